"""Mode names from mode shapes, and the steering loop closed with a compensator."""

import numpy as np
import pytest

from synth.calibration.targets import WOBBLE_BAND
from synth.design.closed_loop import closed_loop_matrices
from synth.design.plant_source import load_default_plant
from synth.errors import ParameterError
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, ModelGrid
from synth.plant import Plant, classify
from synth.plant.modes import participation, swings

VERTICAL_NAMES = ("bounce", "pitch", "front hop", "rear hop")
VERTICAL_GROUPS = ("bounce", "pitch", "fork", "swingarm")
LATERAL_GROUPS = ("steer", "twist", "frame", "lean")


def closed_loop_matrix(model, num, den):
    """The design layer's loop closure on one linear model."""
    return closed_loop_matrices(ModelGrid.stack([model]), num, den)[0]


def _named(modes, name):
    return [m for m in modes if m.name == name]


@pytest.fixture(scope="module")
def gsxr1000_grid():
    """The shipped calibrated plant Ω (560 linear models of the gsxr1000 parameter set)."""
    return load_default_plant()


@pytest.fixture(scope="module")
def gsxr1000():
    """The shipped machine from its parameter file (same models as the artefact)."""
    return Plant("gsxr1000_params")


@pytest.fixture(scope="module")
def gsxr1000_v1():
    """The previous shipped machine (plant v1, gsxr1000_v1_params.json): the namer's
    measured worst cases and surveyed eigenvalues below were taken on it."""
    return Plant("gsxr1000_v1_params")


def check_names(modes, where):
    """The naming rules every model must satisfy (see synth.plant.modes)."""
    wobble, weave = _named(modes, "wobble"), _named(modes, "weave")
    assert len(wobble) == 1, where
    assert WOBBLE_BAND[0] <= wobble[0].frequency <= WOBBLE_BAND[1], (where, wobble[0].eigenvalue)
    if any(swings(m.eigenvalue) and m.frequency < WOBBLE_BAND[0] and m.shares["frame"] >= 0.3
           for m in modes):                                  # an oscillating frame mode exists
        assert len(weave) == 1, where
    for name in ("capsize", "rider lean", "twist", *VERTICAL_NAMES):
        assert len(_named(modes, name)) <= 1, (where, name)
    for m in modes:
        if m.name in VERTICAL_NAMES:                        # pitch & co. are vertical motions
            vertical = sum(m.shares[g] for g in VERTICAL_GROUPS)
            assert vertical >= sum(m.shares[g] for g in LATERAL_GROUPS), (where, m)
    fast = [m for m in modes if swings(m.eigenvalue) and m.frequency >= WOBBLE_BAND[0]]
    steer_led = [m for m in fast if m.shares["steer"] >= max(m.shares.values())]
    assert all(m.name not in VERTICAL_NAMES for m in steer_led), where
    return wobble[0], (weave[0] if weave else None)


def test_straight_running_mode_names(sl2001):
    weave_frequency = []
    for speed in (15.0, 30.0, 50.0, 75.0):
        modes = sl2001.modes(0.0, speed)
        check_names(modes, speed)
        weave = _named(modes, "weave")
        assert len(weave) == 1, speed
        assert len(_named(modes, "capsize")) == 1 and _named(modes, "capsize")[0].frequency == 0
        assert {"front hop", "rear hop"} <= {m.name for m in modes}
        weave_frequency.append(weave[0].frequency)
    assert np.all(np.diff(weave_frequency) > 0)         # weave frequency rises with speed
    assert weave_frequency[-1] < 35.0


def _relative_steps(values):
    values = np.asarray(values)
    return np.abs(np.diff(values)) / values[:-1]


