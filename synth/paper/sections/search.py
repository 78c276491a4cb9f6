"""Section "Topology search": every admittance family up to N elements, SQP on J_f.

The search runs in a temporary store (nothing is reused from earlier runs); its report
(:func:`synth.search.build_report`) writes the J-against-element-count plot and the
netlists and drawings of the Pareto front into ``search/``.  The references are the
Table 4 optima of this run.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from synth.paper.context import PaperContext, json_safe
from synth.paper.tables import Table, fmt
from synth.search import SearchSpec, build_report, run_search
from synth.search.report import plot_j_against_elements
from synth.search.store import Scope

TITLE = "Topology search"


#: "Beats SC-2" needs a relative gain above this: the search's and Table 4's optimisers
#: stop within about 1e-5 of the same optimum, so SC-2's own family must not "beat" it.
BEAT_RTOL = 1e-4


def _redraw_with_this_runs_references(report: dict, refs: dict, ctx: PaperContext) -> None:
    """The search ran without references (they are this run's Table 4 and order-n curve):
    draw SC-1 … SC-5 and the curve onto its J-against-element-count plot."""

    curve = ctx.results.get("convex", {}).get("order_curve", {}).get("points", [])
    scope = Scope(**report["scope"])
    plot_j_against_elements(report["results"], {n: {"J": J} for n, J in refs.items()
                                                 if J is not None},
                            Path(report["plot"]), scope,
                            [{"order": p["order"], "J": p.get("J")} for p in curve])


def run(ctx: PaperContext) -> str:
    s = ctx.settings
    spec = SearchSpec(max_elements=s.search_max_elements, criterion="Jf",
                      n_starts=s.search_starts, max_iter=s.sqp_max_iter, seed=s.seed,
                      references=False)
    out = ctx.out / "search"
    with tempfile.TemporaryDirectory(prefix="synth-paper-search-") as tmp:
        store = Path(tmp) / "search.sqlite"
        summary = run_search(spec, ctx.grid, store, engine="local" if s.search_jobs > 1 else "serial",
                             jobs=s.search_jobs, progress=False, fr=ctx.fr)
        report = build_report(store, top=10**9, out_dir=out, winners=None)
    refs = {name: e.get("Jf", {}).get("J")
            for name, e in ctx.results.get("optimised", {}).get("networks", {}).items()}
    if report.get("plot"):
        _redraw_with_this_runs_references(report, refs, ctx)
    ranked = report["results"][:10]
    rows = [[r["rank"], f"`{r['network']}`", r["element_count"], r["J"], r["worst"].get("roll_deg"),
             r["worst"].get("speed"), r["worst"].get("omega"),
             None if refs.get("SC-2") is None else r["J"] < refs["SC-2"] * (1 - BEAT_RTOL)]
            for r in ranked]
    numbers = {"spec": {"max_elements": spec.max_elements, "n_starts": spec.n_starts,
                        "max_iter": spec.max_iter},
               "planned": summary.planned, "computed": summary.computed,
               "failed": summary.failed, "unstable": summary.unstable,
               "elapsed_s": summary.elapsed_s, "counts": report["counts"],
               "results": ranked, "pareto": report["pareto"],
               "best_per_element_count": report["best_per_element_count"]}
    ctx.results["search"] = json_safe(numbers)
    parts = [f"Searched every admittance family of series-parallel networks with at most "
             f"{fmt(spec.max_elements)} elements ({fmt(summary.planned)} topologies; "
             f"{fmt(report['counts']['ok'])} stabilised every model, "
             f"{fmt(report['counts']['unstable'])} did not, {fmt(report['counts']['failed'])} "
             f"failed), each by SQP from {fmt(spec.n_starts)} random start(s) besides its "
             f"generic start.\n"]
    if rows:
        parts.append(ctx.table(Table("search_top", "Topology search: best networks on J_f",
                                     ["rank", "network", "elements", "J_f", "roll (deg)",
                                      "speed (m/s)", "frequency (rad/s)", "beats SC-2 (Table 4)"],
                                     rows), "search"))
    if report.get("plot"):
        parts.append(ctx.image(report["plot"], "J_f of every searched network against its "
                                               "element count, with the Pareto front"))
    for w in report.get("winners", []):
        ctx.record(w["spice"])
        ctx.record(w["json_netlist"])
        if w.get("drawing"):
            ctx.record(w["drawing"])
    best = report["winners"][-1] if report.get("winners") else None
    if best and best.get("drawing"):
        parts.append(ctx.image(best["drawing"], f"The search's best network, `{best['network']}` "
                                                f"(J_f {best['J']:.4g}), with its optimised values"))
    if report.get("winners"):
        parts.append("Netlists of the Pareto front: " + ", ".join(
            f"[{ctx.relative(w['spice'])}]({ctx.relative(w['spice'])})" for w in report["winners"])
            + ".\n")
    return "\n".join(parts)
