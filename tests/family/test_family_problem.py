"""The family design problem on the synthetic test plant: criteria over variants × trims,
the index map, and a robust design admissible on every variant."""

import numpy as np
import pytest

from synth.design.criteria import evaluate_network
from synth.design.problem import DesignProblem
from synth.design.sqp import optimize_network
from synth.family.grids import stack_grids
from synth.networks import resolve_network


def test_the_union_is_every_variant_with_its_own_slow_bounds(family):
    n = 9                                   # 3 rolls x 3 speeds (conftest)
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


def test_the_saved_union_is_a_plant_any_command_reads(family, tmp_path):
    from synth.design.plant_source import load_plant
    from synth.family.problem import save_union

    save_union(family, tmp_path / "union.npz")
    grid, fr = load_plant(str(tmp_path / "union.npz"))
    assert grid.version == family.problem.grid.version and np.array_equal(grid.A, family.problem.grid.A)
    assert np.array_equal(fr.G, family.problem.fr.G)
    with np.load(tmp_path / "union.npz") as z:
        assert np.array_equal(z["variant"], family.variant)
    # the rule's bounds come from each model's own reference: the same as the family's
    assert np.allclose(DesignProblem(grid, fr).slow_bound, family.problem.slow_bound)
