"""The calibration targets (docs/problem.md), computed from linear models and frequency responses.

Pure numerics on :class:`synth.lti.LinearModel` objects and lists of named modes (any
objects with ``eigenvalue`` (complex, 1/s) and ``name``); nothing here builds a trim.

Loop convention (docs/problem.md): the compensator torque is ``T = −Y(s)·sδ`` with ``G = δ/T``; a
damper c, spring k and inerter b in parallel give ``Y = c + k/s + b s``.  Closed loops are
formed from the linear model's G (:func:`closed_loop_matrix`), never inside the plant.

Mode picks (documented operational definitions, no tuning to the targets):

* wobble at a speed: the least-damped mode *named* ``wobble`` with damped frequency in
  :data:`WOBBLE_BAND`;
* weave: the least-damped mode named ``weave`` with frequency between 1 rad/s and
  :data:`WOBBLE_BAND` (or, where no mode is named so, a mode named ``wobble`` there, see
  :func:`weave`);
* the rider upper-body mode: the lowest-frequency lateral oscillation with damped
  frequency in :data:`UPPER_BODY_BAND` at low speed (the mode the stability constraint
  must stabilise); in this model it can be the low-speed end of the weave branch;
* A and C: the negative-real-axis crossings of ``sG(jω)``; a crossing at ω_k with value
  ``x_k < 0`` puts a closed-loop pole at jω_k for the damper ``c_k = −1/x_k``; A is the
  crossing whose marginal closed-loop mode is wobble (the largest such c_k: below it
  wobble is unstable), C the one whose marginal mode is weave (the smallest c_k);
* the cusp B: the deepest local minimum of the curve's relative parametric speed
  ``|d(sG)/dω|/|sG|`` between C and A (a cusp is where the plot momentarily stops while
  staying away from the origin).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from synth.errors import ParameterError
from synth.lti import LinearModel

#: Damped-frequency window of the wobble pick (rad/s).
WOBBLE_BAND = (30.0, 80.0)
#: Damped-frequency window of the rider upper-body pick (rad/s).
UPPER_BODY_BAND = (1.0, 8.0)
#: Mode names counted as lateral oscillations.
LATERAL_NAMES = ("weave", "wobble", "rider lean", "twist")

Namer = Callable[[np.ndarray], list]      # state matrix -> named modes


def damping_ratio(eigenvalue: complex) -> float:
    """ζ = −Re λ/|λ| (dimensionless)."""
    return float(-eigenvalue.real / abs(eigenvalue)) if eigenvalue != 0 else 0.0


# --------------------------------------------------------------------------- closed loops

def steer_maps(model: LinearModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(b, c, A) of G = c (sI − A)⁻¹ b: the torque column and steer row of a model."""
    return model.A, model.B[:, 0], model.C[0]


def closed_loop_matrix(model: LinearModel, damper: float = 0.0, spring: float = 0.0,
                       inerter: float = 0.0) -> np.ndarray:
    """State matrix with ``T = −(c s + k + b s²) δ`` (c N·m·s/rad, k N·m/rad, b kg·m²).

    Uses δ = C x, sδ = C A x and s²δ = C A² x + C A B T, exact when ``C B = 0`` (the
    steer angle is a configuration coordinate); raises :class:`ParameterError` otherwise.
    """
    A, b, c = steer_maps(model)
    cb = float(c @ b)
    if abs(cb) > 1e-12 * max(np.linalg.norm(c) * np.linalg.norm(b), 1e-300):
        raise ParameterError("model: closed loops need C B = 0 (steer is a coordinate)")
    ca = c @ A
    gain = -(spring * c + damper * ca + inerter * (ca @ A)) / (1.0 + inerter * float(ca @ b))
    return A + np.outer(b, gain)


def loop_response(model: LinearModel, omega: np.ndarray | float) -> np.ndarray:
    """sG(jω) (rad/(N·m·s)·... i.e. steer rate per torque) at ``omega`` (rad/s)."""
    A, b, c = steer_maps(model)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    lam, V = np.linalg.eig(A)
    cv = c @ V
    vb = np.linalg.solve(V, b)
    G = ((cv * vb)[None, :] / (1j * w[:, None] - lam[None, :])).sum(axis=1)
    out = 1j * w * G
    return out if np.ndim(omega) else out[0]


# --------------------------------------------------------------------------- mode picks

