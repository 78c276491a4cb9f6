"""``synth plant calibrate`` and ``synth plant plot``: the calibration's commands.

:mod:`synth.cli.plant` adds them under ``synth plant`` with ``register_cli(sub)`` (``sub`` =
the ``plant`` subparsers); ``python -m synth.calibration`` offers the same commands
stand-alone.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from synth.calibration import parameter_set as ps
from synth.cli import add_json_flag, describe_failure, emit
from synth.cli._paths import writable_dir

PLOT_KINDS = ("root-locus-straight", "root-locus-roll", "damper", "spring", "inerter", "nyquist",
              "road-forcing", "all")


def register_cli(subparsers: argparse._SubParsersAction) -> None:
    """Add ``calibrate`` and ``plot`` to a subparsers object (``synth plant …``)."""
    cal = subparsers.add_parser(
        "calibrate", help="calibrate the gsxr1000 machine to the study's results / write its report",
        description="Fit the estimated values of synth/data/gsxr1000_params.json to the published "
                    "characteristics (spec) and write the calibration report (Markdown + JSON).",
        epilog="examples:\n  synth plant calibrate --report\n  synth plant calibrate --max-evaluations 30",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    cal.add_argument("--report", action="store_true",
                     help="only regenerate the report of the shipped parameter file (no fit)")
    cal.add_argument("--max-evaluations", type=int, default=25, help="optimiser residual evaluations per start")
    cal.add_argument("--starts", type=int, default=1,
                     help="optimiser starts: the file's values plus STARTS-1 Latin-hypercube points (seed 0)")
    cal.add_argument("--output", default=None, help="report folder (default reports/calibration)")
    cal.add_argument("--objective", choices=("damper", "published"), default="damper",
                     help="damper: the study's damper-only results (band, edges, J_t optimum; plants v2 and v3, "
                          "default); published: the published characteristics (plant v1's objective)")
    cal.add_argument("--no-sensitivities", action="store_true", help="skip the identifiability Jacobian")
    cal.add_argument("--workers", type=int, default=2, help="processes for Jacobians (default 2)")
    add_json_flag(cal)
    cal.set_defaults(handler=calibrate_command, text=calibration_text)

    plot = subparsers.add_parser(
        "plot", help="plant views (root loci, Nyquist, road forcing) as PNG",
        description="Plant views of the shipped gsxr1000 plant: root loci with speed as the "
                    "parameter, Nyquist plots of sG(jω), road-forcing responses |P11|.",
        epilog="kinds: " + ", ".join(PLOT_KINDS))
    plot.add_argument("kind", choices=PLOT_KINDS)
    plot.add_argument("--output", default="reports/plant", help="PNG folder (default reports/plant)")
    add_json_flag(plot)
    plot.set_defaults(handler=plot_command, text=lambda result, args: "\n".join(result["files"]))


def calibrate_command(args: argparse.Namespace) -> dict:
    from synth.calibration.report import DEFAULT_OUTPUT, build_report, write_report

    output = writable_dir(Path(args.output) if args.output else DEFAULT_OUTPUT)
    summary: dict = {}
    if not args.report:
        from synth.calibration.calibrate import calibrated_layout, multistart

        from synth.calibration.calibrate import DAMPER_FIT_PARAMETERS, FREE_PARAMETERS, residuals_of
        from synth.calibration.damper_fit import damper_residuals

        layout = ps.load_layout()
        damper = getattr(args, "objective", "damper") == "damper"
        result = multistart(layout, DAMPER_FIT_PARAMETERS if damper else FREE_PARAMETERS, starts=args.starts,
                            max_evaluations=args.max_evaluations, workers=args.workers,
                            verbose=not args.json, function=damper_residuals if damper else residuals_of)
        fitted = calibrated_layout(layout, result)
        fitted["calibration"] = {
            "method": "scipy.optimize.least_squares (trf, box bounds, normalised coordinates, forward-"
                      "difference Jacobian with 2 % steps); command: synth plant calibrate",
            "residuals": ("synth.calibration.damper_fit.damper_residuals (the study's damper-only results on "
                          "a 55-trim subset of Omega)") if damper else (
                          "synth.calibration.measure.fit_residuals, straight running 5-85 m/s in 5 m/s steps "
                          "and the nominal damper's closed loop on the feasibility subset of Omega"),
            "fitted": list(result.paths), "residual_evaluations": result.evaluations,
            "cost_start": float(0.5 * result.residuals_start @ result.residuals_start),
            "cost_fitted": float(0.5 * result.residuals_fitted @ result.residuals_fitted),
            "optimiser_message": result.message}
        path = ps.write_layout(fitted)
        summary.update({"parameter_file": str(path), "evaluations": result.evaluations,
                        "optimiser": result.message,
                        "cost_start": float(0.5 * result.residuals_start @ result.residuals_start),
                        "cost_fitted": float(0.5 * result.residuals_fitted @ result.residuals_fitted)})
    report = build_report(with_sensitivities=not args.no_sensitivities, workers=args.workers)
    md, js = write_report(report, output)
    summary.update({"report": str(md), "report_json": str(js),
                    "targets_met": sum(t["met"] for t in report["targets"]), "targets": len(report["targets"]),
                    "trends_holding": sum(t["holds"] for t in report["trends"]), "trends": len(report["trends"])})
    summary["target_results"] = [{k: t[k] for k in ("name", "model", "target", "met")}
                                 for t in report["targets"]]
    summary["trend_results"] = [{k: t[k] for k in ("name", "holds")} for t in report["trends"]]
    return summary


def calibration_text(summary: dict, args: argparse.Namespace) -> str:
    """One line per target and trend, and where the report went."""
    lines = [f"{t['name']:36s} model {t['model'] if t['model'] is None else round(t['model'], 4)!s:>10} "
             f"wanted {t['target']:28s} {'met' if t['met'] else 'MISSED'}"
             for t in summary["target_results"]]
    lines += [f"trend {t['name']:30s} {'holds' if t['holds'] else 'DOES NOT HOLD'}"
              for t in summary["trend_results"]]
    return "\n".join(lines + [f"report: {summary['report']}"])


def plot_command(args: argparse.Namespace) -> dict | None:
    from synth.calibration.plots import make_plots

    paths = make_plots(args.kind, writable_dir(args.output))
    return {"files": [str(p) for p in paths]}


def main(argv=None) -> int:
    """``python -m synth.calibration [calibrate] [--report] …`` / ``plot KIND``."""
    import sys

    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    if not argv or argv[0].startswith("-"):
        argv = ["calibrate"] + argv
    parser = argparse.ArgumentParser(prog="python -m synth.calibration")
    register_cli(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    try:
        result = args.handler(args)
    except Exception as exc:  # noqa: BLE001 - the same contract as the synth command line
        if debug:
            raise
        code, message = describe_failure(exc)
        print(f"synth.calibration: error: {' '.join(message.splitlines())}", file=sys.stderr)
        return code
    emit(result, getattr(args, "json", False), getattr(args, "text", None), args)
    return 0
