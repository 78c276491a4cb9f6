"""Robustness analyses of a designed network, as the study did them.

* :func:`stable_ranges` — one-parameter stable ranges over the whole grid (Table 5): each
  parameter alone is moved down and up from its design value until the stability rule
  (:mod:`synth.design.stability_rule`, both clauses) first fails; each end reports the trim,
  frequency and clause of the mode that crosses.  The boundary is bracketed by geometric
  steps of ``step`` (default ×1.25) and refined by Brent's method on the rule's smallest
  margin (continuous in the parameter but where a mode crosses |Im λ| = 1 rad/s), to a
  relative tolerance ``rtol``.
  Only the stable interval containing the design value is reported.
* :func:`damping_sensitivities` — change of the damping ratio (and frequency) of a
  chosen mode (wobble by default, identified by continuation from the machine's own
  mode, :func:`track_mode`) at one trim for a 0.01 % change of each network
  parameter (Figs 24, 29), reported as Δζ per 0.01 % and as dζ/d ln p.
* :func:`plant_parameter_sensitivities` — the same for the motorcycle's own parameters
  (Fig 30).  It takes a callable ``params -> ModelGrid`` (one trim), so it works with any
  plant engine; tests use the synthetic plant.
* :func:`loop_margins` — per trim, gain and phase margins of L(jω) = jω Y G and the
  closest approach of the Nyquist plot to −1 (min |1 + L| and its frequency).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from scipy.optimize import brentq

from synth.design.closed_loop import closed_loop_eigenvalues
from synth.design.criteria import stability_from_eigenvalues
from synth.design.problem import DesignProblem, as_problem
from synth.design.stability_rule import DEFAULT_RULE, StabilityRule, StabilityVerdict
from synth.design.parameterization import Parameterization, design_target
from synth.errors import ParameterError
from synth.lti import ModelGrid

#: Frequency band (rad/s) in which the wobble mode is sought.
WOBBLE_BAND = (35.0, 80.0)
#: Frequency band (rad/s) in which the weave mode is sought.
WEAVE_BAND = (5.0, 35.0)
MODE_BANDS = {"wobble": WOBBLE_BAND, "weave": WEAVE_BAND}


# ------------------------------------------------------------------ stable ranges (Table 5)
def _verdict(target: Parameterization, z: np.ndarray, problem: DesignProblem,
             rule: StabilityRule = DEFAULT_RULE) -> StabilityVerdict:
    num, den = target.admittance(z)
    return stability_from_eigenvalues(closed_loop_eigenvalues(problem, num, den), problem, rule)


def _end_report(target: Parameterization, z: np.ndarray, grid: ModelGrid, value: float,
                reason: str, rule: StabilityRule = DEFAULT_RULE) -> dict:
    st = _verdict(target, z, grid, rule)
    return {"value": value, "reason": reason,
            "trim": {"roll_deg": st.roll_deg, "speed": st.speed}, "omega": st.omega,
            "real_part": st.worst_real_part, "clause": st.clause}


def stable_ranges(network: Any, params: Mapping[str, float], grid: ModelGrid,
                  names: Sequence[str] | None = None, limit_factor: float = 1e4,
                  step: float = 1.25, rtol: float = 1e-5,
                  rule: StabilityRule | None = None) -> dict:
    """One-parameter stable ranges: {"ranges": {name: {"min", "max", "at_min", "at_max"}}}.

    ``min``/``max`` are the boundary values (None if stability persists to
    value/limit_factor or value·limit_factor, reported as reason "search limit").
    ``at_min``/``at_max`` = {"trim": {roll_deg, speed}, "omega": rad/s} of the mode that
    goes unstable just beyond the end, and the ``clause`` of the rule that fails there.
    The design point must satisfy the rule.
    """
    target = design_target(network)
    z0 = target.z_from(params)
    grid = as_problem(grid, rule=rule)     # the loop and bounds built once for every end
    rule = grid.rule
    base = _verdict(target, z0, grid, rule)
    if not base.stable:
        raise ParameterError(
            f"the design point is not stable under the stability rule ({base.describe()}): stable "
            "ranges need an admissible design")
    chosen = list(names) if names is not None else list(target.names)
    unknown = sorted(set(chosen) - set(target.names))
    if unknown:
        raise ParameterError(f"unknown parameter(s) {unknown}; {target.label} has {list(target.names)}")
    ranges = {}
    for name in chosen:
        j = target.names.index(name)
        ends = {}
        for direction, key in ((-1, "min"), (1, "max")):
            ends[key], ends["at_" + key] = _one_end(target, z0, j, direction, grid,
                                                    math.log(limit_factor), math.log(step), rtol,
                                                    rule)
        ranges[name] = {"value": target.value(z0, j), **ends}
    return {"network": target.label, "params": dict(params), "ranges": ranges}


def _one_end(target: Parameterization, z0: np.ndarray, j: int, direction: int, grid: ModelGrid,
             log_limit: float, log_step: float, rtol: float,
             rule: StabilityRule = DEFAULT_RULE) -> tuple[float | None, dict]:
    def margin(shift: float) -> float:
        """Minus the rule's margin: < 0 inside the stable range (1/s)."""
        z = target.scaled(z0, j, direction * shift)
        if target.constraints(z).size and np.any(target.constraints(z) < 0):
            return 1.0                                       # leaving the PR set: treat as end
        m = -_verdict(target, z, grid, rule).margin
        return 0.0 if m == 0 else m

    def point(shift: float) -> np.ndarray:
        return target.scaled(z0, j, direction * shift)

    # parameter j times exp(±shift), the others fixed (SC-5: the admittance is invariant
    # under a common scale of its coefficients, so this holds whatever the normalisation)
    value0 = target.value(z0, j)

    lo, hi = 0.0, log_step
    while hi <= log_limit and margin(hi) < 0:
        lo, hi = hi, hi + log_step
    if hi > log_limit:
        hi = log_limit
        if margin(hi) < 0:
            value = value0 * math.exp(direction * hi)
            return None, {"trim": None, "omega": None, "reason": "search limit",
                          "searched_to": value}
    root = brentq(margin, lo, hi, xtol=rtol, rtol=rtol)
    beyond = point(root + 2 * rtol)
    pr_end = target.constraints(beyond).size and np.any(target.constraints(beyond) < 0)
    value = value0 * math.exp(direction * root)
    if pr_end:
        return value, {"trim": None, "omega": None, "reason": "leaves the PR set"}
    report = _end_report(target, beyond, grid, value, "unstable", rule)
    return value, {"trim": report["trim"], "omega": report["omega"], "reason": "unstable",
                   "clause": report["clause"]}


