"""SQP's constraint generation over trims, its restarts, and SC-5's screened starts."""

import numpy as np
import pytest

import synth.design.active_trims as active_trims
import synth.design.epigraph as epigraph
import synth.design.multistart as multistart
import synth.design.sqp as sqp
from synth.design.closed_loop import closed_loop_hessenberg, hessenberg_eigenvalues
from synth.design.criteria import evaluate_network
from synth.design.parameterization import _drop_negligible_leading, design_target
from synth.networks import parse
from synth.design.problem import DesignProblem


def test_subset_of_models_is_the_same_rows(padded_grid):
    num, den = parse("s(b,p(k,c))").admittance({"b": 0.3, "k": 900.0, "c": 12.0})
    full = closed_loop_hessenberg(padded_grid, num, den)
    idx = np.array([3, 0, 2])
    assert np.array_equal(closed_loop_hessenberg(padded_grid, num, den, idx), full[idx])


@pytest.mark.parametrize("net", ["SC-2", "SC-3"])
def test_active_trims_reach_the_full_problems_optimum(grid, fr, net, monkeypatch):
    """Optimising on active trims only must end where the all-trims problem ends (same
    start, same local optimum): J within 1e-5 relative, the SLSQP termination tolerance
    (ftol 1e-7 on J/J₀) amplified by the different iteration paths; and the active-trims
    result is independently stable on every model."""
    fast = sqp.optimize_network(net, grid, fr, "Jf", n_random=0)
    monkeypatch.setattr(active_trims, "JF_INITIAL", 10 ** 6)   # every trim active from the start
    monkeypatch.setattr(active_trims, "STAB_INITIAL", 10 ** 6)
    full = sqp.optimize_network(net, grid, fr, "Jf", n_random=0)
    assert fast.stable and full.stable
    assert fast.J == pytest.approx(full.J, rel=1e-5)
    target = design_target(net)
    res = epigraph.evaluate_point(target, target.z_from(fast.params), DesignProblem(grid, fr),
                                  "Jf")
    assert res.stable and res.J == pytest.approx(fast.J, rel=1e-12)
    assert "active trims" in fast.starts[0].message


def test_violated_trims_are_added(grid, fr):
    """Starting from a J_f set that misses the worst trim, the loop must add it: the
    result's J is the maximum over every trim (checked independently)."""
    target = design_target("SC-3")
    problem = epigraph.EpigraphProblem(target, DesignProblem(grid, fr), "Jf")
    z0 = target.z_from({"b": 0.3, "k": 900.0, "c": 12.0})
    problem.t0 = float(problem.jf_all(z0).max())
    problem.enforce_stability = False
    worst = int(np.argmax(problem.jf_all(z0)))
    trims = active_trims.ActiveTrims(jf={(worst + 1) % len(grid)})
    out = active_trims.solve_on_active_trims(problem, np.append(z0, 1.0), 100, trims)
    assert problem.jf_active is None and problem.active is None      # restored
    assert out.status == "converged" and out.rounds > 1 and out.iterations > 0
    assert worst in trims.jf or problem.jf_all(out.z)[worst] <= out.relaxed_J * (1 + 1e-9)
    assert problem.jf_all(out.z).max() <= out.relaxed_J * (1 + 1e-6)


def test_restart_polish_never_worse(grid, fr):
    target = design_target("SC-2")
    problem = epigraph.EpigraphProblem(target, DesignProblem(grid, fr), "Jf")
    z = target.z_from({"k": 300.0, "c": 8.0, "b": 0.2})
    final, ok = epigraph.verify(problem, z)
    assert ok
    z2, final2, _, _ = multistart._polish(problem, z, final, 50)
    assert final2.stable and final2.J <= final.J


def test_sc5_screening_is_reported_and_exact(grid, fr):
    res = sqp.optimize_network("SC-5", grid, fr, "Jf", n_random=0)
    screening = res.to_dict()["screening"]
    assert len(screening) == len(sqp.SC5_BOUNDARY_NETWORKS)
    assert sum(s["optimised"] for s in screening) <= sqp.SCREEN_NETWORKS
    for s in screening:
        if s["J"] is None:
            continue
        again = evaluate_network(parse(str(design_target(s["network"]).network)), s["params"],
                                 grid, fr, "Jf")
        assert again.stable and again.J == pytest.approx(s["J"], rel=1e-12)
    ranked = sorted((s for s in screening if s["J"] is not None), key=lambda s: s["J"])
    assert {s["network"] for s in ranked[:sqp.SCREEN_NETWORKS]} == {
        s["network"] for s in screening if s["optimised"]}


def test_screening_survives_a_pole_on_a_design_frequency(grid, fr):
    """p(k,b)'s generic start resonates at √(k/b) = 10^1.5 rad/s, a design frequency: the
    screening grid contains it and must skip it, not fail."""
    out = sqp._screen_network("s(c,p(k,b))", DesignProblem(grid, fr), [])
    assert out["vectors"] == sqp.SCREEN_POINTS_3 ** 3


def test_negligible_leading_matches_the_definition():
    rng = np.random.default_rng(0)
    Q = np.exp(rng.uniform(-30, 3, (400, 3))) * (rng.uniform(size=(400, 3)) > 0.2)
    got = _drop_negligible_leading(Q)
    want = np.array(Q)
    for row in want:
        if 0 < row[0] < 1e-6 * max(row[1], row[2]):
            row[0] = 0.0
        if row[0] == 0 and 0 < row[1] < 1e-6 * row[2]:
            row[1] = 0.0
    assert np.array_equal(got, want)
