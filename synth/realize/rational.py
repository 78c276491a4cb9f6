"""Rational immittance functions for the realisation algorithms.

A :class:`Immittance` is a real rational function ``num/den`` (coefficients highest power
first) together with its *role*: ``"Y"`` when the sub-network to be built must have this
function as its admittance (parts combine in parallel), ``"Z"`` when it is the
sub-network's impedance 1/Y (parts combine in series).  Every extraction step of Foster,
Cauer, Brune and Bott–Duffin removes a term from such a function and returns the element
that realises the term, so the algorithms themselves never deal with element kinds.

Element of each removed term (mechanical units: k N·m/rad, c N·m·s/rad, b kg·m²):

==================  ===========================  ===========================
term of F           role Y (F = admittance)      role Z (F = impedance)
==================  ===========================  ===========================
a·s  (pole at ∞)    inerter b = a                spring k = 1/a
a/s  (pole at 0)    spring k = a                 inerter b = 1/a
a    (constant)     damper c = a                 damper c = 1/a
2a·s/(s²+ω²)        series(k = 2a, b = 2a/ω²)    parallel(b = 1/(2a), k = ω²/(2a))
==================  ===========================  ===========================

Tolerances: ``AXIS_RTOL`` (1e-7) decides that a root p lies on the imaginary axis when
|Re p| <= AXIS_RTOL·|p| (numpy's roots of a well-scaled low-degree polynomial are good to
about 1e-12 relative; a double root splits by √eps ≈ 1.5e-8, so 1e-7 groups a root that
algebra put exactly on the axis without capturing genuinely damped ones of ζ > 1e-7).
Coefficients below ``COEFF_RTOL`` (1e-12) of the largest one, after the frequency scaling
that balances the polynomial, are rounding residue of exact cancellations and are zeroed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from synth.errors import NotPositiveRealError, ParameterError
from synth.networks.elements import Kind
from synth.networks.tree import Element, Node, Parallel, Series, flatten, leaves
from synth.poly import cancel_common_roots, degree, trim_leading

AXIS_RTOL = 1e-7
COEFF_RTOL = 1e-12
ROOT_RTOL = 1e-7
RESIDUE_RTOL = 1e-3


def _trim(p: np.ndarray) -> np.ndarray:
    return trim_leading(np.atleast_1d(np.asarray(p, dtype=float)))


def _clean(p: np.ndarray, scale_w: float) -> np.ndarray:
    """Zero coefficients that are rounding residue relative to the balanced polynomial."""
    p = _trim(p)
    n = p.size - 1
    weights = np.abs(p) * scale_w ** np.arange(n, -1, -1, dtype=float)
    if weights.max() == 0:
        return np.zeros(1)
    p = np.where(weights <= COEFF_RTOL * weights.max(), 0.0, p)
    return _trim(p)


def frequency_scale(num: np.ndarray, den: np.ndarray) -> float:
    """A characteristic frequency (rad/s): geometric mean of the finite nonzero roots' sizes."""
    roots = np.concatenate([np.roots(_trim(num)) if degree(num) > 0 else [],
                            np.roots(_trim(den)) if degree(den) > 0 else []])
    mags = np.abs(roots[np.abs(roots) > 0])
    return float(np.exp(np.mean(np.log(mags)))) if mags.size else 1.0


