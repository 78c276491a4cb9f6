"""Bott–Duffin synthesis: any positive-real function, no transformers (series-parallel),
and the RPFG bridge simplification (:func:`bott_duffin_rpfg`, one reactive element fewer
per step).

How it works: ``docs/design_notes.md``, "Bott–Duffin and the RPFG bridges".
"""

from __future__ import annotations

import numpy as np

from dataclasses import dataclass

from synth.errors import NotPositiveRealError
from synth.networks import Network, SeriesParallelNetwork, parse
from synth.networks.elements import Kind
from synth.networks.tree import Element, Node, Parallel, Series, flatten
from synth.pr import min_real_part
from synth.realize.rational import (
    Builder, Immittance, combine, degree, finalize, remove_axis_poles,
    remove_resonant_pair,
)

MIN_RTOL = 1e-10
ZERO_RTOL = 1e-8
#: The bridge of an RPFG step must reproduce the step's immittance (from the exact
#: sub-functions, before they are built) to this relative accuracy at 8 frequencies, else
#: the classic step is used; the built network is verified to 1e-8 afterwards anyway.
RPFG_CHECK_RTOL = 1e-6
_MAX_DEPTH = 60


@dataclass(frozen=True)
class Bridge:
    """Wheatstone bridge between terminals T1, T2 with inner nodes x, y.

    Arms (``children``): a T1–x, b x–T2, c T1–y, d y–T2, e x–y.  A child that is itself a
    Bridge is wrapped in a one-child Series so that tree flattening never merges arms.
    """

    children: tuple

    @classmethod
    def of(cls, *arms) -> "Bridge":
        return cls(tuple(Series((a,)) if isinstance(a, Bridge) else a for a in arms))


def bott_duffin(num, den) -> tuple[Node, dict[str, float], Builder]:
    """Bott–Duffin realisation of the admittance num/den (a series-parallel tree)."""
    builder = Builder()
    node = realise(Immittance.make(num, den, "Y"), builder, 0)
    return node, builder.values, builder


def bott_duffin_rpfg(num, den) -> tuple[Network, dict[str, float], int]:
    """Bott–Duffin with the Reza–Pantell–Fialkow–Gerst bridge at every step it applies to.

    Returns (network, values, number of bridge steps); the network is a
    :class:`GraphNetwork` when at least one step became a bridge, else series-parallel.
    """
    builder = Builder()
    node = realise(Immittance.make(num, den, "Y"), builder, 0, rpfg=True)
    network, values = to_network(node, builder)
    return network, values, _count_bridges(node)



def remove_minimum_real_part(f: Immittance, rest: Immittance, builder: Builder,
                             parts: list) -> tuple[Immittance, float, float]:
    """Brune's first step, shared by Bott–Duffin and Brune: extract min Re F(jω) as a damper.

    Appends the damper to ``parts`` and returns (remainder, ω₀ of the minimum in rad/s, the
    size ``ref`` the minimum was judged against).  Raises NotPositiveRealError when the
    minimum is negative beyond ``MIN_RTOL`` relative.
    """
    minimum, omega0 = min_real_part(rest.num, rest.den)
    # Judge the minimum against the function's size (|F(jω₀)| may itself be ~0).
    at_w0 = abs(rest(1j * omega0)) if np.isfinite(omega0) else abs(rest.num[0] / rest.den[0])
    ref = max(at_w0, rest.scale)
    if minimum < -MIN_RTOL * ref:
        raise NotPositiveRealError(f"Re F(jω) reaches {minimum:.6g} < 0 at ω = {omega0:.6g} "
                                   "rad/s: not positive-real")
    if minimum > MIN_RTOL * ref:
        # At ω = 0 or ∞ the minimum is F(0) or F(∞) itself: take it from the coefficients
        # and make the cancellation exact, so the remainder's zero there is exact.
        if omega0 == 0:
            minimum = rest.num[-1] / rest.den[-1]
        elif not np.isfinite(omega0):
            minimum = rest.num[0] / rest.den[0] if degree(rest.num) == degree(rest.den) else 0.0
        parts.append(builder.damper(minimum, f.role))
        rest_num = np.polysub(rest.num, minimum * rest.den)
        if omega0 == 0:
            rest_num[-1] = 0.0
        elif not np.isfinite(omega0):
            rest_num[0] = 0.0
        rest = Immittance.make(rest_num, rest.den, f.role, w=f.w)
    return rest, omega0, ref

