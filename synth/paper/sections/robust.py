"""Section "Robust designs": nominal-optimal against robust-optimal networks over the
default machine family (``synth/data/family_gsxr1000.toml``), on the nominal machine, on
the design variants and on out-of-sample machines drawn from the family.

Robust = SQP on J_f over the union of the family's 9 design variants × 560 trims (the
stability rule on every variant, each with its own nominal-damper reference); nominal =
the same SQP on the nominal machine alone.  Both are then judged on ``N`` random machines
(seeded, none a design variant): the share stabilised under the rule and J_f's median,
90th percentile and worst.  J_f only: J_t over 5040 models is left for a later run.
"""

from __future__ import annotations

import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from synth.design.sqp import optimize_network  # noqa: E402
from synth.errors import SynthError  # noqa: E402
from synth.family import load_family  # noqa: E402
from synth.family.problem import family_problem  # noqa: E402
from synth.family.spec import machine_parameters  # noqa: E402
from synth.family.validation import Design, validate  # noqa: E402
from synth.paper.context import PaperContext, json_safe  # noqa: E402
from synth.paper.tables import Table  # noqa: E402
from synth.plant import grid_version  # noqa: E402

TITLE = "Robust designs: one network for a family of machines"

NETWORKS = ("SC-1", "SC-2", "SC-3", "SC-4", "SC-5")
#: Out-of-sample machines per mode (full: the issue's 100).
MACHINES = {"full": 100, "quick": 6, "tiny": 0}
#: Seed of the out-of-sample draw (fixed: the report is reproducible).
SEED = 19


def _optimise(network, problem, ctx: PaperContext, start=None):
    s = ctx.settings
    return optimize_network(network, problem, None, "Jf", n_random=s.sqp_random_starts,
                            max_iter=s.sqp_max_iter, seed=s.seed, raise_if_infeasible=False,
                            starts=start)


