"""Mode tracking of the plant figures (Figs 5–10): wobble and weave followed across speed
by continuation between neighbouring models' state matrices, never by nearest frequency."""

from __future__ import annotations

import numpy as np
import pytest

from synth.paper.plant_figures import (MEETS_MODE, REAL_PAIR, at_roll, follow_mode, tracks)


def block(lam: complex) -> np.ndarray:
    """Real 2×2 block with eigenvalues lam and its conjugate."""
    return np.array([[lam.real, lam.imag], [-lam.imag, lam.real]])


def diagonal_matrices(modes: np.ndarray) -> np.ndarray:
    """State matrices (speeds, 2m, 2m), block diagonal with the upper-half-plane
    eigenvalues ``modes`` (speeds, m): uncoupled modes whose identity is known."""
    s, m = modes.shape
    out = np.zeros((s, 2 * m, 2 * m))
    for i in range(s):
        for j in range(m):
            out[i, 2 * j:2 * j + 2, 2 * j:2 * j + 2] = block(modes[i, j])
    return out


def test_weave_followed_out_of_its_band_past_a_static_mode():
    """A weave leaving its band at low speed stays the weave, and a nearby speed-independent
    mode in the band (less damped there, as a 12.3 rad/s mode of the shipped plant is) is
    not picked."""
    n = 12
    weave = np.linspace(-0.6 + 3.4j, -3.0 + 26.0j, n)        # speed rising
    other = np.full(n, -5.7 + 12.3j)
    wobble = np.linspace(-3.0 + 47.0j, 2.0 + 49.0j, n)
    picked = tracks(diagonal_matrices(np.stack([weave, other, wobble], axis=1)))
    assert np.allclose(picked["weave"], weave)
    assert np.allclose(picked["wobble"], wobble)


def test_a_big_step_does_not_hand_the_weave_to_the_nearer_mode():
    """Fig 9's bug: from 19 to 17 m/s the weave under a 200 N·m/rad spring moves from
    −15.3+13.0j to −19.2+3.3j, farther than the distance to the 12.3 rad/s mode
    (9.7 1/s against 10.5); nearest-eigenvalue tracking took that mode."""
    weave = np.array([-19.21 + 3.33j, -15.29 + 13.02j, -12.56 + 15.74j])
    other = np.array([-5.65 + 12.36j, -5.64 + 12.38j, -5.64 + 12.39j])
    lam, end = follow_mode(diagonal_matrices(np.stack([weave, other], axis=1)), (12.5, 30.0))
    assert np.allclose(lam, weave) and end is None
    assert abs(weave[1] - other[0]) < abs(weave[1] - weave[0])     # the trap is real


def test_track_ends_where_the_mode_turns_into_a_real_pair():
    """A 2×2 block [[a, b], [−c, a]] has eigenvalues a ± j√(bc): complex for bc > 0, a real
    pair for bc < 0; the track ends there (NaN below), with the reason."""
    bc = np.array([-4.0, -1.0, 1.0, 9.0, 25.0])                       # speed rising
    matrices = np.array([[[-3.0, 1.0], [-c, -3.0]] for c in bc])
    lam, end = follow_mode(matrices, (2.0, 10.0))
    assert np.isnan(lam[:2]).all() and end == REAL_PAIR
    assert np.allclose(lam[2:], -3.0 + 1j * np.sqrt(bc[2:]))


def test_track_ends_where_two_modes_cross():
    """Two uncoupled modes passing through the same eigenvalue at the same point of the
    homotopy cannot be told apart: the track ends there rather than guessing."""
    a = np.array([-2.0 + 12.0j, -2.0 + 10.0j, -2.0 + 8.0j])
    b = np.array([-4.0 + 10.0j, -2.0 + 10.0j, 0.0 + 10.0j])             # meets a at the middle
    lam, end = follow_mode(diagonal_matrices(np.stack([a, b], axis=1)), (7.0, 9.0))
    assert np.isfinite(lam[2]) and np.isnan(lam[:2]).all() and end == MEETS_MODE


