"""Section "The model": provenance of every parameter (Table 1) and the calibration.

On the shipped plant the parameter file ``gsxr1000_params.json`` gives each value's
status (known, estimated, calibrated) and source, and the calibration report
(:func:`synth.calibration.report.build_report`, recomputed here) compares the model with
the study's published characteristics.  On the synthetic test plant the table lists the
fixture's parameters and says that it is not a motorcycle.
"""

from __future__ import annotations

from dataclasses import asdict

from synth.calibration import parameter_set as ps
from synth.calibration.report import build_report
from synth.paper.context import PaperContext, json_safe
from synth.paper.tables import Table, fmt
from synth.plant.synthetic import SyntheticParameters

TITLE = "The model: parameters, provenance and calibration"


def run(ctx: PaperContext) -> str:
    if ctx.plant["kind"] == "shipped":
        return _shipped(ctx)
    return _not_calibrated(ctx)


def _plant_paragraph(ctx: PaperContext) -> str:
    p = ctx.plant
    return (f"Plant: {p['description']} (version `{p['version']}`), {fmt(p['models'])} linear "
            f"models of {fmt(p['states'])} states over {fmt(p['roll_count'])} roll angles "
            f"({fmt(p['roll_min'])}–{fmt(p['roll_max'])} deg) × {fmt(p['speed_count'])} speeds "
            f"({fmt(p['speed_min'])}–{fmt(p['speed_max'])} m/s).\n")


def _shipped(ctx: PaperContext) -> str:
    layout = ps.load_layout()
    counts = ps.status_counts(layout)
    rows = []
    for path, info in sorted(layout["provenance"].items()):
        try:
            value = float(ps.get_path(layout, path))
        except (TypeError, ValueError, KeyError):
            value = None
        rows.append([f"`{path}`", value, info["status"], info.get("source", "")])
    table1 = Table("table1_parameters", "Table 1: parameters of the machine with provenance",
                   ["parameter", "value (SI)", "status", "source"], rows)
    report = build_report(layout, with_sensitivities=False)
    targets = Table("calibration_targets", "Calibration targets (study's published characteristics)",
                    ["target", "description", "wanted", "model", "met"],
                    [[t["name"], t["description"], t["target"], t["model"], t["met"]]
                     for t in report["targets"]])
    trends = Table("calibration_trends", "Qualitative trends of the study on our model",
                   ["trend", "statement", "holds"],
                   [[t["name"], t["statement"], t["holds"]] for t in report["trends"]])
    met = sum(t["met"] for t in report["targets"])
    holds = sum(t["holds"] for t in report["trends"])
    ctx.results["model"] = json_safe({
        "provenance_counts": counts, "parameter_count": len(rows),
        "targets_met": met, "targets_total": len(report["targets"]),
        "trends_hold": holds, "trends_total": len(report["trends"]),
        "calibration": {k: report[k] for k in ("parameter_set", "version", "targets", "trends",
                                               "fitted", "extra_values", "crossings_75")}})
    return "\n".join([
        _plant_paragraph(ctx),
        f"The parameter set `{layout['name']}` has {fmt(len(rows))} values with a recorded "
        f"provenance: {fmt(counts.get('known', 0))} known (published), "
        f"{fmt(counts.get('estimated', 0))} estimated and {fmt(counts.get('calibrated', 0))} "
        "calibrated (fitted by least squares to the study's published characteristics).\n",
        ctx.table(table1, "model"),
        f"Calibration: {fmt(met)} of {fmt(len(report['targets']))} numeric targets are met "
        f"within their tolerances and {fmt(holds)} of {fmt(len(report['trends']))} qualitative "
        "trends hold (recomputed by this run from the parameter file).\n",
        ctx.table(targets, "model"), ctx.table(trends, "model")])


def _not_calibrated(ctx: PaperContext) -> str:
    rows: list[list] = []
    if ctx.plant["kind"] == "synthetic":
        rows = [[f"`{k}`", float(v), "synthetic", "synth.plant.synthetic (test fixture)"]
                for k, v in asdict(SyntheticParameters()).items()]
    table1 = Table("table1_parameters", "Table 1: parameters of the plant",
                   ["parameter", "value (SI)", "status", "source"], rows)
    ctx.results["model"] = {"provenance_counts": {"synthetic": len(rows)},
                            "parameter_count": len(rows), "calibration": None}
    warning = ("**This is the synthetic test plant, not a motorcycle**: its numbers exercise the "
               "pipeline and must not be quoted as results. It has no calibration.\n"
               if ctx.plant["kind"] == "synthetic" else
               "The plant was read from a file; its parameters and calibration are not known "
               "to this report.\n")
    return "\n".join([_plant_paragraph(ctx), warning, ctx.table(table1, "model")])