# ------------------------------------------------------------------ damping sensitivities
@dataclass(frozen=True)
class ModeSelection:
    """The tracked closed-loop mode: eigenvalue (rad/s), ζ, damped frequency Im λ."""

    eigenvalue: complex

    @property
    def zeta(self) -> float:
        return -self.eigenvalue.real / abs(self.eigenvalue)

    @property
    def omega(self) -> float:
        return self.eigenvalue.imag


def _trim_index(grid: ModelGrid, roll_deg: float, speed: float) -> int:
    hit = np.flatnonzero(np.isclose(grid.roll_deg, roll_deg) & np.isclose(grid.speed, speed))
    if hit.size == 0:
        raise ParameterError(f"trim roll {roll_deg} deg, speed {speed} m/s is not in the grid")
    return int(hit[0])


def select_mode(eigenvalues: np.ndarray, band: tuple[float, float]) -> ModeSelection:
    """The least-damped eigenvalue with Im λ in ``band`` (rad/s)."""
    ev = eigenvalues[(eigenvalues.imag > band[0]) & (eigenvalues.imag < band[1])]
    if ev.size == 0:
        raise ParameterError(f"no mode with frequency in {band} rad/s")
    return ModeSelection(complex(ev[np.argmax(ev.real / np.abs(ev))]))


