"""Positive-real (PR) tests for real rational functions.

* :func:`is_positive_real` -- the general test for any degree, exact in structure, with a
  scale-free margin; returns a :class:`PRResult`.
* :func:`biquadratic_pr` -- the biquadratic PR test (``docs/problem.md``, "Elements").
* :func:`min_real_part` -- ``min over ω >= 0 of Re Y(jω)`` and the ω attaining it.
* :func:`parse_coefficients` -- the coefficient parser of :mod:`synth.poly`.

Coefficients are always given **highest power first** (``[1, 2]`` is ``s + 2``).

How it works: ``docs/design_notes.md``, "The positive-real test".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from synth.errors import ParameterError
from synth.poly import (
    add, derivative, multiply, parse_coefficients, trailing_zeros, trim_leading,
)

__all__ = [
    "DEFAULT_RTOL",
    "DEFAULT_ROOT_TOL",
    "DEFAULT_AXIS_TOL",
    "PRResult",
    "is_positive_real",
    "biquadratic_pr",
    "min_real_part",
    "parse_coefficients",
]

#: Relative tolerance of the PR decision (see the module docstring, "Tolerances").
DEFAULT_RTOL = 1e-9
#: Relative distance below which roots are merged (multiplicity) or cancelled.
DEFAULT_ROOT_TOL = 1e-6
#: Damping ratio |Re p|/|p| below which a root counts as lying on the imaginary axis.
DEFAULT_AXIS_TOL = 1e-12

Coefficients = Sequence[float] | np.ndarray


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class PRResult:
    """Verdict of a positive-real test.

    Attributes
    ----------
    positive_real : bool
        The verdict (also the object's truth value).
    reason : str
        One sentence naming the binding condition.
    margin : float
        Signed, scale-free slack in [-1, 1] (dimensionless): > 0 strictly PR, ~0 on the
        boundary, < 0 violated; PR iff ``margin >= -details["tolerance"]`` (normally rtol).
    failed : tuple[str, ...], optional
        Names of the violated conditions.
    binding : str, optional
        Name of the condition attaining the margin.
    omega_min : float or None, optional
        Frequency (rad/s) where ``Re Y/|Y|`` is smallest (``inf`` for the limit ω → ∞,
        None if not computed).
    details : dict, optional
        Diagnostic data (poles, zeros, residues, roots of E, slacks of all conditions, the
        tolerance).
    """

    positive_real: bool
    reason: str
    margin: float
    failed: tuple[str, ...] = ()
    binding: str = ""
    omega_min: float | None = None
    details: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.positive_real

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of the command line: ``positive_real``, ``reason``, ``margin``."""
        return {
            "positive_real": bool(self.positive_real),
            "reason": self.reason,
            "margin": float(self.margin),
        }


@dataclass(frozen=True)
class _Check:
    """One condition: its name, slack in [-1, 1] and a human-readable description."""

    name: str
    slack: float
    message: str


@dataclass(frozen=True)
class _Reduced:
    """Y(s) = gain · num(s/omega0) / den(s/omega0), coprime, both polys max-|coef| 1.

    ``zeros`` and ``poles`` are root clusters (σ-plane centre, multiplicity) of ``num`` and
    ``den`` (σ = s/omega0), including those at the origin; ``cancelled`` holds the
    cancelled (zero, pole, multiplicity) triples in the σ-plane.
    """

    num: np.ndarray
    den: np.ndarray
    gain: float
    omega0: float
    zeros: list[tuple[complex, int]]
    poles: list[tuple[complex, int]]
    cancelled: list[tuple[complex, complex, int]]


# ----------------------------------------------------------------------- input parsing


def _as_coefficients(coefficients: Coefficients, name: str) -> np.ndarray:
    """Validate a coefficient vector: 1-D, nonempty, real, finite; returns float array."""
    arr = np.asarray(coefficients)
    if arr.dtype.kind == "c":
        if np.any(arr.imag != 0):
            raise ParameterError(f"{name}: coefficients must be real, got {arr!r}")
        arr = arr.real
    if arr.dtype.kind not in "biuf":
        try:
            arr = arr.astype(float)
        except (TypeError, ValueError):
            raise ParameterError(f"{name}: coefficients must be real numbers, got {arr!r}") from None
    arr = np.atleast_1d(arr.astype(float))
    if arr.ndim != 1:
        raise ParameterError(f"{name}: coefficients must be a 1-D sequence, got shape {arr.shape}")
    if arr.size == 0:
        raise ParameterError(f"{name}: empty coefficient vector")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name}: coefficients must be finite, got {arr.tolist()}")
    return arr


