"""Fit the estimated values of the gsxr1000 set to the study's published targets (docs/problem.md).

Only values whose provenance status is ``estimated`` and that carry physical ``bounds``
are fitted (:data:`FREE_PARAMETERS`, a chosen subset: the ones the wobble, weave and
Nyquist targets depend on); known values never move.  The optimiser is
``scipy.optimize.least_squares`` (trust-region reflective, box bounds) on the fit
residuals of :func:`synth.calibration.measure.fit_residuals` (the study's published targets (docs/problem.md), including
the feasibility of the nominal damper on a subset of Ω), in normalised coordinates
``u = (p − lo)/(hi − lo)`` ∈ [0, 1].  The mode picks make the residuals piecewise
smooth, so the Jacobian is a forward difference with a finite step (2 % of each range),
evaluated in parallel worker processes.
"""

from __future__ import annotations

import copy
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from scipy.optimize import least_squares

from synth.calibration import parameter_set as ps
from synth.calibration.linear_models import PlantEvaluator
from synth.calibration.measure import FIT_SPEEDS, TARGETS, fit_residuals, measure
from synth.errors import ParameterError, SynthError
from synth.calibration.measure import FEASIBILITY_COUNT

#: Estimated values fitted by default (provenance paths).
FREE_PARAMETERS = (
    "compliances.frame_twist_stiffness_Nm_per_rad",
    "compliances.frame_twist_damping_Nms_per_rad",
    "inertias_kgm2.front_steer_body.Ixx",
    "inertias_kgm2.front_steer_body.Izz",
    "inertias_kgm2.main_frame.Ixx",
    "inertias_kgm2.main_frame.Izz",
    "points_m.p8_centre_of_mass_main_frame.z",
    "points_m.p8_centre_of_mass_main_frame.x",
    "inertias_kgm2.front_wheel_spin_Iyy",
    "tyres_motorcycle_magic_formula.relaxation_scale.front",
    "tyres_motorcycle_magic_formula.relaxation_scale.rear",
    "aerodynamics.drag_area_CDA_m2",
    "aerodynamics.lift_area_CLA_m2",
    "points_m.p1_aerodynamic_centre_of_pressure.z",
    "compliances.rider_upper_body_lean_damping_Nms_per_rad",
)
#: Estimated values fitted since plant v2 (issue 18) to the study's damper-only results
#: (:func:`synth.calibration.damper_fit.damper_residuals`), with the stiff restraint.
DAMPER_FIT_PARAMETERS = (
    "tyres_motorcycle_magic_formula.relaxation_scale.front",
    "tyres_motorcycle_magic_formula.relaxation_scale.rear",
    "compliances.frame_twist_stiffness_Nm_per_rad",
    "compliances.frame_twist_damping_Nms_per_rad",
    "inertias_kgm2.front_steer_body.Izz",
    "inertias_kgm2.front_steer_body.Ixx",
    "inertias_kgm2.front_wheel_spin_Iyy",
    "points_m.p8_centre_of_mass_main_frame.z",
    "points_m.p8_centre_of_mass_main_frame.x",
    "inertias_kgm2.main_frame.Ixx",
    "inertias_kgm2.main_frame.Izz",
    "inertias_kgm2.rear_wheel_spin_Iyy",
    "compliances.rider_upper_body_lean_damping_Nms_per_rad",
)
#: Finite-difference step in normalised coordinates.
STEP = 0.02


def bounds_of(layout: dict[str, Any], paths: Sequence[str]) -> np.ndarray:
    """(n, 2) bounds of the free values; raises :class:`ParameterError` for a value that
    is not estimated/calibrated or has no bounds."""
    out = []
    for path in paths:
        info = layout["provenance"].get(path)
        if info is None or info["status"] == "known":
            raise ParameterError(f"parameter '{path}': only estimated values may be fitted")
        if "bounds" not in info:
            raise ParameterError(f"parameter '{path}': has no physical bounds to fit within")
        out.append(info["bounds"])
    return np.array(out, dtype=float)


def apply(layout: dict[str, Any], paths: Sequence[str], values: Sequence[float]) -> dict[str, Any]:
    """A copy of ``layout`` with ``values`` at ``paths`` and the derived values redone."""
    out = copy.deepcopy(layout)
    for path, value in zip(paths, values):
        ps.set_path(out, path, float(value))
    ps.update_derived(out)
    return out


def _residual_count(speeds: Sequence[float]) -> int:
    """Number of fit residuals (see :func:`synth.calibration.measure.fit_residuals`)."""

    n = len(speeds)
    return n + sum(1 for v in speeds if v <= 22.0 or v >= 28.0) + 9 + FEASIBILITY_COUNT


def residuals_of(layout: dict[str, Any], speeds: Sequence[float] = FIT_SPEEDS) -> np.ndarray:
    """Fit residuals of a layout (an impossible trim costs 10 per residual)."""
    try:
        return fit_residuals(measure(PlantEvaluator(ps.parameters_of(layout)), speeds))
    except SynthError:
        return np.full(_residual_count(speeds), 10.0)


def scaled_targets_of(layout: dict[str, Any], speeds: Sequence[float] = FIT_SPEEDS) -> np.ndarray:
    """Measured value / tolerance of every :data:`~synth.calibration.measure.TARGETS`
    (NaN where it cannot be measured), for the report's sensitivity Jacobian."""
    try:
        values = measure(PlantEvaluator(ps.parameters_of(layout)), speeds).values
    except SynthError:
        return np.full(len(TARGETS), np.nan)
    return np.array([values.get(t.name, np.nan) / t.tolerance for t in TARGETS])


def _residuals_at(args) -> np.ndarray:
    layout, paths, values, function = args
    return function(apply(layout, paths, values))