def run(ctx: PaperContext) -> str:

    family = load_family()
    n_machines = MACHINES.get(ctx.settings.mode, 0)
    if grid_version(machine_parameters(family, family.nominal())) != ctx.grid.version or not n_machines:
        ctx.results["robust"] = {"skipped": "needs the shipped plant (the family's nominal machine)"}
        return ("This section runs on the shipped plant only (its family's nominal machine is "
                "that plant); skipped here.\n")
    t0 = time.perf_counter()
    fam = family_problem(family, workers=ctx.settings.search_jobs)
    build_s = time.perf_counter() - t0
    rows, designs, numbers = [], [], {"networks": {}, "family": family.as_dict(),
                                      "models": len(fam), "grid_build_s": build_s}
    candidates = [(n, n) for n in NETWORKS]
    best = (ctx.results.get("search", {}).get("results") or [None])[0]
    if best and best.get("params"):
        candidates.append((f"search best {best['network']}", best["network"]))
    for label, network in candidates:
        t1 = time.perf_counter()
        try:
            nominal = _optimise(network, fam.variant_problem(0), ctx)
            robust = _optimise(network, fam.problem, ctx, start=[dict(nominal.params)])
        except SynthError as exc:
            numbers["networks"][label] = {"error": str(exc)}
            continue
        rep_n = fam.report(nominal.params, network, "Jf")
        rep_r = fam.report(robust.params, network, "Jf")
        ok_n = sum(r["stable"] for r in rep_n["variants"])
        ok_r = sum(r["stable"] for r in rep_r["variants"])
        numbers["networks"][label] = json_safe({
            "network": network, "nominal": {"params": nominal.params, "report": rep_n},
            "robust": {"params": robust.params, "report": rep_r, "stable": robust.stable},
            "seconds": time.perf_counter() - t1})
        rows.append([label, rep_n["variants"][0]["J"], rep_r["variants"][0]["J"],
                     f"{ok_n}/9", rep_n["J"] if ok_n == 9 else None, f"{ok_r}/9",
                     rep_r["J"] if ok_r == 9 else None, rep_r["worst_variant"]])
        designs += [Design(f"{label} nominal", network, dict(nominal.params)),
                    Design(f"{label} robust", network, dict(robust.params))]
    parts = [f"Family `{family.name}` ({len(family.parameters)} ranges, "
             f"{len(fam.machines)} design variants at level {family.design_level:g} of the "
             f"ranges, {len(fam)} models; grids built or read in {build_s:.0f} s).\n"]
    failed = [f"{r[0]} (best admissible on {r[5]})" for r in rows
              if not numbers["networks"][r[0]]["robust"]["stable"]]
    note = ("Worst J_f over the 9 variants, shown only where the design is admissible on all "
            "of them.")
    if failed:
        note += (" The robust SQP found no design admissible on every variant for "
                 f"{', '.join(failed)}: the least inadmissible outcome is shown (at this "
                 f"mode's settings: {ctx.settings.sqp_random_starts} random starts, "
                 f"{ctx.settings.sqp_max_iter} iterations).")
    parts.append(ctx.table(Table(
        "robust_variants", "Nominal-optimal against robust-optimal J_f on the design variants",
        ["network", "nominal-opt J_f (nominal machine)", "robust-opt J_f (nominal machine)",
         "nominal-opt admissible on", "nominal-opt worst J_f", "robust-opt admissible on",
         "robust-opt worst J_f", "robust worst variant"], rows,
        note=note), "robust"))
    if designs:
        val = validate(family, designs, n=n_machines, seed=SEED, workers=ctx.settings.search_jobs)
        stats = val.statistics()
        numbers["out_of_sample"] = json_safe(val.to_dict())
        orows = [[d.name, 100 * stats[d.name]["stabilised"], stats[d.name]["median"],
                  stats[d.name]["p90"], stats[d.name]["worst"]] for d in designs]
        parts.append(ctx.table(Table(
            "robust_out_of_sample",
            f"Out-of-sample J_f on {n_machines} random machines of the family (seed {SEED})",
            ["design", "stabilised (%)", "J_f median", "J_f 90th percentile", "J_f worst"], orows,
            note=f"Machines drawn from every range independently (none a design variant); "
                 f"{val.wall_s:.0f} s on {val.workers} processes; per machine "
                 f"{_per_machine(val)}. J_f over all machines, stabilised or not."), "robust"))
        parts.append(_figure(ctx, val, designs))
    ctx.results["robust"] = numbers
    return "\n".join(parts)


def _per_machine(val) -> str:
    cold, warm = val.seconds[~val.cached], val.seconds[val.cached]
    parts = []
    if cold.size:
        parts.append(f"{np.mean(cold):.1f} s with its grid built ({cold.size} machines)")
    if warm.size:
        parts.append(f"{np.mean(warm):.1f} s with its grid read from the cache ({warm.size})")
    return ", ".join(parts)


def _figure(ctx: PaperContext, val, designs) -> str:
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for j, d in enumerate(designs):
        y = val.J[:, j]
        colour = "tab:blue" if d.name.endswith("nominal") else "tab:red"
        x = np.full(y.size, j) + np.linspace(-0.15, 0.15, y.size)
        ax.scatter(x, y, s=12, c=colour, marker="o", alpha=0.8)
        bad = ~val.stable[:, j]
        if bad.any():
            ax.scatter(x[bad], y[bad], s=40, facecolors="none", edgecolors="k")
    ax.set_yscale("log")
    ax.set_xticks(range(len(designs)))
    ax.set_xticklabels([d.name for d in designs], rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("J_f on out-of-sample machines")
    ax.set_title("nominal-optimal (blue) vs robust-optimal (red); circled: not stabilised")
    return ctx.figure(fig, "robust_out_of_sample",
                      "J_f of nominal- and robust-optimal designs on random machines of the family")
