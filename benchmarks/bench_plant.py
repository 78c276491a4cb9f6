"""Plant engine: trim + linearisation, eigenvalues, and the 560-point grid build.

Baseline of the linearisation: what a user would write — central differences of the same
nonlinear right-hand side, one perturbed state or input per call
(:func:`central_difference_jacobians`); the same run checks that the complex-step
Jacobians agree with it within its truncation error (:data:`FD_RTOL`).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from benchmarks.timing import cpu_median, measure, row
from synth.plant import Plant, linearize
from synth.plant.linear import jacobians

#: Relative step of the central differences (of each value, at least 1 in its units).
FD_STEP = 1e-6
#: Agreement required of the complex step with central differences: their truncation
#: error is O(h² f‴), about 1e-7 relative at FD_STEP; rounding adds about ε/h = 1e-10.
FD_RTOL = 1e-5


def central_difference_jacobians(model, x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """[∂f/∂x, ∂f/∂w] by central differences, one model call per perturbation."""
    n, values = model.n_x, np.concatenate([x, w])
    columns = []
    for j in range(values.size):
        h = FD_STEP * max(1.0, abs(values[j]))
        up, down = values.copy(), values.copy()
        up[j] += h
        down[j] -= h
        f_up = model.rhs(up[:n, None], up[n:, None])[:, 0]
        f_down = model.rhs(down[:n, None], down[n:, None])[:, 0]
        columns.append((f_up - f_down) / (2 * h))
    return np.column_stack(columns)


def linearisation_row(plant: Plant, repeats: int) -> dict:
    """Complex-step Jacobians at one trim against the central-difference loop."""
    trim = plant.trim(30.0, 20.0)
    model, x, w = plant.model, trim.x, trim.w
    t, spread = measure(lambda: jacobians(model, x, w), repeats)
    t_fd, _ = measure(lambda: central_difference_jacobians(model, x, w), repeats)
    exact = np.hstack(jacobians(model, x, w))
    peak = np.max(np.abs(exact), axis=0)
    error = float(np.max(np.abs(central_difference_jacobians(model, x, w) - exact)
                         / np.maximum(peak, 1e-9 * peak.max())))
    return row(f"linearisation at one trim (30 deg, 20 m/s; {model.n_x} states, {w.size} inputs): "
               "complex step vs a central-difference loop", t, spread, repeats,
               f"faster than central differences and equal to them within {FD_RTOL:g} relative",
               t < t_fd and error <= FD_RTOL, t_fd, max_relative_difference=error)


def _continuation_step(plant: Plant, roll_from: float, roll_to: float, speed: float):
    """One grid step: Newton from the neighbouring trim, then linearize."""
    start = plant.trim(roll_from, speed)
    guess = plant.solver._pack(start.x, start.w)
    def step():
        y, res, it = plant.solver.newton(guess, np.radians(roll_to), speed)
        trim = plant.solver._finish(y, roll_to, speed, res, it)
        return linearize(plant.model, trim)
    return step


def _cold_grid_seconds(params: str = "sl2001") -> float:
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, SYNTH_CACHE_DIR=cache)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "synth", "plant", "build", "--params", params,
                        "--grid", "paper", "--workers", "2", "--json"], check=True, env=env,
                       capture_output=True)
        return time.perf_counter() - t0


def run(quick: bool) -> list[dict]:
    plant = Plant("sl2001")
    repeats = 5 if quick else 15
    rows = []
    steps = [(0.0, 3.0, 20.0), (27.0, 30.0, 20.0), (42.0, 45.0, 9.0), (12.0, 15.0, 75.0)]
    times = [measure(_continuation_step(plant, *s), repeats)[0] for s in steps]
    cpu = float(np.median([cpu_median(_continuation_step(plant, *s), repeats) for s in steps]))
    t = float(np.median(times))
    rows.append(row("trim + linearisation, one grid step (Newton from the neighbour)", t,
                    float(np.ptp(times)), repeats, "≤ 50 ms median (generated code cached)", t <= 0.05,
                    cpu_s=cpu, load_average=os.getloadavg()[0]))
    rows.append(linearisation_row(plant, repeats))
    fresh = Plant("sl2001")
    t_single, sp = measure(lambda: (fresh._upright.clear(), fresh.linear_model(30.0, 20.0)), 3)
    rows.append(row("trim from scratch (upright → 30 deg continuation) + linearisation", t_single,
                    sp, 3, "informational", True))
    A = plant.linear_model(30.0, 20.0).A
    t_eig, sp = measure(lambda: np.linalg.eigvals(A), 50)
    rows.append(row("eigenvalues of one linear model (23 states)", t_eig, sp, 50, "≤ 1 ms", t_eig <= 1e-3))
    # Always the real cold build (fresh cache: derivation, C compile, 560 trims): a warm
    # subset extrapolated to 560 points would not measure what the target states.
    t_cold = _cold_grid_seconds()
    rows.append(row("paper grid (560 points) cold on 2 workers, incl. code generation",
                    t_cold, 0.0, 1, "≤ 60 s cold on 2 cores", t_cold <= 60))
    # issue 18: the shipped calibrated machine's grid (its own trims: 45 deg at 7 m/s)
    t_shipped = _cold_grid_seconds("gsxr1000")
    rows.append(row("paper grid (560 points) of the shipped plant (gsxr1000, plant v3) cold on "
                    "2 workers, incl. code generation", t_shipped, 0.0, 1,
                    "≤ 60 s cold on 2 cores", t_shipped <= 60))
    return rows