# --------------------------------------------------------------------- preprocessing


def _balance_frequency(n1: np.ndarray, d1: np.ndarray) -> float:
    """ω0 = geometric mean of |roots| of n1·d1 (Vieta: |c_0/c_lead|^(1/deg))."""
    degree = (n1.size - 1) + (d1.size - 1)
    if degree == 0:
        return 1.0
    log_sum = 0.0
    for c in (n1, d1):
        if c.size > 1:
            log_sum += math.log(abs(c[-1])) - math.log(abs(c[0]))
    return math.exp(log_sum / degree)


def _scale_frequency(c: np.ndarray, omega0: float) -> np.ndarray:
    """Coefficients of c(omega0·σ) in σ (highest power first)."""
    powers = np.arange(c.size - 1, -1, -1, dtype=float)
    return c * np.exp(powers * math.log(omega0))


def _cluster_roots(roots: np.ndarray, tol: float) -> list[tuple[complex, int]]:
    """Group roots closer than ``tol·max(|a|,|b|)`` (single linkage) into (centre, mult)."""
    roots = [complex(r) for r in roots]
    parent = list(range(len(roots)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(roots)):
        for j in range(i + 1, len(roots)):
            if abs(roots[i] - roots[j]) <= tol * max(abs(roots[i]), abs(roots[j])):
                parent[find(i)] = find(j)
    groups: dict[int, list[complex]] = {}
    for i, r in enumerate(roots):
        groups.setdefault(find(i), []).append(r)
    clusters = []
    for members in groups.values():
        centre = sum(members) / len(members)
        if abs(centre.imag) <= tol * abs(centre):
            centre = complex(centre.real, 0.0)
        clusters.append((centre, len(members)))
    return clusters


def _cancel_common(
    zeros: list[tuple[complex, int]], poles: list[tuple[complex, int]], tol: float
) -> tuple[list[tuple[complex, int]], list[tuple[complex, int]], list[tuple[complex, complex, int]]]:
    """Cancel zero/pole clusters closer than ``tol·max(|z|,|p|)``, closest pairs first.

    Returns the remaining zeros and poles and the cancelled (zero, pole, multiplicity).
    """
    zm = [m for _, m in zeros]
    pm = [m for _, m in poles]
    pairs = sorted(
        (abs(z - p), i, j)
        for i, (z, _) in enumerate(zeros)
        for j, (p, _) in enumerate(poles)
        if abs(z - p) <= tol * max(abs(z), abs(p))
    )
    cancelled: list[tuple[complex, complex, int]] = []
    for _, i, j in pairs:
        m = min(zm[i], pm[j])
        if m:
            zm[i] -= m
            pm[j] -= m
            cancelled.append((zeros[i][0], poles[j][0], m))
    new_zeros = [(z, m) for (z, _), m in zip(zeros, zm) if m]
    new_poles = [(p, m) for (p, _), m in zip(poles, pm) if m]
    return new_zeros, new_poles, cancelled


def _poly_from_clusters(lead: float, clusters: list[tuple[complex, int]]) -> np.ndarray:
    """lead · Π (σ - c)^m as real coefficients (highest power first)."""
    roots = [c for c, m in clusters for _ in range(m)]
    return lead * np.real(np.poly(roots)) if roots else np.array([lead])


def _reduce(num: Coefficients, den: Coefficients, root_tol: float) -> _Reduced | None:
    """Validate, strip, balance and cancel; ``None`` for the zero function Y ≡ 0."""
    n = trim_leading(_as_coefficients(num, "numerator"))
    d = trim_leading(_as_coefficients(den, "denominator"))
    if not np.any(d):
        raise ParameterError("denominator is the zero polynomial")
    if not np.any(n):
        return None
    k = trailing_zeros(n) - trailing_zeros(d)  # Y = s^k · n1/d1
    n1 = n[: n.size - trailing_zeros(n)]
    d1 = d[: d.size - trailing_zeros(d)]
    omega0 = _balance_frequency(n1, d1)
    n1, d1 = _scale_frequency(n1, omega0), _scale_frequency(d1, omega0)
    cn, cd = float(np.max(np.abs(n1))), float(np.max(np.abs(d1)))
    n1, d1 = n1 / cn, d1 / cd
    gain = math.exp(math.log(cn) - math.log(cd) + k * math.log(omega0))
    zeros = _cluster_roots(np.roots(n1), root_tol)
    poles = _cluster_roots(np.roots(d1), root_tol)
    zeros, poles, cancelled = _cancel_common(zeros, poles, root_tol)
    if cancelled:
        n1, d1 = _poly_from_clusters(n1[0], zeros), _poly_from_clusters(d1[0], poles)
    if k > 0:
        zeros.append((0j, k))
    elif k < 0:
        poles.append((0j, -k))
    num_b = np.concatenate([n1, np.zeros(max(k, 0))])
    den_b = np.concatenate([d1, np.zeros(max(-k, 0))])
    return _Reduced(num_b, den_b, gain, omega0, zeros, poles, cancelled)


# ------------------------------------------------------------- polynomials in x = ω²


def _trim(p: np.ndarray) -> np.ndarray:
    """Drop exactly-zero leading coefficients (the zero polynomial stays ``[0.]``)."""
    return trim_leading(np.asarray(p, dtype=float))


_X = np.array([1.0, 0.0])  # the polynomial x


def _even_odd(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Pe(-x), Po(-x)) with c(s) = Pe(s²) + s Po(s²); all highest power first."""
    low = c[::-1]
    even, odd = low[0::2].copy(), low[1::2].copy()
    even[1::2] *= -1.0
    odd[1::2] *= -1.0
    return _trim(even[::-1]), _trim(odd[::-1]) if odd.size else np.zeros(1)


def _even_part_polys(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(E, F) with N(jω) D(-jω) = E(ω²) + j ω F(ω²), polynomials in x = ω²."""
    ne, no = _even_odd(num)
    de, do = _even_odd(den)
    e = add(multiply(ne, de), multiply(_X, multiply(no, do)))
    f = add(multiply(no, de), -multiply(ne, do))
    return e, f


def _is_zero_poly(p: np.ndarray) -> bool:
    return not np.any(p)


def _positive_roots(p: np.ndarray) -> list[complex]:
    """Roots of p with positive real part and |Im| <= |x| (candidates for real roots)."""
    if p.size < 2:
        return []
    return [r for r in np.roots(p) if r.real > 0 and abs(r.imag) <= abs(r)]


def _real_positive_root_clusters(roots: list[complex], tol: float) -> list[tuple[float, int]]:
    """The real roots in (0, ∞) with multiplicity (clusters of width ``tol``)."""
    clusters = _cluster_roots(np.array(roots), tol)
    return sorted((c.real, m) for c, m in clusters if c.imag == 0.0 and c.real > 0)


# ------------------------------------------------------------- real-part condition


def _limit_cos(ratio: float, power: int) -> float:
    """cos arg of ratio·(jω)^power (ratio real, nonzero): exact limit of cos arg Y."""
    return math.copysign(1.0, ratio) * (1, 0, -1, 0)[power % 4]


class _PhaseEvaluator:
    """cos arg Y(jσ), exact also next to imaginary-axis poles and zeros.

    The axis roots jw are divided out of N and D (polynomial deflation); each removed
    factor (jσ - jw) = j(σ - w) contributes exactly ±90°, so
    Y(jσ) = Ỹ(jσ) · j^k · Π(σ - w_zeros)/Π(σ - w_poles) with Ỹ free of axis roots.
    """

    def __init__(self, red: _Reduced, axis_tol: float):
        self.zero_w = _axis_frequencies(red.zeros, axis_tol)
        self.pole_w = _axis_frequencies(red.poles, axis_tol)
        self.num = _deflate(red.num, self.zero_w)
        self.den = _deflate(red.den, self.pole_w)
        self.rotation = 1j ** ((len(self.zero_w) - len(self.pole_w)) % 4)

    def __call__(self, sigma: np.ndarray) -> np.ndarray:
        """Re Y/|Y| at s = jσ (vector); NaN at an axis root or where Y is not finite."""
        sigma = np.asarray(sigma, dtype=float)
        real = np.ones_like(sigma)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for w in self.zero_w:
                real = real * (sigma - w)
            for w in self.pole_w:
                real = real / (sigma - w)
            y = np.polyval(self.num, 1j * sigma) / np.polyval(self.den, 1j * sigma)
            y = y * self.rotation * np.sign(real)
            out = y.real / np.abs(y)
        bad = (real == 0) | ~np.isfinite(real) | ~np.isfinite(y) | (y == 0)
        return np.where(bad, np.nan, out)


def _axis_frequencies(clusters: list[tuple[complex, int]], axis_tol: float) -> list[float]:
    """Imaginary parts w of the roots on the axis (with multiplicity, both signs)."""
    return [c.imag for c, m in clusters if _on_axis(c, axis_tol) for _ in range(m)]


def _deflate(poly: np.ndarray, frequencies: list[float]) -> np.ndarray:
    """poly / Π (σ - jw): the quotient (real coefficients), remainder dropped."""
    if not frequencies:
        return poly
    factor = np.real(np.poly([1j * w for w in frequencies]))
    return np.polydiv(poly, factor)[0]


def _phase_candidates(
    num: np.ndarray, den: np.ndarray, root_tol: float
) -> tuple[list[float], list[tuple[float, int]]]:
    """Candidate x = σ² for the minimum of cos arg Y, and the real positive roots of E."""
    e, f = _even_part_polys(num, den)
    wronskian = add(multiply(derivative(e), f), -multiply(e, derivative(f)))
    g = add(2.0 * multiply(_X, wronskian), -multiply(e, f))
    e_candidates = _positive_roots(e)
    xs = [r.real for p in (f, g) for r in _positive_roots(p)] + [r.real for r in e_candidates]
    e_roots = _real_positive_root_clusters(e_candidates, root_tol)
    ordered = [r for r, _ in e_roots]
    if ordered:
        xs += [ordered[0] / 2, ordered[-1] * 2]
        xs += [math.sqrt(a * b) for a, b in zip(ordered, ordered[1:])]
    xs.append(1.0)
    return xs, e_roots


def _real_part_check(
    red: _Reduced, root_tol: float, axis_tol: float
) -> tuple[_Check, float, list[tuple[float, int]]]:
    """Slack ``min_ω Re Y/|Y|``, the ω (rad/s) attaining it and the real roots of E."""
    num, den = red.num, red.den
    n_low, d_low = np.flatnonzero(num[::-1])[0], np.flatnonzero(den[::-1])[0]
    best = _limit_cos(num[-1 - n_low] / den[-1 - d_low], int(n_low - d_low))
    best_sigma = 0.0
    at_inf = _limit_cos(num[0] / den[0], num.size - den.size)
    if at_inf < best:
        best, best_sigma = at_inf, math.inf
    xs, e_roots = _phase_candidates(num, den, root_tol)
    sigmas = np.sqrt(np.array(xs))
    values = _PhaseEvaluator(red, axis_tol)(sigmas)
    if np.any(np.isfinite(values)):
        i = int(np.nanargmin(values))
        if values[i] < best:
            best, best_sigma = float(values[i]), float(sigmas[i])
    omega = best_sigma * red.omega0
    e_out = [(math.sqrt(r) * red.omega0, m) for r, m in e_roots]
    message = f"min over ω of Re Y(jω)/|Y(jω)| = {best:.6g} at ω = {omega:.6g} rad/s"
    return _Check("real_part", best, message), omega, e_out


# --------------------------------------------------------- pole and zero conditions


def _fmt(z: complex) -> str:
    """Compact complex number: '2', '-0.5+0.866j', '1j'."""
    z = complex(z)
    if z.imag == 0:
        return f"{z.real:.6g}"
    if z.real == 0:
        return f"{z.imag:.6g}j"
    return f"{z.real:.6g}{z.imag:+.6g}j"


def _on_axis(c: complex, axis_tol: float) -> bool:
    """|Re c| <= axis_tol·|c| (σ-plane root counted as lying on the imaginary axis)."""
    return c == 0 or abs(c.real) <= axis_tol * abs(c)


def _residue_slack(r: complex) -> float:
    """0 for a real positive residue; Re r/|r| if Re r < 0; -|Im r|/|r| if complex."""
    if r == 0 or not np.isfinite(r):
        return -1.0
    return min(0.0, r.real / abs(r), -abs(r.imag) / abs(r))


def _finite_root_checks(
    roots: list[tuple[complex, int]], top: np.ndarray, bottom: np.ndarray,
    kind: str, red: _Reduced, axis_tol: float,
) -> list[_Check]:
    """Checks for the finite poles (kind='pole') or zeros (kind='zero') of Y.

    ``top/bottom`` is Y for poles and 1/Y for zeros, so a zero's residue is that of 1/Y.
    """
    checks = []
    scale = red.omega0 * (red.gain if kind == "pole" else 1.0 / red.gain)
    for c, m in roots:
        s = c * red.omega0
        if not _on_axis(c, axis_tol):
            zeta = -c.real / abs(c)
            side = "right" if zeta < 0 else "left"
            checks.append(_Check(f"{kind}_location", zeta,
                                 f"{kind} in the {side} half-plane at s = {_fmt(s)} "
                                 f"(damping ratio {zeta:.3g})"))
        elif c.imag < 0:
            continue  # conjugate of an axis root checked with the upper one
        elif m > 1:
            checks.append(_Check(f"axis_{kind}_multiplicity", -1.0,
                                 f"{kind} of multiplicity {m} on the imaginary axis at s = {_fmt(s)}"))
        else:
            r = complex(np.polyval(top, c) / np.polyval(np.polyder(bottom), c))
            what = "residue" if kind == "pole" else "residue of 1/Y"
            checks.append(_Check(f"axis_{kind}_residue", _residue_slack(r),
                                 f"simple {kind} on the imaginary axis at s = {_fmt(s)}, "
                                 f"{what} {_fmt(r * scale)}"))
    return checks


def _infinity_checks(red: _Reduced) -> list[_Check]:
    """Degree difference and the residue of the pole (zero) at s = ∞."""
    excess = red.num.size - red.den.size
    lead = red.num[0] / red.den[0]
    if abs(excess) > 1:
        return [_Check("degree", -1.0, f"degree difference deg N - deg D = {excess} (|.| > 1)")]
    if excess == 0:
        return []
    kind = "pole" if excess == 1 else "zero"
    value = red.gain * lead / red.omega0 if excess == 1 else 1.0 / (red.gain * lead * red.omega0)
    slack = 0.0 if lead > 0 else -1.0
    what = "lim Y(s)/s" if excess == 1 else "lim 1/(s Y(s))"
    return [_Check(f"{kind}_at_infinity", slack, f"simple {kind} at s = ∞ with {what} = {value:.6g}")]


# ------------------------------------------------------------------------ public API


def _validate_tolerance(value: float, name: str) -> float:
    if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and 0 <= value < 1):
        raise ParameterError(f"{name} must be a finite number in [0, 1), got {value!r}")
    return float(value)