def pick(modes: Iterable, name: str, band: tuple[float, float]):
    """The least-damped mode called ``name`` with damped frequency in ``band`` (rad/s),
    or ``None``."""
    chosen = [m for m in modes if m.name == name and band[0] <= abs(m.eigenvalue.imag) <= band[1]]
    return max(chosen, key=lambda m: m.eigenvalue.real / abs(m.eigenvalue), default=None)


def wobble(modes: Iterable):
    """The wobble pick (see the module docstring)."""
    return pick(modes, "wobble", WOBBLE_BAND)


def weave(modes: Iterable):
    """The weave pick: the least-damped mode named ``weave`` between 1 rad/s and the
    wobble band (:data:`WOBBLE_BAND`); where the namer names none there, the least-damped
    mode named ``wobble`` in that range.

    Why the range: the namer can call a fast mode ``weave`` (gsxr1000 straight running
    at 5–12 m/s with a 100–400 N·m/rad spring: a 56–74 rad/s mode); the study's weave lies
    below 28 rad/s.  Why the fallback: the namer tells wobble from weave by steer against
    frame amplitude, and on gsxr1000 straight running at 20–40 m/s the weave (16–23
    rad/s) moved the steer more than the frame, so it was called ``wobble``; by the wobble
    pick's band such a mode is not the wobble, and without the fallback the weave went
    missing there.
    """
    below = (1.0, float(np.nextafter(WOBBLE_BAND[0], 0.0)))
    named = pick(modes, "weave", below)
    return named if named is not None else pick(modes, "wobble", below)


def upper_body(modes: Iterable):
    """The lowest-frequency lateral oscillation in :data:`UPPER_BODY_BAND`, or ``None``."""
    chosen = [m for m in modes if m.name in LATERAL_NAMES
              and UPPER_BODY_BAND[0] <= abs(m.eigenvalue.imag) <= UPPER_BODY_BAND[1]]
    return min(chosen, key=lambda m: abs(m.eigenvalue.imag), default=None)


def track(modes_per_speed: Sequence[Iterable], chooser: Callable) -> np.ndarray:
    """Eigenvalue of ``chooser(modes)`` at each speed (NaN where it picks nothing)."""
    out = np.full(len(modes_per_speed), np.nan + 1j * np.nan)
    for i, modes in enumerate(modes_per_speed):
        m = chooser(modes)
        if m is not None:
            out[i] = m.eigenvalue
    return out


# --------------------------------------------------------------------------- crossings in speed

@dataclass(frozen=True)
class StabilityCrossing:
    """Where a tracked mode's real part changes sign with speed."""

    speed: float          # m/s (linear interpolation between sweep points)
    frequency: float      # damped frequency there, rad/s
    unstable_below: bool  # True: unstable at lower speeds, stable above


def stability_crossings(speeds: Sequence[float], eigenvalues: np.ndarray) -> list[StabilityCrossing]:
    """Every sign change of Re λ along a speed sweep (NaN points break the track)."""
    v = np.asarray(speeds, dtype=float)
    lam = np.asarray(eigenvalues)
    out = []
    for i in range(len(v) - 1):
        a, b = lam[i], lam[i + 1]
        if np.isnan(a) or np.isnan(b) or np.sign(a.real) == np.sign(b.real):
            continue
        t = a.real / (a.real - b.real)
        out.append(StabilityCrossing(float(v[i] + t * (v[i + 1] - v[i])),
                                     float(abs(a.imag) + t * (abs(b.imag) - abs(a.imag))),
                                     bool(a.real > 0)))
    return out


def refine_crossing(eigenvalue_at: Callable[[float], complex], crossing: StabilityCrossing,
                    bracket: tuple[float, float], xtol: float = 1e-3) -> StabilityCrossing:
    """``crossing`` refined by Brent's method on Re λ(V) in ``bracket`` (m/s, the sweep
    speeds around it), ``eigenvalue_at(V)`` giving the tracked mode's λ (1/s) at speed V.

    Why: Re λ(V) is curved, so the linear interpolation of :func:`stability_crossings`
    misplaces the crossing (gsxr1000 upper-body mode on the 2.5 m/s sweep: 6.14 m/s and
    3.31 rad/s against 6.22 m/s and 3.38 rad/s).  Returns ``crossing`` unchanged if the
    mode is lost (NaN) at an intermediate speed or the ends do not bracket a sign change.
    """
    lo, hi = bracket
    ends = [eigenvalue_at(lo), eigenvalue_at(hi)]
    if not all(np.isfinite(e.real) for e in ends) or np.sign(ends[0].real) == np.sign(ends[1].real):
        return crossing
    lost = []

    def re(v: float) -> float:
        lam = eigenvalue_at(v)
        if not np.isfinite(lam.real):
            lost.append(v)
            return 0.0           # ends the search; the result is discarded below
        return float(lam.real)

    v = brentq(re, lo, hi, xtol=xtol)
    if lost:
        return crossing
    return StabilityCrossing(float(v), float(abs(eigenvalue_at(v).imag)), crossing.unstable_below)


