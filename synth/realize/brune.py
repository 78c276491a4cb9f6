"""Brune synthesis: degree −2 per cycle, but an ideal transformer (a lever) per cycle.

The preamble is that of Bott–Duffin (axis poles and zeros, minimum real part as a
damper).  Then, on the impedance F₁ = 1/Y₁ with F₁(jω₀) = jX (X ≠ 0), one Brune cycle
(electrical language: L is a spring's compliance 1/k, C an inerter's b):

1. L₁ = X/ω₀ in series: F₂ = F₁ − L₁s has a zero at ±jω₀;
2. a shunt branch L₂ + 1/(C₂s) removes the pole of 1/F₂ at ±jω₀;
3. L₃ removes the resulting pole of the impedance at ∞; the load F₄ has degree deg F₁ − 2.

One of L₁, L₃ is negative and L₁L₂ + L₂L₃ + L₃L₁ = 0, so the T of L₁, L₂, L₃ is a pair of
perfectly coupled inductors Lp = L₁ + L₂, Ls = L₃ + L₂, M = L₂ (coupling 1): mechanically
an ideal lever/transformer between two springs, which a spring–damper–inerter network does
not contain.  Such a result has ``needs_transformer=True``, ``network=None``, a SPICE
netlist with a ``K`` (coupling) card, and :func:`synth.realize.realize` with
``method="auto"`` never returns it.  Cycles with X = 0 need no transformer (a resonant
shunt branch) and give an ordinary network.

Verification evaluates the built ladder (its own elements, including the negative
compliance) at the 200 verification frequencies.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

from synth.errors import NotPositiveRealError
from synth.networks import SeriesParallelNetwork
from synth.networks.elements import Kind
from synth.networks.tree import Element, Node, Parallel, Series, flatten
from synth.realize.bott_duffin import ZERO_RTOL, remove_minimum_real_part
from synth.realize.rational import (Builder, Immittance, finalize,
                                    remove_axis_poles, remove_pole_at_infinity,
                                    remove_resonant_pair)
from synth.realize.result import Realization, verification_frequencies


@dataclass(frozen=True)
class BruneSection:
    """T of compliances L1, L3 (series), L2 + C2 (shunt), loaded by ``load`` (impedances)."""

    L1: float
    L2: float
    C2: float
    L3: float
    load: "AnyNode"

    def __str__(self) -> str:
        return f"brune(L1={self.L1:.6g},L2={self.L2:.6g},C2={self.C2:.6g},L3={self.L3:.6g},{self.load})"


AnyNode = Union[Node, BruneSection]


def _admittance(node: AnyNode, values: dict[str, float], s: np.ndarray) -> np.ndarray:
    if isinstance(node, Element):
        return node.kind.admittance_at(values[node.name], s)
    if isinstance(node, BruneSection):
        z_load = 1.0 / _admittance(node.load, values, s)
        z_shunt = node.L2 * s + 1.0 / (node.C2 * s)
        z = node.L1 * s + 1.0 / (1.0 / z_shunt + 1.0 / (node.L3 * s + z_load))
        return 1.0 / z
    ys = [_admittance(c, values, s) for c in node.children]
    if isinstance(node, Parallel):
        return sum(ys)
    return 1.0 / sum(1.0 / y for y in ys)


def combine(role: str, parts: list[AnyNode]) -> AnyNode:
    """Like :func:`synth.realize.rational.combine`, but children may be Brune sections."""
    if len(parts) == 1:
        return parts[0]
    return Parallel(tuple(parts)) if role == "Y" else Series(tuple(parts))


def _realise(f: Immittance, builder: Builder, depth: int) -> AnyNode:
    if depth > 60:
        raise NotPositiveRealError("Brune recursion does not terminate (ill-conditioned)")
    parts, rest = remove_axis_poles(f, builder)
    if rest.is_zero:
        return combine(f.role, parts)
    if rest.is_constant:
        return combine(f.role, parts + [builder.damper(rest.num[0] / rest.den[0], f.role)])
    if rest.has_axis_zero():
        return combine(f.role, parts + [_realise(rest.inverse(), builder, depth + 1)])
    rest, omega0, ref = remove_minimum_real_part(f, rest, builder, parts)
    if rest.is_zero:
        return combine(f.role, parts)
    if not np.isfinite(omega0) or omega0 == 0:
        return combine(f.role, parts + [_realise(rest.inverse(), builder, depth + 1)])
    # As in Bott–Duffin: an axis zero can only sit at ω₀; decide by the value there.
    if abs(rest(1j * omega0)) <= ZERO_RTOL * max(ref, rest.scale):
        return combine(f.role, parts + [_realise(rest.inverse(), builder, depth + 1)])
    impedance = rest if rest.role == "Z" else rest.inverse()
    parts.append(_brune_cycle(impedance, omega0, builder, depth))
    return combine(f.role, parts)


def _brune_cycle(z1: Immittance, omega0: float, builder: Builder, depth: int) -> BruneSection:
    x = float(z1(1j * omega0).imag)
    l1 = x / omega0
    z2 = Immittance.make(np.polysub(z1.num, l1 * np.polymul([1.0, 0.0], z1.den)), z1.den, "Z", w=z1.w)
    two_a, y3 = remove_resonant_pair(z2.inverse(), omega0)
    l2 = 1.0 / two_a
    c2 = two_a / omega0**2
    z3 = y3.inverse()
    l3, z4 = remove_pole_at_infinity(z3)
    load = _realise(z4, builder, depth + 1)
    return BruneSection(l1, l2, c2, l3, load)


def _contains_section(node: AnyNode) -> bool:
    if isinstance(node, BruneSection):
        return True
    if isinstance(node, Element):
        return False
    return any(_contains_section(c) for c in node.children)


def _spice(node: AnyNode, values: dict[str, float], name: str = "compensator") -> str:
    lines: list[str] = []
    counter = iter(range(1, 10**6))
    sections = iter(range(1, 10**6))

    def place(n: AnyNode, u: str, v: str) -> None:
        if isinstance(n, Element):
            value = values[n.name]
            elec = value if n.kind is Kind.INERTER else 1.0 / value
            lines.append(f"{'LRC'['kcb'.index(n.kind.value)]}{n.name} {u} {v} {float(elec)!r}")
        elif isinstance(n, BruneSection):
            i = next(sections)
            x, b = f"x{i}", f"m{i}"
            lines.append(f"Lp{i} {u} {x} {float(n.L1 + n.L2)!r}")
            lines.append(f"Ls{i} {b} {x} {float(n.L3 + n.L2)!r}")
            lines.append(f"K{i} Lp{i} Ls{i} 1")
            lines.append(f"Cc{i} {x} {v} {float(n.C2)!r}")
            place(n.load, b, v)
        elif isinstance(n, Parallel):
            for c in n.children:
                place(c, u, v)
        else:
            nodes = [u] + [f"n{next(counter)}" for _ in n.children[:-1]] + [v]
            for c, a, b in zip(n.children, nodes[:-1], nodes[1:]):
                place(c, a, b)

    place(node, "t1", "t2")
    header = ["* synth Brune realisation (force-current analogy: L = 1/k, R = 1/c, C = b)",
              "* needs ideal transformers: perfectly coupled inductor pairs (K = 1), i.e.",
              "* ideal levers between springs; not a spring-damper-inerter network"]
    return "\n".join(header + [f".subckt {name} t1 t2"] + lines + [f".ends {name}"]) + "\n"


def _describe(node: AnyNode) -> list[str]:
    out = []

    def walk(n: AnyNode) -> None:
        if isinstance(n, BruneSection):
            lp, ls = n.L1 + n.L2, n.L3 + n.L2
            out.append(f"Brune section at ω₀ = {1 / np.sqrt(n.L2 * n.C2):.6g} rad/s: springs of "
                       f"compliance L1 = {n.L1:.6g}, L3 = {n.L3:.6g} rad/(N·m) (one negative) and "
                       f"shunt spring L2 = {n.L2:.6g} with inerter b = {n.C2:.6g} kg·m²; realised as "
                       f"a perfectly coupled spring pair Lp = {lp:.6g}, Ls = {ls:.6g}, M = {n.L2:.6g} "
                       f"— an ideal lever of ratio {np.sqrt(lp / ls):.6g}")
            walk(n.load)
        elif not isinstance(n, Element):
            for c in n.children:
                walk(c)

    walk(node)
    return out


def _finalize_mixed(node: AnyNode, builder: Builder) -> tuple[AnyNode, dict[str, float]]:
    """Rename elements like :func:`finalize`, through Brune sections."""
    if not _contains_section(node):
        return finalize(flatten(node), builder)
    counts: dict[Kind, int] = {}

    def rename(n: AnyNode) -> AnyNode:
        if isinstance(n, Element):
            counts[n.kind] = counts.get(n.kind, 0) + 1
            new = Element(n.kind, f"{n.kind.value}{counts[n.kind]}")
            values[new.name] = builder.values[n.name]
            return new
        if isinstance(n, BruneSection):
            return BruneSection(n.L1, n.L2, n.C2, n.L3, rename(n.load))
        return type(n)(tuple(rename(c) for c in n.children))

    values: dict[str, float] = {}
    return rename(node), values


def brune(num, den) -> Realization:
    """Brune realisation of the admittance num/den (see the module docstring)."""
    builder = Builder()
    node = _realise(Immittance.make(num, den, "Y"), builder, 0)
    node, values = _finalize_mixed(node, builder)
    omega = verification_frequencies(num, den)
    sj = 1j * omega
    target = np.polyval(num, sj) / np.polyval(den, sj)
    got = _admittance(node, values, sj)
    error = float(np.max(np.abs(got - target) / np.abs(target)))
    if not _contains_section(node):
        network = SeriesParallelNetwork(node)
        return Realization(network, values, "brune", error, (num, den),
                           notes=["Brune: every cycle had a real zero on the axis; no transformer"])
    description = _describe(node)
    sections = len(description)
    return Realization(None, values, "brune", error, (num, den), needs_transformer=True,
                       notes=[f"Brune: {sections} section(s) need an ideal transformer (lever); "
                              "each counts 4 reactive elements (L1, L2, L3, C2)"] + description,
                       description=str(node), spice_text=_spice(node, values),
                       transformer_elements=4 * sections)