def is_positive_real(
    num: Coefficients,
    den: Coefficients,
    rtol: float = DEFAULT_RTOL,
    root_tol: float = DEFAULT_ROOT_TOL,
    axis_tol: float = DEFAULT_AXIS_TOL,
) -> PRResult:
    """Decide whether Y(s) = num(s)/den(s) is positive-real (any degree).

    ``num``, ``den``: real coefficients, highest power first (leading and trailing zeros
    allowed, common factors cancelled first).  ``rtol``: the function is PR iff every
    condition's slack is >= -rtol (widened by the phase error of inexact cancellations).
    ``root_tol``: relative root distance for multiplicity and cancellation.  ``axis_tol``:
    roots with |Re p| <= axis_tol·|p| count as imaginary-axis roots.  See the module
    docstring for the method and the meaning of
    ``margin``.  The zero function is PR (margin 0).  Raises
    :class:`~synth.errors.ParameterError` for empty, non-finite or non-real coefficients
    and for a zero denominator.

    Parameters
    ----------
    num : array_like
        Numerator coefficients, highest power first.
    den : array_like
        Denominator coefficients, highest power first.
    rtol : float, optional
        A slack ≥ −rtol counts as satisfied.
    root_tol : float, optional
        Roots closer than root_tol·|root| are one multiple root (and cancel).
    axis_tol : float, optional
        A root with |Re p| ≤ axis_tol·|p| lies on the imaginary axis.

    Returns
    -------
    PRResult
        The verdict, the scale-free margin and the binding condition.

    Raises
    ------
    ParameterError
        For coefficients that are not finite real numbers, or a bad tolerance.
    """
    rtol = _validate_tolerance(rtol, "rtol")
    root_tol = _validate_tolerance(root_tol, "root_tol")
    axis_tol = _validate_tolerance(axis_tol, "axis_tol")
    red = _reduce(num, den, root_tol)
    if red is None:
        return PRResult(True, "positive real: the zero function Y ≡ 0", 0.0, binding="zero",
                        details={"zero_function": True})
    checks = _infinity_checks(red)
    checks += _finite_root_checks(red.poles, red.num, red.den, "pole", red, axis_tol)
    checks += _finite_root_checks(red.zeros, red.den, red.num, "zero", red, axis_tol)
    real_part, omega_min, e_roots = _real_part_check(red, root_tol, axis_tol)
    checks.append(real_part)
    tolerance = rtol + min(_cancellation_phase_error(red.cancelled, axis_tol), root_tol)
    return _verdict(red, checks, tolerance, omega_min, e_roots)


