"""Property-based fuzz of every user input class (#20): network strings, coefficient
lists, parameter lists and JSON graphs, in process (the parsing and validation functions
the commands call), and a smaller sample through the command line.

Each example ends in a clean error (a :class:`~synth.errors.SynthError`; on the command
line exit 1 or 2 with one line on stderr, no traceback) or a correct answer, checked
against an independent computation: the admittance of a parsed network against a direct
evaluation of its tree at a complex frequency (series: reciprocal sum, parallel: sum) and
through its graph form (spanning trees); a JSON graph's admittance against nodal analysis
(a Laplacian solved with numpy).  10,300 examples in all (deterministic: the same ones on every run), about 90 s.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from synth.cli import main
from synth.errors import SynthError
from synth.networks import parse, parse_values
from synth.networks.network import GraphNetwork, SeriesParallelNetwork
from synth.networks.tree import Element, Parallel, Series
from synth.poly import parse_coefficients

def FUZZ(n: int) -> settings:
    """Deterministic (the same examples on every run and in CI), no deadline."""
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much,
                                           HealthCheck.function_scoped_fixture])
S0 = 0.37 + 1.9j          # the complex frequency of the independent evaluations


# -- network strings ----------------------------------------------------------------
def _tree_text(draw_leaf):
    return st.recursive(
        draw_leaf,
        lambda inner: st.tuples(st.sampled_from("sp"), st.lists(inner, min_size=2, max_size=4))
        .map(lambda t: f"{t[0]}({','.join(t[1])})"),
        max_leaves=7)


LEAF = st.sampled_from("kcb")
VALID_SHAPES = _tree_text(LEAF)


def _number(text: str) -> str:
    """Give each leaf of a generated shape its own index, so names are unique."""
    out, i = [], 0
    for ch in text:
        if ch in "kcb":
            i += 1
            out.append(f"{ch}{i}")
        else:
            out.append(ch)
    return "".join(out)


def _mutate(text: str, data) -> str:
    """Delete, insert or replace one character (often makes it malformed)."""
    if not text:
        return text
    i = data.draw(st.integers(0, len(text) - 1))
    op = data.draw(st.sampled_from(["del", "ins", "rep", "none"]))
    ch = data.draw(st.sampled_from(list("spkcb(),1_ x{}[]\"0") + ["\n", "é", "\x00"]))
    if op == "del":
        return text[:i] + text[i + 1:]
    if op == "ins":
        return text[:i] + ch + text[i:]
    if op == "rep":
        return text[:i] + ch + text[i + 1:]
    return text


def _direct(node, values, s):
    """Admittance of a tree at s from the element laws alone (independent of the package)."""
    if isinstance(node, Element):
        v = values[node.name]
        return {"k": v / s, "c": v, "b": v * s}[node.kind.value]
    parts = [_direct(child, values, s) for child in node.children]
    if isinstance(node, Series):
        return 1 / sum(1 / p for p in parts)
    assert isinstance(node, Parallel)
    return sum(parts)


def _poly_at(num, den, s):
    return np.polyval(num, s) / np.polyval(den, s)


def _close(a, b, rtol=1e-7):
    return abs(a - b) <= rtol * max(abs(a), abs(b), 1e-300)


def _check_network_answer(net, rng_values, graph_path=True):
    values = {name: float(v) for name, v in zip(net.element_names, rng_values)}
    num, den = net.admittance(values)
    assert np.all(np.isfinite(num)) and np.all(np.isfinite(den))
    got = _poly_at(num, den, S0)
    if isinstance(net, SeriesParallelNetwork):
        assert _close(got, _direct(net.root, values, S0)), (str(net), values)
        if graph_path and len(values) <= 6:                     # second path: spanning trees
            gnum, gden = net.to_graph().admittance(values)
            assert _close(_poly_at(gnum, gden, S0), got), str(net)
        assert str(parse(str(net))) == str(net)                 # printing round-trips


@FUZZ(3000)
@given(data=st.data())
def test_network_strings(data):
    kind = data.draw(st.sampled_from(["valid", "mutated", "noise"]))
    if kind == "noise":
        text = data.draw(st.text(alphabet=st.sampled_from(list("spkcb(),0123_ \t{}[]:\"x-")),
                                 max_size=40))
    else:
        text = _number(data.draw(VALID_SHAPES))
        if kind == "mutated":
            text = _mutate(text, data)
    try:
        net = parse(text)
    except SynthError:
        assert kind != "valid", text
        return
    values = data.draw(st.lists(st.floats(0.01, 100.0), min_size=len(net.element_names),
                                max_size=len(net.element_names)))
    _check_network_answer(net, values)


def test_deep_nesting_is_a_clean_error_not_a_recursion_error():
    for depth in (101, 1000, 100000):
        text = "s(" * depth + "k,c" + ")" * depth
        with pytest.raises(SynthError, match="nesting deeper"):
            parse(text)
    text = "k0"
    for i in range(100):                       # the deepest accepted: still computed
        text = f"{'sp'[i % 2]}(c{i},{text})"
    net = parse(text)
    _check_network_answer(net, [1.0 + 0.01 * i for i in range(len(net.element_names))],
                          graph_path=False)
    with pytest.raises(SynthError, match="too large"):     # its graph form is refused, not run
        net.to_graph().admittance({n: 1.0 for n in net.element_names})


# -- coefficient and parameter lists -------------------------------------------------
NUMBERISH = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10**6, 10**6).map(str),
    st.sampled_from(["", " ", "nan", "-inf", "1e999", "1e-999", "0x10", "1_000", "--1", "1,",
                     "½", "١", "1e", "e1", ".", "+.5", "  2  ", "NaN", "infinity", "1j"]),
    st.text(max_size=6))


@FUZZ(2500)
@given(items=st.lists(NUMBERISH, max_size=6), sep=st.sampled_from([",", ", ", ";", " "]))
def test_coefficient_lists(items, sep):
    text = sep.join(items)
    try:
        got = parse_coefficients(text, "--num")
    except SynthError as exc:
        assert "--num" in str(exc)
        return
    # the format: comma-separated, or white-space-separated when there is no comma;
    # the values are float()'s own
    expected = [float(t) for t in (text.split(",") if "," in text else text.split())]
    assert all(math.isfinite(x) for x in expected)
    assert got.tolist() == expected


NAMES = st.one_of(st.sampled_from(["k", "c", "b", "k1", "c2", "b_x", "", " k ", "k=1", "x"]),
                  st.text(max_size=4))


@FUZZ(2000)
@given(pairs=st.lists(st.tuples(NAMES, st.sampled_from(["=", "", "==", ":"]), NUMBERISH),
                      max_size=5))
def test_parameter_lists(pairs):
    text = ",".join(f"{n}{eq}{v}" for n, eq, v in pairs)
    try:
        got = parse_values(text)
    except SynthError:
        return
    assert all(isinstance(v, float) and math.isfinite(v) for v in got.values())
    # independent re-parse of what was accepted
    expected = {}
    for item in (t.strip() for t in text.split(",")):
        if item:
            name, _, val = item.partition("=")
            expected[name.strip()] = float(val)
    assert got == expected
    assert parse_values(",".join(f"{k}={v!r}" for k, v in got.items())) == got   # round trip


# -- JSON graphs --------------------------------------------------------------------
NODE = st.one_of(st.integers(-2, 5), st.sampled_from(["a", "0", None, 1.5, True, [], {}]))
ELEMENT = st.one_of(st.sampled_from(["k", "c", "b"]).flatmap(
    lambda k: st.integers(0, 9).map(lambda i: f"{k}{i}")), st.sampled_from(["x", "", "s(k,c)", 3, None]))
EDGE = st.one_of(st.tuples(st.integers(0, 4), st.integers(0, 4), ELEMENT).map(list),
                 st.lists(NODE, max_size=4), NODE)
GRAPH = st.fixed_dictionaries(
    {}, optional={"terminals": st.one_of(st.lists(st.one_of(st.integers(0, 4), NODE), max_size=3),
                                         NODE),
                  "edges": st.one_of(st.lists(EDGE, max_size=7), NODE),
                  "extra": NODE})


def _nodal(net: GraphNetwork, values, s):
    """Admittance between the terminals by nodal analysis at s (numpy, independent)."""
    nodes = sorted(net.graph.nodes, key=repr)
    index = {n: i for i, n in enumerate(nodes)}
    L = np.zeros((len(nodes), len(nodes)), dtype=complex)
    for u, v, e in net.edge_list:
        y = {"k": values[e.name] / s, "c": values[e.name], "b": values[e.name] * s}[e.kind.value]
        i, j = index[u], index[v]
        L[i, i] += y
        L[j, j] += y
        L[i, j] -= y
        L[j, i] -= y
    a, b = (index[t] for t in net.terminals)
    keep = [i for i in range(len(nodes)) if i != b]          # ground terminal b
    current = np.zeros(len(nodes), dtype=complex)
    current[a] = 1.0
    voltage = np.linalg.lstsq(L[np.ix_(keep, keep)], current[keep], rcond=None)[0]
    return 1.0 / voltage[keep.index(a)]


@FUZZ(2500)
@given(graph=GRAPH, as_text=st.booleans(), data=st.data())
def test_json_graphs(graph, as_text, data):
    import networkx as nx

    source = json.dumps(graph) if as_text else graph
    try:
        net = parse(source) if as_text else GraphNetwork.from_json(graph)
    except SynthError:
        return
    net = net.to_graph()
    values = {name: data.draw(st.floats(0.01, 100.0)) for name in net.element_names}
    u, v = net.terminals
    if not nx.has_path(net.graph, u, v):
        with pytest.raises(SynthError, match="not connected"):
            net.admittance(values)
        return
    # a component not touching the terminals carries nothing: nodal analysis on the
    # terminals' component only
    comp = nx.node_connected_component(net.graph, u)
    sub = GraphNetwork(net.graph.subgraph(comp).copy(), net.terminals) \
        if len(comp) < net.graph.number_of_nodes() else net
    num, den = net.admittance(values)
    got = _poly_at(num, den, S0)
    assert _close(got, _nodal(sub, values, S0), rtol=1e-6), (graph, values)


# -- the command line -----------------------------------------------------------------
CLI_NETWORK = st.one_of(VALID_SHAPES.map(_number), st.text(max_size=12), st.just("SC-4"),
                        st.builds(json.dumps, GRAPH))
CLI_VALUES = st.lists(st.tuples(st.sampled_from(["k", "c", "b", "k1", "c1", "c2", "b1", "x"]),
                                NUMBERISH), max_size=4).map(
    lambda ps: ",".join(f"{n}={v}" for n, v in ps))


@FUZZ(300)
@given(data=st.data())
def test_command_line(data, capsys, tmp_path_factory):
    command = data.draw(st.sampled_from(["admittance", "info", "netlist", "pr-test"]))
    if command == "pr-test":
        argv = ["pr-test", "--num=" + ",".join(data.draw(st.lists(NUMBERISH, max_size=4))),
                "--den=" + ",".join(data.draw(st.lists(NUMBERISH, max_size=4)))]
    else:
        network = data.draw(CLI_NETWORK)
        if command == "info":
            argv = ["network", "info", network]
        elif command == "admittance":
            argv = ["network", "admittance", network, "--params", data.draw(CLI_VALUES)]
        else:
            argv = ["netlist", network, "--params", data.draw(CLI_VALUES)]
            if data.draw(st.booleans()):
                out = data.draw(st.sampled_from(["ok.cir", "ok.json", "missing/x.cir", ""]))
                argv += ["-o", str(tmp_path_factory.getbasetemp() / out) if out else ""]
    argv += data.draw(st.sampled_from([[], ["--json"]]))
    try:
        code = main(argv)
    except SystemExit as exc:                 # argparse's own usage errors
        code = exc.code
    captured = capsys.readouterr()
    assert code in (0, 1, 2), (argv, code)
    assert "Traceback" not in captured.err, (argv, captured.err)
    if code != 0:
        lines = [line for line in captured.err.strip().splitlines()
                 if not line.startswith("usage:") and not line.startswith(" ")]
        assert len(lines) == 1, (argv, captured.err)
        assert "internal error" not in captured.err, (argv, captured.err)
