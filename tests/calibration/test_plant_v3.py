"""Issue 18's plant-v3 candidate (``gsxr1000_v3_candidate_params.json``, artefact
``plant_gsxr1000_v3_candidate.npz``; docs/calibration.md, "The v3 candidate"): known
answers for the damper band, its edges, the optima, A and C, at the tolerances reached.

The candidate is not the default plant (the lead decides); these tests keep its
characteristics from drifting and check the artefact against its parameter file.
"""

import math

import numpy as np
import pytest

from synth.calibration import artefact as art
from synth.calibration import damper as D
from synth.calibration import parameter_set as ps
from synth.calibration import targets as T
from synth.calibration.linear_models import PlantEvaluator
from synth.calibration.measure import nyquist_values

NAME = "gsxr1000_v3_candidate"
STUDY = {"low": 6.1328, "high": 9.1992, "jt_c": 7.2526, "jt_J": 112.99, "jf_c": 8.0695, "jf_J": 109.84,
         "low_omega": 54.40, "high_omega": 28.36, "A": 47.6, "C": 28.4}
# reached by the candidate (docs/calibration.md): band +0.1 %, -0.6 %; edges' frequencies
# -0.2 %, -0.2 %; J_t c +0.5 %, J -6.1 %; J_f c -4.8 %, J +0.4 %; A +0.2 %, C -0.3 %
# ("done when": 5, 5, 10, 10, 10, 25, 10, 25, 3, 3 %)
REACHED = {"low": 0.01, "high": 0.01, "low_omega": 0.01, "high_omega": 0.01, "jt_c": 0.01, "jt_J": 0.07,
           "jf_c": 0.055, "jf_J": 0.01, "A": 0.01, "C": 0.01}


@pytest.fixture(scope="module")
def candidate():
    grid, fr, meta = art.load_artefact(NAME)
    return grid, fr, meta, D.characteristics(grid, fr)


def test_candidate_artefact_is_built_from_its_parameter_file(candidate):
    grid, fr, meta, _ = candidate
    assert len(grid) == 560 and meta["unreachable"] == 0
    assert meta["plant_version"] == "v3-candidate" != art.CURRENT_VERSION
    assert meta["parameter_hash"] == art.parameter_hash(ps.data_file(art.VERSIONS[NAME][1]))
    # the default plant is untouched
    assert art.load_artefact("gsxr1000")[2]["parameter_file"] == ps.PARAMETER_FILE


def test_candidate_keeps_the_machine_total_mass():
    from synth.calibration.v3_fit import TOTAL_MASS_KG

    layout = ps.load_layout(ps.data_file(art.VERSIONS[NAME][1]))
    assert sum(layout["masses_kg"].values()) == pytest.approx(TOTAL_MASS_KG, abs=1e-9)
    ps.check_provenance(layout)
    for path, info in layout["provenance"].items():
        if info["status"] == "calibrated" and "bounds" in info:
            lo, hi = info["bounds"]
            assert lo <= ps.get_path(layout, path) <= hi, path


def test_candidate_damper_band_and_edges(candidate):
    b = candidate[3]["band"]
    assert b["low"] == pytest.approx(STUDY["low"], rel=REACHED["low"])
    assert b["high"] == pytest.approx(STUDY["high"], rel=REACHED["high"])
    low, high = b["low_edge"], b["high_edge"]
    # wobble within 2 roll / 2 speed steps of (45 deg, 11 m/s); weave at (0 deg, 75 m/s)
    assert low["mode"] == "wobble" and low["roll_deg"] >= 39.0 and low["speed"] <= 15.0
    assert low["omega"] == pytest.approx(STUDY["low_omega"], rel=REACHED["low_omega"])
    assert high["mode"] == "weave" and high["roll_deg"] <= 6.0 and high["speed"] >= 71.0
    assert high["omega"] == pytest.approx(STUDY["high_omega"], rel=REACHED["high_omega"])
    assert b["rule_b_margin"] > 0


def test_candidate_damper_optima(candidate):
    jt, jf = candidate[3]["jt"], candidate[3]["jf"]
    assert jt["c"] == pytest.approx(STUDY["jt_c"], rel=REACHED["jt_c"])
    assert jt["J"] == pytest.approx(STUDY["jt_J"], rel=REACHED["jt_J"])
    assert jt["mode"] == "wobble" and jt["roll_deg"] >= 39.0 and jt["speed"] <= 15.0
    assert jt["zeta"] < 0.015
    assert jf["c"] == pytest.approx(STUDY["jf_c"], rel=REACHED["jf_c"])
    assert jf["J"] == pytest.approx(STUDY["jf_J"], rel=REACHED["jf_J"])
    assert jf["roll_deg"] >= 39.0 and jf["omega"] > D.WOBBLE_MIN
    assert jf["speed"] <= JF_WORST_SPEED_REACHED


#: J_f's worst trim speed reached (study 9 m/s, "done when" ≤ 15 m/s).
JF_WORST_SPEED_REACHED = 17.0


def test_candidate_A_and_C():
    lin = PlantEvaluator(ps.parameters_of(ps.load_layout(ps.data_file(art.VERSIONS[NAME][1])))).straight([75.0])[0]
    assert T.wobble(lin.modes).eigenvalue.real > 0          # wobble unstable without a damper
    v = nyquist_values(lin)["values"]
    assert v["A_frequency"] == pytest.approx(STUDY["A"], rel=REACHED["A"])
    assert v["C_frequency"] == pytest.approx(STUDY["C"], rel=REACHED["C"])
    # C on the negative real axis at -1/(band's upper end), A beyond it (a smaller damper)
    assert v["C_value"] == pytest.approx(-1.0 / STUDY["high"], rel=0.02)
    assert v["A_value"] < v["C_value"] and math.isfinite(v["A_value"])


def test_candidate_weave_edge_is_at_the_envelope_end():
    # the binding constraint of the A-and-C trial: straight-running weave's critical damper
    # must be smallest at 75 m/s, not at 63-69 m/s
    from synth.calibration import damper_fit as F

    ev = PlantEvaluator(ps.parameters_of(ps.load_layout(ps.data_file(art.VERSIONS[NAME][1]))))
    speeds = (55.0, 61.0, 65.0, 69.0, 73.0, 75.0)
    loop = D.DamperLoop([s.model for s in ev.straight(speeds)], [(0.0, v) for v in speeds])
    d = F.critical_dampers(loop)
    c = np.array([d[(0.0, v)][2] for v in speeds])
    assert c[-1] == c.min()


def test_named_artefact_builder_refuses_unknown_and_default_plants():
    from synth.errors import ParameterError

    with pytest.raises(ParameterError, match="not one of"):
        art.build_named_artefact("gsxr1000_v9", "v9")
    with pytest.raises(ParameterError, match="default plant"):
        art.build_named_artefact("gsxr1000", "v2")
