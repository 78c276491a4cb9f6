"""Remove elements a realisation does not need: near-degenerate values made exact.

Constructive methods applied to a nearly degenerate target (a pole–zero pair that almost
cancels, an extraction step whose remainder is almost zero) return networks with elements
of absurd value — a damper of 1e130 N·m·s/rad is a rigid link, an inerter of 1e-20 kg·m²
is absent.  Such a network verifies, but nobody can build it.  :func:`prune` replaces an
element by a short circuit or an open circuit whenever the result still matches the
target within the verification tolerance, and repeats until no element can go.  The
pruned network is verified exactly like the original, so pruning can only remove
elements the check cannot see at the verification frequencies.
"""

from __future__ import annotations

from dataclasses import replace

import networkx as nx

from synth.networks.network import GraphNetwork, Network
from synth.realize.result import Realization, verify

#: Pruned networks must match the target as well as any realisation must (relative).
PRUNE_RTOL = 1e-8


def prune(result: Realization, rtol: float = PRUNE_RTOL) -> Realization:
    """``result`` with every removable element shorted or opened (see the module doc)."""
    if result.network is None or len(result.values) <= 1:
        return result
    num, den = result.target
    network, values = result.network, dict(result.values)
    removed: list[str] = []
    while True:
        best = None
        for name in sorted(values, key=lambda n: -abs(_log_extreme(values[n]))):
            for how in ("short", "open"):
                candidate = _without(network.to_graph(), name, how)
                if candidate is None:
                    continue
                kept = {n: values[n] for n in candidate.element_names}
                error = verify(candidate, kept, num, den)
                if error <= rtol and (best is None or error < best[0]):
                    best = (error, candidate, kept, f"{name} ({how})")
            if best is not None:
                break                        # most extreme removable element first
        if best is None:
            break
        error, network, values, label = best
        removed.append(label)
    if not removed:
        return result
    note = (f"pruned {len(removed)} element(s) of near-degenerate value: "
            + ", ".join(removed) + " (match unchanged within the verification tolerance)")
    return replace(result, network=network, values=values,
                   verification_error=verify(network, values, num, den),
                   notes=[*result.notes, note])


def _log_extreme(value: float) -> float:
    import math

    return math.log10(value) if value > 0 else 0.0


def _without(net: GraphNetwork, name: str, how: str) -> Network | None:
    """The network with element ``name`` shorted or opened, dead ends removed; None if that
    shorts or opens the terminals."""
    g = nx.MultiGraph(net.graph)
    u, v = net.terminals
    ends = next((a, b) for a, b, k in g.edges(keys=True) if k == name)
    g.remove_edge(*ends, key=name)
    if how == "short":
        a, b = ends
        if {a, b} == {u, v}:
            return None
        keep, drop = (a, b) if b not in (u, v) else (b, a)
        for x, y, k, data in list(g.edges(drop, keys=True, data=True)):
            other = y if x == drop else x
            g.remove_edge(x, y, key=k)
            if other == drop:
                continue
            if other == keep:                     # became a self-loop: carries nothing
                continue
            data = {**data, "ends": tuple(keep if n == drop else n
                                          for n in data.get("ends", (x, y)))}
            g.add_edge(keep, other, key=k, **data)
        g.remove_node(drop)
    g = _live_part(g, u, v)
    if g is None or g.number_of_edges() == 0:
        return None
    graph = GraphNetwork(g, (u, v))
    # a tree evaluates stably with extreme values; nodal determinants overflow at 1e130
    return graph.to_series_parallel() or graph


def _live_part(g: nx.MultiGraph, u, v) -> nx.MultiGraph | None:
    """Only the elements on some simple path between the terminals (the biconnected
    component that holds a virtual u–v edge); None if the terminals are disconnected."""
    if u not in g or v not in g or not nx.has_path(g, u, v):
        return None
    simple = nx.Graph()
    simple.add_nodes_from(g.nodes)
    simple.add_edges_from((a, b) for a, b in g.edges())
    simple.add_edge(u, v)
    for component in nx.biconnected_component_edges(simple):
        edges = {frozenset(e) for e in component}
        if frozenset((u, v)) in edges:
            live = nx.MultiGraph()
            live.add_nodes_from({n for e in edges for n in e})
            for a, b, k, data in g.edges(keys=True, data=True):
                if frozenset((a, b)) in edges:
                    live.add_edge(a, b, key=k, **data)
            return live
    return None