def onset_speed(speeds: Sequence[float], eigenvalues: np.ndarray) -> float:
    """Lowest speed (m/s) where a mode goes from stable to unstable; NaN if never."""
    ups = [c.speed for c in stability_crossings(speeds, eigenvalues) if not c.unstable_below]
    return min(ups) if ups else float("nan")


# --------------------------------------------------------------------------- Nyquist measures

@dataclass(frozen=True)
class AxisCrossing:
    """A negative-real-axis crossing of sG(jω): frequency (rad/s), value x (< 0), the
    damper c = −1/x (N·m·s/rad) that puts a closed-loop pole at jω, and its mode name."""

    omega: float
    value: float
    damper: float
    mode: str = ""


def negative_real_crossings(fun: Callable[[np.ndarray], np.ndarray], omega: np.ndarray,
                            ) -> list[tuple[float, float]]:
    """(ω, Re) of the zeros of Im fun(jω) with Re < 0, found on the grid ``omega``
    (rad/s) and refined by Brent's method to 1e-12 relative."""
    w = np.asarray(omega, dtype=float)
    values = fun(w)
    im = values.imag
    out = []
    for i in np.nonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0)[0]:
        root = brentq(lambda x: float(np.imag(fun(np.array([x]))[0])), w[i], w[i + 1], xtol=1e-12 * w[i])
        re = float(np.real(fun(np.array([root]))[0]))
        if re < 0:
            out.append((float(root), re))
    return out


def classify_crossings(model: LinearModel, crossings: Sequence[tuple[float, float]],
                       namer: Namer) -> list[AxisCrossing]:
    """Name each crossing by the closed-loop mode at jω_k under the damper c_k = −1/x_k."""
    out = []
    for omega, value in crossings:
        c = -1.0 / value
        modes = namer(closed_loop_matrix(model, damper=c))
        nearest = min(modes, key=lambda m: abs(m.eigenvalue - 1j * omega))
        out.append(AxisCrossing(omega, value, c, nearest.name))
    return out


def points_A_and_C(crossings: Sequence[AxisCrossing]) -> tuple[AxisCrossing | None, AxisCrossing | None]:
    """A: the wobble crossing with the largest damper; C: the weave crossing with the
    smallest damper (either ``None`` if absent)."""
    wob = [c for c in crossings if c.mode == "wobble"]
    wea = [c for c in crossings if c.mode == "weave"]
    return (max(wob, key=lambda c: c.damper, default=None),
            min(wea, key=lambda c: c.damper, default=None))


def curve_speed(fun: Callable[[np.ndarray], np.ndarray], omega: np.ndarray) -> np.ndarray:
    """Relative parametric speed |dH/dω|/|H| (1/(rad/s)) by central differences."""
    w = np.asarray(omega, dtype=float)
    h = 1e-6 * w
    return np.abs(fun(w + h) - fun(w - h)) / (2 * h) / np.abs(fun(w))


def cusp_frequency(fun: Callable[[np.ndarray], np.ndarray], band: tuple[float, float],
                   points: int = 400) -> float:
    """Frequency (rad/s) of the deepest local minimum of :func:`curve_speed` in ``band``."""
    w = np.linspace(band[0], band[1], points)
    speed = curve_speed(fun, w)
    interior = [i for i in range(1, points - 1) if speed[i] <= speed[i - 1] and speed[i] <= speed[i + 1]]
    if not interior:
        return float("nan")
    i = min(interior, key=lambda k: speed[k])
    res = minimize_scalar(lambda x: float(curve_speed(fun, np.array([x]))[0]),
                          bounds=(w[i - 1], w[i + 1]), method="bounded",
                          options={"xatol": 1e-9 * w[i]})
    return float(res.x)


def damper_position(damper: float, value_A: float, value_C: float) -> float:
    """Relative distance of −1/damper from the midpoint of A and C: (−1/c − m)/|m|."""
    mid = 0.5 * (value_A + value_C)
    return float((-1.0 / damper - mid) / abs(mid))
