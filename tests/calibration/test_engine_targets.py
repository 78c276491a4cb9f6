"""Targets measured on the real engine: structural properties, not stored numbers."""

import numpy as np
import pytest

from synth.calibration import parameter_set as ps
from synth.calibration import targets as T
from synth.calibration.artefact import STRAIGHT_FILE, load_artefact
from synth.calibration.linear_models import PlantEvaluator
from synth.calibration.measure import nyquist_values

pytestmark = pytest.mark.slow      # builds the engine (code generation on a cold cache: tens of s)


@pytest.fixture(scope="module")
def at75():
    return PlantEvaluator(ps.parameters_of()).straight([75.0])[0]


def test_every_crossing_is_a_stability_boundary_of_the_real_plant(at75):
    nv = nyquist_values(at75)
    assert nv["crossings"], "sG(jω) at 75 m/s should cross the negative real axis"
    for c in nv["crossings"]:
        lam = np.linalg.eigvals(T.closed_loop_matrix(at75.model, damper=c.damper))
        assert np.min(np.abs(lam - 1j * c.omega)) < 1e-6 * c.omega
        assert c.mode in ("wobble", "weave", "rider lean", "twist", "pitch", "front hop", "bounce", "rear hop")


def test_engine_model_matches_the_shipped_straight_sweep(at75):
    grid, _, _ = load_artefact(STRAIGHT_FILE)
    i = int(np.argmin(np.abs(grid.speed - 75.0)))
    assert np.max(np.abs(grid.A[i] - at75.model.A)) <= 1e-8 * np.max(np.abs(grid.A[i]))


def test_straight_running_is_symmetric_no_road_forcing(at75):
    # upright, a vertical road input cannot steer: |P_front|, |P_rear| vanish (rad/m; in
    # turns they are of order 1-100 rad/m, see the figure written by `synth plant plot road_forcing`)
    H = at75.model.C[0] @ np.linalg.solve(30j * np.eye(at75.model.A.shape[0]) - at75.model.A, at75.model.B)
    assert abs(H[1]) < 1e-9 and abs(H[2]) < 1e-9


def test_weave_is_found_at_every_straight_running_speed_above_the_low_speed_branch():
    # 20-40 m/s: the plant's namer has called the weave "wobble"; the pick must still find
    # it, and the track must be one smooth branch: frequency (rad/s) rising with speed in
    # steps < 35 % per 5 m/s (the measured steepest is 30 %, 20 -> 25 m/s, on plant v2;
    # 23 % on v1: a mode jump would be a factor, not a third)
    speeds = np.arange(20.0, 85.1, 5.0)
    sweep = PlantEvaluator(ps.parameters_of()).straight(speeds)
    track = T.track([s.modes for s in sweep], T.weave)
    assert np.all(np.isfinite(track.real))
    f = np.abs(track.imag)
    assert np.all((f > 10.0) & (f < T.WOBBLE_BAND[0]))
    assert np.all(np.diff(f) > 0) and np.all(np.diff(f) < 0.35 * f[:-1])


def test_upper_body_crossing_is_where_the_mode_is_marginal():
    # the measured crossing (speed m/s, frequency rad/s) must be a marginal eigenvalue of
    # the straight-running model there: |Re λ| below 5e-3 1/s (Brent to 1e-3 m/s, with
    # dRe/dV about 0.8 1/s per m/s); the old chord between sweep points left Re λ ≈ +0.06
    from synth.calibration.measure import SWEEP_SPEEDS, measure

    ev = PlantEvaluator(ps.parameters_of())
    values = measure(ev, SWEEP_SPEEDS, feasibility=False).values
    mode = T.upper_body(ev.straight([values["upper_body_crossing_speed"]])[0].modes)
    assert abs(mode.eigenvalue.real) < 5e-3
    assert abs(mode.eigenvalue.imag) == pytest.approx(values["upper_body_crossing_frequency"], rel=1e-9)
    onset = T.wobble(ev.straight([values["wobble_onset_speed"]])[0].modes)
    assert abs(onset.eigenvalue.real) < 5e-3