def _cancellation_phase_error(cancelled: list[tuple[complex, complex, int]], axis_tol: float) -> float:
    """Bound on the change of arg Y(jω) made by cancelling inexact pairs (rad).

    Dropping the factor (s - z)/(s - p) changes arg Y(jω) by at most about |z - p|/|Re p|
    for a pair off the axis.  Pairs on the axis contribute nothing: the verdict is then
    the reduced function's.
    """
    error = 0.0
    for z, p, m in cancelled:
        centre = 0.5 * (z + p)
        if not _on_axis(centre, axis_tol):
            error += m * abs(z - p) / abs(centre.real)
    return error


def _verdict(red: _Reduced, checks: list[_Check], tolerance: float, omega_min: float,
             e_roots: list[tuple[float, int]]) -> PRResult:
    """Combine the slacks: margin = min slack, PR iff margin >= -tolerance."""
    binding = min(checks, key=lambda c: c.slack)
    margin = float(np.clip(binding.slack, -1.0, 1.0))
    failed = tuple(dict.fromkeys(c.name for c in checks if c.slack < -tolerance))
    positive_real = bool(not failed)
    if not positive_real:
        reason = f"not positive real: {binding.message}"
    elif margin <= tolerance:
        reason = f"positive real, on the boundary: {binding.message}"
    else:
        reason = f"positive real (closest condition: {binding.message})"
    details = {
        "poles": [(c * red.omega0, m) for c, m in red.poles],
        "zeros": [(c * red.omega0, m) for c, m in red.zeros],
        "cancelled": [0.5 * (z + p) * red.omega0 for z, p, m in red.cancelled for _ in range(m)],
        "tolerance": tolerance,
        "E_roots": e_roots,
        "slacks": {c.name: min(d.slack for d in checks if d.name == c.name) for c in checks},
        "messages": [c.message for c in checks],
        "omega0": red.omega0,
    }
    return PRResult(positive_real, reason, margin, failed, binding.name, omega_min, details)


