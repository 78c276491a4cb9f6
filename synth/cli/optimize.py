"""``synth optimize``: the study's SQP optimisation of a network on J_t or J_f."""

from __future__ import annotations

import argparse

from synth.cli import add_json_flag
from synth.cli._options import add_plant_argument, add_plant_family_argument
from synth.design.criteria import GAMMA, ROADS, normalize_criterion
from synth.design.plant_source import load_plant
from synth.design.sqp import optimize_network
from synth.design.tables import format_markdown, study_tables
from synth.family import problem as families
from synth.errors import ParameterError
from synth.networks import parse_values

EXAMPLES = """\
examples:
  synth optimize SC-2 --criterion Jf --method sqp --plant synthetic --json
  synth optimize SC-4 --criterion Jt --start c1=10,c2=3.33,k=416.67,b=0.667 --random 2
  synth optimize "p(c1,s(k,c2))" --criterion Jt --plant synthetic:small
  synth optimize --table --plant synthetic        # Tables 3 and 4 for SC-1..SC-5
  synth optimize SC-2 --criterion Jf --plant-family default   # robust: 9 machines x 560 trims

NETWORK is SC-1..SC-5 or a network string (s = series, p = parallel; k spring N·m/rad,
c damper N·m·s/rad, b inerter kg·m²).  SQP starts from the hand design (the study's,
where it gives one) and --random spread random starts (seeded); every start's outcome is
reported.  Passivity: positive element values (SC-1..4), the PR biquadratic condition
(SC-5).  The stability rule is enforced at every trim: (a) Re <= -0.001 1/s for every
mode with |Im| > 1 rad/s, (b) slow modes no more unstable than with the nominal damper,
plus 0.05 1/s.  --method convex dispatches to the convex design
(J_f only; SC-2..SC-5 or --order N): it warm-starts from the SQP result (--sqp-start) and
reports both J values and times under "comparison", so it is never worse than that SQP.
J_t stays with SQP: it is a max over closed-loop eigenvalue angles with no convex
structure in the coefficients; a convex (sector-LMI) version needs a Lyapunov certificate
per trim, 560 LMIs of size 2x(states + network order) per step (see
synth.design.convex.bound, "Why SQP stays the method for J_t").
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "optimize", help="SQP optimisation of a network on J_t or J_f (Tables 3, 4)",
        description="Minimise J_t or J_f over a network's parameters subject to the stability "
                    "constraint over the whole plant grid.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("network", metavar="NETWORK", nargs="?",
                        help="SC-1..SC-5 or a network string (omit with --table)")
    parser.add_argument("--criterion", default="Jf", help="Jt or Jf (default Jf)")
    parser.add_argument("--method", default="sqp", choices=("sqp", "convex"))
    parser.add_argument("--start", action="append", default=None, metavar="PARAMS",
                        help="explicit start, e.g. k=236,c=7,b=0.2 (repeatable; default: hand)")
    parser.add_argument("--random", type=int, default=4, help="random starts (default 4)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-iter", type=int, default=100)
    parser.add_argument("--gamma", type=float, default=GAMMA)
    parser.add_argument("--road", default="wheelbase", choices=ROADS)
    parser.add_argument("--order", type=int, default=None,
                        help="--method convex only: all PR admittances of this degree")
    parser.add_argument("--sqp-start", default="auto", choices=("auto", "run", "none"),
                        help="--method convex only: warm start from SQP (auto: SC-2..SC-4, "
                             "where it is cheap; run: also SC-5, minutes; none)")
    parser.add_argument("--table", action="store_true",
                        help="optimise SC-1..SC-5 on Jt and Jf: the study's Tables 3 and 4")
    add_plant_argument(parser)
    add_plant_family_argument(parser)
    parser.add_argument("--family-jobs", type=int, default=2, metavar="N",
                        help="--plant-family: processes building the variants' grids (default 2)")
    add_json_flag(parser)
    parser.set_defaults(handler=optimize_command, text=optimization_text)


def _family(args: argparse.Namespace):
    """The family problem of --plant-family (None without it)."""
    if getattr(args, "plant_family", None) is None:
        return None
    if args.plant is not None:
        raise ParameterError("give --plant or --plant-family, not both (a family names its "
                             "own parameter set)")
    if args.table:
        raise ParameterError("--table is the study's tables on one plant; drop --plant-family")
    return families.load_plant_family(args.plant_family, workers=args.family_jobs)


def _with_family(result: dict, family, network, criterion: str) -> dict:
    """``result`` with the design's report on every machine of the family."""
    adm = result.get("admittance")
    report = (family.report_admittance(adm["num"], adm["den"], criterion) if adm else
              family.report(result["params"], network if network else result["network"], criterion))
    return dict(result, family=dict(report, name=family.family.name if family.family else None,
                                    grid_build_s=round(family.build_seconds, 3)))