@dataclass(frozen=True)
class Immittance:
    """F(s) = num/den to be realised as an admittance (role "Y") or impedance ("Z")."""

    num: np.ndarray
    den: np.ndarray
    role: str
    w: float = 1.0  # characteristic frequency (rad/s) of the top-level target

    @classmethod
    def make(cls, num, den, role: str, reduce: bool = True, w: float | None = None
             ) -> "Immittance":
        """Trimmed, cleaned, reduced and den-monic.  ``w`` is the frequency scale that
        balances the coefficients; it is computed for a top-level target and passed down
        unchanged, because a remainder's own roots can be spurious (a rounding residue in
        a leading coefficient puts a root near 1e17) and would mis-scale the cleaning."""
        num, den = _trim(num), _trim(den)
        if not np.any(den):
            raise ParameterError("denominator is identically zero")
        if w is None:
            w = frequency_scale(num, den) if np.any(num) else 1.0
        num, den = _clean(num, w), _clean(den, w)
        if reduce and np.any(num):
            num, den = cancel_common_roots(num, den, rtol=ROOT_RTOL)
        lead = den[0]
        return cls(num / lead, den / lead, role, w)

    # -- basic facts -----------------------------------------------------------------
    @property
    def is_zero(self) -> bool:
        return not np.any(self.num)

    @property
    def is_constant(self) -> bool:
        return degree(self.num) == 0 and degree(self.den) == 0

    def __call__(self, s):
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    def inverse(self) -> "Immittance":
        if self.is_zero:
            raise ParameterError("cannot invert the zero function")
        return Immittance.make(self.den, self.num, "Z" if self.role == "Y" else "Y",
                               reduce=False, w=self.w)

    def scaled(self, factor: float) -> "Immittance":
        return Immittance(self.num * factor, self.den, self.role, self.w)

    @property
    def scale(self) -> float:
        """|F| at the characteristic frequency: the size against which terms are judged."""
        return float(abs(self(1j * self.w)))

    # -- poles on the imaginary axis ---------------------------------------------------
    def has_pole_at_infinity(self) -> bool:
        return degree(self.num) > degree(self.den)

    def has_pole_at_zero(self) -> bool:
        return self.den[-1] == 0 and np.any(self.den)

    def axis_pole_frequencies(self) -> list[float]:
        """ω > 0 of the finite nonzero poles ±jω (one per conjugate pair)."""
        return _axis_root_frequencies(self.den)

    def has_axis_zero(self) -> bool:
        if self.is_zero:
            return False
        return (degree(self.num) < degree(self.den) or self.num[-1] == 0
                or bool(_axis_root_frequencies(self.num)))

    def has_axis_pole(self) -> bool:
        return (self.has_pole_at_infinity() or self.has_pole_at_zero()
                or bool(self.axis_pole_frequencies()))


def _axis_root_frequencies(p: np.ndarray) -> list[float]:
    p = _trim(p)
    if degree(p) < 2:
        return []
    out = []
    for r in np.roots(p):
        if r.imag > 0 and abs(r.real) <= AXIS_RTOL * abs(r):
            if not any(abs(r.imag - w) <= 1e-6 * w for w in out):
                out.append(float(r.imag))
    return sorted(out)


# -- element construction ----------------------------------------------------------------
class Builder:
    """Creates elements with provisional unique names and records their values."""

    def __init__(self) -> None:
        self.values: dict[str, float] = {}
        self._count = 0

    def element(self, kind: Kind, value: float) -> Element:
        if not (math.isfinite(value) and value > 0):
            raise NotPositiveRealError(f"a {kind.word} value came out as {value!r}: the function "
                                       "is not realisable by this method (not positive-real, or "
                                       "outside the method's class)")
        self._count += 1
        name = f"{kind.value}_{self._count}"
        self.values[name] = float(value)
        return Element(kind, name)

    def damper(self, constant: float, role: str) -> Element:
        return self.element(Kind.DAMPER, constant if role == "Y" else 1.0 / constant)

    def pole_at_infinity(self, a: float, role: str) -> Element:
        return (self.element(Kind.INERTER, a) if role == "Y"
                else self.element(Kind.SPRING, 1.0 / a))

    def pole_at_zero(self, a: float, role: str) -> Element:
        return (self.element(Kind.SPRING, a) if role == "Y"
                else self.element(Kind.INERTER, 1.0 / a))

    def resonant_pair(self, two_a: float, omega: float, role: str) -> Node:
        if role == "Y":
            return Series((self.element(Kind.SPRING, two_a),
                           self.element(Kind.INERTER, two_a / omega**2)))
        return Parallel((self.element(Kind.INERTER, 1.0 / two_a),
                         self.element(Kind.SPRING, omega**2 / two_a)))


def combine(role: str, parts: list[Node]) -> Node:
    """Parts whose immittances add: in parallel for role Y, in series for role Z."""
    if not parts:
        raise ParameterError("nothing to combine")
    if len(parts) == 1:
        return parts[0]
    return flatten(Parallel(tuple(parts)) if role == "Y" else Series(tuple(parts)))


