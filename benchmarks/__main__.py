"""Run every benchmark module and write benchmarks/results.json and benchmarks/results.md.

Each ``bench_*.py`` module exposes ``run(quick) -> list of rows`` (schema:
:data:`ROW_KEYS`, built by :func:`benchmarks.timing.row`).  The runner checks each row's
schema, records the machine (CPU, BLAS, load average before and after: a loaded machine
inflates every time), lists which of the issue's benchmark areas (:data:`AREAS`) have
rows, and reports every target as met or not met.  :data:`TARGETS` lists the speed
targets the other issues state; :func:`target_coverage` finds the rows that check each one
and flags a stated target that no row checks ("no row").
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import pkgutil
import platform
import sys
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent

ROW_KEYS = ("name", "median_s", "spread_s", "repeats", "baseline_median_s", "ratio", "target",
            "met")

#: Benchmark areas the project promises (issue 10), with the module that measures each.
AREAS = {
    "plant build": "bench_plant",
    "frequency-cache / plant load": "bench_calibration",
    "J_f and J_t evaluation": "bench_design",
    "SQP": "bench_design",
    "convex design": "bench_convex",
    "enumeration": "bench_topologies",
    "realisation": "bench_realize",
    "search throughput": "bench_search",
    "network admittances": "bench_networks",
    "robust designs (machine family)": "bench_family",
}


#: Speed targets stated by the other issues: (issue, target as stated, module, words every
#: checking row's name holds, fragment its target holds).  Kept next to AREAS so a target
#: that no benchmark checks shows up as "no row" in the coverage table.
TARGETS = (
    ("6", "J_f of one parameter vector over the grid ≤ 1 ms", "bench_design", ("J_f", "one"),
     "≤ 1 ms"),
    ("6", "J_f of 100 vectors batched ≤ 20 ms", "bench_design", ("J_f", "100", "batched"),
     "≤ 20 ms"),
    ("6", "J_t ≤ 30 ms", "bench_design", ("J_t",), "≤ 30 ms"),
    ("6", "one SQP optimisation ≤ 30 s on 2 cores", "bench_design", ("SQP",), "≤ 30 s"),
    ("6", "one SQP optimisation ≤ 30 s: SC-5 on the shipped plant", "bench_design",
     ("SQP", "SC-5", "shipped"), "≤ 30 s"),
    ("6", "J_f ≥ 100× faster than a python-control loop", "bench_design", ("J_f",), "≥ 100×"),
    ("7", "SC-5 by the convex method ≤ 10 s on 2 cores", "bench_convex", ("convex", "SC-5"),
     "≤ 10 s"),
    ("7", "degree 6 (convex) ≤ 60 s", "bench_convex", ("degree-6",), "≤ 60 s"),
    ("8", "any biquadratic realised and verified by Bott–Duffin ≤ 50 ms", "bench_realize",
     ("Bott–Duffin", "biquadratic"), "≤ 50 ms"),
    ("8", "catalogue search over all networks ≤ 6 elements ≤ 30 s", "bench_realize",
     ("catalogue", "≤ 6"), "≤ 30 s"),
    ("9", "all series-parallel networks ≤ 5 elements optimised in ≤ 10 min on 2 cores",
     "bench_search", ("≤ 5",), "≤ 10 min"),
    ("9", "≤ 6 elements in ≤ 45 min", "bench_search", ("≤ 6",), "≤ 45 min"),
    ("9", "speed-up with 2 workers ≥ 1.8×", "bench_search", ("speed-up",), "≥ 1.8×"),
    ("9", "throughput in topologies per minute recorded", "bench_search", ("throughput",),
     "topologies per minute"),
    ("18", "the shipped plant's 560-trim build ≤ 60 s cold on 2 cores", "bench_plant",
     ("shipped plant", "cold"), "≤ 60 s"),
    ("19", "robust SQP of SC-2 on J_f over 9 variants ≤ 60 s on 2 cores", "bench_family",
     ("robust SQP", "SC-2"), "≤ 60 s"),
    ("19", "convex SC-5 over 9 variants ≤ 90 s", "bench_family", ("convex SC-5", "9 variants"),
     "≤ 90 s"),
    ("19", "out-of-sample validation speed-up with 2 workers ≥ 1.8×", "bench_family",
     ("out-of-sample", "speed-up"), "≥ 1.8×"),
    ("19", "peak memory for 5040 models < 2 GiB", "bench_family", ("peak memory", "5040"),
     "< 2 GiB"),
)


def _norm(text) -> str:
    return " ".join(str(text or "").split())


def target_coverage(rows: list[dict], errors: dict[str, str], chosen: list[str]) -> list[dict]:
    """Per stated target (:data:`TARGETS`): the rows that check it and how many met it;
    status "met", "not met" (some row missed it), "no row" (nothing checks it: a gap),
    "module failed" or "not run (--only)"."""
    out = []
    for issue, stated, module, words, fragment in TARGETS:
        mine = [r for r in rows if r.get("module") == module
                and all(w in _norm(r.get("name")) for w in words)
                and _norm(fragment) in _norm(r.get("target"))]
        met = sum(bool(r.get("met")) for r in mine)
        status = ("module failed" if module in errors and not mine else
                  "not run (--only)" if module not in chosen else
                  "no row" if not mine else "met" if met == len(mine) else "not met")
        out.append({"issue": issue, "target": stated, "module": module, "status": status,
                    "rows": [r.get("name") for r in mine], "met": met,
                    "not_met": len(mine) - met})
    return out


def machine_info() -> dict:
    import numpy as np
    import scipy

    info = {"python": sys.version.split()[0], "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
            "numpy": np.__version__, "scipy": scipy.__version__}
    if hasattr(os, "getloadavg"):
        info["load_average_1_5_15min"] = [round(x, 2) for x in os.getloadavg()]
    try:
        from threadpoolctl import threadpool_info
        info["blas"] = [{k: d.get(k) for k in ("internal_api", "version", "num_threads",
                                               "architecture")} for d in threadpool_info()]
    except Exception:  # threadpoolctl is optional
        pass
    for var in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OMP_NUM_THREADS"):
        if var in os.environ:
            info[var] = os.environ[var]
    return info


def discover() -> list[str]:
    return sorted(m.name for m in pkgutil.iter_modules([str(HERE)]) if m.name.startswith("bench_"))


def schema_problems(r: dict) -> list[str]:
    """What is wrong with a row (missing keys, non-numeric times); empty when fine."""
    problems = [f"missing {k!r}" for k in ROW_KEYS if k not in r]
    for k in ("median_s", "spread_s"):
        if k in r and not isinstance(r[k], (int, float)):
            problems.append(f"{k} is not a number")
    return problems


def coverage(rows: list[dict], errors: dict[str, str], modules: list[str],
             chosen: list[str]) -> list[dict]:
    """Per area: the module, whether it ran, how many rows it produced, met / not met."""
    out = []
    for area, module in AREAS.items():
        mine = [r for r in rows if r.get("module") == module]
        status = ("error" if module in errors else "measured" if mine else
                  "no benchmark module" if module not in modules else
                  "not run (--only)" if module not in chosen else "no rows")
        out.append({"area": area, "module": module, "status": status, "rows": len(mine),
                    "met": sum(bool(r.get("met")) for r in mine),
                    "not_met": sum(not r.get("met") for r in mine)})
    return out


def _fmt_s(x) -> str:
    return "" if x is None else f"{x:.4g}"


#: Row fields that say what a missed target was up against (shown under "Not met").
CONTEXT_KEYS = ("machine_parallel_ceiling", "load_1min", "load_average",
                "load_average_before_after", "cpu_s", "J", "J_sqp")


def _not_met_context(rows: list[dict]) -> list[str]:
    """A line per missed row with the fields of :data:`CONTEXT_KEYS` it carries: e.g. a
    2-worker speed-up next to the machine's own 2-process ceiling measured in the same run."""
    missed = [r for r in rows if not r["met"]]
    if not missed:
        return []
    lines = ["", "## Not met: what each missed row was up against", "",
             "machine_parallel_ceiling: a pure-numpy job's speed-up on 2 processes against 1, "
             "measured in the same run before and after (no 2-worker speed-up can exceed it); "
             "load: the 1-minute load average (above the CPU count, times are inflated).", ""]
    for r in missed:
        ctx = {k: r[k] for k in CONTEXT_KEYS if r.get(k) is not None}
        shown = "; ".join(f"{k} {json.dumps(v, default=str)}" for k, v in ctx.items()) or "—"
        lines.append(f"- {r.get('module', '').removeprefix('bench_')}: {r['name']}: {shown}")
    return lines


