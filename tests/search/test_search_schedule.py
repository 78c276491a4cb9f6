"""Dispatch as parents are stored (no wave barriers), the order chain as one task, and
the compiled frequency response of the search's optimiser."""

from __future__ import annotations

import math

import numpy as np
import pytest

import search_fakes
from search_fakes import TOY
from synth.networks import parse
from synth.search import methods, runner
from synth.search.compiled import fast_target
from synth.search.runner import SearchSpec, run_search
from synth.search.store import ResultStore
from synth.design.parameterization import design_target

pytestmark = pytest.mark.filterwarnings("ignore:the (serial|thread-based dask) engine")


def _families(texts):
    """Fake families keyed by the enumerator's canonical keys (so parents are found)."""
    from topologies import canonical_key

    return [search_fakes.FakeFamily(canonical_key(parse(t)), parse(t), parse(t).reactive_count)
            for t in texts]


def _stored(path, scope):
    with ResultStore(path) as store:
        return {r.family_key: r for r in store.results(scope, role=None)}


@pytest.mark.parametrize("text", ["c", "k", "b", "s(k,c,b)", "p(s(c1,b1),s(c2,p(b2,s(k,c3))))",
                                  "s(k1,p(k2,s(k3,p(c1,s(k4,c2)))))", "p(c,b1,s(k1,b2),s(k2,b3))"])
def test_compiled_response_is_the_networks_own_bit_for_bit(text):
    net = parse(text)
    Z = np.random.default_rng(5).normal(0.0, 3.0, (20, len(net.element_names)))
    omega = np.logspace(1.3, 1.85, 100)
    fast = fast_target(design_target(net))
    assert np.array_equal(fast.response(Z, omega), net.frequency_response(np.exp(Z), omega))


def test_compiled_response_refuses_what_the_network_refuses():
    fast = fast_target(design_target(parse("s(k,c)")))
    with np.errstate(over="ignore"), pytest.raises(Exception, match="positive and finite"):
        fast.response(np.array([[1.0, 800.0]]), np.array([10.0]))


def test_a_child_starts_while_an_unrelated_smaller_family_still_runs(tmp_path, grid,
                                                                     monkeypatch):
    """s(b,c9) (2 elements) takes 6 s; p(k,c,b) (3 elements) has parents p(k,c), p(k,b),
    p(c,b) — not s(b,c9).  With a barrier per element count it would wait for s(b,c9)."""
    monkeypatch.setitem(methods.METHODS, "sqp", "search_fakes:timed_optimizer")
    spec = SearchSpec(max_elements=3, n_starts=1, max_iter=5, references=False)
    assert spec.uses_parent_starts
    families = _families(["k", "c", "b", "p(k,c)", "s(b,c9)", "p(k,c,b)"])
    summary = run_search(spec, grid, tmp_path / "t.sqlite", engine="local", jobs=2,
                         families=families, progress=False)
    rows = {r.network: r for r in _stored(tmp_path / "t.sqlite", summary.scope).values()}
    child, slow = rows["p(k,c,b)"].detail, rows["s(b,c9)"].detail
    assert child["ran"][0] < slow["ran"][1]            # started before s(b,c9) ended
    # and it had its parents' optima: every parent of p(k,c,b) in the search is stored
    parents = runner.parent_keys(runner.search_tasks(spec, families[-1:])[0])
    assert child["warm_keys"] == sorted(parents & {f.key for f in families})
    assert child["warm_keys"]