# -- extraction steps ----------------------------------------------------------------------
def remove_pole_at_infinity(f: Immittance) -> tuple[float, Immittance]:
    """F = a s + F1: returns (a, F1)."""
    num, den = f.num, f.den
    if degree(num) != degree(den) + 1:
        raise NotPositiveRealError(f"the degree of the numerator ({degree(num)}) exceeds the "
                                   f"denominator's ({degree(den)}) by more than one: a pole of "
                                   "order > 1 at s = ∞ (not positive-real)")
    a = num[0] / den[0]
    rest = np.polysub(num, a * np.polymul([1.0, 0.0], den))[1:]  # leading term is exactly 0
    return a, Immittance.make(rest, den, f.role, w=f.w)


def remove_pole_at_zero(f: Immittance) -> tuple[float, Immittance]:
    """F = a/s + F1: returns (a, F1)."""
    num, den = f.num, f.den
    d1 = den[:-1]
    if d1[-1] == 0:
        raise NotPositiveRealError("a pole of order > 1 at s = 0 (not positive-real)")
    a = num[-1] / d1[-1]
    rest = np.polysub(num, a * d1)
    rest = rest[:-1] if rest.size > 1 else np.zeros(1)  # constant term is exactly 0
    return a, Immittance.make(rest, d1, f.role, w=f.w)


def remove_resonant_pair(f: Immittance, omega: float) -> tuple[float, Immittance]:
    """F = 2a s/(s² + ω²) + F1: returns (2a, F1); 2a must be real positive for PR."""
    quad = np.array([1.0, 0.0, omega**2])
    d2, _ = np.polydiv(f.den, quad)
    sj = 1j * omega
    two_a_complex = np.polyval(f.num, sj) / (sj * np.polyval(d2, sj))
    # The pole is known only as accurately as the root finder and min-real-part search put
    # it (about √eps relative near a flat minimum), which leaves a small imaginary part in
    # the residue; RESIDUE_RTOL accepts that, and the final verification (with polishing)
    # guards the result.
    if abs(two_a_complex.imag) > RESIDUE_RTOL * abs(two_a_complex) or two_a_complex.real <= 0:
        raise NotPositiveRealError(f"the residue at the imaginary-axis pole s = ±j{omega:.6g} "
                                   f"is {two_a_complex / 2:.6g}, not real positive (not "
                                   "positive-real)")
    two_a = float(two_a_complex.real)
    rest, _ = np.polydiv(np.polysub(f.num, two_a * np.polymul([1.0, 0.0], d2)), quad)
    return two_a, Immittance.make(rest, d2, f.role, w=f.w)


def remove_axis_poles(f: Immittance, builder: Builder) -> tuple[list[Node], Immittance]:
    """Foster preamble: every pole of F on the imaginary axis, as elements; returns the rest."""
    parts: list[Node] = []
    if f.has_pole_at_infinity():
        a, f = remove_pole_at_infinity(f)
        parts.append(builder.pole_at_infinity(a, f.role))
    if not f.is_zero and f.has_pole_at_zero():
        a, f = remove_pole_at_zero(f)
        parts.append(builder.pole_at_zero(a, f.role))
    if not f.is_zero:
        for omega in f.axis_pole_frequencies():
            two_a, f = remove_resonant_pair(f, omega)
            parts.append(builder.resonant_pair(two_a, omega, f.role))
            if f.is_zero:
                break
    return parts, f


def finalize(node: Node, builder: Builder) -> tuple[Node, dict[str, float]]:
    """Rename provisional elements k_1, c_2, … to k1, k2, c (numbered per kind in order)."""
    leaf_list = list(leaves(node))
    totals: dict[Kind, int] = {}
    for leaf in leaf_list:
        totals[leaf.kind] = totals.get(leaf.kind, 0) + 1
    seen: dict[Kind, int] = {}
    mapping: dict[str, str] = {}
    for leaf in leaf_list:
        seen[leaf.kind] = seen.get(leaf.kind, 0) + 1
        mapping[leaf.name] = leaf.kind.value + (str(seen[leaf.kind]) if totals[leaf.kind] > 1 else "")

    def rename(n: Node) -> Node:
        if isinstance(n, Element):
            return Element(n.kind, mapping[n.name])
        return type(n)(tuple(rename(c) for c in n.children))

    return rename(node), {mapping[k]: builder.values[k] for k in mapping}
