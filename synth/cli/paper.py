"""``synth paper``: regenerate the report folder (the study on our model) from scratch."""

from __future__ import annotations

import argparse

from synth.cli import add_json_flag
from synth.cli._paths import writable_dir

EXAMPLES = """\
examples:
  synth paper --quick                      # the shipped plant, quick mode (target: ≤ 10 min on 2 cores)
  synth paper                              # full mode (see paper/README.md for its time)
  synth paper --quick --plant synthetic --output /tmp/paper
  synth paper --tiny --plant synthetic:small --output /tmp/p --json   # about a minute, for tests

Writes OUTPUT/report.md, results.json (every number of the report), figures/*.png,
tables/*.md and *.csv, networks/ (realised networks: drawings, SPICE and JSON netlists)
and search/ (topology-search plot and netlists).  OUTPUT is emptied first; a folder
that holds anything but a previous report is refused.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "paper", help="regenerate paper/: the study's sections 4-7 on our model",
        description="Regenerate the report (Markdown, PNG figures, Markdown/CSV tables, "
                    "netlists) from scratch.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--quick", action="store_true",
                       help="fewer SQP starts, smaller topology search, fewer convex orders")
    group.add_argument("--tiny", action="store_true",
                       help="the least work that still writes every section (tests)")
    parser.add_argument("--output", default="paper", metavar="DIR", help="report folder (paper)")
    parser.add_argument("--plant", default=None, metavar="PLANT",
                        help="'synthetic', 'synthetic:small' or a ModelGrid .npz; default: the "
                             "shipped calibrated GSX-R1000 plant")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes for the search (2)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_json_flag(parser)
    parser.set_defaults(handler=paper_command, text=paper_text)


def paper_command(args: argparse.Namespace) -> dict:
    from synth.paper import build_paper

    writable_dir(args.output, "--output")
    mode = "quick" if args.quick else "tiny" if args.tiny else "full"
    result = build_paper(args.output, mode=mode, plant=args.plant, jobs=args.jobs,
                         progress=not args.no_progress)
    return {**result.to_dict(), "mode": mode}


def paper_text(result: dict, args: argparse.Namespace) -> str:
    """Where the report went, and the time of each section."""
    lines = [f"wrote {result['report']} in {result['total_s']:.1f} s wall, "
             f"{result['total_cpu_s']:.1f} s CPU ({result['mode']} mode; load average "
             f"{result['load']['start']:.2f} at the start)"]
    lines += [f"  {name}: {t:.1f} s wall, {result['cpu_seconds'][name]:.1f} s CPU, load "
              f"{result['load'][name]:.2f}" for name, t in result["seconds"].items()]
    lines += [f"  FAILED {name}: {err}" for name, err in result["errors"].items()]
    return "\n".join(lines)
