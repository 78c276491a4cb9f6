"""The optimisation core shared by SQP and the search: constraint generation over trims
(``synth.design.active_trims``) and one start / the choice of starts
(``synth.design.multistart``), each against an independent computation."""

from __future__ import annotations

import numpy as np
import pytest

from synth.design.active_trims import ActiveTrims, check_grid, solve_on_active_trims
from synth.design.criteria import evaluate_network
from synth.design.epigraph import EpigraphProblem
from synth.design.multistart import run_start, screen_starts
from synth.design.parameterization import design_target
from synth.design.problem import DesignProblem
from synth.design.sqp import optimize_network
from synth.design.stability_rule import mode_margins
from synth.lti import FrequencyResponseSet
from synth.plant.synthetic import synthetic_grid


@pytest.fixture(scope="module")
def design():
    grid = synthetic_grid()
    return DesignProblem(grid, FrequencyResponseSet.from_grid(grid))


def _independent_margins(design, num, den):
    """The rule's margin per trim from numpy's general eigensolver on the physical
    closed-loop matrices (no Hessenberg path)."""
    from synth.design.closed_loop import closed_loop_matrices

    ev = np.linalg.eigvals(closed_loop_matrices(design.grid, num, den))
    return mode_margins(ev, design.slow_bound, design.rule).min(axis=1)


@pytest.mark.parametrize("values", [{"k": 300.0, "c": 8.0, "b": 0.2},
                                    {"k": 5.0, "c": 0.05, "b": 3.0}])
def test_the_grid_check_matches_an_independent_evaluation(design, values):
    target = design_target("SC-2")
    z = target.z_from(values)
    check = check_grid(target, design, z)
    exact = evaluate_network(target.network, values, design.grid, design.fr, "Jf")
    assert check.complete
    assert check.J == pytest.approx(exact.J, rel=1e-12)
    num, den = target.admittance(z)
    ref = _independent_margins(design, num, den)
    # margins agree to the eigenvalues' accuracy (1e-9 1/s on this plant's scale)
    assert np.allclose(check.margin, ref, atol=1e-7)
    assert check.stable == exact.stable == bool(np.all(ref >= 0))


def test_a_failing_active_trim_ends_the_check_early(design):
    target = design_target("SC-1")
    z = target.z_from({"c": 1e-4})                   # almost no damper: unstable somewhere
    full = check_grid(target, design, z)
    bad = int(np.argmin(full.margin))
    assert not full.stable
    early = check_grid(target, design, z, trims=ActiveTrims(stability={bad}))
    assert not early.complete and not early.stable
    assert early.margin[bad] == pytest.approx(full.margin[bad], abs=1e-9)
    assert np.isinf(np.delete(early.margin, bad)).all()


def test_shared_trims_grow_and_the_problem_is_restored(design):
    target = design_target("SC-3")
    problem = EpigraphProblem(target, design, "Jf")
    problem.enforce_stability = True
    z0 = target.z_from({"b": 0.3, "k": 900.0, "c": 12.0})
    problem.t0 = float(problem.jf_all(z0).max())
    trims = ActiveTrims(jf={0})
    out = solve_on_active_trims(problem, np.append(z0, 1.0), 100, trims)
    assert problem.jf_active is None and problem.active is None
    assert {0} < trims.jf                                 # grew, kept what it had
    # converged: no trim outside the set exceeds the relaxed J, and the rule holds
    assert out.status == "converged" and out.check.complete and out.check.stable
    assert problem.jf_all(out.z).max() <= out.relaxed_J * (1 + 1e-9)


def test_a_start_with_shared_trims_reaches_sqps_optimum(design):
    """The search's stability stage runs the same local optimisation as SQP: from the
    same start it must end at the same local optimum, whatever trims it begins with."""
    target = design_target("SC-2")
    start = {"k": 300.0, "c": 8.0, "b": 0.2}
    sqp = optimize_network("SC-2", design, criterion="Jf", starts=[start], n_random=0)
    problem = EpigraphProblem(target, design, "Jf")
    shared = run_start(problem, "shared", target.z_from(start), 100,
                       trims=ActiveTrims(jf={1, 2}))
    assert sqp.stable and shared.stable
    assert shared.J == pytest.approx(sqp.J, rel=1e-5)     # SLSQP's ftol, different paths
    again = evaluate_network(target.network, shared.params, design.grid, design.fr, "Jf")
    assert again.stable and again.J == pytest.approx(shared.J, rel=1e-12)


def test_screened_starts_are_reproducible_distinct_and_stable_first(design):
    target = design_target("SC-3")
    a = screen_starts(target, design, "Jf", np.random.default_rng(7), 3)
    b = screen_starts(target, design, "Jf", np.random.default_rng(7), 3)
    assert [x[0] for x in a] == [x[0] for x in b]
    assert all(np.array_equal(x[1], y[1]) for x, y in zip(a, b))
    zs = [z for _, z, _ in a]
    for i in range(len(zs)):
        for j in range(i):
            assert not np.all(np.abs(zs[i] - zs[j]) < np.log(1.5))
    verdicts = [evaluate_network(target.network, target.params(z), design.grid, design.fr,
                                 "Jf").stable for z in zs]
    # stable candidates come first
    assert verdicts == sorted(verdicts, reverse=True)
    with_hand = screen_starts(target, design, "Jf", np.random.default_rng(7), 3,
                              include_hand=True, prefer_stable=False)
    scores = [s for _, _, s in with_hand]
    assert scores == sorted(scores) and len(with_hand) == 4