def realise(f: Immittance, builder: Builder, depth: int, rpfg: bool = False) -> Node:
    """A tree whose immittance (in ``f.role``) is F (with ``rpfg``: may contain Bridges)."""
    if depth > _MAX_DEPTH:
        raise NotPositiveRealError("Bott–Duffin recursion does not terminate: the function is "
                                   "numerically not positive-real or too ill-conditioned")
    if f.is_zero:
        raise NotPositiveRealError("a zero immittance cannot be realised as a sub-network "
                                   "(degenerate function)")
    parts, rest = remove_axis_poles(f, builder)
    if rest.is_zero:
        return combine(f.role, parts)
    if rest.is_constant:
        return combine(f.role, parts + [builder.damper(rest.num[0] / rest.den[0], f.role)])
    if rest.has_axis_zero():
        return combine(f.role, parts + [realise(rest.inverse(), builder, depth + 1, rpfg)])
    rest, omega0, ref = remove_minimum_real_part(f, rest, builder, parts)
    if rest.is_zero:
        return combine(f.role, parts)
    if not np.isfinite(omega0) or omega0 == 0:
        if not rest.has_axis_zero():
            raise NotPositiveRealError("the minimum real part is attained at ω = 0 or ∞ but the "
                                       "remainder has no zero there (numerically ill-conditioned)")
        return combine(f.role, parts + [realise(rest.inverse(), builder, depth + 1, rpfg)])
    # Re F₁(jω) ≥ 0 vanishes only at ω₀, so an axis zero can only be there: decide by the
    # value at jω₀, not by root positions (a small reactance X puts zeros *near* the axis,
    # which the Bott–Duffin step, not an axis-zero removal, must handle).
    value = rest(1j * omega0)
    if abs(value) <= ZERO_RTOL * max(ref, rest.scale):
        return combine(f.role, parts + [realise(rest.inverse(), builder, depth + 1, rpfg)])
    reactance = float(value.imag)
    if reactance > 0:
        parts.append(_step(rest, omega0, reactance, builder, depth, rpfg))
    else:
        inv = rest.inverse()
        parts.append(_step(inv, omega0, float(inv(1j * omega0).imag), builder, depth, rpfg))
    return combine(f.role, parts)


def richards_k(f: Immittance, omega0: float, reactance: float) -> float:
    """The k > 0 with F(k) = k·X/ω₀ (it exists: F(0) > 0 = 0·X/ω₀ and F(∞) finite)."""
    slope = reactance / omega0
    poly = np.polysub(f.num, slope * np.polymul([1.0, 0.0], f.den))
    roots = np.roots(poly)
    positive = [r.real for r in roots if abs(r.imag) <= 1e-9 * abs(r) and r.real > 0]
    if not positive:
        raise NotPositiveRealError("no k > 0 with F(k) = k X/ω₀: the function is not "
                                   "positive-real (Richards' condition fails)")
    # Polish by Newton's method on the rational equation, from the best root.
    k = min(positive, key=lambda x: abs(np.polyval(poly, x)))
    dpoly = np.polyder(poly)
    for _ in range(3):
        d = np.polyval(dpoly, k)
        if d == 0:
            break
        k -= np.polyval(poly, k) / d
    return float(k)


def richards_function(f: Immittance, k: float) -> Immittance:
    """R(s) = (k F(s) − s F(k)) / (k F(k) − s F(s)) with the factor (s − k) divided out."""
    fk = float(f(k))
    s_den = np.polymul([1.0, 0.0], f.den)
    s_num = np.polymul([1.0, 0.0], f.num)
    top = np.polysub(k * np.asarray(f.num), fk * s_den)
    bottom = np.polysub(k * fk * np.asarray(f.den), s_num)
    top, _ = np.polydiv(top, [1.0, -k])
    bottom, _ = np.polydiv(bottom, [1.0, -k])
    return Immittance.make(top, bottom, f.role, w=f.w)