def test_sl2001_names_along_speed_and_roll_lines(sl2001):
    """Speed line at 30 deg and roll lines 0–45 deg at 11 and 61 m/s: the rules hold and
    the wobble's frequency moves by < 15 % between neighbouring trims (measured ≤ 13 % on
    the whole grid, where wobble and front hop veer above 60 m/s; a jump to another
    branch — twist 70–105, weave ≤ 21 rad/s — would be > 35 %)."""
    speeds = [v for v in PAPER_SPEEDS if (v - 7) % 4 == 0]
    along_speed = [check_names(sl2001.modes(30.0, v), (30.0, v))[0].frequency for v in speeds]
    assert _relative_steps(along_speed).max() < 0.15
    for speed in (11.0, 61.0):
        rolls = [float(r) for r in range(3, 46, 3)]
        trims = [sl2001.trim(0.0, speed)] + sl2001.solver.roll_path(speed, rolls, start=sl2001.trim(0.0, speed))
        along_roll = [check_names(sl2001.modes(t.roll_deg, speed, trim=t), (t.roll_deg, speed))[0].frequency
                      for t in trims]
        assert _relative_steps(along_roll).max() < 0.15, speed


def test_gsxr1000_names_on_the_shipped_grid(gsxr1000_grid):
    """All 560 models of the shipped plant; the wobble frequency moves by < 15 % between
    neighbouring trims of Ω (measured ≤ 10.5 %)."""
    grid = gsxr1000_grid
    wobble = {}
    for k in range(len(grid)):
        key = (float(grid.roll_deg[k]), float(grid.speed[k]))
        wobble[key] = check_names(classify(grid.A[k], grid.states), key)[0].frequency
    steps = [abs(wobble[n] - f) / f for (r, v), f in wobble.items()
             for n in ((r + 3.0, v), (r, v + 2.0)) if n in wobble]
    assert len(steps) > 1000 and max(steps) < 0.15


@pytest.mark.slow
@pytest.mark.parametrize("plant_name, limit", [("sl2001", 0.16), ("gsxr1000_v1", 0.15)])
def test_names_over_the_whole_grid_and_beyond(request, plant_name, limit):
    """Ω plus the 48 and 50 deg rows (630 trims, ~20 s CPU each): the rules hold at every
    trim, and the wobble's frequency steps between neighbouring trims stay below the
    measured worst cases documented in synth.plant.modes (14.6 % sl2001, 13.4 % gsxr1000)."""
    plant = request.getfixturevalue(plant_name)
    rolls = list(PAPER_ROLLS_DEG) + [48.0, 50.0]
    trims, models = plant.trims_and_models(rolls, PAPER_SPEEDS)
    wobble = {}
    for trim, model in zip(trims, models):
        key = (trim.roll_deg, trim.speed)
        modes = plant.modes(*key, A=model.A, trim=trim)
        wobble[key] = check_names(modes, key)[0].frequency
        assert len(_named(modes, "capsize")) == 1 and len(_named(modes, "rider lean")) == 1, key
    steps = [abs(wobble[n] - f) / f for (r, v), f in wobble.items()
             for n in ((r + 3.0, v), (r + 2.0, v), (r, v + 2.0)) if n in wobble]
    assert len(wobble) == 630 and max(steps) < limit


@pytest.mark.parametrize("plant_name, roll, speed, eigenvalue", [
    # The previous kinetic-energy namer called these wobbles "pitch" (found by a survey of
    # both parameter sets over Ω; steer share 0.34 and 0.19 against pitch 0.11 and 0.24).
    ("gsxr1000_v1", 30.0, 15.0, -0.489 + 47.734j),
    ("sl2001", 36.0, 7.0, 0.816 + 38.056j),
])
def test_wobble_coupled_with_pitch_is_named_wobble(request, plant_name, roll, speed, eigenvalue):
    plant = request.getfixturevalue(plant_name)
    modes = plant.modes(roll, speed)
    nearest = min(modes, key=lambda m: abs(m.eigenvalue - eigenvalue))
    assert abs(nearest.eigenvalue - eigenvalue) < 1e-3 * abs(eigenvalue)
    assert nearest.name == "wobble"
    check_names(modes, (plant_name, roll, speed))


