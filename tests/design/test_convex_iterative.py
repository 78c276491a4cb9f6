"""The iterative convex J_f design on the synthetic test plant (4 × 4 grid, conftest).

Every claim of the method is checked against something independent: J_f against the
criteria module, stability against closed-loop eigenvalues, passivity against the exact PR
test, monotonicity of the step log, feasibility of constraint generation against all rows,
and "never worse than a warm start".
"""

from __future__ import annotations

import numpy as np
import pytest

from synth.design.problem import DesignProblem
from synth.design.closed_loop import closed_loop_eigenvalues
from synth.design.convex import (
    ConvexSettings, best_damper, family_for, optimize_convex, order_bound,
)
from synth.design.convex.families import network_family, pr_family
from synth.design.convex.iterative import (
    StepModel, _scale, linearize, problem_for, run_convex, solve_step, _violations, _worst,
)
from synth.design.criteria import evaluate_admittance
from synth.errors import InfeasibleError, ParameterError
from synth.networks import HAND_DESIGNS, named_network
from synth.pr import is_positive_real

FAST = ConvexSettings(max_steps=25, time_limit=30.0)


def _check_design(result, grid, fr):
    """Independent verification of a returned design."""
    num, den = np.asarray(result.numerator), np.asarray(result.denominator)
    ev = evaluate_admittance(num, den, None, grid, fr, "Jf")
    assert ev.J == pytest.approx(result.J, rel=1e-6)
    lam = closed_loop_eigenvalues(grid, num, den)
    assert np.all(lam.real[np.abs(lam.imag) > 1.0] < 0)
    assert is_positive_real(num, den).positive_real
    js = [s.J for s in result.steps]
    assert all(b <= a * (1 + 1e-12) for a, b in zip(js, js[1:]))       # monotone


@pytest.fixture(scope="module")
def damper(grid, fr):
    return best_damper(grid, fr)


def test_best_damper_is_stable_and_scan_optimal(grid, fr, damper):
    c, J = damper
    assert evaluate_admittance([c], [1.0], None, grid, fr, "Jf").J == pytest.approx(J)
    for factor in (0.8, 1.25):      # neighbours on the scan are no better (or unstable)
        ev = evaluate_admittance([c * factor], [1.0], None, grid, fr, "Jf")
        assert (not ev.stable) or ev.J >= J * (1 - 1e-9)


def test_sc5_beats_damper_and_is_verified(grid, fr, damper):
    res = optimize_convex("SC-5", grid, fr, restarts=0, settings=FAST)
    _check_design(res, grid, fr)
    assert res.J < damper[1] * 0.99                 # a real improvement over the damper
    d = res.to_dict()
    assert {"network", "params", "J", "worst", "starts", "numerator", "denominator"} <= set(d)
    assert set(d["worst"]) >= {"roll_deg", "speed", "omega"}
    assert all(s["solve_s"] >= 0 and s["active"] >= 1 for s in d["steps"])


@pytest.mark.parametrize("name", ["SC-2", "SC-3", "SC-4"])
def test_fixed_structure_families(grid, fr, name):
    res = optimize_convex(name, grid, fr, restarts=0, settings=FAST)
    _check_design(res, grid, fr)
    # The element values rebuild the reported admittance through the network algebra.
    num, den = named_network(name).admittance(res.params)
    assert np.allclose(num, res.numerator, rtol=1e-9) and np.allclose(den, res.denominator)


def test_warm_start_is_never_worsened(grid, fr):
    values = HAND_DESIGNS["SC-4"]
    num, den = named_network("SC-4").admittance(values)
    start = evaluate_admittance(num, den, None, grid, fr, "Jf")
    if not start.stable:
        pytest.skip("the hand design does not stabilise the synthetic plant")
    res = optimize_convex("SC-4", grid, fr, starts=[(num, den)], restarts=0, settings=FAST)
    assert res.starts[0]["J_start"] == pytest.approx(start.J, rel=1e-9)
    assert res.starts[0]["J"] <= start.J * (1 + 1e-12)
    assert res.J <= start.J


def test_unstabilising_start_raises(grid, fr):
    family = pr_family(1)
    with pytest.raises(InfeasibleError, match="not admissible"):
        run_convex(problem_for(DesignProblem(grid, fr), family), family,
                   ([1e-3, 1e-3], [1.0, 1.0]), settings=FAST)


