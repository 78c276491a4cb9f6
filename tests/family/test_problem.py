"""The family design problem on the synthetic test plant: criteria over variants × trims,
the index map, and a robust design admissible on every variant."""

import numpy as np
import pytest

from synth.design.criteria import evaluate_network
from synth.design.problem import DesignProblem
from synth.design.sqp import optimize_network
from synth.family.grids import stack_grids
from synth.family.problem import problem_from_grids
from synth.family.spec import Machine
from synth.lti import FrequencyResponseSet
from synth.networks import resolve_network
from synth.plant.synthetic import SyntheticParameters, synthetic_grid

ROLLS, SPEEDS = (0, 30, 45), (10, 40, 70)


@pytest.fixture(scope="module")
def family():
    variants = {"nominal": SyntheticParameters(),
                "soft frame": SyntheticParameters(frame_damping_ref=40.0),
                "stiff steer": SyntheticParameters(steer_stiffness=900.0, steer_inertia=0.33),
                "slow tyre": SyntheticParameters(relaxation_length=0.13)}
    grids = [synthetic_grid(ROLLS, SPEEDS, params=p) for p in variants.values()]
    responses = [FrequencyResponseSet.from_grid(g) for g in grids]
    machines = [Machine(name, {}) for name in variants]
    return problem_from_grids(grids, machines, responses=responses)


def test_the_union_is_every_variant_with_its_own_slow_bounds(family):
    n = len(ROLLS) * len(SPEEDS)
    assert len(family) == 4 * n
    assert list(np.bincount(family.variant)) == [n] * 4
    for k in range(4):
        own = DesignProblem(family.variant_problem(k).grid, family.variant_problem(k).fr)
        assert np.allclose(family.variant_problem(k).slow_bound, own.slow_bound)
    where = family.where(2 * n + 4)
    assert where["variant"] == "stiff steer" and where["trim_index"] == 4
    assert stack_grids([family.problem.grid]).A.shape == family.problem.grid.A.shape


def test_union_criteria_are_the_worst_over_variants(family):
    net = resolve_network("SC-2")
    values = {"k": 300.0, "c": 8.0, "b": 0.1}
    union = evaluate_network(net, values, family.problem, criterion="Jf")
    per = [evaluate_network(net, values, family.variant_problem(k), criterion="Jf").J
           for k in range(4)]
    assert union.J == pytest.approx(max(per), rel=1e-12)
    report = family.report(values, "SC-2", "Jf")
    assert report["worst_variant"] == family.machines[int(np.argmax(per))].name
    assert report["worst"]["variant"] == report["worst_variant"]


def test_a_robust_design_is_admissible_on_every_design_variant(family):
    res = optimize_network("SC-2", family.problem, None, "Jf", n_random=1, max_iter=40)
    report = family.report(res.params, "SC-2", "Jf")
    assert report["inadmissible"] == [] and all(r["stable"] for r in report["variants"])
    assert report["J"] == pytest.approx(max(r["J"] for r in report["variants"]), rel=1e-12)
    # and the nominal-only optimum is no better than the robust one on the family
    nominal = optimize_network("SC-2", family.variant_problem(0), None, "Jf", n_random=1, max_iter=40)
    assert res.J <= family.report(nominal.params, "SC-2", "Jf")["J"] + 1e-9
