"""Parent families: the smaller networks a network contains at a limit of one element.

A series-parallel network with one element more contains a smaller one at a limit:
an element in parallel with others → 0 (open: its admittance vanishes), an element in
series with others → ∞ (short: its impedance vanishes).  After the removal the tree is
normalised (single-child nodes collapse, nested nodes of one type flatten, elements of
one kind side by side in parallel or in series merge into one element), so the result is
an irreducible network with fewer elements: a *parent*.  Its optimum, mapped back onto
the child's elements with the removed element at its limit, is a start for the child
that is (in the limit) exactly as good as the parent — so a child started there never
ends worse than its best parent except for the limit's approximation (the search's
optimiser checks the start itself on the whole grid).

Mapping back: a merged element of value v made of m parts in parallel gives each part
v/m, in series m·v (every kind's admittance is proportional to its value: k/s, c, b·s),
recursively.  Element names of the parent's stored result are matched to the reduced
network's by walking both trees in a canonical child order that depends on the topology
alone (children of equal topology are interchangeable, so any pairing of them is one).

Only a reduced network whose canonical key is a searched family's key *and* whose
topology equals that family's representative's can be used (a family member that is not
its representative would need the family's reparameterisation): other parents are
silently not used (fewer warm starts, never a wrong one).

Example::

    for red in reductions(parse("s(k1,p(k2,c))")):
        red.removed, red.limit, canonical_key(red.network)      # ('c', 'short', 'sp:k') …
    start = red.child_values(parent_params, parent_network)     # {name: value | limit}
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from synth.networks import Network
from synth.networks import tree as T
from synth.networks.network import SeriesParallelNetwork

#: What a removed element tends to: "open" (value → 0) or "short" (value → ∞).
LIMITS = ("open", "short")


@dataclass(frozen=True)
class _Merge:
    """An element of the reduced network made of child elements in parallel or series."""

    how: str                              # "p" or "s"
    parts: tuple["_Part", ...]


_Part = str | _Merge                      # a child element name, or a merge of parts


@dataclass(frozen=True)
class Reduction:
    """The network left when ``removed`` goes to ``limit``, and where its elements came from."""

    removed: str
    limit: str
    network: SeriesParallelNetwork
    origin: Mapping[str, _Part]           # reduced element name → child parts

    def child_values(self, parent_params: Mapping[str, float], parent: Network
                     ) -> dict[str, float | str] | None:
        """The child's element values from a parent optimum (``parent_params`` of the
        network ``parent``); the removed element gets its limit ("open"/"short").
        None when ``parent``'s topology is not this reduction's."""
        pairing = pair_elements(parent, self.network)
        if pairing is None or set(pairing) != set(parent_params):
            return None
        out: dict[str, float | str] = {self.removed: self.limit}
        for pname, rname in pairing.items():
            _spread(self.origin[rname], float(parent_params[pname]), out)
        return out


def _spread(part: _Part, value: float, out: dict[str, float | str]) -> None:
    if isinstance(part, str):
        out[part] = value
        return
    m = len(part.parts)
    for p in part.parts:            # parallel values add, series values add reciprocally
        _spread(p, value / m if part.how == "p" else value * m, out)


def reductions(network: Network) -> list[Reduction]:
    """Every parent by one element to its limit (open in parallel, short in series);
    empty for a single element or a network that is not series-parallel."""
    root = getattr(network, "root", None)
    if root is None or isinstance(root, T.Element):
        return []
    root = T.flatten(root)
    out = []
    for leaf, parent_type in _leaves_with_parent(root):
        limit = "open" if parent_type is T.Parallel else "short"
        counter = iter(range(10_000))
        origin: dict[str, _Part] = {}
        reduced = _normalize(_without(root, leaf.name), origin, counter)
        if reduced is None:
            continue
        net = SeriesParallelNetwork(reduced)
        origin = {e.name: origin.get(e.name, e.name) for e in net.elements}
        out.append(Reduction(leaf.name, limit, net, origin))
    return out


def _leaves_with_parent(node: T.Node):
    for child in node.children:
        if isinstance(child, T.Element):
            yield child, type(node)
        else:
            yield from _leaves_with_parent(child)


def _without(node: T.Node, name: str) -> T.Node | None:
    if isinstance(node, T.Element):
        return None if node.name == name else node
    kids = tuple(k for k in (_without(c, name) for c in node.children) if k is not None)
    return type(node)(kids) if kids else None


def _normalize(node: T.Node | None, origin: dict[str, _Part], counter) -> T.Node | None:
    """Collapse, flatten and merge like elements, bottom-up (records merges in ``origin``)."""
    if node is None or isinstance(node, T.Element):
        return node
    kids: list[T.Node] = []
    for child in node.children:
        child = _normalize(child, origin, counter)
        if type(child) is type(node):
            kids.extend(child.children)
        elif child is not None:
            kids.append(child)
    merged: list[T.Node] = []
    by_kind: dict = {}
    for kid in kids:
        if isinstance(kid, T.Element):
            by_kind.setdefault(kid.kind, []).append(kid)
        else:
            merged.append(kid)
    how = "p" if isinstance(node, T.Parallel) else "s"
    for kind, elems in by_kind.items():
        if len(elems) == 1:
            merged.append(elems[0])
            continue
        name = f"_m{next(counter)}"
        origin[name] = _Merge(how, tuple(origin.pop(e.name, e.name) for e in elems))
        merged.append(T.Element(kind, name))
    if len(merged) == 1:
        return merged[0]
    return type(node)(tuple(merged))


def _topology_key(node: T.Node) -> tuple:
    if isinstance(node, T.Element):
        return (0, "kcb".index(node.kind.value), "")
    return (1, 0, str(T.canonical(T.topology(node))))


def _ordered(node: T.Node) -> T.Node:
    """Flattened, children sorted by topology only (names play no part)."""
    node = T.flatten(node)
    if isinstance(node, T.Element):
        return node
    return type(node)(tuple(sorted((_ordered(c) for c in node.children), key=_topology_key)))


def pair_elements(a: Network, b: Network) -> dict[str, str] | None:
    """{element of a: element of b} placing each at the same position of one topology;
    None unless both are series-parallel of the same topology."""
    ra, rb = getattr(a, "root", None), getattr(b, "root", None)
    if ra is None or rb is None:
        return None
    oa, ob = _ordered(ra), _ordered(rb)
    if str(T.topology(oa)) != str(T.topology(ob)):
        return None
    return {x.name: y.name for x, y in zip(T.leaves(oa), T.leaves(ob))}