def _step(f: Immittance, omega0: float, reactance: float, builder: Builder, depth: int,
          rpfg: bool = False) -> Node:
    k = richards_k(f, omega0, reactance)
    fk = float(f(k))
    r = richards_function(f, k)
    first = Immittance(r.num * fk, r.den, f.role, f.w)           # F(k)·R
    second = Immittance.make(r.den * fk, r.num, f.role, w=f.w)     # F(k)/R
    if rpfg:
        bridge = _rpfg_step(f, omega0, k, fk, first, second, builder, depth)
        if bridge is not None:
            return bridge
    node_first = realise(first, builder, depth + 1, rpfg)
    node_second = realise(second, builder, depth + 1, rpfg)
    if f.role == "Z":
        return Series((Parallel((node_first, builder.element(Kind.INERTER, 1 / (k * fk)))),
                       Parallel((builder.element(Kind.SPRING, k / fk), node_second))))
    return Parallel((Series((node_first, builder.element(Kind.SPRING, k * fk))),
                     Series((builder.element(Kind.INERTER, fk / k), node_second))))


def _resonant_part(f: Immittance, omega0: float) -> tuple[float, Immittance] | None:
    """(2a, rest) of F = 2a s/(s² + ω²) + rest for F's own axis pole ω nearest ω₀, or None."""
    poles = f.axis_pole_frequencies()
    if not poles:
        return None
    omega = min(poles, key=lambda w: abs(w - omega0))
    if abs(omega - omega0) > 1e-6 * omega0:
        return None
    try:
        return remove_resonant_pair(f, omega)
    except NotPositiveRealError:
        return None


def bridge_admittance(ya, yb, yc, yd, ye):
    """Admittance between T1 and T2 of a Wheatstone bridge (arms as in :class:`Bridge`)."""
    a11, a22 = ya + yb + ye, yc + yd + ye
    det = a11 * a22 - ye * ye
    vx = (ya * a22 + ye * yc) / det       # node potentials for T1 at 1, T2 at 0
    vy = (a11 * yc + ye * ya) / det
    return ya * (1 - vx) + yc * (1 - vy)


def rpfg_values(k: float, fk: float, omega0: float, k_a: float, k_d: float) -> dict[str, float]:
    """Reactive values of one RPFG bridge step (admittance language, see the module doc).

    From the Bott–Duffin step's spring K = k F(k), inerter B = F(k)/k, the spring k_A of
    the tank of F(k)R and the spring k_D of the series branch of F(k)/R (both tuned to ω₀):
    K' = K k_A/(K + k_A), E = K'/ω₀², σ = 1 + K'/(B ω₀²), k' = σ k_D, b' = k'/ω₀².
    """
    spring, inerter = k * fk, fk / k
    k_p = spring * k_a / (spring + k_a)
    sigma = 1.0 + k_p / (inerter * omega0**2)
    return {"K'": k_p, "B": inerter, "E": k_p / omega0**2, "k'": sigma * k_d,
            "b'": sigma * k_d / omega0**2}