@dataclass
class CalibrationResult:
    """Outcome of :func:`calibrate` (values in physical units)."""

    paths: tuple[str, ...]
    bounds: np.ndarray
    start: np.ndarray
    fitted: np.ndarray
    residuals_start: np.ndarray
    residuals_fitted: np.ndarray
    jacobian: np.ndarray          # d residual / d normalised parameter at the fit
    evaluations: int
    message: str
    history: list = field(default_factory=list)


class _Problem:
    def __init__(self, layout, paths, workers, verbose=False, function=residuals_of):
        self.layout, self.paths, self.verbose, self.function = layout, tuple(paths), verbose, function
        self.bounds = bounds_of(layout, paths)
        self.span = self.bounds[:, 1] - self.bounds[:, 0]
        self.pool = ProcessPoolExecutor(workers) if workers > 1 else None
        self.cache: dict[bytes, np.ndarray] = {}
        self.history: list = []

    def physical(self, u):
        return self.bounds[:, 0] + np.clip(u, 0.0, 1.0) * self.span

    def _many(self, us):
        todo = [u for u in us if u.tobytes() not in self.cache]
        args = [(self.layout, self.paths, self.physical(u), self.function) for u in todo]
        results = list(self.pool.map(_residuals_at, args)) if self.pool else [_residuals_at(a) for a in args]
        for u, r in zip(todo, results):
            self.cache[u.tobytes()] = r
        return [self.cache[u.tobytes()] for u in us]

    def fun(self, u):
        r = self._many([np.asarray(u, float)])[0]
        self.history.append(float(0.5 * r @ r))
        if self.verbose:
            print(f"calibrate: evaluation {len(self.history)} cost {self.history[-1]:.4g} "
                  f"u {np.round(u, 3).tolist()}", file=sys.stderr, flush=True)
        return r

    def jac(self, u):
        u = np.asarray(u, float)
        steps = [u.copy() for _ in u]
        h = np.where(u + STEP <= 1.0, STEP, -STEP)
        for j, s in enumerate(steps):
            s[j] += h[j]
        f0 = self._many([u])[0]
        cols = self._many(steps)
        return np.stack([(c - f0) / h[j] for j, c in enumerate(cols)], axis=1)

    def close(self):
        if self.pool:
            self.pool.shutdown()


def calibrate(layout: dict[str, Any], paths: Sequence[str] = FREE_PARAMETERS, max_evaluations: int = 20,
              workers: int | None = None, verbose: bool = False, function=residuals_of) -> CalibrationResult:
    """Fit ``paths`` of ``layout`` (starting from its values) to :data:`TARGETS`.

    ``max_evaluations`` bounds the optimiser's residual evaluations (each Jacobian costs
    ``len(paths)`` more, run on ``workers`` processes, default ``min(2, cpu count)``).
    """
    workers = workers or min(2, os.cpu_count() or 1)
    problem = _Problem(layout, paths, workers, verbose, function)
    try:
        start = np.array([ps.get_path(layout, p) for p in paths], dtype=float)
        u0 = (start - problem.bounds[:, 0]) / problem.span
        r0 = problem.fun(u0)
        fit = least_squares(problem.fun, u0, jac=problem.jac, bounds=(0.0, 1.0), method="trf",
                            x_scale=1.0, max_nfev=max_evaluations, xtol=1e-4, ftol=1e-4)
        jac = problem.jac(fit.x)
        return CalibrationResult(
            paths=tuple(paths), bounds=problem.bounds, start=start, fitted=problem.physical(fit.x),
            residuals_start=r0, residuals_fitted=problem.fun(fit.x), jacobian=jac,
            evaluations=int(fit.nfev), message=str(fit.message), history=problem.history)
    finally:
        problem.close()


def multistart(layout: dict[str, Any], paths: Sequence[str] = FREE_PARAMETERS, starts: int = 1,
               seed: int = 0, max_evaluations: int = 20, workers: int | None = None,
               verbose: bool = False, function=residuals_of) -> CalibrationResult:
    """:func:`calibrate` from the layout's values and from ``starts − 1`` Latin-hypercube
    points of the bounds (fixed ``seed``); the result with the lowest fitted cost wins
    (its ``start`` is the layout's values, so provenance keeps the estimates)."""
    from scipy.stats import qmc

    best = calibrate(layout, paths, max_evaluations, workers, verbose, function)
    bounds = bounds_of(layout, paths)
    if starts > 1:
        sample = qmc.LatinHypercube(d=len(paths), seed=seed).random(starts - 1)
        for u in sample:
            trial_layout = apply(layout, paths, bounds[:, 0] + u * (bounds[:, 1] - bounds[:, 0]))
            trial = calibrate(trial_layout, paths, max_evaluations, workers, verbose, function)
            if 0.5 * trial.residuals_fitted @ trial.residuals_fitted < 0.5 * best.residuals_fitted @ best.residuals_fitted:
                trial.start, trial.residuals_start = best.start, best.residuals_start
                trial.message = f"best of {starts} starts (Latin hypercube, seed {seed}): {trial.message}"
                best = trial
    return best


def calibrated_layout(layout: dict[str, Any], result: CalibrationResult) -> dict[str, Any]:
    """``layout`` with the fitted values, their status ``calibrated`` and the starting
    estimates kept in the provenance."""
    out = apply(layout, result.paths, result.fitted)
    for path, start in zip(result.paths, result.start):
        info = out["provenance"][path]
        info["starting_estimate"] = float(info.get("starting_estimate", start))
        info["status"] = "calibrated"
        info["source"] = "synth.calibration (least-squares fit to the spec's targets)"
    return out
