"""Parent-family warm starts and the compiled admittance of the search's optimiser."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from synth.design.plant_source import load_plant
from synth.errors import SynthError
from synth.networks import Network, parse
from synth.search.active_set import optimize_active_set
from synth.search.compiled import CompiledAdmittance, fast_target
from synth.search.parents import pair_elements, reductions
from synth.search.runner import SearchSpec, enumerate_families, run_search
from synth.search.store import ResultStore
from synth.design.parameterization import design_target
from topologies import canonical_key, iter_networks, mcmillan_degree

OMEGA = np.logspace(0, 2.5, 7)


@pytest.fixture(scope="module")
def small():
    return load_plant("synthetic:small")


def test_compiled_admittance_is_the_networks_own_to_rounding():
    rng = np.random.default_rng(3)
    nets = list(iter_networks(4)) + [parse("s(p(b1,s(k1,b2)),p(b3,s(k2,c)))")]
    for net in nets:
        fast = CompiledAdmittance(net)
        for _ in range(3):
            z = rng.normal(0.0, 4.0, len(net.element_names))
            for a, b in zip(net.admittance(np.exp(z)), fast(z)):
                # same zero pattern (exact zeros stay exact), values to 1e-12 relative
                assert a.shape == b.shape and np.array_equal(a == 0, b == 0), str(net)
                np.testing.assert_allclose(b, a, rtol=1e-12, atol=0, err_msg=str(net))


def test_compiled_admittance_refuses_a_graph_network():
    with pytest.raises(SynthError, match="not series-parallel"):
        CompiledAdmittance(parse("p(k,c)").to_graph())


def test_fast_target_keeps_names_label_and_bounds():
    exact = design_target(parse("s(k1,p(k2,c))"))
    fast = fast_target(exact)
    assert fast.names == exact.names and fast.label == exact.label
    assert fast.bounds == exact.bounds
    z = np.log([300.0, 40.0, 5.0])
    np.testing.assert_allclose(fast.admittance(z)[1], exact.admittance(z)[1], rtol=1e-13)
    assert fast_target(design_target("SC-5")) is not None      # not a network: unchanged


def test_reductions_of_p_k_s_c_b():
    found = {(r.removed, r.limit): canonical_key(r.network)
             for r in reductions(parse("p(k,s(c,b))"))}
    assert found == {("k", "open"): "sp:s(c,b)", ("c", "short"): "sp:p(k,b)",
                     ("b", "short"): "sp:p(k,c)"}
    assert reductions(parse("c")) == []


def _limit_values(values, open_value=1e-13, short_value=1e13):
    return {n: open_value if v == "open" else short_value if v == "short" else v
            for n, v in values.items()}


@pytest.mark.parametrize("text", ["s(k1,p(k2,c))", "p(k1,c1,s(k2,c2))",
                                  "s(p(k1,b1),p(k2,s(c,b2)))", "p(b1,s(k,p(c,b2)))",
                                  "s(c1,p(b,s(k,c2)))"])
def test_child_at_the_limit_is_its_parent(text):
    """Independent check by frequency response: the child with the parent's values
    mapped (merged elements split) and the removed element near its limit has the
    parent's admittance."""
    rng = np.random.default_rng(7)
    child = parse(text)
    for red in reductions(child):
        # the parent as the enumerator writes it: another element order and naming
        parent = parse(str(red.network.relabel()))
        params = {n: float(v) for n, v in zip(parent.element_names,
                                              np.exp(rng.normal(2.0, 1.5, len(parent.element_names))))}
        values = red.child_values(params, parent)
        assert values is not None and values[red.removed] == red.limit
        y_child = child.frequency_response(_limit_values(values), OMEGA)
        y_parent = parent.frequency_response(params, OMEGA)
        np.testing.assert_allclose(y_child, y_parent, rtol=1e-6, err_msg=f"{text} {red}")