def test_participation_is_the_eigenvalue_sensitivity_to_the_diagonal(sl2001):
    """Independent check: |∂λ_i/∂A_kk| by central differences of the eigenvalues."""
    A = sl2001.linear_model(20.0, 30.0).A
    lam, P = participation(A)
    i = int(np.argmin(np.abs(lam - (lam[np.abs(lam.imag) > 30][0]))))   # a fast oscillation
    h = 1e-6 * np.abs(A).max()
    raw = []
    for k in range(A.shape[0]):
        E = np.zeros_like(A)
        E[k, k] = h
        up, down = np.linalg.eigvals(A + E), np.linalg.eigvals(A - E)
        d = (up[np.argmin(np.abs(up - lam[i]))] - down[np.argmin(np.abs(down - lam[i]))]) / (2 * h)
        raw.append(abs(d))
    raw = np.array(raw) / np.sum(raw)
    np.testing.assert_allclose(P[:, i], raw, atol=1e-5)


def test_names_do_not_depend_on_state_units(sl2001):
    """Rescaling the states (rad → mrad, m → mm, …) changes no name and no share."""
    lm = sl2001.linear_model(27.0, 45.0)
    scale = np.random.default_rng(3).uniform(1e-3, 1e3, lm.A.shape[0])
    scaled = (lm.A * scale[:, None]) / scale[None, :]
    before, after = classify(lm.A, lm.states), classify(scaled, lm.states)
    assert [m.name for m in before] == [m.name for m in after]
    for a, b in zip(before, after):
        assert a.eigenvalue == pytest.approx(b.eigenvalue, rel=1e-8, abs=1e-8)
        assert all(a.shares[g] == pytest.approx(b.shares[g], abs=1e-6) for g in a.shares)


def test_classify_rejects_mismatched_state_names():
    with pytest.raises(ParameterError, match="state names"):
        classify(np.eye(3), ("steer", "roll"))


def test_names_are_mirror_invariant(sl2001):
    right = [(m.name, round(m.eigenvalue.real, 6), round(m.eigenvalue.imag, 6)) for m in sl2001.modes(21.0, 33.0)]
    left = [(m.name, round(m.eigenvalue.real, 6), round(m.eigenvalue.imag, 6)) for m in sl2001.modes(-21.0, 33.0)]
    assert right == left


def test_damper_loop_equals_damper_in_the_plant(sl2001):
    c = 7.4
    lm = sl2001.linear_model(15.0, 40.0)
    closed = np.linalg.eigvals(closed_loop_matrix(lm, [c], [1.0]))
    damped = Plant(sl2001.params.replace(include_steering_damper=True, steering_damper=c))
    reference = np.linalg.eigvals(damped.linear_model(15.0, 40.0).A)
    np.testing.assert_allclose(np.sort_complex(closed), np.sort_complex(reference), rtol=1e-7,
                               atol=1e-7 * np.abs(reference).max())


def test_damper_adds_wobble_damping(sl2001):
    def wobble_damping(A):
        (wobble,) = _named(sl2001.modes(0.0, 50.0, A=A), "wobble")
        return wobble.damping_ratio
    lm = sl2001.linear_model(0.0, 50.0)
    assert wobble_damping(closed_loop_matrix(lm, [7.4], [1.0])) > wobble_damping(lm.A)


@pytest.mark.parametrize("num, den", [
    ([0.15, 5.0], [1.0]),                                  # inerter ∥ damper (improper)
    ([400.0, 0.0], [1.0, 400.0 / 5.0, 400.0 / 0.15]),      # s(k, c, b): k s/(s² + s k/c + k/b)
])
def test_closed_loop_poles_solve_the_characteristic_equation(sl2001, num, den):
    lm = sl2001.linear_model(30.0, 25.0)
    lam = np.linalg.eigvals(closed_loop_matrix(lm, num, den))
    n = lm.A.shape[0]
    for s in lam[np.abs(lam.imag) > 5.0][:6]:
        G = lm.C[0] @ np.linalg.solve(s * np.eye(n) - lm.A, lm.B[:, 0])
        Y = np.polyval(num, s) / np.polyval(den, s)
        assert abs(1 + s * Y * G) < 1e-6 * (1 + abs(s * Y * G))
