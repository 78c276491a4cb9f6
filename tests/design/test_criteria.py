"""J_f, J_t and stability checked against independent straightforward computations."""

import control
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from synth.design.cache import frequency_responses
from synth.design.criteria import (
    GAMMA, evaluate_network, jf_from_response, jt, normalize_criterion, stability,
)
from synth.errors import ParameterError
from synth.lti import FrequencyResponseSet
from synth.networks import HAND_DESIGNS, parse, resolve_network
from synth.plant.synthetic import synthetic_grid


def jf_plain(grid, num, den, omega, gamma=GAMMA):
    """J_f by a plain python-control loop over the models (the independent reference)."""
    best = (-np.inf, None, None)
    Y = control.tf(num, den)
    for i in range(len(grid)):
        m = grid.model(i)
        sys = control.ss(m.A, m.B, m.C, m.D)
        resp = sys(1j * omega)                       # (1, 3, n_freq)
        G, Pf, Pr = resp[0, 0], resp[0, 1], resp[0, 2]
        P11 = Pf + np.exp(-1j * omega * m.wheelbase / m.speed) * Pr
        ret = 1 + 1j * omega * Y(1j * omega) * G
        vals = np.maximum(np.abs(P11 / ret), gamma / np.abs(ret))
        j = int(np.argmax(vals))
        if vals[j] > best[0]:
            best = (vals[j], i, j)
    return best


@pytest.mark.parametrize("name,values", [("SC-1", {"c": 7.0}), ("SC-3", HAND_DESIGNS["SC-3"]),
                                         ("SC-4", HAND_DESIGNS["SC-4"])])
def test_jf_matches_python_control_loop(grid, fr, name, values):
    net = resolve_network(name)
    num, den = net.admittance(values)
    res = jf_from_response(net.frequency_response(values, fr.omega), fr)
    ref, i, j = jf_plain(grid, num, den, fr.omega)
    assert res.J == pytest.approx(ref, rel=1e-10)      # same formula, double round-off only
    assert (res.model_index, res.freq_index) == (i, j)


def test_jf_vectorised_equals_one_at_a_time(fr):
    net = resolve_network("SC-2")
    rng = np.random.default_rng(0)
    vals = np.exp(rng.uniform(np.log([50, 2, 0.02]), np.log([500, 20, 0.5]), size=(30, 3)))
    batch = jf_from_response(net.frequency_response(vals, fr.omega), fr)
    single = [jf_from_response(net.frequency_response(v, fr.omega), fr).J for v in vals]
    np.testing.assert_allclose(batch.J, single, rtol=1e-12)
    front = jf_from_response(net.frequency_response(vals, fr.omega), fr, road="front")
    assert front.J.shape == (30,)


def test_jf_road_term_and_gamma(fr):
    Y = np.full(fr.omega.size, 7.0 + 0j)
    low = jf_from_response(Y, fr, gamma=1e-3)
    assert low.term == "road"
    high = jf_from_response(Y, fr, gamma=1e4)
    assert high.term == "nyquist"
    # J_f ≥ γ/|1+L| ≥ γ / max|1+L| and scales linearly with γ when the Nyquist term rules
    assert jf_from_response(Y, fr, gamma=2e4).J == pytest.approx(2 * high.J, rel=1e-12)


def direct_jt(grid, num, den):
    """J_t by explicit loops over models and eigenvalues of python-control's closed loop."""
    worst = -np.inf
    for i in range(len(grid)):
        m = grid.model(i)
        rate = control.ss(m.A, m.B[:, :1], m.C @ m.A, 0)
        for lam in control.poles(control.feedback(rate, control.tf(num, den))):
            if lam.imag > 4:
                worst = max(worst, lam.imag / -lam.real if lam.real < 0 else np.inf)
    return worst


