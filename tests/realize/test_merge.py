"""Same-kind elements in series or parallel are merged into one, exactly."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.networks import GraphNetwork, Kind, SeriesParallelNetwork, parse
from synth.networks.tree import Element, Parallel, Series
from synth.realize.merge import merge_graph, merge_tree
from synth.realize.result import response

OMEGA = np.logspace(-2, 3, 50)


def _merged(text: str, values: dict):
    net = parse(text)
    root, vals, log = merge_tree(net.root, values)
    return SeriesParallelNetwork(root), vals, log


def test_parallel_inerters_add():
    net, vals, log = _merged("p(b3,b2,b1)", {"b1": 0.5, "b2": 0.25, "b3": 2.0})
    assert str(net) == "b3" and vals == {"b3": 2.75}
    assert log == ["p(b3,b2,b1) → b3 = 2.75 kg·m²"]


@pytest.mark.parametrize("kind", "kcb")
def test_series_elements_add_reciprocals(kind):
    net, vals, _ = _merged(f"s({kind}1,{kind}2,{kind}3)",
                           {f"{kind}1": 2.0, f"{kind}2": 4.0, f"{kind}3": 4.0})
    assert str(net) == f"{kind}1" and vals[f"{kind}1"] == 1.0   # 1/(1/2 + 1/4 + 1/4)


def test_parallel_springs_and_dampers_add():
    net, vals, _ = _merged("p(k1,c1,k2,c2)", {"k1": 10.0, "k2": 5.0, "c1": 1.5, "c2": 0.5})
    assert str(net) == "p(k1,c1)" and vals == {"k1": 15.0, "c1": 2.0}


def test_mixed_structure_merges_recursively():
    # s(k2,k3) → k2 = 1; then p(k1,k2) → k1 = 3; then s(b1, k1, c1, c2) keeps one damper.
    net, vals, log = _merged("s(b1,p(k1,s(k2,k3)),c1,c2)",
                             {"b1": 1.0, "k1": 2.0, "k2": 2.0, "k3": 2.0, "c1": 4.0, "c2": 4.0})
    assert str(net) == "s(b1,k1,c1)"
    assert vals == {"b1": 1.0, "k1": 3.0, "c1": 2.0}
    assert len(log) == 3


def test_nothing_to_merge_is_left_alone():
    net, vals, log = _merged("s(b,p(k,c))", {"b": 1.0, "k": 2.0, "c": 3.0})
    assert str(net) == "s(b,p(k,c))" and log == []


def test_bridge_merges_parallel_edges_and_series_chains():
    g = GraphNetwork.from_json({"terminals": [0, 1], "edges": [
        [0, 2, "k1"], [2, 1, "k2"], [0, 3, "c1"], [3, 1, "c2"], [2, 3, "b1"], [2, 3, "b2"],
        [0, 4, "k3"], [4, 2, "k4"]]})
    values = {"k1": 1.0, "k2": 2.0, "c1": 1.0, "c2": 2.0, "b1": 1.0, "b2": 0.5,
              "k3": 3.0, "k4": 3.0}
    net, vals, log = merge_graph(g, values)
    assert net.element_count == 5                     # still a bridge: b, k1, k2, c1, c2
    assert vals["b1"] == 1.5 and vals["k1"] == 1.0 + 1.5
    assert np.allclose(response(net, vals, OMEGA), response(g, values, OMEGA), rtol=1e-12)


# -- property: merging never changes the admittance, never adds elements --------------------
KINDS = {"k": Kind.SPRING, "c": Kind.DAMPER, "b": Kind.INERTER}


def _trees():
    leaf = st.sampled_from("kcb")
    return st.recursive(leaf, lambda kids: st.tuples(st.sampled_from("sp"),
                                                     st.lists(kids, min_size=2, max_size=4)),
                        max_leaves=10)


def _build(shape, counter: list[int]):
    if isinstance(shape, str):
        counter[0] += 1
        return Element(KINDS[shape], f"{shape}{counter[0]}")
    kind, kids = shape
    return (Series if kind == "s" else Parallel)(tuple(_build(k, counter) for k in kids))


@settings(max_examples=150, deadline=None)
@given(_trees(), st.lists(st.floats(-2.0, 2.0), min_size=10, max_size=10))
def test_merging_keeps_the_admittance_and_never_adds_elements(shape, logs):
    root = _build(shape if not isinstance(shape, str) else ("p", [shape, shape]), [0])
    net = SeriesParallelNetwork(root)
    values = {n: 10.0 ** logs[i % len(logs)] for i, n in enumerate(net.element_names)}
    merged_root, vals, _ = merge_tree(root, values)
    merged = SeriesParallelNetwork(merged_root)
    assert merged.element_count <= net.element_count
    before = net.frequency_response(values, OMEGA)
    after = merged.frequency_response(vals, OMEGA)
    assert np.max(np.abs(after - before) / np.abs(before)) <= 1e-10
    # a fixed point: nothing left to merge
    assert merge_tree(merged_root, vals)[2] == []
    assert all(math.isfinite(v) and v > 0 for v in vals.values())


@st.composite
def _bridges(draw):
    """Random non-degenerate two-terminal multigraphs on up to 5 nodes (terminals 0, 1)."""
    import networkx as nx

    nodes = draw(st.integers(3, 5))
    count = draw(st.integers(3, 9))
    g = nx.MultiGraph()
    g.add_nodes_from(range(nodes))
    for i in range(count):
        a, b = draw(st.sampled_from([(a, b) for a in range(nodes) for b in range(a + 1, nodes)]))
        kind = draw(st.sampled_from("kcb"))
        g.add_edge(a, b, key=f"{kind}{i}", element=Element(KINDS[kind], f"{kind}{i}"),
                   order=i, ends=(a, b))
    g.remove_nodes_from([n for n in list(g.nodes) if g.degree(n) == 0 and n > 1])
    net = GraphNetwork(g, (0, 1))
    if not nx.has_path(g, 0, 1) or net.degeneracies():
        from hypothesis import assume
        assume(False)
    return net


@settings(max_examples=100, deadline=None)
@given(_bridges(), st.lists(st.floats(-2.0, 2.0), min_size=9, max_size=9))
def test_merging_a_graph_keeps_the_admittance_and_never_adds_elements(net, logs):
    values = {n: 10.0 ** logs[i] for i, n in enumerate(net.element_names)}
    merged, vals, _ = merge_graph(net, values)
    assert merged.element_count <= net.element_count
    # The networks' own algebra (spanning-tree sums of positive products; a tree's
    # series/parallel rules): nodal analysis loses ~1e-9 when b s and k/s differ by 1e7.
    before = net.frequency_response(values, OMEGA)
    after = merged.frequency_response(vals, OMEGA)
    assert np.max(np.abs(after - before) / np.abs(before)) <= 1e-10


def test_merge_of_a_realisation_is_verified_and_noted():
    from synth.realize.merge import merge
    from synth.realize.result import Realization, verify

    net = parse("s(p(b1,b2),p(k1,c1),s(c2,c3))")
    values = {"b1": 0.25, "b2": 0.75, "k1": 100.0, "c1": 3.0, "c2": 4.0, "c3": 4.0}
    num, den = net.admittance(values)
    r = Realization(net, values, "test", verify(net, values, num, den), (num, den))
    m = merge(r)
    assert str(m.network) == "s(b1,p(k1,c1),c2)" and m.values["b1"] == 1.0
    assert m.values["c2"] == 2.0 and m.verification_error <= 1e-8
    assert any("6 → 4 elements" in n for n in m.notes)


def test_merge_accepts_a_graph_whose_nodal_evaluation_loses_digits():
    # b8·s² = 1e11 against k/s ~ 1 at the top verification frequency (1e5 rad/s): nodal
    # determinants cancel and lose 1e-5 relative, which the 1e-10 merge check, made by
    # nodal analysis, used to reject.  The networks' own algebra is exact to rounding.
    from synth.realize.merge import merge
    from synth.realize.result import Realization

    net = GraphNetwork.from_json({"terminals": [0, 1], "edges": [
        [0, 1, "k0"], [0, 1, "k1"], [0, 3, "k6"], [1, 4, "k7"], [3, 4, "b8"], [0, 5, "k9"],
        [5, 1, "b10"]]})
    values = {n: 1.0 for n in net.element_names} | {"b8": 10.0, "k9": 1e4, "b10": 1e-4}
    num, den = net.admittance(values)
    r = Realization(net, values, "test", 0.0, (num, den))
    m = merge(r)
    assert str(m.network) == "p(k0,s(k9,b10),s(k7,b8))"
    assert m.values["k0"] == 2.0 and m.values["k7"] == 0.5
    assert not any("not merged" in n for n in m.notes)
