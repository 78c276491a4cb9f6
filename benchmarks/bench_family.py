"""Robust designs over a machine family (issue 19): grid builds, robust SQP and convex
design over 9 variants × 560 trims, out-of-sample validation on 1 and 2 workers, and the
peak memory of the 5040-model problem.

The design rows run in a child process (``python -c``) so that their peak resident memory
(``ru_maxrss``) is the family problem's own, not the benchmark runner's.  The variants'
grids come from the disk cache (built first if absent; that build is timed as its own
row).  The validation rows build every machine's grid cold (a fresh cache folder), as the
issue asks ("grid builds included"); quick mode uses 4 machines and projects 100.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.timing import row

ROOT = Path(__file__).resolve().parent.parent

_CHILD = r"""
import json, resource, sys, time
from synth.family.problem import family_problem
what = sys.argv[1]
fam = family_problem(None, workers=2)
t0 = time.perf_counter()
if what == "sqp":
    from synth.design.sqp import optimize_network
    res = optimize_network("SC-2", fam.problem, None, "Jf", n_random=4, raise_if_infeasible=False)
    params = dict(res.params); J = res.J
else:
    from synth.design.convex import optimize_convex
    res = optimize_convex("SC-5", fam.problem, None, "Jf", sqp=None)
    d = res.to_dict(); J = d.get("J"); params = d.get("params") or {}
seconds = time.perf_counter() - t0
rep = fam.report(params, "SC-2", "Jf") if what == "sqp" else None
stable = bool(res.stable) if what == "sqp" else None
print(json.dumps({"seconds": seconds, "J": J, "models": len(fam), "stable": stable,
                  "inadmissible": None if rep is None else rep["inadmissible"],
                  "worst_variant": None if rep is None else rep["worst_variant"],
                  "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def _child(what: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", _CHILD, what], capture_output=True, text=True,
                         env=env, cwd=ROOT, check=True, timeout=1500)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _build_rows() -> list[dict]:
    from synth.family import load_family
    from synth.family.problem import family_problem

    t0 = time.perf_counter()
    fam = family_problem(load_family(), workers=2)
    wall = time.perf_counter() - t0
    cold = [b.seconds for b in fam.builds if not b.cached]
    out = [row("family: 9 design variants' grids (560 trims each) built or read, 2 processes",
               wall, 0.0, 1, "informational", True, cold_builds=len(cold),
               seconds_per_cold_build=(sum(cold) / len(cold)) if cold else None)]
    return out


def _validation_rows(quick: bool) -> list[dict]:
    from synth.family import load_family
    from synth.family.validation import Design, validate

    family = load_family()
    n = 4 if quick else 100
    designs = [Design("damper", "c", {"c": 6.944}),
               Design("SC-2", "SC-2", {"k": 426.03, "c": 12.13, "b": 0.1562})]
    times = {}
    per_machine = {}
    for workers, seed in ((1, 101), (2, 101)):
        with tempfile.TemporaryDirectory() as tmp:
            old = os.environ.get("SYNTH_CACHE_DIR")
            codegen = Path(old or Path.home() / ".cache" / "synth") / "codegen"
            os.environ["SYNTH_CACHE_DIR"] = tmp
            if codegen.exists():                       # the derived kinematics, not the grids
                os.symlink(codegen, Path(tmp) / "codegen")
            try:
                res = validate(family, designs, n=n, seed=seed, workers=workers)
            finally:
                if old is None:
                    os.environ.pop("SYNTH_CACHE_DIR", None)
                else:
                    os.environ["SYNTH_CACHE_DIR"] = old
        times[workers] = res.wall_s
        per_machine[workers] = float(res.seconds.mean())
    from benchmarks.bench_search import parallel_ceiling
    ceiling = parallel_ceiling()["ceiling"]            # the machine's own 2-process ceiling
    speedup = times[1] / times[2]
    projected = per_machine[2] * 100 / 2
    return [
        row(f"family: out-of-sample validation of {n} machines (cold grid builds included), "
            "1 process", times[1], 0.0, 1, "informational", True,
            seconds_per_machine=per_machine[1]),
        row(f"family: out-of-sample validation speed-up, 2 workers vs 1 ({n} machines)",
            times[2], 0.0, 1, "≥ 1.8×", speedup >= 1.8, baseline_median_s=times[1],
            seconds_per_machine=per_machine[2],
            projected_100_machines_2_workers_s=projected, machine_parallel_ceiling=ceiling,
            load_1min=os.getloadavg()[0]),
    ]


def run(quick: bool) -> list[dict]:
    rows = _build_rows()
    sqp = _child("sqp")
    # the optimiser's default starts (hand + 4 random, as `synth optimize --plant-family`):
    # on plant v3 the hand start alone ends inadmissible on the union
    rows.append(row("family: robust SQP of SC-2 on J_f over 9 variants (5040 models), hand "
                    "+ 4 random starts", sqp["seconds"], 0.0, 1, "≤ 60 s",
                    sqp["seconds"] <= 60 and sqp["stable"],
                    J=sqp["J"], inadmissible=sqp["inadmissible"], worst_variant=sqp["worst_variant"]))
    rows.append(row("family: peak memory of the 5040-model problem with robust SQP, in MiB (not s)",
                    sqp["peak_mib"], 0.0, 1, "< 2 GiB", sqp["peak_mib"] < 2048))
    try:
        cvx = _child("convex")
        rows.append(row("family: convex SC-5 on J_f over 9 variants (5040 models)",
                        cvx["seconds"], 0.0, 1, "≤ 90 s", cvx["seconds"] <= 90, J=cvx["J"],
                        peak_mib=cvx["peak_mib"]))
        rows.append(row("family: peak memory of the 5040-model problem with convex SC-5, in "
                        "MiB (not s)", cvx["peak_mib"], 0.0, 1, "< 2 GiB", cvx["peak_mib"] < 2048))
    except subprocess.CalledProcessError as exc:
        tail = (exc.stderr or "").strip().splitlines()[-1:] or ["?"]
        rows.append(row("family: convex SC-5 on J_f over 9 variants (5040 models)",
                        float("nan"), 0.0, 1, "≤ 90 s", False, error=tail[0]))
    rows += _validation_rows(quick)
    return rows
