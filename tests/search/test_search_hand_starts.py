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


@pytest.mark.slow        # a ≤ 3-element search of the shipped plant, serial (≈ 30 s)
def test_the_search_with_parent_starts_keeps_sqps_result_for_sc2(shipped, tmp_path):
    # the paper's flow: parents first, then the hand start was pruned in pass 1
    import json
    import sqlite3
    import warnings

    from synth.search import SearchSpec, run_search

    grid, fr, problem = shipped
    spec = SearchSpec(max_elements=3, criterion="Jf", n_starts=1, max_iter=50, seed=0,
                      references=False)
    store = tmp_path / "search.sqlite"
    with warnings.catch_warnings():       # the serial engine's BLAS-threads notice
        warnings.simplefilter("ignore", RuntimeWarning)
        run_search(spec, grid, store, engine="serial", progress=False, fr=fr)
    with sqlite3.connect(store) as con:
        (J, detail), = con.execute("SELECT J, detail FROM results WHERE network = 's(k,c,b)'")
    sqp = optimize_network("SC-2", problem, fr, "Jf", n_random=0, max_iter=50)
    assert J <= sqp.J * (1 + 1e-7)
    assert any(s["label"].startswith("hand") and s["J"] for s in json.loads(detail)["starts"])
