"""The search's optimiser is never worse than SQP from the same hand start on the study's
own structures (shipped plant).  On plant v3 the search ended ``s(k,c,b)`` at J_f 118.5
(a generic start, then a hand start run only from its relaxed optimum on the family's
shared trims) against SQP's 39.67."""

import pytest

from synth.design.plant_source import load_plant
from synth.design.problem import DesignProblem
from synth.design.sqp import optimize_network
from synth.search.active_set import optimize_active_set


@pytest.fixture(scope="module")
def shipped():
    grid, fr = load_plant(None)
    return grid, fr, DesignProblem(grid, fr)


@pytest.mark.parametrize("name, network", [("SC-2", "s(k,c,b)"), ("SC-4", "s(c1,p(c2,k,b))")])
def test_search_reaches_sqp_from_the_hand_start(shipped, name, network):
    grid, fr, problem = shipped
    sqp = optimize_network(name, problem, fr, "Jf", n_random=0, max_iter=50)
    found = optimize_active_set(network, grid, fr, criterion="Jf", seed=0, n_starts=1,
                                max_iter=50)
    assert sqp.stable and found["stable"]
    # the same SLSQP from the same start, judged by the same rule; 1e-7: the search's
    # compiled admittance against SQP's exact one
    assert found["J"] <= sqp.J * (1 + 1e-7)