def test_pair_elements_needs_one_topology():
    pairing = pair_elements(parse("p(s(c,b),k)"), parse("p(k2,s(b9,c7))"))
    assert pairing == {"c": "c7", "b": "b9", "k": "k2"}
    assert pair_elements(parse("p(k,c)"), parse("s(k,c)")) is None


def test_warm_started_child_is_never_worse_than_its_parent(small):
    """p(k,s(c,b)) from its parent p(k,c)'s optimum (no random start) ends at or below
    the parent's J: the parent's design is the child's at b → ∞."""
    grid, fr = small
    parent = optimize_active_set(parse("p(k,c)"), grid, fr, criterion="Jf", seed=1,
                                 n_starts=2, max_iter=40)
    assert parent["stable"]
    red = next(r for r in reductions(parse("p(k,s(c,b))")) if r.removed == "b")
    values = red.child_values(parent["params"], parse("p(k,c)"))
    child = optimize_active_set(parse("p(k,s(c,b))"), grid, fr, criterion="Jf", seed=1,
                                n_starts=0, max_iter=40, warm_starts=[("sp:p(k,c)", values)])
    assert child["stable"] and child["J"] <= parent["J"] * (1 + 1e-6)
    labels = [s["label"] for s in child["starts"]]
    assert labels[0].startswith("parent sp:p(k,c) (b short) at its limit")


def test_runner_gives_children_their_parents_optima(tmp_path, small):
    grid, fr = small
    spec = SearchSpec(max_elements=2, kinds="kc", n_starts=1, max_iter=30, references=False)
    families = list(enumerate_families(spec))
    summary = run_search(spec, grid, tmp_path / "w.sqlite", fr=fr, engine="serial",
                         families=families, progress=False)
    with ResultStore(tmp_path / "w.sqlite") as store:
        records = {r.network: r for r in store.results(summary.scope, role=None)}
    pkc = records["p(k,c)"]
    parents = {s["label"].split(" ")[1] for s in pkc.detail["starts"]
               if s["label"].startswith("parent ")}
    assert parents and parents <= {"sp:k", "sp:c"}
    assert pkc.J <= records["c"].J * (1 + 1e-6)          # p(k,c) → c as k → 0
    # a search without parent starts is another scope: its results are never mixed
    cold = SearchSpec(max_elements=2, kinds="kc", n_starts=1, max_iter=30,
                      references=False, parent_starts=False)
    assert cold.result_settings(fr) != spec.result_settings(fr)


@dataclass(frozen=True)
class _Family:
    key: str
    representative: Network
    mcmillan_degree: int


def _lineage(text: str) -> list[_Family]:
    """``text``'s family and every ancestor by repeated reduction (what a search holds)."""
    seen: dict[str, Network] = {}
    todo = [parse(text)]
    while todo:
        net = todo.pop()
        key = canonical_key(net)
        if key not in seen:
            seen[key] = parse(str(net.relabel()))
            todo += [r.network for r in reductions(net)]
    return [_Family(k, n, mcmillan_degree(n)) for k, n in seen.items()]


@pytest.mark.slow
def test_quick_paper_search_finds_the_p_k_s_c_b_optimum(tmp_path):
    """The quick paper search's settings (one random start, 50 iterations, seed 0) on the
    v1 plant under the stability rule: p(k,s(c,b)) reaches 29.451 with parent starts, and
    never better without them.  (Under the former rule its optimum was 24.892, reached only
    from its parent s(c,b)'s optimum; that design is a fast divergence at 7 m/s, clause
    (b), and the rule now rejects it.)"""
    from pathlib import Path

    from synth.paper.settings import settings_for

    v1 = Path(__file__).resolve().parents[2] / "synth" / "data" / "plant_gsxr1000_v1.npz"
    try:
        grid, fr = load_plant(str(v1))
    except SynthError as exc:
        pytest.skip(f"v1 plant not available: {exc}")
    s = settings_for("quick")
    families = _lineage("p(k,s(c,b))")
    assert {f.key for f in families} >= {"sp:s(c,b)", "sp:p(k,c)", "sp:p(k,b)", "sp:c"}

    def best(parent_starts: bool) -> float:
        spec = SearchSpec(max_elements=s.search_max_elements, criterion="Jf",
                          n_starts=s.search_starts, max_iter=s.sqp_max_iter, seed=s.seed,
                          references=False, parent_starts=parent_starts)
        path = tmp_path / f"{parent_starts}.sqlite"
        summary = run_search(spec, grid, path, fr=fr, engine="serial", families=families,
                             progress=False)
        with ResultStore(path) as store:
            return next(r.J for r in store.results(summary.scope)
                        if r.family_key == "sp:p(k,s(c,b))")

    with_parents = best(True)
    assert with_parents == pytest.approx(29.451, rel=2e-4)
    assert best(False) >= with_parents * (1 - 1e-9)


