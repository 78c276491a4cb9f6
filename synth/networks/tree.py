"""Series-parallel networks as expression trees.

A tree is made of :class:`Element` leaves and :class:`Series` / :class:`Parallel` nodes
with two or more children.  Trees are immutable and hashable; the order of children is
kept as written (so printing round-trips) and :func:`canonical` gives the form that is
unique up to commutativity and associativity.

Example::

    >>> from synth.networks import parse
    >>> str(parse("s(c1,p(c2,k,b))").root)
    's(c1,p(c2,k,b))'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Union

from synth.networks.elements import Kind


@dataclass(frozen=True)
class Element:
    """One spring, damper or inerter.

    Attributes
    ----------
    kind : Kind
        Spring (value in N·m/rad), damper (N·m·s/rad) or inerter (kg·m²).
    name : str
        Its parameter name, e.g. ``"c2"``.
    """

    kind: Kind
    name: str

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Series:
    """Elements or sub-networks in series (admittances combine like conductances).

    Attributes
    ----------
    children : tuple of Element, Series or Parallel
        The parts in series, at least two in a canonical tree.
    """

    children: tuple["Node", ...]

    def __str__(self) -> str:
        return "s(" + ",".join(str(c) for c in self.children) + ")"


@dataclass(frozen=True)
class Parallel:
    """Elements or sub-networks in parallel (admittances add).

    Attributes
    ----------
    children : tuple of Element, Series or Parallel
        The parts in parallel, at least two in a canonical tree.
    """

    children: tuple["Node", ...]

    def __str__(self) -> str:
        return "p(" + ",".join(str(c) for c in self.children) + ")"


Node = Union[Element, Series, Parallel]


def leaves(node: Node) -> Iterator[Element]:
    """The elements of ``node`` in written (left-to-right) order."""
    if isinstance(node, Element):
        yield node
    else:
        for child in node.children:
            yield from leaves(child)


def flatten(node: Node) -> Node:
    """Merge nested nodes of the same type (associativity): s(a,s(b,c)) → s(a,b,c)."""
    if isinstance(node, Element):
        return node
    kids: list[Node] = []
    for child in node.children:
        child = flatten(child)
        if type(child) is type(node):
            kids.extend(child.children)  # type: ignore[union-attr]
        else:
            kids.append(child)
    return type(node)(tuple(kids))


def canonical(node: Node) -> Node:
    """Flattened tree with children sorted by their canonical strings (commutativity).

    Parameters
    ----------
    node : Node
        A series-parallel tree.

    Returns
    -------
    Node
        The canonical tree (equal for networks equal up to reordering).
    """
    node = flatten(node)
    if isinstance(node, Element):
        return node
    kids = sorted((canonical(c) for c in node.children), key=_sort_key)
    return type(node)(tuple(kids))


def _sort_key(node: Node) -> tuple:
    # Leaves before compound nodes, then kind order k < c < b, then by text.
    if isinstance(node, Element):
        return (0, "kcb".index(node.kind.value), node.name)
    return (1, str(node))


def topology(node: Node) -> Node:
    """The same tree with element names replaced by their bare kind letters."""
    if isinstance(node, Element):
        return Element(node.kind, node.kind.value)
    return type(node)(tuple(topology(c) for c in node.children))


def dual(node: Node) -> Node:
    """The dual network: series ↔ parallel and k ↔ b (c stays c).

    With reciprocal element values (b' = 1/k, k' = 1/b, c' = 1/c, numerically; the
    units change accordingly) its admittance is the impedance of the original:
    Y'(s) = 1/Y(s).
    """
    if isinstance(node, Element):
        kind = node.kind.dual
        return Element(kind, kind.value + node.name[1:])
    other = Parallel if isinstance(node, Series) else Series
    return other(tuple(dual(c) for c in node.children))


def relabel(node: Node) -> Node:
    """Number the elements of each kind in written order: s(c,p(c,k)) → s(c1,p(c2,k)).

    A kind that occurs once keeps its bare letter.
    """
    counts: dict[Kind, int] = {}
    for leaf in leaves(node):
        counts[leaf.kind] = counts.get(leaf.kind, 0) + 1
    seen: dict[Kind, int] = {}

    def rename(n: Node) -> Node:
        if isinstance(n, Element):
            seen[n.kind] = seen.get(n.kind, 0) + 1
            suffix = str(seen[n.kind]) if counts[n.kind] > 1 else ""
            return Element(n.kind, n.kind.value + suffix)
        return type(n)(tuple(rename(c) for c in n.children))

    return rename(node)


def depth(node: Node) -> int:
    """Nesting depth (an element has depth 0)."""
    if isinstance(node, Element):
        return 0
    return 1 + max(depth(c) for c in node.children)
