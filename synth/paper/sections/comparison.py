"""Section "Comparison with the study": its headline findings checked on our numbers."""

from __future__ import annotations

from synth.calibration.damper import characteristics, study_vs_ours
from synth.paper.context import PaperContext, json_safe
from synth.paper import findings as F
from synth.paper.findings import findings, verdict_word
from synth.paper.tables import Table, fmt

TITLE = "Comparison with the study's findings"


def run(ctx: PaperContext) -> str:
    found = findings(ctx.results)
    ctx.results["findings"] = [f.to_dict() for f in found]
    ctx.results["findings_thresholds"] = {"slightly": F.SLIGHTLY, "slightly_percent": 100 * F.SLIGHTLY,
                                          "several_fold": F.SEVERAL_FOLD,
                                          "almost_undamped": F.ALMOST_UNDAMPED,
                                          "road_cut_db": F.ROAD_CUT_DB}
    lines = ["Each statement of the study is checked against this run's numbers; the verdict "
             "and the evidence are generated from them. The study's numbers for SC-2 … SC-5 "
             "are withheld (they check our model blind); its damper-only results are "
             "released, and are compared first.\n"]
    ch = characteristics(ctx.grid, ctx.fr)
    rows_sv = study_vs_ours(ch)
    ctx.results["study_vs_ours_damper"] = json_safe({"rows": rows_sv, "ours": ch})
    lines.append(ctx.table(Table(
        "study_vs_ours_damper", "Study vs ours: the pure damper (the study's Tables 3–5, SC-1)",
        ["quantity", "study", "ours", "error (%)"], rows_sv,
        note="Ours: synth.calibration.damper on this run's plant (the band under the "
             "stability rule on all trims; the optima by a 1-D scan and bounded minimisation "
             "inside the band). At a tie the wobble trim is the worst reported, as the study "
             "reports its optima; the tied trims are listed."),
        "comparison"))
    rows = ctx.results.get("optimised", {}).get("rows", [])
    failed = [f"{r['network']} on {r['criterion'].replace('J', 'J_')}" for r in rows if not r["stable"]]
    if failed:
        starts = 1 + ctx.settings.sqp_random_starts
        lines.append(f"No stabilising optimum was found for {', '.join(failed)} from "
                     f"{fmt(starts)} SQP start(s) per network ({ctx.settings.mode} mode); "
                     "statements that need those designs are left undecided, not decided "
                     "against the study.\n")
    for f in found:
        lines.append(f"- **{verdict_word(f.holds)}** — {f.statement} Ours: {f.evidence}")
    return "\n".join(lines) + "\n"