def biquadratic_pr(
    a2: float, a1: float, a0: float, d2: float, d1: float, d0: float, rtol: float = DEFAULT_RTOL
) -> PRResult:
    """The biquadratic PR test for Y = (a2 s² + a1 s + a0)/(d2 s² + d1 s + d0).

    With all coefficients >= 0 and some d_i > 0, Y is PR iff
    ``a1·d1 >= (√(a0 d2) - √(a2 d0))²``.  The margin is the relative slack

        μ = [a1 d1 - (√(a0 d2) - √(a2 d0))²] / [a1 d1 + (√(a0 d2) + √(a2 d0))²]  ∈ [-1, 1],

    invariant under scaling of numerator, denominator and frequency (every term scales
    like a1 d1); with ω1, ω2, ζ1, ζ2 of ``docs/problem.md`` it is
    [4ζ1ζ2ω1ω2 - (ω1-ω2)²]/[4ζ1ζ2ω1ω2 + (ω1+ω2)²].  μ = 0 when both brackets vanish
    (e.g. a constant).  PR iff μ >= -rtol.  A polynomial with all coefficients <= 0 is
    negated first; if exactly one of N, D was negated Y(σ) < 0 for real σ > 0 (not PR).
    Mixed signs inside N or D raise :class:`ParameterError` (the theorem does not apply;
    use :func:`is_positive_real`).  So do non-finite values and an all-zero denominator.

    Parameters
    ----------
    a2, a1, a0 : float
        Numerator coefficients.
    d2, d1, d0 : float
        Denominator coefficients.
    rtol : float, optional
        Relative tolerance of the test.

    Returns
    -------
    PRResult
        The verdict of the closed-form test.
    """
    rtol = _validate_tolerance(rtol, "rtol")
    a = _as_coefficients([a2, a1, a0], "numerator")
    d = _as_coefficients([d2, d1, d0], "denominator")
    if not np.any(d):
        raise ParameterError("denominator is the zero polynomial")
    if not np.any(a):
        return PRResult(True, "positive real: the zero function Y ≡ 0", 0.0, binding="zero")
    a, flip_a = _nonnegative(a, "numerator")
    d, flip_d = _nonnegative(d, "denominator")
    if flip_a != flip_d:
        return PRResult(False, "not positive real: Y(σ) < 0 for real σ > 0 (N and D of opposite sign)",
                        -1.0, ("sign",), "sign")
    return _biquadratic_verdict(*a, *d, rtol)


