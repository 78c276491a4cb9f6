"""``synth search``: optimise every network up to N elements; ``synth search report``: rank them."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from synth.cli import add_json_flag, emit
from synth.cli._options import add_plant_argument, add_plant_family_argument
from synth.cli._paths import writable_dir
from synth.design.plant_source import load_plant
from synth.errors import ParameterError, SynthError
from synth.family import problem as families
from synth.search.methods import METHODS
from synth.search.report import build_report, report_text
from synth.search import runner
from synth.search.runner import SearchSpec

EXAMPLES = """\
examples:
  synth search --max-elements 3 --plant synthetic:small --store results.sqlite --jobs 2
  synth search --max-elements 5 --criterion Jf --starts 8 --store results.sqlite
  synth search --max-elements 4 --kinds c,b --max-reactive 2 --store cb.sqlite --engine dask
  synth search report --store results.sqlite --top 20 --out report/ --json

One network is optimised per admittance family (irreducible series-parallel networks by
default; --all adds bridges and other graphs), smallest first, with the stability
constraint enforced.  Each result is committed to the SQLite store as soon as it is
found: stop the run (Ctrl-C, or even kill it) and start the same command again to
continue where it stopped.  Results are kept apart by plant version, criterion and
optimiser settings, so one store can hold several searches without mixing them.
References optimised in the same run: SC-1 ... SC-4 (same optimiser and settings;
when a reference's family is searched, that family's result is the reference, so it
is optimised once, with the study's hand start among its starts),
SC-5 (every PR biquadratic: the better of SQP and the convex method) and, for J_f, the
order-n curve (best PR admittance of McMillan degree <= n, convex method, one task
climbing the degrees 1 ... n as `synth bound --order n` does).
"""

REPORT_EXAMPLES = """\
examples:
  synth search report --store results.sqlite
  synth search report --store results.sqlite --top 50 --out report/ --json
  synth search report --store results.sqlite --criterion Jt --plant-version synthetic-1a2b...

Marks: '2' beats SC-2, '~' within 1 % of SC-5, '5' beats SC-5.  With --out, writes
J_vs_elements.png (J against element count, SC-1 ... SC-5 as reference lines) and SPICE /
JSON netlists (and drawings, when available) of the Pareto-front winners.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "search", help="optimise every network up to N elements and store the results",
        description="Exhaustive topology search: every admittance family up to "
                    "--max-elements elements, element values optimised for J_f or J_t.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_search_options(parser)
    add_json_flag(parser)
    parser.set_defaults(handler=search_command)
    sub = parser.add_subparsers(dest="search_command", metavar="[report]", required=False,
                                title="subcommand (optional)")
    report = sub.add_parser(
        "report", help="rank stored results against SC-1 ... SC-5",
        description="Ranking table, Pareto front of element count against J, best network "
                    "per element count, plot and netlists of the winners.",
        epilog=REPORT_EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_report_options(report)
    add_json_flag(report)
    report.set_defaults(handler=report_command, text=lambda report, args: report_text(report))


def _add_search_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("what to search")
    g.add_argument("--max-elements", type=int, metavar="N",
                   help="largest number of elements (required for a search)")
    shape = g.add_mutually_exclusive_group()
    shape.add_argument("--series-parallel", dest="series_parallel_only", action="store_true",
                       default=True, help="series-parallel networks only (default)")
    shape.add_argument("--all", dest="series_parallel_only", action="store_false",
                       help="also bridges and other non-series-parallel graphs")
    g.add_argument("--reducible", dest="irreducible", action="store_false", default=True,
                   help="keep networks with removable/mergeable elements (default: irreducible)")
    g.add_argument("--kinds", default="k,c,b", help="element kinds to use (default k,c,b)")
    g.add_argument("--max-reactive", type=int, metavar="R",
                   help="at most R springs + inerters")
    o = p.add_argument_group("how to optimise")
    o.add_argument("--criterion", choices=("Jf", "Jt"), default="Jf",
                   help="J_f (frequency domain, default) or J_t (time domain)")
    o.add_argument("--method", default="sqp", choices=sorted(METHODS),
                   help="optimiser of each family's element values (default sqp: multi-start "
                        "SQP with the stability constraint, for J_f by constraint generation "
                        "over the trims, every result checked exactly on the whole grid; "
                        "sqp-full: SQP on every trim at every step)")
    o.add_argument("--optimizer", metavar="MODULE:FUNCTION",
                   help="use a custom optimiser function instead of --method")
    o.add_argument("--starts", type=int, default=8, dest="n_starts",
                   help="random starts per topology (default 8)")
    o.add_argument("--max-iter", type=int, default=100, help="iterations per start (default 100)")
    o.add_argument("--seed", type=int, default=0,
                   help="base seed; each topology's seed derives from it and its family key")
    add_plant_argument(o)
    add_plant_family_argument(o)
    o.add_argument("--no-references", dest="references", action="store_false",
                   help="do not optimise the references (SC-1 ... SC-5, order-n curve)")
    o.add_argument("--no-parent-starts", dest="parent_starts", action="store_false",
                   default=True,
                   help="do not start families from their parent families' stored optima "
                        "(J_f, method sqp; default: they do)")
    o.add_argument("--order-curve", type=int, metavar="N",
                   help="J_f reference curve: best PR admittance of each McMillan degree "
                        "1..N (convex method; default N = min(max-elements, 4); 0: none)")
    r = p.add_argument_group("where to run and store")
    r.add_argument("--store", default="results.sqlite", help="SQLite result store")
    r.add_argument("--engine", choices=("local", "dask", "serial"), default="local",
                   help="local process pool (default), Dask distributed, or this process")
    r.add_argument("--jobs", type=int, default=2,
                   help="worker processes (local) or LocalCluster workers (dask); default 2")
    r.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler address (default: start a LocalCluster on 127.0.0.1)")
    r.add_argument("--no-progress", dest="progress", action="store_false",
                   help="no progress bar")


def _add_report_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--store", default="results.sqlite", help="SQLite result store")
    p.add_argument("--top", type=int, default=20, help="rows of the ranking (default 20)")
    p.add_argument("--out", metavar="DIR", help="write the plot and winners' netlists here")
    p.add_argument("--winners", type=int, default=5,
                   help="export the N best networks of the Pareto front, its lowest-J end "
                        "(default 5)")
    p.add_argument("--plant-version", help="which plant's results (when the store has several)")
    p.add_argument("--criterion", choices=("Jf", "Jt"), help="which criterion's results")
    p.add_argument("--settings", dest="settings_key", help="which optimiser settings' results")


def search_command(args: argparse.Namespace) -> runner.SearchSummary:
    if args.max_elements is None:
        raise SynthError("--max-elements is required (or use 'synth search report')")
    spec = SearchSpec(
        max_elements=args.max_elements, series_parallel_only=args.series_parallel_only,
        irreducible=args.irreducible, kinds=args.kinds.replace(",", "").replace(" ", ""),
        max_reactive=args.max_reactive, criterion=args.criterion, method=args.method,
        n_starts=args.n_starts, max_iter=args.max_iter, seed=args.seed,
        references=args.references, optimizer=args.optimizer, order_curve=args.order_curve,
        parent_starts=args.parent_starts)
    family = None
    if getattr(args, "plant_family", None) is not None:
        if args.plant is not None:
            raise ParameterError("give --plant or --plant-family, not both (a family names its "
                                 "own parameter set)")
        family = families.load_plant_family(args.plant_family, workers=args.jobs)
        grid, fr = family.problem.grid, family.problem.fr
    else:
        grid, fr = load_plant(args.plant)
    summary = runner.run_search(spec, grid, args.store, fr=fr, engine=args.engine, jobs=args.jobs,
                         scheduler=args.scheduler, progress=args.progress)
    if family is not None:
        for row in summary.best:                 # each winner on every machine of the family
            row["family"] = families.variant_summary(
                family.report(row["params"], row["network"], spec.criterion))
    if summary.interrupted:
        emit(summary, args.json)            # what was stored before the interruption
        sys.stdout.flush()
        raise KeyboardInterrupt
    return summary


def report_command(args: argparse.Namespace) -> dict[str, Any]:
    if args.out is not None:
        writable_dir(args.out, "--out")
    report = build_report(args.store, top=args.top, plant_version=args.plant_version,
                          criterion=args.criterion, settings_key=args.settings_key,
                          out_dir=args.out, winners=args.winners)
    return report