def test_results_do_not_depend_on_the_engine_with_parent_starts(tmp_path, grid, monkeypatch):
    monkeypatch.setitem(methods.METHODS, "sqp", "search_fakes:timed_optimizer")
    spec = SearchSpec(max_elements=4, n_starts=1, max_iter=5, references=False)
    families = _families(search_fakes.NETWORKS)
    a = run_search(spec, grid, tmp_path / "a.sqlite", engine="serial", families=families,
                   progress=False)
    b = run_search(spec, grid, tmp_path / "b.sqlite", engine="local", jobs=2,
                   families=families[::-1], progress=False)
    ra, rb = _stored(tmp_path / "a.sqlite", a.scope), _stored(tmp_path / "b.sqlite", b.scope)
    assert ra.keys() == rb.keys()
    assert any(r.detail["warm_keys"] for r in ra.values())
    for key in ra:                                     # "ran" is wall-clock: not compared
        da = {k: v for k, v in ra[key].detail.items() if k not in ("ran", "timing")}
        db = {k: v for k, v in rb[key].detail.items() if k not in ("ran", "timing")}
        assert da == db and ra[key].J == rb[key].J and ra[key].params == rb[key].params


def test_an_order_chain_is_one_task_stored_as_every_degree(tmp_path, grid, monkeypatch):
    log = tmp_path / "chain.log"
    monkeypatch.setenv("SYNTH_CHAIN_LOG", str(log))
    monkeypatch.setitem(methods.METHODS, "sqp", TOY)
    monkeypatch.setattr(runner, "ORDER_OPTIMIZER", "search_fakes:chain_optimizer")
    monkeypatch.setattr(runner, "SC5_OPTIMIZER", TOY)
    path = tmp_path / "c.sqlite"
    first = run_search(SearchSpec(max_elements=2, order_curve=2, n_starts=1, max_iter=5),
                       grid, path, engine="serial", families=[], progress=False)
    rows = _stored(path, first.scope)
    orders = {r.name: r for r in rows.values() if (r.name or "").startswith("order-")}
    assert sorted(orders) == ["order-1", "order-2"] and log.read_text().split() == ["2"]
    assert orders["order-1"].J == 10.0 and orders["order-1"].mcmillan_degree == 1
    assert orders["order-1"].detail["chain_of"] == "reference:order-2"
    assert first.computed == first.planned == 5 + 1        # SC-1 … SC-5, one chain task
    # a longer curve later: one chain task again, the stored degrees kept as they are
    more = run_search(SearchSpec(max_elements=2, order_curve=3, n_starts=1, max_iter=5),
                      grid, path, engine="serial", families=[], progress=False)
    assert more.computed == 1 and log.read_text().split() == ["2", "3"]
    rows = _stored(path, more.scope)
    assert {r.name for r in rows.values()} >= {"order-1", "order-2", "order-3"}
    assert more.references["order-3"] == pytest.approx(10.0 / 3)


def test_the_search_order_curve_is_the_better_of_two_chains_per_degree(grid):
    """Degrees 1-3 on the synthetic plant: each degree is the better of ``synth bound``'s
    direct chain and the balanced chain (measured: degree 2 direct 24.332, balanced
    23.076; degree 3 both 20.7056), and the chain beats a cold degree-3 run (the search's
    former order-3 task)."""
    from synth.design.convex import ConvexSettings, order_chain
    from synth.design.convex.bound import BALANCED_CHAIN, DIRECT, order_bound
    from synth.lti import FrequencyResponseSet

    fr = FrequencyResponseSet.from_grid(grid)
    out = methods.optimize_order("order:3", grid, fr, criterion="Jf", seed=123, n_starts=8,
                                 max_iter=100)
    settings = ConvexSettings(time_limit=math.inf)
    direct = [p["J"] for p in order_chain(grid, fr, 3, settings=settings, seed=0).points]
    balanced = [p["J"] for p in order_bound(grid, fr, range(1, 4), settings=settings, seed=0,
                                            **{**DIRECT, **BALANCED_CHAIN}).points]
    got = [p["J"] for p in out["chain"]] + [out["J"]]
    assert got == [min(a, b) for a, b in zip(direct, balanced)]
    assert balanced[1] < direct[1] * (1 - 1e-3)          # the second chain matters here
    assert out["chain"][1]["chain_variant"] == "balanced"
    assert out["stable"] and got[2] <= got[1] <= got[0]
    cold = methods._convex(grid, fr, order=3)
    assert out["J"] < cold["J"] * (1 - 1e-4)           # the chain is better than cold here
