"""Reduce a near-degenerate target before realising it, within a stated tolerance.

:func:`reduce_target` removes stray roots far outside a band of interest and near
pole–zero cancellations when the admittance changes by at most ``tol`` (relative, over
the band, against the original target), keeps the result positive real, and reports
every step.

How it works: ``docs/design_notes.md``, "Reducing a near-degenerate target".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from synth.errors import ParameterError
from synth.pr import is_positive_real
from synth.realize.target import prepare

#: Frequencies of the band grid on which every reduction is measured.
BAND_POINTS = 400
#: Decades either side of the median root magnitude in the default band.
DEFAULT_BAND_DECADES = 3.0
#: Roots with |Im r| ≤ this × |r| are real (np.roots returns rounding-level imaginary
#: parts for real roots).
REAL_ROOT_RTOL = 1e-9
#: Safety factor on the parallel damper that restores positive-realness (see module doc).
REPAIR_MARGIN = 1e-3


@dataclass
class Reduction:
    """One applied (or skipped) reduction step; frequencies in rad/s."""

    kind: str                 # leading, trailing, zero-root, infinite-root, cancel
    polynomial: str           # "numerator", "denominator" or "both"
    removed: str              # what was removed, e.g. "denominator root -1.07e-08"
    closeness: float          # the kind's closeness measure (module docstring)
    step_error: float         # max over the band |ΔY|/|Y| of this step alone
    error: float              # max over the band |Y_red − Y_orig|/|Y_orig| after it
    applied: bool = True
    repair: str = ""          # the PR-restoring change, if one was needed
    reason: str = ""          # why a step was skipped

    def to_dict(self) -> dict:
        return {"kind": self.kind, "polynomial": self.polynomial, "removed": self.removed,
                "closeness": self.closeness, "step_error": self.step_error,
                "error_vs_original": self.error, "applied": self.applied,
                "repair": self.repair, "reason": self.reason}

    def describe(self) -> str:
        if not self.applied:
            return f"not reduced ({self.kind}): {self.removed}: {self.reason}"
        text = (f"{self.kind}: removed {self.removed} (closeness {self.closeness:.2e}; "
                f"admittance change on the band {self.step_error:.2e})")
        return text + (f"; {self.repair}" if self.repair else "")


@dataclass
class ReducedTarget:
    """The reduced admittance num/den and how it was obtained."""

    num: np.ndarray
    den: np.ndarray
    original: tuple[np.ndarray, np.ndarray]
    band: tuple[float, float]
    tol: float
    steps: list[Reduction] = field(default_factory=list)

    @property
    def applied(self) -> list[Reduction]:
        return [s for s in self.steps if s.applied]

    @property
    def reduced(self) -> bool:
        return bool(self.applied)

    @property
    def error(self) -> float:
        """max over the band |Y_red − Y_orig| / |Y_orig| (0 if nothing was reduced)."""
        return band_error(self.num, self.den, *self.original, self.band)

    def to_dict(self) -> dict:
        return {"tol": self.tol, "band_rad_s": list(self.band), "band_points": BAND_POINTS,
                "reduced": self.reduced, "error_vs_original_on_band": self.error,
                "num": [float(x) for x in self.num], "den": [float(x) for x in self.den],
                "steps": [s.to_dict() for s in self.steps]}


# -- measuring ----------------------------------------------------------------------------
def band_grid(band: tuple[float, float]) -> np.ndarray:
    """BAND_POINTS log-spaced ω (rad/s) on the band."""
    return np.logspace(math.log10(band[0]), math.log10(band[1]), BAND_POINTS)


def band_error(num, den, num0, den0, band: tuple[float, float]) -> float:
    """max over the band grid of |Y − Y0| / |Y0| for Y = num/den, Y0 = num0/den0."""
    sj = 1j * band_grid(band)
    y = np.polyval(num, sj) / np.polyval(den, sj)
    y0 = np.polyval(num0, sj) / np.polyval(den0, sj)
    return float(np.max(np.abs(y - y0) / np.abs(y0)))


def default_band(num, den, decades: float = DEFAULT_BAND_DECADES) -> tuple[float, float]:
    """Three decades (``decades``) either side of the median nonzero root magnitude, rad/s."""
    mags = [abs(r) for p in (num, den) for r in _roots(p) if abs(r) > 0]
    centre = float(np.median(mags)) if mags else 1.0
    return centre * 10.0 ** -decades, centre * 10.0 ** decades


# -- the reduction ------------------------------------------------------------------------
def reduce_target(num, den, tol: float, band: tuple[float, float] | None = None
                  ) -> ReducedTarget:
    """Reduce Y = num/den (highest power first) within ``tol`` on ``band`` (rad/s).

    ``tol``: the largest relative change of Y allowed over the band, in total (e.g. 1e-6).
    ``band``: (ω_lo, ω_hi) in rad/s, default :func:`default_band`.  The input must be a
    valid target (see :func:`synth.realize.prepare`); the result is positive real.
    Raises :class:`ParameterError` for a bad tolerance or band.
    """
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and 0 < tol < 1):
        raise ParameterError(f"reduction tolerance must be in (0, 1), got {tol!r}")
    num0, den0 = prepare(num, den)
    band = default_band(num0, den0) if band is None else _checked_band(band)
    out = ReducedTarget(num0.copy(), den0.copy(), (num0, den0), band, float(tol))
    tried: set[str] = set()
    while True:
        step = _next_step(out, tried)
        if step is None:
            return out
        tried.add(step[0].removed)
        reduction, num_new, den_new = step
        out.steps.append(reduction)
        if reduction.applied:
            out.num, out.den = prepare(num_new, den_new)


def _checked_band(band) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in band)
    except (TypeError, ValueError):
        raise ParameterError(f"band must be (ω_lo, ω_hi) in rad/s, got {band!r}") from None
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ParameterError(f"band must satisfy 0 < ω_lo < ω_hi < ∞ (rad/s), got ({lo}, {hi})")
    return lo, hi


def _next_step(state: ReducedTarget, tried: set[str]):
    """The first candidate (smallest closeness first) not yet tried: (Reduction, num, den)
    with applied=True if it keeps Y within tol of the original and PR, else a skipped one."""
    candidates = sorted(_candidates(state.num, state.den, state.band), key=lambda c: c[1])
    for kind, closeness, poly, removed, num_new, den_new in candidates:
        if removed in tried:
            continue
        step_error = band_error(num_new, den_new, state.num, state.den, state.band)
        if step_error > state.tol:
            continue                                  # not degenerate at this tolerance
        reduction = Reduction(kind, poly, removed, closeness, step_error, 0.0)
        num_new, den_new = _made_pr(reduction, num_new, den_new)
        if reduction.reason:
            return reduction, None, None
        reduction.error = band_error(num_new, den_new, *state.original, state.band)
        if reduction.error > state.tol:
            reduction.applied = False
            reduction.reason = (f"the total change on the band would be {reduction.error:.2e} "
                                f"> tol {state.tol:g}")
            return reduction, None, None
        return reduction, num_new, den_new
    return None


def _made_pr(reduction: Reduction, num, den):
    """(num, den) if PR; else repaired by a parallel damper (noted); else marks skipped."""

    if np.any(num) and is_positive_real(num, den).positive_real:
        return num, den
    deficit, where = _min_real_part(num, den)
    c = (1.0 + REPAIR_MARGIN) * max(0.0, -deficit)
    if c > 0:
        repaired = np.polyadd(num, c * np.asarray(den, float))
        if is_positive_real(repaired, den).positive_real:
            reduction.repair = (f"the reduced function was not positive real (min Re Y(jω) = "
                                f"{deficit:.3e} N·m·s/rad at ω = {where:.4g} rad/s); restored "
                                f"by a damper of {c:.3e} N·m·s/rad in parallel")
            return repaired, den
    reduction.applied = False
    reduction.reason = ("it would leave a function that is not positive real, "
                        + is_positive_real(num, den).reason)
    return num, den


def _min_real_part(num, den) -> tuple[float, float]:
    """(min over ω ≥ 0 of Re Y(jω) in N·m·s/rad, the ω in rad/s), on a dense log grid
    spanning the roots and refined by a bounded scalar search around the grid minimum."""
    from scipy.optimize import minimize_scalar

    mags = [abs(r) for p in (num, den) for r in _roots(p) if abs(r) > 0] or [1.0]
    logs = np.linspace(math.log10(min(mags)) - 3, math.log10(max(mags)) + 3, 4000)

    def re_y(log_w: float) -> float:
        sj = 1j * 10.0 ** log_w
        return float((np.polyval(num, sj) / np.polyval(den, sj)).real)

    values = np.array([re_y(x) for x in logs])
    i = int(np.argmin(values))
    lo, hi = logs[max(i - 1, 0)], logs[min(i + 1, logs.size - 1)]
    best = minimize_scalar(re_y, bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-12})
    x = float(best.x) if best.fun < values[i] else float(logs[i])
    return min(float(best.fun), float(values[i])), 10.0 ** x


# -- candidates ---------------------------------------------------------------------------
def _roots(p) -> np.ndarray:
    p = np.trim_zeros(np.asarray(p, float), "f")
    return np.roots(p) if p.size > 1 else np.array([])


def _root_groups(p) -> list[np.ndarray]:
    """Roots of p as groups: a real root alone, a complex root with its conjugate."""
    groups = []
    for r in _roots(p):
        if abs(r.imag) <= REAL_ROOT_RTOL * abs(r):
            groups.append(np.array([r.real]))
        elif r.imag > 0:
            groups.append(np.array([r, r.conjugate()]))
    return groups


def _factor(group: np.ndarray) -> np.ndarray:
    return np.real(np.poly(group))


def _label(group: np.ndarray) -> str:
    r = group[0]
    return f"{r.real:.6g}" if np.isrealobj(group) else f"{r.real:.6g}±{abs(r.imag):.6g}j"


def _candidates(num, den, band):
    """(kind, closeness, polynomial, removed, num', den') for every possible reduction."""
    sj = 1j * band_grid(band)
    polys = {"numerator": np.asarray(num, float), "denominator": np.asarray(den, float)}
    for which, p in polys.items():
        yield from _coefficient_candidates(which, p, polys, sj)
        for g in _root_groups(p):
            mag = float(abs(g[0]))
            if mag == 0.0:
                continue                              # already at s = 0
            if mag < band[0]:
                new = np.polymul(_deflate(p, g), np.poly(np.zeros(g.size)))  # (s − r) → s
                yield ("zero-root", mag / band[0], which, f"{which} root {_label(g)}",
                       *_swap(polys, which, new))
            elif mag > band[1]:
                new = _deflate_large(p, g)
                yield ("infinite-root", band[1] / mag, which, f"{which} root {_label(g)}",
                       *_swap(polys, which, new))
    zeros = _root_groups(num)
    for pole in _root_groups(den):
        same = [z for z in zeros if z.size == pole.size]
        if not same:
            continue
        z = min(same, key=lambda g: abs(g[0] - pole[0]))
        distance = float(abs(z[0] - pole[0]))
        closeness = distance / float(np.min(np.abs(sj - pole[0])))
        yield ("cancel", closeness, "both",
               f"pole {_label(pole)} with zero {_label(z)} (|p − z| = {distance:.3e} rad/s)",
               _deflate(num, z), _deflate(den, pole))


def _coefficient_candidates(which: str, p: np.ndarray, polys: dict, sj: np.ndarray):
    nz = np.flatnonzero(p)
    if nz.size < 2:
        return
    values = np.abs(np.polyval(p, sj))
    n = p.size - 1
    for kind, i in (("leading", nz[0]), ("trailing", nz[-1])):
        term = np.abs(p[i]) * np.abs(sj) ** (n - i)
        closeness = float(np.max(term / values))
        new = p.copy()
        new[i] = 0.0
        yield (kind, closeness, which, f"{which} {kind} coefficient {p[i]:.6g} (power {n - i})",
               *_swap(polys, which, new))


def _swap(polys: dict, which: str, new: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    out = dict(polys)
    out[which] = new
    return out["numerator"], out["denominator"]


def _deflate(p: np.ndarray, group: np.ndarray) -> np.ndarray:
    """p / Π(s − r) for the roots of ``group`` (forward division: stable for small roots)."""
    quotient, _ = np.polydiv(np.trim_zeros(np.asarray(p, float), "f"), _factor(group))
    return quotient


def _deflate_large(p: np.ndarray, group: np.ndarray) -> np.ndarray:
    """p with each factor (s − r) of ``group`` replaced by (−r): divide the reversed
    polynomial (roots 1/r, small) by the monic factor of 1/r and reverse back.  Roots of
    p at s = 0 (trailing zeros, which reversal would turn into roots at infinity) are
    set aside and restored."""
    p = np.trim_zeros(np.asarray(p, float), "f")
    core = np.trim_zeros(p, "b")
    shift = p.size - core.size                  # powers of s factored out of p
    quotient, _ = np.polydiv(core[::-1], _factor(1.0 / group))
    out = quotient[::-1]
    return np.concatenate([out, np.zeros(shift)]) if shift else out