@settings(max_examples=15, deadline=None, derandomize=True)
@given(c=st.floats(1.0, 40.0))
def test_jt_matches_direct_loop_for_dampers(grid, c):
    num, den = np.array([c]), np.array([1.0])
    res = jt(grid, num, den)
    ref = direct_jt(grid, num, den)
    if np.isinf(ref):
        assert np.isinf(res.J) and not res.stable
    else:
        assert res.J == pytest.approx(ref, rel=1e-8)   # eigenvalues of a 6×6, rel. ~1e-12
        zeta = res.detail["zeta"]
        assert res.J == pytest.approx(np.sqrt(1 - zeta**2) / zeta, rel=1e-9)


def test_stability_verdicts(grid):
    assert stability(grid, np.array([7.0]), np.array([1.0])).stable
    bad = stability(grid, np.array([1.0]), np.array([1.0]))
    assert not bad.stable and bad.worst_real_part > 0
    assert 40 < bad.omega < 60            # wobble is the offender of a weak damper
    assert bad.speed >= 50
    weave = stability(grid, np.array([60.0]), np.array([1.0]))
    assert not weave.stable and weave.omega < 35      # a strong damper loses weave


def test_capsize_is_ignored(grid):
    # the capsize mode is real and unstable at low speed; with a good damper the grid is
    # 'stable' although an eigenvalue has positive real part
    num, den = np.array([7.0]), np.array([1.0])
    from synth.design.closed_loop import closed_loop_eigenvalues
    ev = closed_loop_eigenvalues(grid, num, den)
    assert ev.real.max() > 0
    assert stability(grid, num, den).stable


def test_evaluate_worst_case_fields(grid, fr):
    res = evaluate_network(parse("c"), {"c": 7.0}, grid, fr, "Jf").to_dict()
    assert set(res) >= {"J", "stable", "worst"}
    assert set(res["worst"]) == {"roll_deg", "speed", "omega"}
    assert res["worst"]["omega"] in fr.omega
    jt_res = evaluate_network(parse("c"), {"c": 7.0}, grid, fr, "jt").to_dict()
    assert jt_res["stable"] and jt_res["J"] > 1


def test_unsupported_criterion_and_mismatched_cache(grid, fr):
    with pytest.raises(ParameterError, match="unsupported criterion"):
        normalize_criterion("H2")
    other = FrequencyResponseSet.from_grid(synthetic_grid((0, 45), (10, 70)))
    with pytest.raises(ParameterError, match="does not belong"):
        evaluate_network(parse("c"), {"c": 7.0}, grid, other, "Jf")
    with pytest.raises(ParameterError):
        evaluate_network(parse("c"), {"c": float("nan")}, grid, fr, "Jf")
    coarse = FrequencyResponseSet.from_grid(grid, np.linspace(20, 70, 11))
    with pytest.raises(ParameterError, match="design frequencies"):
        evaluate_network(parse("c"), {"c": 7.0}, grid, coarse, "Jf")
    with pytest.raises(ParameterError):
        evaluate_network(parse("c"), {"c": -1.0}, grid, fr, "Jt")


def test_disk_cache_round_trip(tmp_path, grid):
    from synth.design import cache
    cache._MEMORY.clear()
    a = frequency_responses(grid, cache_dir=tmp_path)
    assert (tmp_path / next(p.name for p in tmp_path.iterdir()) / "G.npy").exists()
    cache._MEMORY.clear()
    b = frequency_responses(grid, cache_dir=tmp_path)
    assert isinstance(b.G, np.memmap)
    np.testing.assert_array_equal(np.asarray(b.G), a.G)
    np.testing.assert_array_equal(b.P11, a.P11)


@settings(max_examples=20, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10_000), scale=st.floats(0.05, 20.0))
def test_certified_single_precision_equals_double(fr, seed, scale):
    net = resolve_network("SC-4")
    rng = np.random.default_rng(seed)
    base = np.array([10.0, 3.33, 416.7, 0.667])
    vals = base * scale * np.exp(rng.uniform(-1.5, 1.5, size=(19, 4)))
    Y = net.frequency_response(vals, fr.omega)
    auto = jf_from_response(Y, fr)
    double = jf_from_response(Y, fr, precision="double")
    np.testing.assert_array_equal(auto.J, double.J)   # both exact at the same maximiser
    np.testing.assert_array_equal(auto.model_index, double.model_index)