def test_non_pr_start_raises(grid, fr, damper):
    c, w = damper[0], 37.6             # light damping and ω1 ≠ ω2 violate the theorem
    num, den = c * np.array([1.0, 0.01 * w, w**2]), np.array([1.0, 0.01 * w, 4 * w**2])
    assert not is_positive_real(num, den).positive_real
    with pytest.raises(InfeasibleError, match="positive-real"):
        run_convex(problem_for(DesignProblem(grid, fr), pr_family(2)), pr_family(2), (num, den),
                   settings=FAST)


def test_jt_is_refused_and_unknown_networks_too(grid, fr):
    with pytest.raises(ParameterError, match="J_f only"):
        optimize_convex("SC-5", grid, fr, "Jt")
    with pytest.raises(ParameterError, match="supports"):
        family_for("p(k,c)")
    assert family_for("s(k,b,c)").name == "SC-2"          # same structure, other order
    assert family_for(order=3).degree == 3


@pytest.mark.parametrize("kind", ["joint", "Y", "1/Y"])
def test_constraint_generation_ends_feasible_for_all_rows(grid, fr, damper, kind):
    """After a step, every one of the linearised rows (all pairs) holds to the tolerance,
    so the inner-approximation argument applies to the full problem, not the active set."""
    family = pr_family(2)
    settings = ConvexSettings()
    prob = problem_for(DesignProblem(grid, fr), family, settings=settings)
    num, den = family.damper_like(damper[0], prob.omega_s)
    n, d = _scale(num, prob.omega_s), _scale(den, prob.omega_s)
    n, d = n / np.abs(d).max(), d / np.abs(d).max()
    lin = linearize(prob, n, d)
    model = StepModel(kind, family, settings, prob.hurwitz_V)
    sol, _, rounds, _, _ = solve_step(model, prob, lin, family,
                                      _worst(lin.ratios.ravel(), 4), np.zeros(0, int),
                                      1.0, settings)
    assert sol is not None and sol[2] >= -1e-9        # τ ≥ 0: the iterate is feasible
    perf, stab = _violations(prob, lin, sol[0], sol[1], sol[2], settings.stability_margin)
    assert perf.max() <= 1e-5 and stab.max() <= 1e-5
    # Inner approximation: the true J_f terms obey the certified bound J_k/(1 + τ·…).
    ratios = prob.ratios(sol[0], sol[1])
    assert ratios.max() <= lin.J * (1 + 1e-6)


def test_alternating_scheme_also_monotone(grid, fr):
    res = optimize_convex("SC-5", grid, fr, restarts=0,
                          settings=ConvexSettings(steps="alternate", max_steps=12))
    _check_design(res, grid, fr)
    assert {s.kind for s in res.steps} == {"Y", "1/Y"}


@pytest.mark.slow
def test_order_curve_is_non_increasing_and_verified(grid, fr, damper):
    curve = order_bound(grid, fr, orders=(1, 2, 3), settings=FAST, restarts=0)
    Js = [p["J"] for p in curve.points]
    assert [p["order"] for p in curve.points] == [1, 2, 3]
    assert Js[0] <= damper[1] and all(b <= a for a, b in zip(Js, Js[1:]))
    for p in curve.points:
        ev = evaluate_admittance(np.array(p["numerator"]), np.array(p["denominator"]),
                                 None, grid, fr, "Jf")
        assert ev.stable and ev.J == pytest.approx(p["J"], rel=1e-9)
    assert curve.to_dict()["upper_bounds_only"] is True


def test_family_members_round_trip():
    for name in ("SC-2", "SC-3", "SC-4"):
        fam = network_family(name)
        for num, den in fam.spread_members(7.0, 37.6):
            assert fam.contains(num, den)
            values = fam.element_values(num, den)
            n2, d2 = named_network(name).admittance(values)
            w = 1j * np.geomspace(1.0, 1e3, 7)
            assert np.allclose(np.polyval(n2, w) / np.polyval(d2, w),
                               np.polyval(num, w) / np.polyval(den, w), rtol=1e-9)
            y = abs(np.polyval(num, 37.6j) / np.polyval(den, 37.6j))
            assert y == pytest.approx(7.0, rel=1e-12)


