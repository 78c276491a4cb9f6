"""The design problem object: settings, derived data kept with it, subsets, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from synth.design.closed_loop import closed_loop_eigenvalues
from synth.design.criteria import evaluate_admittance, jf_from_response, stability
from synth.design.problem import DesignProblem, as_problem
from synth.design.sqp import optimize_network
from synth.design.stability_rule import StabilityRule, nominal_reference
from synth.errors import ParameterError
from synth.lti import FrequencyResponseSet
from synth.plant.synthetic import synthetic_grid


def test_subset_keeps_the_full_problems_data(grid, fr):
    problem = DesignProblem(grid, fr)
    idx = [3, 0, 7]
    sub = problem.subset(idx)
    np.testing.assert_array_equal(sub.slow_bound, problem.slow_bound[idx])
    full = closed_loop_eigenvalues(problem, [7.0], [1.0])
    np.testing.assert_allclose(np.sort_complex(closed_loop_eigenvalues(sub, [7.0], [1.0])),
                               np.sort_complex(full[idx]), rtol=1e-12)
    assert sub.fr.G.shape[0] == 3 and np.array_equal(sub.grid.speed, grid.speed[idx])


def test_the_same_numbers_with_or_without_a_problem(grid, fr):
    problem = DesignProblem(grid, fr)
    Y = np.full(fr.omega.size, 6.0 + 0j)
    assert jf_from_response(Y, problem).J == jf_from_response(Y, fr).J
    a = evaluate_admittance([6.0], [1.0], None, problem, criterion="Jf")
    b = evaluate_admittance([6.0], [1.0], None, grid, fr, "Jf")
    assert a.J == b.J and a.stable == b.stable and a.stability.margin == b.stability.margin
    np.testing.assert_array_equal(problem.slow_bound,
                                  np.maximum(nominal_reference(grid), 0) + problem.rule.tau)


def test_settings_are_replaced_not_mutated(grid, fr):
    problem = DesignProblem(grid, fr)
    assert as_problem(problem) is problem and as_problem(problem, fr) is problem
    other = as_problem(problem, gamma=20.0, rule=StabilityRule(sigma=0.01))
    assert other is not problem and other.loop is problem.loop
    assert (problem.gamma, problem.rule.sigma) == (16.0, 1e-3)
    assert (other.gamma, other.rule.sigma) == (20.0, 0.01)
    # the slow-mode reference does not depend on σ: kept; on τ: recomputed
    assert other.slow_bound is problem.slow_bound
    wider = as_problem(problem, rule=StabilityRule(tau=0.1))
    np.testing.assert_allclose(wider.slow_bound - problem.slow_bound, 0.05)
    stricter = stability(problem, [6.944], [1.0], StabilityRule(sigma=1.0))
    assert not stricter.admissible and stricter.clause == "a"


@pytest.mark.parametrize("kwargs, match", [
    ({"road": "rear"}, "road"), ({"gamma": float("nan")}, "gamma"), ({"gamma": -1.0}, "gamma"),
    ({"rule": 0.05}, "StabilityRule"),
])
def test_bad_settings_are_refused(grid, fr, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        DesignProblem(grid, fr, **kwargs)


def test_a_response_set_of_another_grid_is_refused(grid):
    other = synthetic_grid(rolls_deg=(0, 30), speeds=(20, 60))
    with pytest.raises(ParameterError, match="does not belong"):
        DesignProblem(grid, FrequencyResponseSet.from_grid(other))
    with pytest.raises(ParameterError, match="ModelGrid"):
        DesignProblem("grid")


def test_optimisers_accept_a_problem_and_give_the_grid_result(grid, fr):
    problem = DesignProblem(grid, fr)
    a = optimize_network("SC-2", problem, criterion="Jf", n_random=0)
    b = optimize_network("SC-2", grid, fr, "Jf", n_random=0)
    assert a.J == b.J and a.params == b.params


@pytest.mark.slow
def test_a_start_ending_just_outside_the_rule_is_repaired():
    """SC-4 on J_f from its hand start with the quick paper's 50 iterations ended at
    Re λ = −1.3e-4 1/s (clause (a) needs ≤ −1e-3) on the shipped plant and was lost; one more
    constrained run from its end point makes it admissible (J_f 28.559)."""
    from pathlib import Path

    from synth.design.plant_source import load_plant
    v1 = Path(__file__).resolve().parents[2] / "synth" / "data" / "plant_gsxr1000_v1.npz"
    problem = DesignProblem(*load_plant(str(v1)))       # the plant this was measured on
    res = optimize_network("SC-4", problem, criterion="Jf", n_random=0, max_iter=50,
                           raise_if_infeasible=False)
    assert res.stable and res.J < 28.7
    assert "repaired" in res.starts[0].message
    assert stability(problem, *problem_admittance(res)).admissible


def problem_admittance(res):
    from synth.design.parameterization import design_target
    target = design_target(res.network)
    return target.admittance(target.z_from(res.params))