def _nonnegative(c: np.ndarray, name: str) -> tuple[np.ndarray, bool]:
    """Return (c, False) if c >= 0, (-c, True) if c <= 0; raise for mixed signs."""
    if np.all(c >= 0):
        return c, False
    if np.all(c <= 0):
        return -c, True
    raise ParameterError(
        f"{name} {c.tolist()} has coefficients of both signs: the biquadratic theorem needs "
        "nonnegative coefficients (use is_positive_real)"
    )


def _biquadratic_verdict(a2: float, a1: float, a0: float, d2: float, d1: float, d0: float,
                         rtol: float) -> PRResult:
    """Evaluate the theorem's inequality and its relative margin μ."""
    p, q = math.sqrt(a0 * d2), math.sqrt(a2 * d0)
    lhs, rhs = a1 * d1, (p - q) ** 2
    scale = lhs + (p + q) ** 2
    margin = (lhs - rhs) / scale if scale > 0 else 0.0
    positive_real = bool(margin >= -rtol)
    text = f"a1·d1 = {lhs:.6g} {'>=' if positive_real else '<'} (√(a0 d2) - √(a2 d0))² = {rhs:.6g}"
    reason = ("positive real: " if positive_real else "not positive real: ") + text
    details = {"a1d1": lhs, "bound": rhs, "scale": scale}
    return PRResult(positive_real, reason, float(margin), () if positive_real else ("biquadratic",),
                    "biquadratic", None, details)


