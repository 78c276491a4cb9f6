"""Convex J_f design at the study's grid size (560 trims): SC-5 and degree 6.

Plants: the synthetic *test* plant on Ω = 16 rolls × 35 speeds (the CLI's
``--plant synthetic``) and, when present, the shipped calibrated plant (560 trims, 23
states).  Targets (issue 7, on 2 cores): SC-5 by the convex method ≤ 10 s and never
worse than SQP; degree 6 directly ≤ 60 s and within 0.5 % of the order curve's degree 6
(the curve is computed only in the full run).  Rows record wall-clock medians and the
process CPU time (user + sys, all threads) of the same calls, since the machine is shared
and wall time is inflated by load.  Baseline for SC-5: the criteria engineer's SQP
(:func:`synth.design.sqp.optimize_network` with its default starts, ``n_random=0``) on
the same problem in the same run, timed once; the cold row runs the convex method without
it, the warm row from it.  Every row also reports J_f, the number of steps, the median
per-step solver time and the active constraint counts (the constraint-generation working
set, out of 56,000 performance pairs).
"""

from __future__ import annotations

import statistics
import time

from benchmarks.timing import row
from synth.design.convex import optimize_convex, order_bound
from synth.design.convex.bound import DIRECT
from synth.design.sqp import optimize_network
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, FrequencyResponseSet
from synth.plant.synthetic import synthetic_grid


def _timed(fn, repeats: int):
    times, cpu, out = [], [], None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    times.sort()
    spread = times[-1] - times[0] if len(times) > 1 else 0.0
    return statistics.median(times), spread, statistics.median(cpu), out


def _step_stats(result) -> dict:
    steps = result.steps
    return {"J": result.J, "steps": len(steps),
            "step_solve_median_s": statistics.median(s.solve_s for s in steps) if steps else None,
            "active_max": max((s.active for s in steps), default=0),
            "active_stability_max": max((s.active_stability for s in steps), default=0),
            "per_step": [{"solve_s": round(s.solve_s, 4), "active": s.active,
                          "active_stability": s.active_stability, "J": s.J} for s in steps]}


def run(quick: bool) -> list[dict]:
    grid = synthetic_grid(PAPER_ROLLS_DEG, PAPER_SPEEDS)
    fr = FrequencyResponseSet.from_grid(grid)
    rows = _rows(grid, fr, "560 trims (synthetic)", quick)
    from synth.design.plant_source import PlantNotAvailableError, load_plant
    try:
        grid, fr = load_plant(None)
    except PlantNotAvailableError:
        return rows
    return rows + _rows(grid, fr, f"shipped plant ({len(grid)} trims, {grid.state_count} "
                                  "states)", quick)


def _rows(grid, fr, size: str, quick: bool) -> list[dict]:
    repeats = 1 if quick else 3
    rows = []
    # SC-5's SQP (default starts: nine network optima first) takes minutes on the shipped
    # plant; it is the J baseline of the SC-5 rows, timed once.
    t_sqp, _, cpu_sqp, sqp = _timed(
        lambda: optimize_network("SC-5", grid, fr, "Jf", n_random=0), 1)
    t_cvx, s_cvx, cpu_cvx, cvx = _timed(lambda: optimize_convex("SC-5", grid, fr, sqp=None),
                                        repeats)
    rows.append(row(f"convex SC-5 J_f (cold starts, no SQP), {size}", t_cvx, s_cvx, repeats,
                    "≤ 10 s on 2 cores and J ≤ J_SQP",
                    t_cvx <= 10.0 and cvx.J <= sqp.J * (1 + 1e-9), baseline_median_s=t_sqp,
                    cpu_s=cpu_cvx, J_sqp=sqp.J, J_sqp_time_s=t_sqp, J_sqp_cpu_s=cpu_sqp,
                    not_worse_than_sqp=cvx.J <= sqp.J * (1 + 1e-9), **_step_stats(cvx)))
    t_w, s_w, cpu_w, cvw = _timed(lambda: optimize_convex("SC-5", grid, fr, sqp=sqp), repeats)
    rows.append(row(f"convex SC-5 J_f warm-started from SQP (+ own starts), {size}", t_w, s_w,
                    repeats, "≤ 10 s and J ≤ J_SQP",
                    t_w <= 10.0 and cvw.J <= sqp.J * (1 + 1e-9),
                    baseline_median_s=t_sqp, cpu_s=cpu_w, J_sqp=sqp.J,
                    J_sqp_time_s=t_sqp, J_sqp_cpu_s=cpu_sqp, **_step_stats(cvw)))
    # degree 6 directly, as `synth bound --order 6` runs it (the chain of degrees with the
    # cheaper settings); the full run also computes the curve (the CLI's --curve: SQP SC-5
    # and SC-2..SC-4 starts, minutes) for the J check, --quick compares with nothing
    t6, s6, cpu6, r6 = _timed(lambda: order_bound(grid, fr, range(1, 7), **DIRECT), 1)
    direct = r6.points[-1]
    J_curve = None
    if not quick:
        J_curve = order_bound(grid, fr, range(1, 7)).points[-1]["J"]
    good = J_curve is None or direct["J"] <= J_curve * 1.005
    steps = direct["steps"]
    rows.append(row(f"convex degree-6 PR J_f directly (chain 1..6, cheap settings), {size}",
                    t6, s6, 1, "≤ 60 s on 2 cores and J ≤ 1.005 J_curve(6)",
                    t6 <= 60.0 and good, baseline_median_s=None, cpu_s=cpu6,
                    J=direct["J"], J_curve=J_curve,
                    chain=[{"order": p["order"], "J": p["J"], "time_s": p["time_s"]}
                           for p in r6.points],
                    steps=len(steps),
                    step_solve_median_s=(statistics.median(x["solve_s"] for x in steps)
                                         if steps else None),
                    active_max=max((x["active"] for x in steps), default=0),
                    per_step=[{"solve_s": round(x["solve_s"], 4), "active": x["active"],
                               "active_stability": x["active_stability"], "J": x["J"]}
                              for x in steps]))
    return rows
