"""Foster (partial fractions) and Cauer (continued fractions) realisations.

They cover the functions whose poles and zeros all lie on the imaginary axis (lossless,
spring–inerter networks) or on the negative real axis (spring–damper and
inerter–damper networks, the mechanical analogues of RL and RC circuits).

* Foster I: partial fractions of the admittance Y — elements or element pairs in parallel.
* Foster II: partial fractions of the impedance 1/Y — in series.
* Cauer I: continued fraction about s = ∞ — a ladder, removing at each step the pole at
  infinity (or, for dissipative functions, the constant value at infinity when it is the
  minimum of the real part) and inverting.
* Cauer II: the same about s = 0.

Example (the lossless Y = s + (3/2)/s + (1/2)s/(s² + 2), through the public API)::

    >>> from synth.realize import realize
    >>> r = realize([1, 0, 4, 0, 3], [1, 0, 2, 0], method="foster1")
    >>> str(r.network), sorted(round(v, 12) for v in r.values.values())
    ('p(b1,k1,s(k2,b2))', [0.25, 0.5, 1.0, 1.5])
"""

from __future__ import annotations

import numpy as np

from synth.errors import NotPositiveRealError, ParameterError
from synth.networks.elements import Kind
from synth.networks.tree import Node, Parallel, Series
from synth.realize.rational import (AXIS_RTOL, Builder, Immittance, combine, degree,
                                    remove_axis_poles, remove_pole_at_infinity,
                                    remove_pole_at_zero)

CLASS_HELP = ("Foster and Cauer realise only lossless (spring–inerter), spring–damper and "
              "inerter–damper functions, whose poles and zeros lie on the imaginary or the "
              "negative real axis; use method 'bott-duffin', 'catalogue' or 'auto'")


def check_class(f: Immittance) -> None:
    """Raise unless every finite pole and zero is on the imaginary or negative real axis."""
    for label, poly in (("pole", f.den), ("zero", f.num)):
        if degree(poly) < 1:
            continue
        for r in np.roots(poly):
            on_axis = abs(r.real) <= AXIS_RTOL * abs(r)
            on_negative_real = abs(r.imag) <= AXIS_RTOL * abs(r) and r.real < 0
            if not (on_axis or on_negative_real):
                raise NotPositiveRealError(f"{label} at s = {r:.6g} is off the imaginary and "
                                           f"negative real axes: {CLASS_HELP}")


def foster(num, den, form: int = 1) -> tuple[Node, dict[str, float], Builder]:
    """Foster realisation; ``form=1`` expands Y, ``form=2`` expands Z = 1/Y."""
    if form not in (1, 2):
        raise ParameterError(f"Foster form must be 1 or 2, got {form!r}")
    f = Immittance.make(num, den, "Y")
    check_class(f)
    if form == 2:
        f = f.inverse()
    builder = Builder()
    parts, rest = remove_axis_poles(f, builder)
    if not rest.is_zero:
        parts += _real_pole_terms(rest, builder)
    return combine(f.role, parts), builder.values, builder


def _real_pole_terms(f: Immittance, builder: Builder) -> list[Node]:
    """F (no poles at 0 or ∞, poles real negative and simple) as damper-containing terms.

    F = F(∞) + Σ r/(s + σ).  A positive residue is the term r/(s + σ) (shape A: role Y
    series spring–damper, role Z parallel inerter–damper); a negative one is rewritten
    r/σ − (r/σ)·s/(s + σ) (shape B: role Y series inerter–damper, role Z parallel
    spring–damper) and its constant r/σ joins F(∞).
    """
    num, den = f.num, f.den
    if degree(den) == 0:
        return [builder.damper(num[0] / den[0], f.role)]
    constant = num[0] / den[0] if degree(num) == degree(den) else 0.0
    proper = np.polysub(num, constant * den)
    poles = np.roots(den)
    if np.any(np.abs(poles.imag) > AXIS_RTOL * np.abs(poles)):
        raise NotPositiveRealError(f"complex poles {poles[np.abs(poles.imag) > 0]}: {CLASS_HELP}")
    poles = np.sort(poles.real)
    if np.any(np.diff(poles) <= 1e-9 * np.abs(poles[1:])):
        raise NotPositiveRealError(f"repeated real pole among {poles}: a PR function with poles "
                                   "on the negative real axis and only two element kinds has "
                                   "simple poles (not realisable by Foster/Cauer)")
    if np.any(poles >= 0):
        raise NotPositiveRealError(f"pole at s = {poles.max():.6g} in the closed right half-plane")
    dprime = np.polyder(den)
    parts: list[Node] = []
    for p in poles:
        r = float(np.polyval(proper, p) / np.polyval(dprime, p))
        sigma = -p
        if r > 0:
            parts.append(_shape_a(r, sigma, f.role, builder))
        elif r < 0:
            constant += r / sigma
            parts.append(_shape_b(-r / sigma, sigma, f.role, builder))
    scale = abs(num[-1] / den[-1]) + abs(num[0] / den[0]) if degree(num) == degree(den) else 1.0
    if constant < -1e-9 * scale:
        raise NotPositiveRealError(f"the constant part of the Foster expansion is {constant:.6g} "
                                   f"< 0: {CLASS_HELP}")
    if constant > 1e-12 * scale:
        parts.append(builder.damper(constant, f.role))
    return parts