def min_real_part(
    num: Coefficients, den: Coefficients, root_tol: float = DEFAULT_ROOT_TOL
) -> tuple[float, float]:
    """(min over ω in [0, ∞] of Re Y(jω), ω attaining it in rad/s), exactly.

    Re Y(jω) = E(x)/Q(x) with x = ω², E as in the module docstring and
    Q(x) = |D(jω)|² = Π over poles p of (x + p²).  Common roots of E and Q are cancelled
    (a simple imaginary-axis pole with real residue leaves Re Y finite); the minimum is
    then taken over the real roots in (0, ∞) of E'Q - E Q' and the limits x -> 0 and
    x -> ∞.  Returns ``(-inf, ω_p)`` if Re Y is unbounded below near an imaginary-axis pole
    at ω_p and ``(value, inf)`` when the infimum is the limit ω -> ∞.  The value has the
    units of Y (N·m·s/rad for an admittance).  The zero function gives ``(0.0, 0.0)``.

    Parameters
    ----------
    num : array_like
        Numerator coefficients, highest power first.
    den : array_like
        Denominator coefficients, highest power first.
    root_tol : float, optional
        Root clustering tolerance, as in :func:`is_positive_real`.

    Returns
    -------
    tuple of float
        (min over ω ≥ 0 of Re Y(jω), the ω in rad/s attaining it).
    """
    root_tol = _validate_tolerance(root_tol, "root_tol")
    red = _reduce(num, den, root_tol)
    if red is None:
        return 0.0, 0.0
    e, _ = _even_part_polys(red.num, red.den)
    if _is_zero_poly(e):
        return 0.0, 0.0
    e1, q1, axis = _cancel_even_part(e, red.den, red.poles, root_tol)
    candidates = _real_part_candidates(e1, q1, axis)
    value, x = min(candidates, key=lambda vx: vx[0])
    omega = math.inf if x == math.inf else math.sqrt(x) * red.omega0
    return float(value * red.gain), omega