@pytest.mark.parametrize("name", ["SC-2", "SC-3", "SC-4"])
def test_structures_are_multi_affine_and_match_the_networks(name):
    from synth.design.convex.structured import STRUCTURES, _scaled, affine_maps
    rng = np.random.default_rng(3)
    st = STRUCTURES[name]
    net = named_network(name)
    for _ in range(3):
        values = {k: float(v) for k, v in zip(net.element_names,
                                               rng.uniform(0.2, 20.0, len(net.element_names)))}
        theta = st.from_elements(values)
        assert st.to_elements(theta) == pytest.approx(values, rel=1e-12)
        num, den = st.polys(theta)
        w = 1j * np.geomspace(0.1, 100, 9)
        n2, d2 = net.admittance(values)
        assert np.allclose(np.polyval(num, w) / np.polyval(den, w),
                           np.polyval(n2, w) / np.polyval(d2, w), rtol=1e-10)
        for block in st.blocks:                    # affine in each block, exactly
            Tn, tn, Td, td = affine_maps(st, theta, block, 30.0)
            other = theta.copy()
            other[list(block)] = rng.uniform(0.1, 10.0, len(block))
            n_ref, d_ref = _scaled(st, other, 30.0)
            tb = other[list(block)]
            assert np.allclose(Tn @ tb + tn, n_ref, rtol=1e-9, atol=1e-9 * np.abs(n_ref).max())
            assert np.allclose(Td @ tb + td, d_ref, rtol=1e-9, atol=1e-9 * np.abs(d_ref).max())


def test_sqp_style_short_coefficients_are_accepted(grid, fr):
    """SQP reports SC-2 as num = [k, 0] (two coefficients): a valid warm start."""
    num, den = named_network("SC-2").admittance({"k": 600.0, "c": 9.0, "b": 0.3})
    fam = network_family("SC-2")
    assert fam.element_values(num, den) == pytest.approx({"k": 600.0, "c": 9.0, "b": 0.3})


def test_structured_start_outside_family_is_refused(grid, fr):
    from synth.design.convex.structured import run_structured
    fam = network_family("SC-4")
    prob = problem_for(DesignProblem(grid, fr), fam)
    # a0 d2 ≠ a2 d0: a biquadratic that is not an SC-4 network
    with pytest.raises(InfeasibleError, match="not a member"):
        run_structured(prob, fam, ([10.0, 50.0, 1000.0], [1.0, 20.0, 625.0]),
                       FAST)


def test_a_run_failing_verification_gives_way_to_the_next(grid, fr, monkeypatch):
    """If the best run's end fails the criteria module's re-check (a marginal mode on the
    axis can flip between two eigenvalue computations), the next verified run is returned
    and the failure is recorded; before, the whole optimisation raised."""
    import synth.design.convex.optimize as convex
    real = convex.verified_result
    calls = []

    def first_fails(family, design, run, *args):
        calls.append(run.J)
        if len(calls) == 1:
            raise InfeasibleError("internal error: the convex result is not stable (test)")
        return real(family, design, run, *args)

    monkeypatch.setattr(convex, "verified_result", first_fails)
    res = optimize_convex("SC-5", grid, fr, restarts=2, sqp=None,
                          settings=ConvexSettings(max_steps=6, keep=2))
    assert len(calls) == 2 and calls[0] <= calls[1] and res.J == pytest.approx(calls[1])
    assert "failed verification" in res.detail["verification_failures"][0]
    _check_design(res, grid, fr)


def test_a_run_returns_the_bits_its_last_check_accepted(grid, fr, damper, monkeypatch):
    """The design a run returns is, bit for bit, the last one the exact check admitted.
    Before, the check saw the iterate before its normalisation and the result after it
    (and after dividing by den[0]); on a degree-6 optimum of the shipped plant that
    rounding moved a mode by 5e-5 1/s and the verified result failed the rule."""
    from synth.design.convex import iterative
    from synth.design.convex.starts import as_admittance
    accepted = []
    real = iterative._admissible

    def recording(prob, n, d):
        ok, why = real(prob, n, d)
        if ok:
            accepted.append(iterative.physical(n, d, prob.omega_s))
        return ok, why

    monkeypatch.setattr(iterative, "_admissible", recording)
    family = pr_family(2)
    prob = problem_for(DesignProblem(grid, fr), family)
    run = run_convex(prob, family, as_admittance(([damper[0]], [1.0])), FAST)
    assert len(run.steps) >= 2 and run.J < run.J_start
    num, den = accepted[-1]
    assert np.array_equal(run.num, num) and np.array_equal(run.den, den)
