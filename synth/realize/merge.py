"""Merge elements of the same kind that sit in parallel or in series.

Pruning and the constructive methods can leave p(b3,b2,b1) — three inerters in parallel,
one inerter b1 + b2 + b3 to build — or springs in series.  The admittances combine
exactly:

* in parallel every kind adds: k/s, c and b s are linear in the value, so
  k = Σ k_i, c = Σ c_i, b = Σ b_i;
* in series the impedances add: s/k, 1/c and 1/(b s) are linear in 1/value, so
  1/k = Σ 1/k_i, 1/c = Σ 1/c_i, 1/b = Σ 1/b_i.

:func:`merge_tree` applies these bottom-up to a series-parallel tree (a node left with one
child becomes that child, nested nodes of one type are flattened, and merging repeats to
a fixed point, so mixed structures such as s(p(b1,b2),p(b3,s(k1,k2))) reduce fully).
:func:`merge_graph` does the same on a bridge network: same-kind edges between the same
two nodes (parallel), and two same-kind edges meeting at an internal node of degree two
(series).  The merged element keeps the name of the first one merged.

:func:`merge` applies this to a :class:`Realization` and verifies the merged network:
its own response must equal the unmerged one at the verification frequencies within
:data:`MERGE_RTOL` (exact sums lose only rounding) and match the target within the
acceptance 1e-8; otherwise the unmerged result is kept, with a note saying why.
"""

from __future__ import annotations

from dataclasses import replace

import networkx as nx
import numpy as np

from synth.networks import GraphNetwork, Kind, Network, SeriesParallelNetwork
from synth.networks.tree import Element, Node, Series, flatten, leaves
from synth.realize.result import VERIFY_RTOL, Realization, response, verification_frequencies, verify

#: Merged and unmerged networks must agree to this relative error (rounding of the sums).
MERGE_RTOL = 1e-10
#: Up to this many elements a graph is compared by its own spanning-tree algebra (accurate
#: to rounding); larger ones by nodal analysis, which loses ~1e-9 when b·s and k/s differ
#: by 1e7 (measured: tests/realize/test_merge.py), so they are held to the 1e-8 acceptance.
EXACT_GRAPH_ELEMENTS = 16


def combine(values: list[float], in_series: bool) -> float:
    """The value of one element replacing same-kind ``values`` (parallel: Σ x_i; series:
    1/Σ(1/x_i)), for any kind (see the module docstring); units are the elements' own."""
    if in_series:
        return 1.0 / sum(1.0 / v for v in values)
    return float(sum(values))


def merge_tree(node: Node, values: dict[str, float]
               ) -> tuple[Node, dict[str, float], list[str]]:
    """(merged tree, its values, one description per merge) — see the module docstring."""
    values = dict(values)
    log: list[str] = []
    while True:
        merged = flatten(_merge_node(flatten(node), values, log))
        if merged == node:
            return node, {e.name: values[e.name] for e in _leaves(node)}, log
        node = merged


def _leaves(node: Node):
    return leaves(node)


def _merge_node(node: Node, values: dict[str, float], log: list[str]) -> Node:
    if isinstance(node, Element):
        return node
    kids = [_merge_node(child, values, log) for child in node.children]
    in_series = isinstance(node, Series)
    groups: dict[Kind, list[Element]] = {}
    for kid in kids:
        if isinstance(kid, Element):
            groups.setdefault(kid.kind, []).append(kid)
    out: list[Node] = []
    for kid in kids:
        if not isinstance(kid, Element):
            out.append(kid)
            continue
        group = groups[kid.kind]
        if len(group) == 1:
            out.append(kid)
        elif kid is group[0]:                       # the merged element takes its place
            value = combine([values[e.name] for e in group], in_series)
            log.append(_describe(group, values, value, in_series))
            values[kid.name] = value
            out.append(kid)
    if len(out) == 1:
        return out[0]
    return type(node)(tuple(out))


def _describe(group: list[Element], values: dict[str, float], value: float,
              in_series: bool) -> str:
    how = "s" if in_series else "p"
    parts = ",".join(e.name for e in group)
    unit = group[0].kind.unit
    return f"{how}({parts}) → {group[0].name} = {value:.6g} {unit}"