def _rpfg_step(f: Immittance, omega0: float, k: float, fk: float, first: Immittance,
               second: Immittance, builder: Builder, depth: int) -> Node | None:
    """The RPFG bridge for one Bott–Duffin step, or None where it does not apply.

    F(k)R has a zero at ±jω₀ (its inverse a resonant term: the tank k_A ∥ b_A of the
    classic step) and F(k)/R a pole there (the series branch k_D, b_D).  The bridge keeps
    the remainders A' (of F(k)R) and D' (of F(k)/R), drops the tank, merges its spring
    with K and puts an inerter E across the bridge (values: :func:`rpfg_values`).  Role Z
    builds the dual bridge.  The bridge is checked against F before anything is built.
    """
    tank = _resonant_part(first.inverse(), omega0)
    branch = _resonant_part(second, omega0)
    if tank is None or branch is None or tank[1].is_zero or branch[1].is_zero:
        return None
    (two_a, a_rest_inv), (k_d, d_rest) = tank, branch
    a_rest = a_rest_inv.inverse()
    v = rpfg_values(k, fk, omega0, omega0**2 / two_a, k_d)
    s = 1j * omega0 * np.logspace(-1.5, 1.5, 8)
    if f.role == "Y":
        arms = (a_rest(s), v["K'"] / s, v["B"] * s,
                d_rest(s) + 1.0 / (s / v["k'"] + 1.0 / (v["b'"] * s)), v["E"] * s)
        got = bridge_admittance(*arms)
    else:  # dual bridge: each arm's admittance is the primal arm's impedance
        arms = (1.0 / a_rest(s), 1.0 / (v["B"] * s), s / v["K'"],
                1.0 / (d_rest(s) + 1.0 / (s / v["k'"] + 1.0 / (v["b'"] * s))), 1.0 / (v["E"] * s))
        got = 1.0 / bridge_admittance(*arms)
    want = f(s)
    with np.errstate(all="ignore"):
        if not np.all(np.abs(got - want) <= RPFG_CHECK_RTOL * np.abs(want)):
            return None
    node_a = realise(a_rest, builder, depth + 1, True)
    node_d = realise(d_rest, builder, depth + 1, True)
    if f.role == "Y":
        return Bridge.of(node_a, builder.element(Kind.SPRING, v["K'"]),
                         builder.element(Kind.INERTER, v["B"]),
                         Parallel((node_d, Series((builder.element(Kind.SPRING, v["k'"]),
                                                   builder.element(Kind.INERTER, v["b'"]))))),
                         builder.element(Kind.INERTER, v["E"]))
    return Bridge.of(node_a, builder.element(Kind.SPRING, 1.0 / v["B"]),
                     builder.element(Kind.INERTER, 1.0 / v["K'"]),
                     Series((node_d, Parallel((builder.element(Kind.INERTER, 1.0 / v["k'"]),
                                               builder.element(Kind.SPRING, 1.0 / v["b'"]))))),
                     builder.element(Kind.SPRING, 1.0 / v["E"]))


def _count_bridges(node) -> int:
    if isinstance(node, Element):
        return 0
    return int(isinstance(node, Bridge)) + sum(_count_bridges(c) for c in node.children)


def to_network(node, builder: Builder) -> tuple[Network, dict[str, float]]:
    """The built tree (possibly with Bridges) as a network with finalised element names."""
    if not _count_bridges(node):
        node, values = finalize(flatten(node), builder)
        return SeriesParallelNetwork(node), values
    counts: dict[Kind, int] = {}
    values: dict[str, float] = {}
    edges: list = []
    fresh = iter(range(2, 10**6))

    def place(n, u: int, v: int) -> None:
        if isinstance(n, Element):
            counts[n.kind] = counts.get(n.kind, 0) + 1
            name = f"{n.kind.value}{counts[n.kind]}"
            values[name] = builder.values[n.name]
            edges.append([u, v, name])
        elif isinstance(n, Bridge):
            x, y = next(fresh), next(fresh)
            for arm, (p, q) in zip(n.children, ((u, x), (x, v), (u, y), (y, v), (x, y))):
                place(arm, p, q)
        elif isinstance(n, Parallel):
            for c in n.children:
                place(c, u, v)
        else:
            nodes = [u] + [next(fresh) for _ in n.children[:-1]] + [v]
            for c, p, q in zip(n.children, nodes[:-1], nodes[1:]):
                place(c, p, q)

    place(node, 0, 1)
    return parse({"terminals": [0, 1], "edges": edges}), values


def degree_of(num, den) -> int:
    """McMillan degree of num/den (after cancellation)."""
    f = Immittance.make(num, den, "Y")
    return max(degree(f.num), degree(f.den))