def _shape_a(a: float, sigma: float, role: str, builder: Builder) -> Node:
    """a/(s + σ): role Y series(k = a, c = a/σ); role Z parallel(b = 1/a, c = σ/a)."""
    if role == "Y":
        return Series((builder.element(Kind.SPRING, a), builder.element(Kind.DAMPER, a / sigma)))
    return Parallel((builder.element(Kind.INERTER, 1 / a), builder.element(Kind.DAMPER, sigma / a)))


def _shape_b(a: float, sigma: float, role: str, builder: Builder) -> Node:
    """a·s/(s + σ): role Y series(b = a/σ, c = a); role Z parallel(c = 1/a, k = σ/a)."""
    if role == "Y":
        return Series((builder.element(Kind.INERTER, a / sigma), builder.element(Kind.DAMPER, a)))
    return Parallel((builder.element(Kind.DAMPER, 1 / a), builder.element(Kind.SPRING, sigma / a)))


def cauer(num, den, form: int = 1) -> tuple[Node, dict[str, float], Builder]:
    """Cauer ladder; ``form=1`` expands about s = ∞, ``form=2`` about s = 0."""
    if form not in (1, 2):
        raise ParameterError(f"Cauer form must be 1 or 2, got {form!r}")
    f = Immittance.make(num, den, "Y")
    check_class(f)
    builder = Builder()
    levels: list[tuple[str, list[Node]]] = []
    idle_inversions = 0
    while True:
        removed = _cauer_step(f, form, builder)
        if removed is None:
            idle_inversions += 1
            if idle_inversions > 1:
                raise NotPositiveRealError(f"the Cauer {form} expansion stalls: nothing removable "
                                           f"at s = {'∞' if form == 1 else '0'}; {CLASS_HELP}")
        else:
            idle_inversions = 0
            element, f = removed
            if levels and levels[-1][0] == f.role:
                levels[-1][1].append(element)
            else:
                levels.append((f.role, [element]))
            if f.is_zero:
                break
            continue
        f = f.inverse()
    node: Node | None = None
    for role, elements in reversed(levels):
        node = combine(role, elements + ([node] if node is not None else []))
    assert node is not None
    return node, builder.values, builder


def _cauer_step(f: Immittance, form: int, builder: Builder):
    """Remove the pole (or the minimum constant) of F at s = ∞ (form 1) or s = 0 (form 2)."""
    if form == 1 and f.has_pole_at_infinity():
        a, rest = remove_pole_at_infinity(f)
        return builder.pole_at_infinity(a, f.role), rest
    if form == 2 and f.has_pole_at_zero():
        a, rest = remove_pole_at_zero(f)
        return builder.pole_at_zero(a, f.role), rest
    at_inf = f.num[0] / f.den[0] if degree(f.num) == degree(f.den) else 0.0
    at_zero = np.inf if f.has_pole_at_zero() else f.num[-1] / f.den[-1]
    here, there = (at_inf, at_zero) if form == 1 else (at_zero, at_inf)
    # The constant is removable when it is the smaller end value: for two-kind dissipative
    # functions Re F(jω) is monotonic between F(0) and F(∞), so that end is its minimum.
    if here > 0 and here <= there * (1 + 1e-12):
        rest_num = np.polysub(f.num, here * f.den)
        rest_num[0 if form == 1 else -1] = 0.0  # the removed constant cancels exactly
        rest = Immittance.make(rest_num, f.den, f.role, w=f.w)
        return builder.damper(here, f.role), rest
    return None