def optimize_command(args: argparse.Namespace):
    family = _family(args)
    if args.table:
        grid, fr = load_plant(args.plant)
        rows = study_tables(grid, fr, n_random=args.random, seed=args.seed,
                            max_iter=args.max_iter)
        return {"rows": rows}
    if not args.network and not (args.method == "convex" and args.order):
        raise ParameterError("give a NETWORK (e.g. SC-2) or --table")
    criterion = normalize_criterion(args.criterion)
    if args.method == "convex":
        out = _convex(args, criterion, family)
        if family is None or args.order is not None:
            return out
        return _with_family(out, family, args.network, criterion)
    starts = [parse_values(s) for s in args.start] if args.start else None
    grid, fr = (family.problem, None) if family is not None else load_plant(args.plant)
    result = optimize_network(args.network, grid, fr, criterion, starts=starts,
                              n_random=args.random, seed=args.seed, max_iter=args.max_iter,
                              gamma=args.gamma, road=args.road)
    if family is not None:
        return _with_family(result.to_dict(), family, args.network, criterion)
    return result.to_dict()


def optimization_text(result: dict, args: argparse.Namespace) -> str:
    """Tables 3 and 4 as Markdown (``--table``), else a summary of the optimisation (and,
    with ``--plant-family``, the design on every machine of the family)."""
    if "rows" in result:
        return format_markdown(result["rows"])
    text = summary_text(result)
    report = result.get("family")
    if report is None:
        return text
    head = text.splitlines()
    if result.get("method") == "convex":        # its starts are convex runs, not SQP starts
        head = [line for line in head if " start(s), " not in line]
        head.append(f"  convex method, {result.get('time_s', float('nan')):.1f} s (details: --json)")
    lines = ["\n".join(head),
             f"  over the family: {len(report['variants'])} machines x trims = "
             f"{report['models']} models; worst variant {report['worst_variant']}"]
    for row in report["variants"]:
        j = "undefined" if row["J"] is None else f"{row['J']:.6g}"
        lines.append(f"    {row['variant']:<12} {result.get('criterion', '')} = {j:<10} "
                     f"{'admissible' if row['stable'] else 'NOT admissible'}")
    return "\n".join(lines)


def summary_text(result: dict) -> str:
    """A readable summary of an optimisation result (the --json form has every detail)."""
    units = {"k": "N·m/rad", "c": "N·m·s/rad", "b": "kg·m²"}
    if result.get("network") == "SC-5":
        # the biquadratic's gain scales an admittance (torque per steer rate); its other
        # natural parameters are frequencies and damping ratios, its coefficients mixed
        units = {"k": "N·m·s/rad", "o": "rad/s", "z": "(dimensionless)"}
    worst = result.get("worst") or {}
    value = "undefined" if result.get("J") is None else f"{result['J']:.6g}"
    lines = [f"{result['network']}: {result['criterion']} = {value} "
             f"({'stable' if result.get('stable') else 'UNSTABLE'} over the grid)"]
    for name, value in (result.get("params") or {}).items():
        lines.append(f"  {name:<8} = {value:.6g} {units.get(name[:1], '')}".rstrip())
    if worst:
        lines.append(f"  worst case: roll {worst.get('roll_deg')} deg, {worst.get('speed')} m/s, "
                     f"{worst.get('omega', float('nan')):.4g} rad/s")
    starts = result.get("starts") or []
    ok = sum(1 for s in starts if s.get("stable"))
    elapsed = result.get("elapsed_s", result.get("time_s", float("nan")))
    lines.append(f"  {len(starts)} start(s), {ok} ended stable; "
                 f"{elapsed:.1f} s (details: --json)")
    return "\n".join(lines)


def _convex(args: argparse.Namespace, criterion: str, family=None):
    """Dispatch to the convex design (synth.design.convex.optimize_convex, J_f only)."""
    from synth.design.convex import optimize_convex      # cvxpy: loaded for this method only
    if args.start:
        raise ParameterError("--start is an SQP option; the convex method takes its own starts")
    grid, fr = (family.problem, None) if family is not None else load_plant(args.plant)
    network = args.network if args.order is None else None
    result = optimize_convex(network, grid, fr, criterion, order=args.order,
                             gamma=args.gamma, road=args.road,
                             sqp=None if args.sqp_start == "none" else args.sqp_start)
    return result.to_dict()