def _stability_stages(result) -> int:
    return sum("(stability stage)" in s["label"] or "from its start" in s["label"]
               for s in result["starts"])


def test_all_parents_unstable_shortens_the_stability_stage(small):
    """A spring–inerter network whose parents were all searched without a stable design
    gives up after one failed stability start, not retried from its start point (three,
    each retried, without that knowledge)."""
    grid, fr = small
    kw = dict(criterion="Jf", seed=1, n_starts=4, max_iter=30)
    alone = optimize_active_set(parse("s(k1,p(k2,b))"), grid, fr, **kw)
    told = optimize_active_set(parse("s(k1,p(k2,b))"), grid, fr, **kw,
                               warm_starts=[("sp:p(k,b)", {}), ("sp:k", {})])
    assert not alone["stable"] and not told["stable"]
    assert _stability_stages(alone) == 6 and _stability_stages(told) == 1


def test_runner_tells_a_child_which_parents_found_nothing_stable(tmp_path, small):
    grid, fr = small
    spec = SearchSpec(max_elements=2, kinds="kb", n_starts=1, max_iter=20, references=False)
    families = list(enumerate_families(spec))
    summary = run_search(spec, grid, tmp_path / "u.sqlite", fr=fr, engine="serial",
                         families=families, progress=False)
    with ResultStore(tmp_path / "u.sqlite") as store:
        records = {r.family_key: r for r in store.results(summary.scope, role=None)}
        from synth.search.runner import parent_warm_starts, search_tasks

        task = next(t for t in search_tasks(spec, families) if t.key == "sp:p(k,b)")
        warm = parent_warm_starts(task, records)
    assert records["sp:k"].status == records["sp:b"].status == "unstable"
    assert sorted(warm) == [("sp:b", ()), ("sp:k", ())]
    assert _stability_stages(records["sp:p(k,b)"].detail) <= 2


def test_only_the_best_scored_parent_starts_go_straight_to_the_stability_stage(small):
    """Three parents of p(k,s(c,b)): each gives a start off its limit; the two best
    scored take the stability stage at once, the third pass 1 only (WARM_STAGED)."""
    from synth.search import active_set

    grid, fr = small
    warm = [("sp:s(c,b)", {"k": "open", "c": 5.0, "b": 0.2}),
            ("sp:p(k,b)", {"k": 300.0, "c": "short", "b": 0.1}),
            ("sp:p(k,c)", {"k": 100.0, "c": 7.0, "b": "short"})]
    out = optimize_active_set(parse("p(k,s(c,b))"), grid, fr, criterion="Jf", seed=1,
                              n_starts=1, max_iter=30, warm_starts=warm)
    moved = [s for s in out["starts"] if s["label"].startswith("parent ")
             and "at its limit" not in s["label"]]
    staged = [s for s in moved if s["label"].endswith("(stability stage)")]
    assert active_set.WARM_STAGED == 2 and len(staged) == 2
    first_pass = [s for s in moved if not s["label"].endswith("(stability stage)")]
    assert len(first_pass) == 3                  # every parent start takes pass 1
    scores = sorted(s["start_J_f"] for s in first_pass)
    assert sorted(s["start_J_f"] for s in staged) == scores[:2]