def _track(eigenvalues: np.ndarray, previous: complex) -> ModeSelection:
    return ModeSelection(complex(eigenvalues[np.argmin(np.abs(eigenvalues - previous))]))


def track_mode(sub: ModelGrid, num: np.ndarray, den: np.ndarray, band: tuple[float, float],
               steps: int = 60) -> ModeSelection:
    """The closed-loop continuation of the machine's own mode in ``band``.

    The mode is picked on the machine with the network scaled to zero (compensator
    decoupled; its own poles excluded), then followed by nearest-eigenvalue continuation
    while the admittance is scaled up to its full value (geometric steps from 1e-4): a
    network can move wobble well outside its band (an inerter lowers it), so a fixed band
    on the closed loop would mislabel modes.
    """
    comp_poles = np.roots(den) if den.size > 1 else np.zeros(0)
    open_ev = np.linalg.eigvals(sub.A[0])
    mode = select_mode(open_ev, band)
    for alpha in np.concatenate([[0.0], np.geomspace(1e-4, 1.0, steps)]):
        scale = alpha if alpha > 0 else 1e-12
        ev = closed_loop_eigenvalues(sub, num * scale, den)[0]
        if comp_poles.size and alpha == 0:
            ev = np.array([e for e in ev if np.min(np.abs(comp_poles - e)) > 1e-6 * (1 + abs(e))])
        mode = _track(ev, mode.eigenvalue)
    return mode


def _band(mode: str | tuple[float, float]) -> tuple[float, float]:
    if isinstance(mode, str):
        if mode not in MODE_BANDS:
            raise ParameterError(f"mode must be one of {sorted(MODE_BANDS)} or a (low, high) band")
        return MODE_BANDS[mode]
    return (float(mode[0]), float(mode[1]))


def damping_sensitivities(network: Any, params: Mapping[str, float], grid: ModelGrid,
                          roll_deg: float, speed: float, mode: str | tuple = "wobble",
                          rel_change: float = 1e-4) -> dict:
    """Δζ of the chosen mode at one trim for a ``rel_change`` (0.01 %) rise of each parameter.

    Returns {"mode": {eigenvalue, zeta, omega}, "sensitivities": {name: {"delta_zeta",
    "dzeta_dlnp", "delta_omega"}}}; ``dzeta_dlnp`` = Δζ / ln(1 + rel_change).
    """
    target = design_target(network)
    z0 = target.z_from(params)
    sub = grid.subset([_trim_index(grid, roll_deg, speed)])
    num, den = target.admittance(z0)
    base = track_mode(sub, num, den, _band(mode))
    out = {}
    h = math.log1p(rel_change)
    for j, name in enumerate(target.names):
        z = target.scaled(z0, j, h)
        num, den = target.admittance(z)
        moved = _track(closed_loop_eigenvalues(sub, num, den)[0], base.eigenvalue)
        out[name] = {"delta_zeta": moved.zeta - base.zeta,
                     "dzeta_dlnp": (moved.zeta - base.zeta) / h,
                     "delta_omega": moved.omega - base.omega}
    return {"trim": {"roll_deg": roll_deg, "speed": speed}, "rel_change": rel_change,
            "mode": {"eigenvalue": [base.eigenvalue.real, base.eigenvalue.imag],
                     "zeta": base.zeta, "omega": base.omega},
            "sensitivities": out}