def to_markdown(results: dict) -> str:
    rows = results["rows"]
    met = sum(bool(r["met"]) for r in rows)
    lines = ["# Benchmarks", "", f"Generated {results['generated']} by `python -m benchmarks"
             f"{' --quick' if results['quick'] else ''}` in {results['elapsed_s']:.0f} s. "
             f"Targets met: {met} of {len(rows)} rows"
             + (f"; {len(results['errors'])} module(s) failed" if results["errors"] else "") + "."
             + (f" Re-run at {results['rerun']['generated']} "
                f"(`--only {' --only '.join(m.removeprefix('bench_') for m in results['rerun']['modules'])}"
                f" --splice`, {results['rerun']['elapsed_s']:.0f} s): {results['rerun']['why']}."
                if results.get("rerun") else ""),
             "", "Times are medians over the repeats; spread is the interquartile range (the "
             "full range below 4 repeats); ratio = baseline / ours, the baseline being the "
             "straightforward implementation measured in the same run.", "",
             "| module | benchmark | median (s) | spread (s) | repeats | baseline (s) | ratio | "
             "target | met |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ratio = "" if r.get("ratio") is None else f"{r['ratio']:.3g}×"
        lines.append(f"| {r.get('module', '').removeprefix('bench_')} | {r['name']} | "
                     f"{_fmt_s(r['median_s'])} | {_fmt_s(r['spread_s'])} | {r['repeats']} | "
                     f"{_fmt_s(r.get('baseline_median_s'))} | {ratio} | {r['target']} | "
                     f"{'met' if r['met'] else '**not met**'} |")
    for name, err in results["errors"].items():
        lines.append(f"| {name.removeprefix('bench_')} | error: {err.strip().splitlines()[-1]} "
                     "| | | | | | | **not met** |")
    lines += ["", "## Coverage of the benchmark areas", "",
              "| area | module | status | rows | met | not met |", "|---|---|---|---|---|---|"]
    for c in results["coverage"]:
        lines.append(f"| {c['area']} | `{c['module']}` | {c['status']} | {c['rows']} | "
                     f"{c['met']} | {c['not_met']} |")
    lines += ["", "## Targets stated by the other issues", "",
              "Each target as its issue states it, the rows that check it, and whether they "
              "met it; \"no row\" is a target no benchmark checks yet.", "",
              "| issue | target | module | status | rows met / checking |",
              "|---|---|---|---|---|"]
    for t in results.get("targets", []):
        lines.append(f"| {t['issue']} | {t['target']} | `{t['module']}` | "
                     f"{'**' + t['status'] + '**' if t['status'] != 'met' else 'met'} | "
                     f"{t['met']} / {len(t['rows'])} |")
    lines += _not_met_context(rows)
    if results["schema_problems"]:
        lines += ["", "## Rows with schema problems", ""]
        lines += [f"- {name}: {', '.join(p)}" for name, p in results["schema_problems"].items()]
    lines += ["", "## Machine", "", "Load average before the run "
              f"{results['machine'].get('load_average_1_5_15min')}, after "
              f"{results.get('load_after')} (1, 5, 15 min; more than the CPU count means the "
              "times are inflated by other work).", "", "```",
              json.dumps(results["machine"], indent=2), "```", ""]
    return "\n".join(lines)


def run_modules(names: list[str], quick: bool) -> tuple[list[dict], dict[str, str], dict]:
    rows, errors, problems = [], {}, {}
    for name in names:
        print(f"== {name}", flush=True)
        try:
            module = importlib.import_module(f"benchmarks.{name}")
            for r in module.run(quick=quick):
                r.setdefault("module", name)
                bad = schema_problems(r)
                if bad:
                    problems[f"{name}: {r.get('name', '?')}"] = bad
                    for k in ROW_KEYS:
                        r.setdefault(k, None)
                    r["met"] = False
                rows.append(r)
                print(f"   {r['name']}: {_fmt_s(r['median_s'])} s  "
                      f"({'met' if r['met'] else 'NOT met'}: {r['target']})", flush=True)
        except Exception:
            errors[name] = traceback.format_exc()
            print(errors[name], file=sys.stderr)
    return rows, errors, problems


def splice(previous: dict, new: dict, chosen: list[str], modules: list[str], why: str) -> dict:
    """``previous`` with the rows and errors of the ``chosen`` modules replaced by
    ``new``'s, coverage, targets and summary recomputed, and the re-run recorded."""
    if not chosen:
        raise SystemExit("--splice needs --only: which modules to re-run")
    rows = [r for r in previous["rows"] if r.get("module") not in chosen] + new["rows"]
    errors = {k: v for k, v in previous.get("errors", {}).items() if k not in chosen}
    errors.update(new["errors"])
    problems = {k: v for k, v in previous.get("schema_problems", {}).items()
                if k.split(":")[0] not in chosen}
    problems.update(new["schema_problems"])
    everything = sorted({r.get("module") for r in rows} | set(errors) | set(chosen))
    out = dict(previous, rows=rows, errors=errors, schema_problems=problems,
               coverage=coverage(rows, errors, modules, everything),
               targets=target_coverage(rows, errors, everything),
               summary={"rows": len(rows), "met": sum(bool(r["met"]) for r in rows),
                        "not_met": sum(not r["met"] for r in rows)})
    out["rerun"] = {"modules": chosen, "generated": new["generated"],
                    "elapsed_s": new["elapsed_s"], "load_after": new["load_after"], "why": why}
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer repeats and smaller cases")
    parser.add_argument("--only", action="append", default=[], help="run only bench_NAME")
    parser.add_argument("--output", default=str(HERE), help="folder for results.json/.md")
    parser.add_argument("--list", action="store_true", help="list the modules and exit")
    parser.add_argument("--splice", metavar="WHY", default=None,
                        help="re-run only the --only modules and replace their rows (and "
                             "errors) in the results.json already in --output, recording "
                             "the re-run and WHY under 'rerun' (the other rows are kept)")
    args = parser.parse_args(argv)
    modules = discover()
    if args.list:
        print("\n".join(modules))
        return 0
    chosen = [m for m in modules if not args.only or m.removeprefix("bench_") in args.only
              or m in args.only]
    t0 = time.perf_counter()
    machine = machine_info()
    rows, errors, problems = run_modules(chosen, args.quick)
    results = {"generated": time.strftime("%Y-%m-%d %H:%M:%S"), "quick": args.quick,
               "elapsed_s": time.perf_counter() - t0, "machine": machine,
               "load_after": [round(x, 2) for x in os.getloadavg()] if hasattr(os, "getloadavg") else None,
               "rows": rows, "errors": errors, "schema_problems": problems,
               "coverage": coverage(rows, errors, modules, chosen),
               "targets": target_coverage(rows, errors, chosen),
               "summary": {"rows": len(rows), "met": sum(bool(r["met"]) for r in rows),
                           "not_met": sum(not r["met"] for r in rows)}}
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    if args.splice is not None:
        results = splice(json.loads((out / "results.json").read_text()), results, chosen,
                         modules, args.splice)
    (out / "results.json").write_text(json.dumps(results, indent=2, default=str) + "\n")
    (out / "results.md").write_text(to_markdown(results))
    print(f"wrote {out / 'results.json'} and {out / 'results.md'}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