def test_no_mode_in_the_band_gives_an_empty_track():
    lam, end = follow_mode(diagonal_matrices(np.array([[-1.0 + 5.0j], [-1.0 + 6.0j]])),
                           (20.0, 30.0))
    assert np.isnan(lam).all() and end is None


@pytest.fixture(scope="module")
def shipped_roll0():
    """Plant v1 (the shipped plant until issue 18), roll 0: the regressions below were
    found and measured on it (its 12.3 rad/s mode; v2 has none to jump onto)."""
    from synth.calibration.artefact import load_artefact

    return at_roll(load_artefact("gsxr1000_v1")[0], 0.0)


def test_fig9_spring_weave_never_takes_the_speed_independent_mode(shipped_roll0):
    """On plant v1, roll 0: under every spring of Fig 9 the weave track stays away
    from the 12.3 rad/s mode (present unchanged at every speed: a spring does not touch it)
    and the 200 N·m/rad weave track ends as a real pair, not on that mode."""
    from synth.design.closed_loop import closed_loop_matrices
    from synth.design.robustness import WEAVE_BAND

    sub = shipped_roll0
    static = [e for e in np.linalg.eigvals(sub.A[0]) if abs(e - (-5.67 + 12.27j)) < 0.05]
    assert len(static) == 1                          # the mode the old tracking jumped onto
    for k in (100.0, 200.0, 400.0):
        M = closed_loop_matrices(sub, np.array([k]), np.array([1.0, 0.0]))
        lam, end = follow_mode(M, WEAVE_BAND)
        ok = np.isfinite(lam.real)
        assert np.all(np.abs(lam[ok] - static[0]) > 1.0), k
    M = closed_loop_matrices(sub, np.array([200.0]), np.array([1.0, 0.0]))
    lam, end = follow_mode(M, WEAVE_BAND)
    assert end == REAL_PAIR and sub.speed[np.isfinite(lam.real)].min() == 17.0


@pytest.mark.slow
def test_continuation_matches_tracking_on_finely_built_plant_models(shipped_roll0):
    """Independent check on the real plant path (no matrix interpolation): plant models
    built every 0.05 m/s from 15 to 19 m/s, nearest-eigenvalue tracking of the 200 N·m/rad
    weave from 19 m/s equals the continuation's value at 17 m/s, and the mode turns into a
    real pair before 15 m/s, where the continuation's track ends."""
    from synth.calibration import parameter_set as ps
    from synth.calibration.artefact import build_points
    from synth.design.closed_loop import closed_loop_matrices
    from synth.design.robustness import WEAVE_BAND

    sub = shipped_roll0
    spring = (np.array([200.0]), np.array([1.0, 0.0]))
    lam, _ = follow_mode(closed_loop_matrices(sub, *spring), WEAVE_BAND)
    at = {float(v): lam[i] for i, v in enumerate(sub.speed)}
    speeds = np.round(np.arange(15.0, 19.0 + 1e-9, 0.05), 6)
    v1 = ps.parameters_of(ps.load_layout(ps.data_file("gsxr1000_v1_params.json")))
    fine, _, _ = build_points(v1, [0.0], list(speeds))
    ev = np.linalg.eigvals(closed_loop_matrices(fine, *spring))
    current = ev[-1][np.argmin(np.abs(ev[-1] - at[19.0]))]
    assert abs(current - at[19.0]) < 1e-8 * abs(current)    # same models at the grid speeds
    real_below = None
    for i in range(len(speeds) - 1, -1, -1):
        current = ev[i][np.argmin(np.abs(ev[i] - current))]
        if speeds[i] == 17.0:
            assert abs(current - at[17.0]) < 1e-8 * abs(current)
        if current.imag <= 1e-9 and real_below is None:
            real_below = speeds[i]
    assert real_below is not None and 15.0 < real_below < 17.0 and np.isnan(at[15.0])