def plant_parameter_sensitivities(build: Callable[[Mapping[str, float]], ModelGrid],
                                  plant_params: Mapping[str, float], names: Sequence[str],
                                  network: Any, params: Mapping[str, float],
                                  mode: str | tuple = "wobble", rel_change: float = 1e-4) -> dict:
    """Δζ of a mode for a ``rel_change`` rise of each named motorcycle parameter (Fig 30).

    ``build(plant_params)`` must return a one-trim ModelGrid (the trim of interest); each
    named parameter is raised by ``rel_change`` (relative; zero-valued parameters by
    ``rel_change`` absolute) with the network fixed.
    """
    target = design_target(network)
    num, den = target.admittance(target.z_from(params))
    base_grid = build(dict(plant_params))
    if len(base_grid) != 1:
        raise ParameterError("build(params) must return a grid with exactly one trim")
    base = track_mode(base_grid, num, den, _band(mode))
    out = {}
    for name in names:
        if name not in plant_params:
            raise ParameterError(f"unknown plant parameter {name!r}")
        changed = dict(plant_params)
        v = float(changed[name])
        changed[name] = v * (1 + rel_change) if v != 0 else rel_change
        moved = _track(closed_loop_eigenvalues(build(changed), num, den)[0], base.eigenvalue)
        out[name] = {"delta_zeta": moved.zeta - base.zeta,
                     "dzeta_dlnp": (moved.zeta - base.zeta) / math.log1p(rel_change),
                     "delta_omega": moved.omega - base.omega}
    return {"trim": {"roll_deg": float(base_grid.roll_deg[0]), "speed": float(base_grid.speed[0])},
            "mode": {"eigenvalue": [base.eigenvalue.real, base.eigenvalue.imag],
                     "zeta": base.zeta, "omega": base.omega},
            "rel_change": rel_change, "sensitivities": out}


# ------------------------------------------------------------------ margins
def dense_frequencies(low: float = 0.5, high: float = 500.0, count: int = 4000) -> np.ndarray:
    """Log-spaced frequencies (rad/s) for margin and Nyquist computations."""
    return np.logspace(math.log10(low), math.log10(high), count)


def loop_margins(network: Any, params: Mapping[str, float], grid: ModelGrid,
                 omega: np.ndarray | None = None) -> list[dict]:
    """Per trim: gain margin, phase margin and closest approach of L = jωYG to −1.

    ``gain_margin``: 1/|L| at the phase crossover (Im L = 0, Re L < 0) whose factor is
    nearest 1 in dB (None if none); ``phase_margin_deg``: 180° + ∠L at the gain crossover
    (|L| = 1) with the smallest |margin|; ``distance``: min |1 + L| over ``omega``.
    Crossovers are located by linear interpolation between the dense frequencies.
    """
    target = design_target(network)
    z = target.z_from(params)
    omega = dense_frequencies() if omega is None else np.asarray(omega, float)
    G = grid.frequency_response(omega)[..., 0]
    Y = target.response(z[None, :], omega)[0]
    L = 1j * omega[None, :] * Y[None, :] * G
    rows = []
    for i in range(len(grid)):
        rows.append({"roll_deg": float(grid.roll_deg[i]), "speed": float(grid.speed[i]),
                     **_margins_of(L[i], omega)})
    return rows


def _margins_of(L: np.ndarray, omega: np.ndarray) -> dict:
    gm, w_gm = None, None
    im = L.imag
    for k in np.flatnonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0):
        a = im[k] / (im[k] - im[k + 1])
        re = L[k].real + a * (L[k + 1].real - L[k].real)
        if re < 0:
            g = -1.0 / re
            if gm is None or abs(math.log(g)) < abs(math.log(gm)):
                gm, w_gm = g, float(omega[k] + a * (omega[k + 1] - omega[k]))
    pm, w_pm = None, None
    mag = np.abs(L) - 1.0
    for k in np.flatnonzero(np.sign(mag[:-1]) * np.sign(mag[1:]) < 0):
        a = mag[k] / (mag[k] - mag[k + 1])
        point = L[k] + a * (L[k + 1] - L[k])
        margin = (math.degrees(np.angle(point)) + 180.0 + 180.0) % 360.0 - 180.0
        if pm is None or abs(margin) < abs(pm):
            pm, w_pm = margin, float(omega[k] + a * (omega[k + 1] - omega[k]))
    dist = np.abs(1.0 + L)
    k = int(np.argmin(dist))
    return {"gain_margin": gm, "gain_margin_db": None if gm is None else 20 * math.log10(gm),
            "gain_margin_omega": w_gm, "phase_margin_deg": pm, "phase_margin_omega": w_pm,
            "distance": float(dist[k]), "distance_omega": float(omega[k])}
