"""SPICE and JSON netlists of mechanical networks under the force–current analogy.

Torque ↔ current (A), relative angular velocity ↔ voltage (V), so the mechanical
admittance Y(s) = T/Ω equals the electrical admittance I/V of the subcircuit between its
ports ``t1`` and ``t2``:

=========================  =====================================
mechanical                 electrical
=========================  =====================================
spring  k  (N·m/rad)       inductor  L = 1/k  (H)
damper  c  (N·m·s/rad)     resistor  R = 1/c  (Ω)
inerter b  (kg·m²)         capacitor C = b    (F)
=========================  =====================================

Element ``k1`` becomes ``Lk1``, ``c`` becomes ``Rc``, ``b2`` becomes ``Cb2``, so names
survive the round trip.  Values are written with :func:`repr` (shortest text that reads
back to the same double).

Parsing never evaluates its input: a strict tokeniser accepts numbers with the SPICE scale
suffixes (f p n u m k meg g t mil, case-insensitive, optionally followed by the element's
unit letter H, F or Ohm) and rejects anything else with the line number.

Example::

    >>> from synth.networks import parse
    >>> text = to_spice(parse("s(k,c,b)"), {"k": 100.0, "c": 5.0, "b": 0.1})
    >>> from_spice(text)[1] == {"k": 100.0, "c": 5.0, "b": 0.1}
    True
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Mapping, Sequence

import networkx as nx
import numpy as np

from synth.errors import NetworkParseError, ParameterError
from synth.networks import GraphNetwork, Kind, Network
from synth.networks.parse import parse_tree
from synth.networks.tree import Element

#: SPICE element letter of each mechanical kind (force–current analogy).
SPICE_LETTER = {Kind.SPRING: "L", Kind.DAMPER: "R", Kind.INERTER: "C"}
_KIND_OF_LETTER = {v: k for k, v in SPICE_LETTER.items()}
ELECTRICAL_UNIT = {Kind.SPRING: "H", Kind.DAMPER: "Ohm", Kind.INERTER: "F"}
_MECH_UNIT_ASCII = {Kind.SPRING: "N*m/rad", Kind.DAMPER: "N*m*s/rad", Kind.INERTER: "kg*m^2"}

_SCALE = {"t": 1e12, "g": 1e9, "meg": 1e6, "k": 1e3, "mil": 25.4e-6, "m": 1e-3,
          "u": 1e-6, "n": 1e-9, "p": 1e-12, "f": 1e-15}
# Unit words allowed after the scale suffix, per element letter (SPICE ignores them; we
# accept only the right one so that "1.5x" or a wrong unit is caught, not silently dropped).
_UNIT_WORDS = {"L": ("h",), "R": ("ohm", "ohms"), "C": ("f",)}
_NUMBER = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)([A-Za-z]*)\Z")
_NODE = re.compile(r"[A-Za-z0-9_.:#\-+]+\Z")
_INDEX = re.compile(r"[0-9A-Za-z_]*\Z")


# -- electrical values ------------------------------------------------------------------
def electrical_value(kind: Kind, value: float) -> float:
    """Electrical analogue of a mechanical value: L = 1/k (H), R = 1/c (Ω), C = b (F).

    Parameters
    ----------
    kind : Kind
        The element's kind.
    value : float
        Its mechanical value: k in N·m/rad, c in N·m·s/rad or b in kg·m² (> 0).

    Returns
    -------
    float
        L in H, R in Ω or C in F (force–current analogy).
    """
    return value if kind is Kind.INERTER else 1.0 / value


def mechanical_value(kind: Kind, value: float) -> float:
    """Inverse of :func:`electrical_value`: k = 1/L, c = 1/R, b = C.

    Parameters
    ----------
    kind : Kind
        The element's kind.
    value : float
        Its electrical value: L in H, R in Ω or C in F (> 0).

    Returns
    -------
    float
        k in N·m/rad, c in N·m·s/rad or b in kg·m².
    """
    return value if kind is Kind.INERTER else 1.0 / value


def parse_spice_number(token: str, letter: str | None = None) -> float:
    """A SPICE number such as ``"2.5"``, ``"1e-3"``, ``"1.5m"``, ``"1k"``, ``"1meg"``, ``"10mH"``.

    Note the SPICE convention: ``m`` is milli and ``meg`` is mega, ``f`` is femto.  The text
    is never evaluated.

    Parameters
    ----------
    token : str
        The number as written in the netlist.
    letter : str, optional
        ``"L"``, ``"R"`` or ``"C"``: allows that element's unit word after the suffix.

    Returns
    -------
    float
        The value, scaled by its suffix.

    Raises
    ------
    NetworkParseError
        Anything that is not a plain SPICE number.
    """
    match = _NUMBER.match(token)
    if not match:
        raise NetworkParseError(f"not a SPICE number: {token!r} (expressions and parameters "
                                "are not evaluated)")
    mantissa, tail = float(match.group(1)), match.group(2).lower()
    scale = 1.0
    for suffix in ("meg", "mil", *"tgkmunpf"):
        if tail.startswith(suffix):
            rest = tail[len(suffix):]
            if not rest or (letter and rest in _UNIT_WORDS[letter]):
                scale, tail = _SCALE[suffix], ""
                break
    if tail and not (letter and tail in _UNIT_WORDS[letter]):
        allowed = "f p n u m k meg g t mil"
        raise NetworkParseError(f"unrecognised suffix {match.group(2)!r} in {token!r}: SPICE "
                                f"scale suffixes are {allowed}"
                                + (f", optionally followed by {_UNIT_WORDS[letter][0]!r}"
                                   if letter else ""))
    value = mantissa * scale
    if not math.isfinite(value):
        raise NetworkParseError(f"value {token!r} is not finite")
    return value


def _format(x: float) -> str:
    return repr(float(x))


# -- export -----------------------------------------------------------------------------
def _node_names(graph_net: GraphNetwork) -> dict:
    """Terminals → t1, t2; internal nodes → n1, n2, … in a deterministic order."""
    u, v = graph_net.terminals
    names = {u: "t1", v: "t2"}
    internal = sorted((n for n in graph_net.graph.nodes if n not in names), key=repr)
    names.update({n: f"n{i}" for i, n in enumerate(internal, start=1)})
    return names


def _checked_values(network: Network, values: Mapping[str, float]) -> dict[str, float]:
    graph = network.to_graph()
    u, v = graph.terminals
    if u == v or u not in graph.graph or v not in graph.graph or not nx.has_path(graph.graph, u, v):
        # the same refusal as the admittance's: such a "network" transmits no torque
        raise ParameterError("the terminals are not connected: the admittance is identically "
                             "zero, so there is no network to export")
    array = network.value_array(values)  # validates names, positivity, finiteness
    return dict(zip(network.element_names, (float(x) for x in array[0])))


def to_spice(network: Network, values: Mapping[str, float], name: str = "compensator") -> str:
    """The network as a SPICE ``.subckt NAME t1 t2`` under the force–current analogy.

    The comment header states the network, the analogy and every mechanical value with
    its unit.  Example line: ``Lk n1 t2 0.01`` for a spring k = 100 N·m/rad.

    Parameters
    ----------
    network : Network
        The network.
    values : mapping of str to float
        Element values by name (k N·m/rad, c N·m·s/rad, b kg·m²).
    name : str, optional
        Name of the subcircuit.

    Returns
    -------
    str
        A SPICE subcircuit with ports ``t1 t2`` (force–current analogy).
    """
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise ParameterError(f"subcircuit name {name!r} must be a SPICE identifier")
    vals = _checked_values(network, values)
    graph_net = network.to_graph()
    nodes = _node_names(graph_net)
    lines = [
        f"* synth mechanical network {network}",
        "* force-current analogy: torque <-> current (A), angular velocity <-> voltage (V);",
        "* Y_mech(s) = torque/angular velocity = I/V between ports t1 and t2",
        "* spring k [N*m/rad] -> L = 1/k [H]; damper c [N*m*s/rad] -> R = 1/c [Ohm];",
        "* inerter b [kg*m^2] -> C = b [F]",
    ]
    for element in network.elements:
        lines.append(f"*   {element.kind.word} {element.name} = {_format(vals[element.name])} "
                     f"{_MECH_UNIT_ASCII[element.kind]}")
    lines.append(f".subckt {name} t1 t2")
    for a, b, data in graph_net.graph.edges(data=True):
        element: Element = data["element"]
        letter = SPICE_LETTER[element.kind]
        value = electrical_value(element.kind, vals[element.name])
        lines.append(f"{letter}{element.name} {nodes[a]} {nodes[b]} {_format(value)}")
    lines.append(f".ends {name}")
    return "\n".join(lines) + "\n"


def to_json_netlist(network: Network, values: Mapping[str, float]) -> dict:
    """JSON form: the network, its graph, ports, and per element the mechanical value and
    unit, its nodes and its electrical analogue (``{"name", "type", "value", "unit"}``).

    Parameters
    ----------
    network : Network
        The network.
    values : mapping of str to float
        Element values by name (k N·m/rad, c N·m·s/rad, b kg·m²).

    Returns
    -------
    dict
        The JSON netlist (terminals, edges, values, units).
    """
    vals = _checked_values(network, values)
    graph_net = network.to_graph()
    nodes = _node_names(graph_net)
    elements = []
    for a, b, data in graph_net.graph.edges(data=True):
        e: Element = data["element"]
        elements.append({
            "name": e.name, "kind": e.kind.value, "word": e.kind.word,
            "value": vals[e.name], "unit": e.kind.unit, "nodes": [nodes[a], nodes[b]],
            "electrical": {"name": SPICE_LETTER[e.kind] + e.name, "type": SPICE_LETTER[e.kind],
                           "value": electrical_value(e.kind, vals[e.name]),
                           "unit": ELECTRICAL_UNIT[e.kind]},
        })
    return {"format": "synth-netlist/1", "analogy": "force-current",
            "network": str(network), "ports": ["t1", "t2"], "elements": elements}


# -- import -----------------------------------------------------------------------------
def _logical_lines(text: str) -> list[tuple[int, str]]:
    """(line number, text) with comments removed and '+' continuations joined."""
    out: list[tuple[int, str]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("*"):
            continue
        for marker in (";", " $ ", "\t$ "):
            cut = line.find(marker)
            if cut >= 0:
                line = line[:cut].rstrip()
        if not line:
            continue
        if line.startswith("+"):
            if not out:
                raise NetworkParseError(f"line {number}: continuation '+' with nothing to continue")
            out[-1] = (out[-1][0], out[-1][1] + " " + line[1:].strip())
        else:
            out.append((number, line))
    return out


def _mechanical_name(spice_name: str, kind: Kind, number: int) -> str:
    rest = spice_name[1:]
    name = rest if rest[:1] == kind.value else kind.value + rest
    if not _INDEX.match(name[1:]):
        raise NetworkParseError(f"line {number}: element name {spice_name!r} may only use "
                                "letters, digits and '_' after its type letter")
    return name


def _select_block(lines: list[tuple[int, str]], subckt: str | None, ports: Sequence[str]
                  ) -> tuple[list[tuple[int, str]], tuple[str, str]]:
    blocks: dict[str, tuple[tuple[str, ...], list[tuple[int, str]]]] = {}
    top: list[tuple[int, str]] = []
    current: str | None = None
    for number, line in lines:
        tokens = line.split()
        card = tokens[0].lower()
        if card == ".subckt":
            if current is not None:
                raise NetworkParseError(f"line {number}: nested .subckt is not supported")
            if len(tokens) < 2:
                raise NetworkParseError(f"line {number}: .subckt needs a name")
            current = tokens[1]
            if current.lower() in {b.lower() for b in blocks}:
                raise NetworkParseError(f"line {number}: duplicate subcircuit {current!r}")
            blocks[current] = (tuple(tokens[2:]), [])
        elif card == ".ends":
            if current is None:
                raise NetworkParseError(f"line {number}: .ends without .subckt")
            current = None
        elif current is not None:
            blocks[current][1].append((number, line))
        else:
            top.append((number, line))
    if current is not None:
        raise NetworkParseError(f"subcircuit {current!r} has no .ends")
    if not blocks:
        body = [(n, l) for n, l in top if l.split()[0].lower() not in (".end", ".title")]
        return body, (ports[0], ports[1])
    if subckt is None:
        if len(blocks) > 1:
            raise NetworkParseError(f"several subcircuits {sorted(blocks)}: say which (subckt=...)")
        subckt = next(iter(blocks))
    chosen = {b.lower(): b for b in blocks}.get(subckt.lower())
    if chosen is None:
        raise NetworkParseError(f"no subcircuit {subckt!r}; found {sorted(blocks)}")
    port_names, body = blocks[chosen]
    if len(port_names) != 2:
        raise NetworkParseError(f"subcircuit {chosen!r} has ports {list(port_names)}: a "
                                "two-terminal network needs exactly two")
    return body, (port_names[0], port_names[1])


def from_spice(text: str, subckt: str | None = None, ports: Sequence[str] = ("t1", "t2")
               ) -> tuple[Network, dict[str, float]]:
    """Read a netlist of L, R and C elements back into a network and mechanical values.

    Uses the subcircuit named ``subckt`` (or the only one); without any ``.subckt`` the
    top-level elements form the network between the nodes ``ports``.  Returns a
    :class:`SeriesParallelNetwork` when the graph reduces by series/parallel steps, else
    a :class:`GraphNetwork`.  Any other element type, dot-card, parameter or extra field
    is rejected with its line number.

    Parameters
    ----------
    text : str
        A netlist as written by :func:`to_spice` (or compatible).
    subckt : str, optional
        Which subcircuit to read (default: the only one).
    ports : sequence of str, optional
        The two port nodes.

    Returns
    -------
    tuple
        (Network, values by element name).

    Raises
    ------
    NetworkParseError
        Naming the line of the first error.
    """
    if not isinstance(text, str):
        raise NetworkParseError(f"netlist must be text, got {type(text).__name__}")
    body, (t1, t2) = _select_block(_logical_lines(text), subckt, ports)
    graph = nx.MultiGraph()
    graph.add_nodes_from([t1, t2])
    values: dict[str, float] = {}
    seen_spice: dict[str, int] = {}
    for number, line in body:
        tokens = line.split()
        head = tokens[0]
        letter = head[0].upper()
        if head.startswith("."):
            raise NetworkParseError(f"line {number}: {head} is not supported inside a network "
                                    "netlist (only L, R and C elements)")
        if letter not in _KIND_OF_LETTER:
            raise NetworkParseError(f"line {number}: element {head!r}: only L (spring), R "
                                    "(damper) and C (inerter) elements have mechanical analogues")
        if len(tokens) != 4:
            raise NetworkParseError(f"line {number}: expected '{letter}name node1 node2 value', "
                                    f"got {len(tokens)} fields: {line!r}")
        if head.lower() in seen_spice:
            raise NetworkParseError(f"line {number}: duplicate element {head!r} (first on line "
                                    f"{seen_spice[head.lower()]})")
        seen_spice[head.lower()] = number
        kind = _KIND_OF_LETTER[letter]
        name = _mechanical_name(head, kind, number)
        if name in values:
            raise NetworkParseError(f"line {number}: element {head!r} maps to mechanical name "
                                    f"{name!r}, already used")
        a, b = tokens[1], tokens[2]
        for node in (a, b):
            if not _NODE.match(node):
                raise NetworkParseError(f"line {number}: bad node name {node!r}")
        if a == b:
            raise NetworkParseError(f"line {number}: element {head!r} connects node {a!r} to itself")
        try:
            electrical = parse_spice_number(tokens[3], letter)
        except NetworkParseError as exc:
            raise NetworkParseError(f"line {number}: {exc}") from None
        if electrical <= 0:
            raise NetworkParseError(f"line {number}: element {head!r} must have a positive value, "
                                    f"got {tokens[3]!r}")
        leaf = parse_tree(name)
        assert isinstance(leaf, Element) and leaf.kind is kind
        graph.add_edge(a, b, key=name, element=leaf)
        values[name] = mechanical_value(kind, electrical)
    if not values:
        raise NetworkParseError("the netlist has no L, R or C elements")
    network = GraphNetwork(graph, (t1, t2))
    problems = network.degeneracies()
    if problems:
        raise NetworkParseError("degenerate network: " + "; ".join(problems))
    reduced = network.to_series_parallel()
    return (reduced if reduced is not None else network), values


def from_json_netlist(data: Mapping) -> tuple[Network, dict[str, float]]:
    """Inverse of :func:`to_json_netlist` (mechanical values are authoritative).

    Parameters
    ----------
    data : mapping
        A JSON netlist as written by :func:`to_json_netlist`.

    Returns
    -------
    tuple
        (Network, values by element name).
    """
    if not isinstance(data, Mapping) or "elements" not in data or "ports" not in data:
        raise NetworkParseError('a JSON netlist needs "ports" and "elements"')
    ports = data["ports"]
    if not (isinstance(ports, list) and len(ports) == 2 and all(isinstance(p, str) for p in ports)):
        raise NetworkParseError(f'"ports" must be two node names, got {ports!r}')
    edges, values = [], {}
    for i, item in enumerate(data["elements"]):
        try:
            name, (a, b), value = item["name"], item["nodes"], item["value"]
        except (KeyError, TypeError, ValueError):
            raise NetworkParseError(f'element {i} needs "name", "nodes" [a, b] and "value"') from None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise NetworkParseError(f"element {i} ({name!r}): value must be a number, got {value!r}")
        edges.append([a, b, name])
        values[name] = float(value)
    network = GraphNetwork.from_json({"terminals": ports, "edges": edges})
    network.value_array(values)  # positivity and finiteness, naming the element
    reduced = network.to_series_parallel()
    return (reduced if reduced is not None else network), values


def read_netlist(text: str) -> tuple[Network, dict[str, float]]:
    """A SPICE or JSON netlist (JSON if the text starts with '{').

    Parameters
    ----------
    text : str
        A SPICE or JSON netlist (told apart by content).

    Returns
    -------
    tuple
        (Network, values by element name).
    """
    import json

    if text.lstrip().startswith("{"):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise NetworkParseError(f"invalid JSON netlist: {exc.msg}", text, exc.pos) from None
        return from_json_netlist(data)
    return from_spice(text)


# -- simulation -------------------------------------------------------------------------
def ngspice_admittance(subckt_text: str, omega_min: float, omega_max: float,
                       points_per_decade: int = 20, name: str | None = None,
                       executable: str = "ngspice", timeout_s: float = 60.0
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Y(jω) of a subcircuit simulated by ngspice.

    Drives port t1 with a 1 A AC current source, grounds port t2, runs an AC sweep
    (ngspice frequencies are in Hz: ω/2π) and returns Y = 1/V(t1), which under the
    force–current analogy is the mechanical admittance in N·m·s/rad.  A 1e15 Ω shunt from
    every node to ground (``rshunt``) gives floating nodes (inerters in series) a DC path;
    it changes Y by about 1e-15 S, far below any tolerance used here.

    Parameters
    ----------
    subckt_text : str
        The netlist, with one ``.subckt`` whose ports are t1 and t2.
    omega_min, omega_max : float
        The sweep's range (rad/s).
    points_per_decade : int, optional
        Sweep points per decade.
    name : str, optional
        The subcircuit's name (default: the netlist's first ``.subckt``).
    executable : str, optional
        The ngspice program, looked up on PATH.
    timeout_s : float, optional
        Time limit of the simulation (s).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ω (rad/s) and the complex admittance Y(jω) (N·m·s/rad).

    Raises
    ------
    FileNotFoundError
        ngspice is not on PATH.
    NetworkParseError
        The netlist has no ``.subckt``.
    RuntimeError
        ngspice failed.
    """
    exe = shutil.which(executable)
    if exe is None:
        raise FileNotFoundError(f"{executable} is not on PATH")
    if name is None:
        match = re.search(r"^\s*\.subckt\s+(\S+)", subckt_text, re.IGNORECASE | re.MULTILINE)
        if not match:
            raise NetworkParseError("no .subckt in the netlist")
        name = match.group(1)
    f_lo, f_hi = omega_min / (2 * math.pi), omega_max / (2 * math.pi)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "ac.txt"
        deck = "\n".join([
            "* synth admittance check", subckt_text.strip(), "I1 0 t1 AC 1", f"X1 t1 0 {name}",
            ".option rshunt=1e15", ".control", "set wr_singlescale", "option numdgt=15",
            f"ac dec {int(points_per_decade)} {f_lo!r} {f_hi!r}", f"wrdata {out} v(t1)",
            "quit", ".endc", ".end", ""])
        deck_path = Path(tmp) / "deck.cir"
        deck_path.write_text(deck)
        run = subprocess.run([exe, "-b", str(deck_path)], capture_output=True, text=True,
                             timeout=timeout_s, cwd=tmp)
        if run.returncode != 0 or not out.exists():
            raise RuntimeError(f"ngspice failed (exit {run.returncode}):\n{run.stdout[-2000:]}"
                               f"\n{run.stderr[-2000:]}")
        data = np.loadtxt(out, ndmin=2)
    freq_hz, voltage = data[:, 0], data[:, 1] + 1j * data[:, 2]
    return 2 * math.pi * freq_hz, 1.0 / voltage


__all__ = ["to_spice", "from_spice", "to_json_netlist", "from_json_netlist", "read_netlist",
           "parse_spice_number", "electrical_value", "mechanical_value", "SPICE_LETTER",
           "ELECTRICAL_UNIT", "ngspice_admittance"]