def _cancel_even_part(
    e: np.ndarray, den: np.ndarray, poles: list[tuple[complex, int]], root_tol: float
) -> tuple[np.ndarray, np.ndarray, list[tuple[float, int]]]:
    """E/Q with common roots cancelled, and the remaining roots of Q in [0, ∞).

    Q(x) = |D(jω)|² = den[0]² Π over poles p of (x + p²), so its roots are the -p²; a
    root x0 >= 0 left after cancellation is an imaginary-axis pole near which Re Y is
    unbounded.
    """
    q_roots = _cluster_roots(np.array([-(p * p) for p, m in poles for _ in range(m)]), root_tol)
    e_roots = _cluster_roots(np.roots(e), root_tol) if e.size > 1 else []
    e_roots, q_roots, _ = _cancel_common(e_roots, q_roots, root_tol)
    axis = [(c.real, m) for c, m in q_roots if c.real >= 0 and abs(c.imag) <= root_tol * abs(c)]
    return _poly_from_clusters(e[0], e_roots), _poly_from_clusters(den[0] ** 2, q_roots), axis


def _real_part_candidates(
    e1: np.ndarray, q1: np.ndarray, axis: list[tuple[float, int]]
) -> list[tuple[float, float]]:
    """(R, x) at the stationary points of R = e1/q1, its limits at 0 and ∞, and -∞ at x0
    if R is unbounded below next to a root x0 >= 0 of q1 (x0 > 0 of odd multiplicity: R
    changes sign through ±∞; otherwise R -> -∞ iff e1 and q1 have opposite signs beside
    x0 on the side x > x0)."""
    out: list[tuple[float, float]] = []
    for x0, m in axis:
        rest = np.polydiv(q1, np.poly([x0] * m))[0]
        if (m % 2 and x0 > 0) or np.polyval(e1, x0) * np.polyval(rest, x0) < 0:
            out.append((-math.inf, x0))
    q0 = q1[-1]
    if q0 != 0:
        out.append((e1[-1] / q0, 0.0))
    if e1.size < q1.size:
        out.append((0.0, math.inf))
    elif e1.size == q1.size:
        out.append((e1[0] / q1[0], math.inf))
    elif e1[0] < 0:
        out.append((-math.inf, math.inf))
    stationary = add(multiply(derivative(e1), q1), -multiply(e1, derivative(q1)))
    for r in _positive_roots(stationary):
        qv = np.polyval(q1, r.real)
        if qv != 0:
            out.append((np.polyval(e1, r.real) / qv, r.real))
    if not out:
        out.append((np.polyval(e1, 1.0) / np.polyval(q1, 1.0), 1.0))
    return out
