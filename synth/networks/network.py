"""Two-terminal spring–damper–inerter networks and their admittances.

Two representations share one interface, :class:`Network`:

* :class:`SeriesParallelNetwork` — an expression tree (see :mod:`synth.networks.tree`);
  admittances by the series/parallel rules.
* :class:`GraphNetwork` — a networkx multigraph with two terminal nodes, for bridges and
  any other graph; admittances by nodal analysis in its matrix-tree form:

  .. math::  Y(s) = \\frac{\\det L_{v}(s)}{\\det L_{uv}(s)}
             = \\frac{\\sum_{T} \\prod_{e\\in T} y_e}{\\sum_{F} \\prod_{e\\in F} y_e}

  where L is the nodal admittance (Laplacian) matrix, ``T`` runs over spanning trees and
  ``F`` over spanning 2-forests separating the terminals.  Every term is a product of
  element admittances with positive coefficients, so the polynomial coefficients are
  sums of positive terms: no cancellation, full floating-point accuracy.

Element values are given as a mapping ``{name: value}``, a sequence in
:attr:`Network.element_names` order, or an array of shape ``(n_vectors, n_elements)`` for
vectorised evaluation.  Values must be positive and finite (units: k in N·m/rad,
c in N·m·s/rad, b in kg·m²).

Example::

    >>> net = parse("s(k,c,b)")                      # SC-2
    >>> num, den = net.admittance({"k": 100.0, "c": 5.0, "b": 0.1})
    >>> num, den                                     # k s / (s² + s k/c + k/b)
    (array([100.,   0.]), array([   1.,   20., 1000.]))
"""

from __future__ import annotations

import functools
import itertools
import json
import math
from typing import Mapping, Sequence, Union

import networkx as nx
import numpy as np
import sympy

from synth.errors import NetworkParseError, ParameterError
from synth.networks import tree as T
from synth.networks.elements import KINDS, Kind
from synth.networks.parse import parse_tree
from synth.poly import cancel_common_roots, normalize, strip_common_s, trim_leading

Values = Union[Mapping[str, float], Sequence[float], np.ndarray]

#: The Laplace variable of symbolic admittances.
s = sympy.Symbol("s")