def merge_graph(net: GraphNetwork, values: dict[str, float]
                ) -> tuple[Network, dict[str, float], list[str]]:
    """(merged network, its values, merge descriptions) for a graph network; returned as a
    tree when the graph is series-parallel."""
    sp = net.to_series_parallel()
    if sp is not None:
        root, vals, log = merge_tree(sp.root, values)
        return SeriesParallelNetwork(root), vals, log
    g = nx.MultiGraph(net.graph)
    values = dict(values)
    log: list[str] = []
    while _merge_parallel_edges(g, values, log) or _merge_series_edges(g, net.terminals,
                                                                       values, log):
        pass
    merged = GraphNetwork(g, net.terminals)
    kept = {e.name: values[e.name] for e in merged.elements}
    sp = merged.to_series_parallel()
    if sp is not None:                               # merging may expose a tree
        root, kept, more = merge_tree(sp.root, kept)
        return SeriesParallelNetwork(root), kept, log + more
    return merged, kept, log


def _merge_parallel_edges(g: nx.MultiGraph, values: dict[str, float], log: list[str]) -> bool:
    for a, b in {tuple(sorted((x, y), key=repr)) for x, y in g.edges()}:
        by_kind: dict[Kind, list[tuple[str, Element]]] = {}
        for key, data in g.get_edge_data(a, b).items():
            by_kind.setdefault(data["element"].kind, []).append((key, data["element"]))
        for group in by_kind.values():
            if len(group) > 1:
                group.sort(key=lambda item: _edge_order(g, a, b, item[0]))
                elements = [e for _, e in group]
                value = combine([values[e.name] for e in elements], in_series=False)
                log.append(_describe(elements, values, value, in_series=False))
                values[elements[0].name] = value
                for key, _ in group[1:]:
                    g.remove_edge(a, b, key=key)
                return True
    return False


def _merge_series_edges(g: nx.MultiGraph, terminals: tuple, values: dict[str, float],
                        log: list[str]) -> bool:
    for node in list(g.nodes):
        if node in terminals or g.degree(node) != 2:
            continue
        (x, y1, k1, d1), (_, y2, k2, d2) = list(g.edges(node, keys=True, data=True))
        e1, e2 = d1["element"], d2["element"]
        if e1.kind is not e2.kind or y1 == y2:
            continue              # y1 == y2: a parallel pair hanging on one node (dead end)
        value = combine([values[e1.name], values[e2.name]], in_series=True)
        log.append(_describe([e1, e2], values, value, in_series=True))
        values[e1.name] = value
        g.remove_node(node)
        g.add_edge(y1, y2, key=k1, **{**d1, "ends": (y1, y2)})
        return True
    return False


def _edge_order(g: nx.MultiGraph, a, b, key) -> tuple:
    return (g.get_edge_data(a, b)[key].get("order", 0), key)


def merge(result: Realization) -> Realization:
    """``result`` with same-kind parallel/series elements merged and re-verified."""
    if result.network is None or result.element_count <= 1:
        return result
    net = result.network
    if isinstance(net, SeriesParallelNetwork):
        root, values, log = merge_tree(net.root, result.values)
        merged: Network = SeriesParallelNetwork(root)
    else:
        merged, values, log = merge_graph(net.to_graph(), result.values)
    if not log:
        return result
    omega = verification_frequencies(*result.target)
    exact = isinstance(net, SeriesParallelNetwork) or net.element_count <= EXACT_GRAPH_ELEMENTS
    evaluate = (lambda n, v: n.frequency_response(v, omega)) if exact else (
        lambda n, v: response(n, v, omega))
    before, after = evaluate(net, result.values), evaluate(merged, values)
    change = float(np.max(np.abs(after - before) / np.abs(before)))
    limit = MERGE_RTOL if exact else VERIFY_RTOL
    error = verify(merged, values, *result.target)
    if change > limit or not error <= VERIFY_RTOL:
        note = (f"same-kind elements not merged: the merged network differs from the "
                f"unmerged one by {change:.2e} (limit {limit:g}) or from the target by "
                f"{error:.2e}")
        return replace(result, notes=[*result.notes, note])
    note = (f"merged {len(log)} group(s) of same-kind elements: " + "; ".join(log)
            + f" ({result.element_count} → {len(values)} elements; response unchanged "
              f"within {change:.1e})")
    return replace(result, network=merged, values=values, verification_error=error,
                   notes=[*result.notes, note])
