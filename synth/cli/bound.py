"""``synth bound``: the best J_f found over PR admittances of degree ≤ N (the order-n curve).

Each point is a verified design (PR by the exact test, stable by eigenvalues, J_f by the
criteria module), so the curve is a sequence of **upper bounds** on the best J_f any
passive network of that degree can achieve; see :mod:`synth.design.convex.bound`.
"""

from __future__ import annotations

import argparse

from synth.cli import add_json_flag
from synth.cli._options import add_plant_argument, add_plant_family_argument
from synth.design.criteria import GAMMA, ROADS, normalize_criterion
from synth.design.plant_source import load_plant
from synth.family import problem as families
from synth.errors import ParameterError

EXAMPLES = """examples:
  synth bound --criterion Jf --order 2 --plant synthetic --json
  synth bound --criterion Jf --order 6 --curve --plant synthetic      # n = 1 … 6
  synth bound --criterion Jf --order 3 --json                         # the shipped plant
  synth bound --criterion Jf --order 3 --quick                        # one chain only

The answer for degree n is the project's one answer (synth.design.convex.order_best, also
the search's order-n reference and paper/'s order curve): two chains of degrees 1 … n are
climbed (each degree starts from the previous degree's design, the small networks'
optimised element values and seeded random positive-real starts, so neither chain ever
rises), the direct chain (lambda = 1 PR approximation) and the balanced one
(lambda = |Y|, extra notch/random starts), and each degree keeps the better design; the
output says which ("chain_variant").  --full adds a third chain with the optimised
SC-2..SC-4 and the SQP SC-5 as starts (minutes); --quick climbs the direct chain alone.
Every point is a verified design (PR, the stability rule on every trim, J_f by the
criteria module): an UPPER bound on the best J_f of any passive network of degree <= n;
no lower bound is claimed.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "bound", help="best J_f over PR admittances of degree ≤ N (convex, verified)",
        description="Minimise J_f over all positive-real admittances of McMillan degree ≤ N "
                    "by iterative convex approximation (order continuation from degree 0). "
                    "Results are verified designs: upper bounds on the optimum, not lower "
                    "bounds.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--criterion", default="Jf", help="Jf (J_t: use 'synth optimize')")
    parser.add_argument("--order", type=int, required=True, help="degree N (1 … 12)")
    parser.add_argument("--curve", action="store_true",
                        help="report every degree 1 … N, not only N")
    parser.add_argument("--quick", action="store_true",
                        help="climb the direct chain only (faster, may end higher)")
    parser.add_argument("--full", action="store_true",
                        help="add a chain with the optimised SC-2..SC-4 and SQP SC-5 starts")
    parser.add_argument("--gamma", type=float, default=GAMMA)
    parser.add_argument("--road", default="wheelbase", choices=ROADS)
    add_plant_argument(parser)
    add_plant_family_argument(parser)
    add_json_flag(parser)
    parser.set_defaults(handler=bound_command, text=bound_text)


def bound_command(args: argparse.Namespace) -> dict:
    if normalize_criterion(args.criterion) != "Jf":
        raise ParameterError("synth bound computes J_f only; J_t stays with SQP "
                             "('synth optimize NETWORK --criterion Jt')")
    if not 1 <= args.order <= 12:
        raise ParameterError(f"--order must be in 1 … 12, got {args.order}")
    if args.quick and args.full:
        raise ParameterError("--quick and --full exclude each other")
    from synth.design.convex.bound import best_of_chains, order_best, order_chain

    family = None
    if getattr(args, "plant_family", None) is not None:
        if args.plant is not None:
            raise ParameterError("give --plant or --plant-family, not both (a family names its "
                                 "own parameter set)")
        family = families.load_plant_family(args.plant_family)
        grid, fr = family.problem, None
    else:
        grid, fr = load_plant(args.plant)
    if args.quick:
        curve = order_chain(grid, fr, args.order, gamma=args.gamma, road=args.road)
        curve.points[:] = [{**p, "chain_variant": "direct"} for p in curve.points]
        how = "the direct chain alone (--quick)"
    else:
        curve = order_best(grid, fr, args.order, gamma=args.gamma, road=args.road)
        how = "the better of the direct and balanced chains per degree (order_best)"
        if args.full:
            full = order_chain(grid, fr, args.order, full=True, gamma=args.gamma,
                               road=args.road)
            curve = best_of_chains(curve, full, "full")
            how += ", and the chain with the SC-2..SC-4 and SQP SC-5 starts (--full)"
    points = [_point(p) for p in curve.points]
    if family is not None:                       # each degree's design on every machine
        for p in points:
            p["family"] = families.variant_summary(
                family.report_admittance(p["numerator"], p["denominator"], "Jf"))
    if not args.curve:
        chain = [{"order": p["order"], "J": p["J"], "time_s": p["time_s"],
                  "chain_variant": p["chain_variant"], "family": p.get("family")}
                 for p in points]
        return {**points[-1], "chain": chain, "total_time_s": curve.time_s,
                "how": how, "upper_bound_only": True, "notes": curve.notes}
    return {"points": points, "saturates_at": curve.saturates_at, "time_s": curve.time_s,
            "how": how, "upper_bounds_only": True, "notes": curve.notes}


def _point(p: dict) -> dict:
    return {"order": p["order"], "J": p["J"], "numerator": p["numerator"],
            "denominator": p["denominator"], "worst": p["worst"], "stable": p["stable"],
            "chain_variant": p.get("chain_variant"), "family": p.get("family"),
            "time_s": p["time_s"], "steps": len(p["steps"]),
            "step_solve_s": [s["solve_s"] for s in p["steps"]],
            "active": [s["active"] for s in p["steps"]]}


def bound_text(out: dict, args: argparse.Namespace) -> str:
    """The best J_f found per degree (upper bounds: verified designs) and the final design."""
    points = out.get("points") or out["chain"]
    lines = [f"best J_f found, PR admittances of degree ≤ n ({out['how']}; upper bounds, "
             "verified designs):"]
    lines += [f"  n = {p['order']}: J_f = {p['J']:.6g}  ({p['chain_variant']} chain)"
              + (f"; worst variant {p['family']['worst_variant']}" if p.get("family") else "")
              for p in points]
    final = points[-1] if "points" in out else out
    lines.append(f"  degree {final['order']}: numerator {final['numerator']}")
    lines.append(f"  {'':>{len(str(final['order'])) + 7}} denominator {final['denominator']}")
    return "\n".join(lines)
