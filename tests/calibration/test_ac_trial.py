"""Issue 18's A-and-C trial (docs/calibration.md): the evidence that led from plant v2 to v3.

* v2 (the previous plant) has no A: its straight-running wobble at 75 m/s is stable
  without a damper;
* the trial's parameter set (``gsxr1000_ac_trial_params.json``, inside v2's bounds) has A
  and C within the spec's 3 %, wobble unstable at 75 m/s without a damper;
* what binds: on the trial, straight-running weave loses rule (a) at a smaller damper at
  65 m/s than at 75 m/s, so the band's upper edge leaves the study's trim (0°, 75).
"""

import math

import pytest

from synth.calibration import damper_fit as F
from synth.calibration import parameter_set as ps
from synth.calibration import targets as T
from synth.calibration.damper import DamperLoop
from synth.calibration.linear_models import PlantEvaluator
from synth.calibration.measure import nyquist_values


@pytest.fixture(scope="module")
def trial():
    return PlantEvaluator(ps.parameters_of(ps.load_layout(ps.data_file("gsxr1000_ac_trial_params.json"))))


def test_previous_plant_v2_has_no_A():
    ev = PlantEvaluator(ps.parameters_of(ps.load_layout(ps.data_file("gsxr1000_v2_params.json"))))
    lin = ev.straight([75.0])[0]
    assert T.wobble(lin.modes).eigenvalue.real < 0
    assert math.isnan(nyquist_values(lin)["values"]["A_frequency"])


def test_trial_has_A_and_C_within_three_per_cent(trial):
    lin = trial.straight([75.0])[0]
    assert T.wobble(lin.modes).eigenvalue.real > 0          # wobble unstable without a damper
    v = nyquist_values(lin)["values"]
    assert v["A_frequency"] == pytest.approx(47.6, rel=0.03)
    assert v["C_frequency"] == pytest.approx(28.4, rel=0.03)
    assert -0.12 < v["C_value"] < -0.10 and v["A_value"] < v["C_value"]


def test_trial_upper_edge_binds_at_mid_high_speed(trial):
    speeds = (65.0, 75.0)
    loop = DamperLoop([s.model for s in trial.straight(speeds)], [(0.0, v) for v in speeds])
    d = F.critical_dampers(loop)
    c65, c75 = d[(0.0, 65.0)][2], d[(0.0, 75.0)][2]
    assert 8.5 < c65 < c75 < 10.0
    assert d[(0.0, 75.0)][3] == pytest.approx(28.4, rel=0.05)   # weave at C's frequency


def test_ac_objective_is_finite_on_the_trial():
    r = F.damper_residuals_ac(ps.load_layout(ps.data_file("gsxr1000_ac_trial_params.json")))
    assert r.shape == (F.RESIDUALS,) and all(math.isfinite(x) for x in r)
    assert abs(r[6]) < 1.5 * 1.5          # A's frequency within 1.5 tolerances (weighted ×1.5)