class Network:
    """Interface shared by series-parallel and graph networks."""

    elements: tuple[T.Element, ...]

    # -- structure ---------------------------------------------------------------
    @property
    def element_names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.elements)

    @property
    def kinds(self) -> tuple[Kind, ...]:
        return tuple(e.kind for e in self.elements)

    def counts(self) -> dict[str, int]:
        """Number of elements of each kind, e.g. ``{"k": 1, "c": 2, "b": 1}``."""
        return {kind.value: sum(e.kind is kind for e in self.elements) for kind in KINDS}

    @property
    def element_count(self) -> int:
        return len(self.elements)

    @property
    def reactive_count(self) -> int:
        """Springs plus inerters (bounds the McMillan degree of the admittance)."""
        return sum(e.kind.is_reactive for e in self.elements)

    @property
    def is_series_parallel(self) -> bool:
        raise NotImplementedError

    def to_graph(self) -> "GraphNetwork":
        raise NotImplementedError

    def to_json(self) -> dict:
        """The JSON graph form ``{"terminals": [u, v], "edges": [[u, v, name], ...]}``."""
        return self.to_graph().to_json()

    # -- values ------------------------------------------------------------------
    def value_array(self, values: Values) -> np.ndarray:
        """Element values as an array (n_vectors, n_elements), validated positive and finite."""
        names = self.element_names
        if isinstance(values, Mapping):
            unknown = sorted(set(values) - set(names))
            if unknown:
                raise ParameterError(f"unknown element name(s) {unknown}; network has {list(names)}")
            missing = [n for n in names if n not in values]
            if missing:
                raise ParameterError(f"missing value(s) for {missing}")
            arr = np.array([[float(values[n]) for n in names]])
        else:
            arr = np.atleast_2d(np.asarray(values, dtype=float))
            if arr.shape[-1] != len(names):
                raise ParameterError(f"expected {len(names)} values for {list(names)}, "
                                     f"got shape {arr.shape}")
        bad = ~np.isfinite(arr) | (arr <= 0)
        if bad.any():
            col = int(np.argwhere(bad)[0][1])
            raise ParameterError(f"element {names[col]} must be positive and finite, "
                                 f"got {arr[np.argwhere(bad)[0][0], col]}")
        return arr

    # -- admittance --------------------------------------------------------------
    def admittance(self, values: Values, reduce: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Numeric admittance (num, den), highest power first, den monic.

        Common powers of s are always cancelled; ``reduce=True`` also cancels other
        numerically common roots (see :func:`synth.poly.cancel_common_roots`).
        """
        vals = self.value_array(values)
        if vals.shape[0] != 1:
            raise ParameterError("admittance() takes one value vector; use admittance_coefficients")
        num, den = self._poly_admittance(dict(zip(self.element_names, vals[0])))
        num, den = strip_common_s(trim_leading(num), trim_leading(den))
        if reduce:
            num, den = cancel_common_roots(num, den)
        return normalize(num, den)

    def _poly_admittance(self, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def symbols(self) -> tuple[sympy.Symbol, ...]:
        """Positive sympy symbols named after the elements."""
        return tuple(sympy.Symbol(n, positive=True) for n in self.element_names)

    def symbolic_admittance(self) -> tuple[sympy.Poly, sympy.Poly]:
        """Admittance as coprime polynomials in s with coefficients in the element symbols."""
        return _symbolic_admittance(self)

    def frequency_response(self, values: Values, omega: np.ndarray) -> np.ndarray:
        """Y(jω) for every value vector and frequency (rad/s).

        Returns shape (n_vectors, n_freq); with a mapping or one vector, (n_freq,).
        """
        vals = self.value_array(values)
        sj = 1j * np.asarray(omega, dtype=float)[None, :]
        out = self.evaluate(vals, sj)
        single = isinstance(values, Mapping) or np.ndim(values) == 1
        return out[0] if single else out

    def evaluate(self, vals: np.ndarray, s_points: np.ndarray) -> np.ndarray:
        """Y at complex points: ``vals`` (n_vec, n_elem), ``s_points`` broadcastable (…, n_s)."""
        raise NotImplementedError

    def __str__(self) -> str:
        raise NotImplementedError


# ------------------------------------------------------------------------------------
class SeriesParallelNetwork(Network):
    """A network given by a series-parallel expression tree.

    Parameters
    ----------
    root : Element or Series or Parallel
        The tree (see :func:`synth.networks.parse` for the text form ``s(k,p(c,b))``).

    Raises
    ------
    NetworkParseError
        Two elements share a name.
    """

    def __init__(self, root: T.Node):
        self.root = root
        self.elements = tuple(T.leaves(root))
        names = [e.name for e in self.elements]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise NetworkParseError(f"duplicate element name(s) {dup}")

    @classmethod
    def _from_parts(cls, root: T.Node, elements: tuple[T.Element, ...]) -> "SeriesParallelNetwork":
        """Internal constructor for enumerators: no checks, no tree walk.

        The caller guarantees ``elements == tuple(T.leaves(root))`` with unique names
        (what ``__init__`` computes and checks); ``topologies`` builds hundreds of
        thousands of networks whose leaves it already knows.
        """
        net = cls.__new__(cls)
        net.root = root
        net.elements = elements
        return net

    def __str__(self) -> str:
        return str(self.root)

    def __repr__(self) -> str:
        return f"SeriesParallelNetwork({str(self.root)!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SeriesParallelNetwork) and self.root == other.root

    def __hash__(self) -> int:
        return hash(self.root)

    @property
    def is_series_parallel(self) -> bool:
        return True

    def canonical(self) -> "SeriesParallelNetwork":
        """Unique form up to commutativity and associativity of s(...) and p(...)."""
        return SeriesParallelNetwork(T.canonical(self.root))

    def topology_string(self) -> str:
        """Canonical string with bare kind letters: the topology, names forgotten."""
        return str(T.canonical(T.topology(self.root)))

    def relabel(self) -> "SeriesParallelNetwork":
        return SeriesParallelNetwork(T.relabel(self.root))

    def dual(self) -> "SeriesParallelNetwork":
        """Dual network: Y_dual(s) = 1/Y(s) with reciprocal values b' = 1/k, k' = 1/b, c' = 1/c."""
        return SeriesParallelNetwork(T.dual(self.root))

    def to_graph(self) -> "GraphNetwork":
        graph = nx.MultiGraph()
        counter = itertools.count(2)

        def place(node: T.Node, u: int, v: int) -> None:
            if isinstance(node, T.Element):
                graph.add_edge(u, v, key=node.name, element=node, order=graph.number_of_edges(),
                               ends=(u, v))
            elif isinstance(node, T.Parallel):
                for child in node.children:
                    place(child, u, v)
            else:
                nodes = [u] + [next(counter) for _ in node.children[:-1]] + [v]
                for child, a, b in zip(node.children, nodes[:-1], nodes[1:]):
                    place(child, a, b)

        graph.add_nodes_from([0, 1])
        place(self.root, 0, 1)
        return GraphNetwork(graph, (0, 1))

    def _poly_admittance(self, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        def rec(node: T.Node) -> tuple[np.ndarray, np.ndarray]:
            if isinstance(node, T.Element):
                return node.kind.admittance_poly(values[node.name])
            parts = [rec(c) for c in node.children]
            if isinstance(node, T.Parallel):
                return _parallel_poly(parts)
            return _series_poly(parts)

        return rec(self.root)

    def evaluate(self, vals: np.ndarray, s_points: np.ndarray) -> np.ndarray:
        index = {name: i for i, name in enumerate(self.element_names)}

        def rec(node: T.Node) -> np.ndarray:
            if isinstance(node, T.Element):
                return node.kind.admittance_at(vals[:, index[node.name], None], s_points)
            ys = [rec(c) for c in node.children]
            if isinstance(node, T.Parallel):
                return functools.reduce(np.add, ys)
            return reciprocal(functools.reduce(np.add, [reciprocal(y) for y in ys]))

        return rec(self.root)


def reciprocal(y: np.ndarray) -> np.ndarray:
    """1/y elementwise for complex admittances or impedances, with 1/0 = +inf (real).

    numpy's complex 1/(0+0j) is inf+nan·j, which poisons every sum it enters; a branch at
    exact resonance (Y = 0: an open circuit, or Z = 0: a short) must instead give the
    limit, so that a series sum through it is 1/(inf + z) = 0.  Nonzero entries are
    ``1.0 / y`` exactly (the compiled response relies on the same operations)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        out = 1.0 / y
    zero = y == 0
    if zero.any():
        out = np.where(zero, np.inf + 0j, out)
    return out


def _parallel_poly(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    num, den = parts[0]
    for n2, d2 in parts[1:]:
        num, den = np.polyadd(np.polymul(num, d2), np.polymul(n2, den)), np.polymul(den, d2)
        num, den = strip_common_s(num, den)
    return num, den


def _series_poly(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    # Series adds impedances D/N: invert, add as in parallel, invert back.
    den, num = _parallel_poly([(d, n) for n, d in parts])
    return num, den


# ------------------------------------------------------------------------------------
class GraphNetwork(Network):
    """A two-terminal network on a networkx MultiGraph.

    Parameters
    ----------
    graph : networkx.MultiGraph
        Edges carry an ``element`` attribute (:class:`~synth.networks.tree.Element`) and
        are keyed by element name.
    terminals : tuple
        The pair of terminal nodes.

    Raises
    ------
    NetworkParseError
        Terminals not two distinct nodes of the graph, a self-loop, or two elements
        sharing a name.
    """

    def __init__(self, graph: nx.MultiGraph, terminals: tuple):
        if len(terminals) != 2 or terminals[0] == terminals[1]:
            raise NetworkParseError(f"a network needs two distinct terminals, got {terminals}")
        for t in terminals:
            if t not in graph:
                raise NetworkParseError(f"terminal {t!r} is not a node of the graph")
        for u, v, data in graph.edges(data=True):
            if u == v:
                raise NetworkParseError(f"self-loop on node {u!r} (element {data['element'].name})")
        self.graph = graph
        self.terminals = tuple(terminals)
        self.edge_list = _ordered_edges(graph)
        self.elements = tuple(e for _, _, e in self.edge_list)
        names = [e.name for e in self.elements]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise NetworkParseError(f"duplicate element name(s) {dup}")

    # -- construction ------------------------------------------------------------
    @classmethod
    def from_json(cls, data: Union[str, Mapping]) -> "GraphNetwork":
        """From ``{"terminals": [u, v], "edges": [[u, v, "k1"], ...]}`` (a dict or JSON text)."""
        if isinstance(data, str):
            try:
                data = json.loads(data)
            except json.JSONDecodeError as exc:
                raise NetworkParseError(f"invalid JSON: {exc.msg}", data, exc.pos) from None
            except RecursionError:
                raise NetworkParseError("graph JSON nested too deeply") from None
        if not isinstance(data, Mapping) or "terminals" not in data or "edges" not in data:
            raise NetworkParseError('graph JSON needs "terminals" and "edges"')
        if not isinstance(data["terminals"], (list, tuple)) or len(data["terminals"]) != 2:
            raise NetworkParseError(f'"terminals" must be a list of two nodes, '
                                    f'got {data["terminals"]!r}')
        if not isinstance(data["edges"], (list, tuple)):
            raise NetworkParseError(f'"edges" must be a list of [u, v, name], '
                                    f'got {data["edges"]!r}')
        graph = nx.MultiGraph()
        terminals = tuple(_node_id(t) for t in data["terminals"])
        graph.add_nodes_from(terminals)
        for i, edge in enumerate(data["edges"]):
            if not isinstance(edge, (list, tuple)) or len(edge) != 3:
                raise NetworkParseError(f"edge {i} must be [u, v, name], got {edge!r}")
            u, v, name = _node_id(edge[0]), _node_id(edge[1]), edge[2]
            leaf = parse_tree(name) if isinstance(name, str) else None
            if not isinstance(leaf, T.Element):
                raise NetworkParseError(f"edge {i}: {name!r} is not an element name (k…, c…, b…)")
            if graph.has_edge(u, v, key=leaf.name) or any(
                    d["element"].name == leaf.name for *_, d in graph.edges(data=True)):
                raise NetworkParseError(f"edge {i}: duplicate element name {leaf.name!r}")
            graph.add_edge(u, v, key=leaf.name, element=leaf, order=i, ends=(u, v))
        return cls(graph, terminals)

    def to_json(self) -> dict:
        return {"terminals": list(self.terminals),
                "edges": [[u, v, e.name] for u, v, e in self.edge_list]}

    def to_graph(self) -> "GraphNetwork":
        return self

    def __str__(self) -> str:
        sp = self.to_series_parallel()
        return str(sp) if sp is not None else json.dumps(self.to_json())

    def __repr__(self) -> str:
        return f"GraphNetwork({json.dumps(self.to_json())})"

    # -- structure ---------------------------------------------------------------
    def to_series_parallel(self) -> SeriesParallelNetwork | None:
        """The equivalent tree if the network reduces by series/parallel steps, else None.

        Elements on no path between the terminals (dead ends) make the network
        degenerate; such networks return None.
        """
        return _reduce_series_parallel(self)

    @property
    def is_series_parallel(self) -> bool:
        return self.to_series_parallel() is not None

    def degeneracies(self) -> list[str]:
        """Reasons the network is degenerate (empty list if it is not).

        Degenerate: an element lies on no simple path between the terminals (it carries
        no torque), or an element is shorted (both its nodes merged by the rest being
        irrelevant is covered by the first rule), or the terminals are not connected.
        """
        u, v = self.terminals
        reasons = []
        if not nx.has_path(self.graph, u, v):
            return ["the terminals are not connected"]
        useful = _elements_on_terminal_paths(self.graph, u, v)
        for e in self.elements:
            if e.name not in useful:
                reasons.append(f"element {e.name} lies on no path between the terminals")
        return reasons

    def dual(self) -> "GraphNetwork":
        """The dual network (planar graphs only: terminals joined by an extra edge).

        Raises ParameterError for a non-planar graph.
        """
        return _planar_dual(self)

    # -- admittance --------------------------------------------------------------
    def _forests(self) -> tuple[list[tuple[int, ...]], list[tuple[int, ...]]]:
        return _spanning_structures(self)

    def _poly_admittance(self, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        trees, forests = self._forests()
        # s·y_e: k → k, c → c s, b → b s² (polynomials with positive coefficients)
        scaled = [_scaled_poly(e, values[e.name]) for e in self._edge_elements()]
        num = _sum_of_products(trees, scaled)
        den = np.polymul(_sum_of_products(forests, scaled), [1.0, 0.0])
        return num, den

    def _edge_elements(self) -> list[T.Element]:
        return [d["element"] for _, _, d in self._core_edges()]

    def _core_edges(self):
        return _core_edges(self)

    def evaluate(self, vals: np.ndarray, s_points: np.ndarray) -> np.ndarray:
        trees, forests = self._forests()
        index = {name: i for i, name in enumerate(self.element_names)}
        ys = np.stack([e.kind.admittance_at(vals[:, index[e.name], None], s_points)
                       for e in self._edge_elements()], axis=-1)
        num = sum(np.prod(ys[..., list(t)], axis=-1) for t in trees)
        den = sum(np.prod(ys[..., list(f)], axis=-1) for f in forests)
        return num / den


def _ordered_edges(graph: nx.MultiGraph) -> list[tuple]:
    """Edges as (u, v, element) in the order they were given (``order``/``ends`` attributes)."""
    rows = []
    for u, v, d in graph.edges(data=True):
        a, b = d.get("ends", (u, v))
        rows.append((d.get("order", float("inf")), a, b, d["element"]))
    rows.sort(key=lambda r: r[0])
    return [(a, b, e) for _, a, b, e in rows]


def _node_id(x: object) -> Union[int, str]:
    if isinstance(x, bool) or not isinstance(x, (int, str)):
        raise NetworkParseError(f"node ids must be integers or strings, got {x!r}")
    return x


def _scaled_poly(e: T.Element, value: float) -> np.ndarray:
    return {Kind.SPRING: np.array([value]), Kind.DAMPER: np.array([value, 0.0]),
            Kind.INERTER: np.array([value, 0.0, 0.0])}[e.kind]


def _sum_of_products(index_sets: list[tuple[int, ...]], polys: list[np.ndarray]) -> np.ndarray:
    total = np.zeros(1)
    for idx in index_sets:
        term = np.ones(1)
        for i in idx:
            term = np.polymul(term, polys[i])
        total = np.polyadd(total, term)
    return total


def _core_edges(net: GraphNetwork) -> list:
    """Edges of the connected component holding the terminals (others carry no torque)."""
    u, _ = net.terminals
    comp = nx.node_connected_component(net.graph, u)
    return [(a, b, d) for a, b, d in net.graph.edges(data=True) if a in comp]


@functools.lru_cache(maxsize=4096)
def _spanning_structures_cached(edges: tuple, terminals: tuple) -> tuple[list, list]:
    nodes = sorted({n for e in edges for n in e}, key=repr)
    pos = {n: i for i, n in enumerate(nodes)}
    pairs = [(pos[a], pos[b]) for a, b in edges]
    n = len(nodes)
    tu, tv = pos[terminals[0]], pos[terminals[1]]
    trees, forests = [], []
    for size, bucket in ((n - 1, trees), (n - 2, forests)):
        for combo in itertools.combinations(range(len(pairs)), size):
            parent = list(range(n))

            def find(x: int) -> int:
                while parent[x] != x:
                    parent[x] = parent[parent[x]]
                    x = parent[x]
                return x

            ok = True
            for i in combo:
                ra, rb = find(pairs[i][0]), find(pairs[i][1])
                if ra == rb:
                    ok = False
                    break
                parent[ra] = rb
            if ok and (size == n - 1 or find(tu) != find(tv)):
                bucket.append(combo)
    return trees, forests


def _spanning_structures(net: GraphNetwork) -> tuple[list, list]:
    u, v = net.terminals
    if not nx.has_path(net.graph, u, v):
        raise ParameterError("the terminals are not connected: the admittance is identically zero")
    edges = tuple((a, b) for a, b, _ in _core_edges(net))
    n = len({x for e in edges for x in e})
    subsets = math.comb(len(edges), n - 1) + math.comb(len(edges), max(n - 2, 0))
    if subsets > MAX_EDGE_SUBSETS:
        raise ParameterError(
            f"the graph ({len(edges)} elements on {n} nodes) is too large for the exact "
            f"admittance by spanning trees ({subsets:,} edge subsets to try, limit "
            f"{MAX_EDGE_SUBSETS:,}); write a series-parallel network as s(...)/p(...) text")
    return _spanning_structures_cached(edges, net.terminals)


#: Most edge subsets the spanning-tree admittance of a graph may try (a few seconds).
MAX_EDGE_SUBSETS = 1_000_000


def _elements_on_terminal_paths(graph: nx.MultiGraph, u, v) -> set[str]:
    """Names of elements lying on some simple u–v path.

    An edge (a, b) lies on a simple u–v path iff, after adding a virtual u–v edge, it
    is in the same biconnected component as that virtual edge.
    """
    simple = nx.Graph()
    for a, b, d in graph.edges(data=True):
        simple.add_edge(a, b)
    virtual = ("__virtual_u__", "__virtual_v__")
    simple.add_edge(u, virtual[0])
    simple.add_edge(virtual[0], v)
    useful_pairs: set[frozenset] = set()
    for comp in nx.biconnected_component_edges(simple):
        comp = [frozenset(e) for e in comp]
        if frozenset((u, virtual[0])) in comp:
            useful_pairs.update(comp)
    return {d["element"].name for a, b, d in graph.edges(data=True)
            if frozenset((a, b)) in useful_pairs}


def _reduce_series_parallel(net: GraphNetwork) -> SeriesParallelNetwork | None:
    if net.degeneracies():
        return None
    u, v = net.terminals
    # Work on a multigraph whose edges carry sub-trees.
    g = nx.MultiGraph()
    for a, b, d in net.graph.edges(data=True):
        g.add_edge(a, b, node=d["element"])
    changed = True
    while changed and g.number_of_edges() > 1:
        changed = False
        for a, b in list({tuple(sorted((a, b), key=repr)) for a, b in g.edges()}):
            if g.number_of_edges(a, b) > 1:
                kids = tuple(d["node"] for d in g.get_edge_data(a, b).values())
                g.remove_edges_from([(a, b, k) for k in list(g.get_edge_data(a, b))])
                g.add_edge(a, b, node=T.flatten(T.Parallel(kids)))
                changed = True
        for n in list(g.nodes()):
            if n in (u, v) or g.degree(n) != 2:
                continue
            (a, _, ka, da), (b, _, kb, db) = [(x, y, k, d) for y, x, k, d in
                                               g.edges(n, keys=True, data=True)]
            if a == n or b == n:
                continue
            g.remove_node(n)
            g.add_edge(a, b, node=T.flatten(T.Series((da["node"], db["node"]))))
            changed = True
            break
    if g.number_of_edges() == 1 and set(next(iter(g.edges()))) == {u, v}:
        (_, _, data), = g.edges(data=True)
        return SeriesParallelNetwork(data["node"])
    return None


def _planar_dual(net: GraphNetwork) -> GraphNetwork:
    """Dual of a planar two-terminal network via a planar embedding with a u–v port edge."""
    u, v = net.terminals
    simple_check = nx.Graph()
    simple_check.add_edges_from((a, b) for a, b in net.graph.edges())
    simple_check.add_edge(u, v)
    # Subdivide parallel edges so the embedding sees each element as its own edge.
    g = nx.Graph()
    mid_of: dict[str, object] = {}
    for a, b, d in net.graph.edges(data=True):
        m = ("mid", d["element"].name)
        mid_of[d["element"].name] = m
        g.add_edge(a, m)
        g.add_edge(m, b)
    port = ("mid", "__port__")
    g.add_edge(u, port)
    g.add_edge(port, v)
    planar, emb = nx.check_planarity(g)
    if not planar:
        raise ParameterError("the network graph is not planar: it has no dual network")
    # Faces of the embedding on the subdivided graph.
    faces: list[list] = []
    visited: set[tuple] = set()
    for a, b in emb.edges():
        if (a, b) in visited:
            continue
        faces.append(emb.traverse_face(a, b, mark_half_edges=visited))
    face_of_half: dict[tuple, int] = {}
    for i, face in enumerate(faces):
        for j, node in enumerate(face):
            face_of_half[(node, face[(j + 1) % len(face)])] = i
    def faces_across(m) -> tuple[int, int]:
        a, b = list(emb.neighbors(m))
        return face_of_half[(a, m)], face_of_half[(m, a)]
    fu, fv = faces_across(port)
    dual = nx.MultiGraph()
    dual.add_nodes_from([fu, fv])
    for a, b, d in net.graph.edges(data=True):
        e = d["element"]
        f1, f2 = faces_across(mid_of[e.name])
        kind = e.kind.dual
        leaf = T.Element(kind, kind.value + e.name[1:])
        dual.add_edge(f1, f2, key=leaf.name, element=leaf)
    mapping = {fu: 0, fv: 1}
    mapping.update({f: i + 2 for i, f in enumerate(sorted(set(dual.nodes()) - {fu, fv}))})
    return GraphNetwork(nx.relabel_nodes(dual, mapping), (0, 1))


# ------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=20000)
def _symbolic_cached(kind_of_network: str, text: str) -> tuple[sympy.Poly, sympy.Poly]:
    net = parse(text)
    syms = dict(zip(net.element_names, net.symbols()))
    if isinstance(net, SeriesParallelNetwork):
        def rec(node: T.Node) -> sympy.Expr:
            if isinstance(node, T.Element):
                x = syms[node.name]
                return {Kind.SPRING: x / s, Kind.DAMPER: x, Kind.INERTER: x * s}[node.kind]
            ys = [rec(c) for c in node.children]
            if isinstance(node, T.Parallel):
                return sympy.Add(*ys)
            return 1 / sympy.Add(*[1 / y for y in ys])
        expr = rec(net.root)
    else:
        trees, forests = net._forests()
        ys = [{Kind.SPRING: syms[e.name] / s, Kind.DAMPER: syms[e.name],
               Kind.INERTER: syms[e.name] * s}[e.kind] for e in net._edge_elements()]
        num = sympy.Add(*[sympy.Mul(*[ys[i] for i in t]) for t in trees])
        den = sympy.Add(*[sympy.Mul(*[ys[i] for i in f]) for f in forests])
        expr = num / den
    n, d = sympy.fraction(sympy.cancel(sympy.together(expr)))
    return sympy.Poly(n, s), sympy.Poly(d, s)


def _symbolic_admittance(net: Network) -> tuple[sympy.Poly, sympy.Poly]:
    text = str(net) if isinstance(net, SeriesParallelNetwork) else json.dumps(net.to_json())
    return _symbolic_cached(type(net).__name__, text)


# ------------------------------------------------------------------------------------
def parse(text: Union[str, Mapping]) -> Network:
    """Parse a network: a series-parallel string or the JSON graph form (text or dict).

    Raises :class:`~synth.errors.NetworkParseError` pointing at the offending character.

    Parameters
    ----------
    text : str or mapping
        ``s(...)``/``p(...)`` text, or the JSON graph form of a network.

    Returns
    -------
    Network
        A SeriesParallelNetwork or a GraphNetwork.

    Raises
    ------
    NetworkParseError
        Naming the position of the first error.
    """
    if isinstance(text, Mapping):
        return GraphNetwork.from_json(text)
    if not isinstance(text, str):
        raise NetworkParseError(f"network must be a string or a graph dict, got {type(text).__name__}")
    if text.lstrip().startswith("{"):
        return GraphNetwork.from_json(text)
    return SeriesParallelNetwork(parse_tree(text))


def parse_values(text: str) -> dict[str, float]:
    """Parse ``"k=194.1,c=5.744,b=0.1699"`` into a dict; never evaluates input.

    Every value must be a finite number and every name given once (ParameterError).

    Parameters
    ----------
    text : str
        ``"k=100,c=5,b=0.1"`` (names as in the network).

    Returns
    -------
    dict of str to float
        The values (k N·m/rad, c N·m·s/rad, b kg·m²).

    Raises
    ------
    ParameterError
        For a malformed item, a repeated name or a non-finite value.
    """
    values: dict[str, float] = {}
    if not isinstance(text, str):
        raise ParameterError(f"element values must be text name=value,..., got {type(text).__name__}")
    for item in (t.strip() for t in text.split(",")):
        if not item:
            continue
        name, sep, val = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError(f"expected name=value, got {item!r}")
        try:
            value = float(val)
        except ValueError:
            raise ParameterError(f"not a number for {name!r}: {val!r}") from None
        if not np.isfinite(value):
            raise ParameterError(f"{name} must be a finite number, got {val.strip()!r}")
        if name in values:
            raise ParameterError(f"{name} is given twice")
        values[name] = value
    return values


def series(*parts: Union[str, Network]) -> SeriesParallelNetwork:
    """Series connection of networks given as strings or trees.

    Parameters
    ----------
    *parts : str or Network
        The networks connected in series.

    Returns
    -------
    SeriesParallelNetwork
        Their series connection.
    """
    return SeriesParallelNetwork(T.Series(tuple(_root(p) for p in parts)))


def parallel(*parts: Union[str, Network]) -> SeriesParallelNetwork:
    """Parallel connection of networks given as strings or trees.

    Parameters
    ----------
    *parts : str or Network
        The networks connected in parallel.

    Returns
    -------
    SeriesParallelNetwork
        Their parallel connection.
    """
    return SeriesParallelNetwork(T.Parallel(tuple(_root(p) for p in parts)))


def _root(part: Union[str, Network]) -> T.Node:
    net = parse(part) if isinstance(part, str) else part
    if not isinstance(net, SeriesParallelNetwork):
        raise ParameterError("series()/parallel() take series-parallel networks")
    return net.root
