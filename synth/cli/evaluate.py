"""``synth evaluate``: J_t, J_f or the stability verdict of a network over the plant grid."""

from __future__ import annotations

import argparse

from synth.cli import add_json_flag
from synth.cli._options import add_plant_argument, add_plant_family_argument
from synth.design.criteria import CRITERIA, GAMMA, ROADS, evaluate_admittance, normalize_criterion
from synth.design.parameterization import admittance_of
from synth.design.plant_source import load_plant
from synth.errors import ParameterError
from synth.family import problem as families
from synth.networks import parse_values

EXAMPLES = """\
examples:
  synth evaluate SC-1 --params c=6.944 --criterion Jt --plant synthetic --json
  synth evaluate SC-3 --params b=0.1699,k=194.14,c=5.744 --criterion Jf --plant synthetic
  synth evaluate "s(k,c,b)" --params k=236,c=7,b=0.207 --criterion stability --plant synthetic
  synth evaluate SC-5 --params k=10,omega1=25,omega2=25,zeta1=0.1,zeta2=0.4 --plant synthetic
  synth evaluate SC-5 --params a2=10,a1=50,a0=6250,d2=1,d1=20,d0=625 --plant synthetic

Output (JSON): {"J": .., "stable": bool, "worst": {"roll_deg": deg, "speed": m/s,
"omega": rad/s}} -- omega is the design frequency of the worst point for Jf, the damped
natural frequency of the least-damped mode for Jt, the binding mode's |Im| for stability.
"stable" is the stability rule: (a) Re <= -0.001 1/s for every mode with |Im| > 1 rad/s,
(b) slow modes (|Im| <= 1 rad/s) no more unstable than with the nominal damper 6.944 fitted,
plus 0.05 1/s, at every trim.  For --criterion stability J is the rule's smallest margin
(bound - Re, 1/s; >= 0 admissible) and "clause" names the binding clause.  Units: k N·m/rad,
c N·m·s/rad, b kg·m²; SC-5 natural k N·m·s/rad, omega rad/s.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "evaluate", help="J_t, J_f or stability of a network over the plant grid",
        description="Evaluate a network with given element values on every model of the plant "
                    "grid, reporting the worst case (roll angle, speed, frequency).",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("network", metavar="NETWORK", help="SC-1..SC-5, or a network string")
    parser.add_argument("--params", required=True, help="values, e.g. k=194.14,c=5.744,b=0.1699")
    parser.add_argument("--criterion", default="Jt", help=f"one of {', '.join(CRITERIA)}")
    parser.add_argument("--gamma", type=float, default=GAMMA, help="J_f Nyquist weight (16)")
    parser.add_argument("--road", default="wheelbase", choices=ROADS,
                        help="road input: both wheels with wheelbase delay, or front only")
    add_plant_argument(parser)
    add_plant_family_argument(parser)
    add_json_flag(parser)
    parser.set_defaults(handler=evaluate_command, text=evaluation_text)


def evaluate_command(args: argparse.Namespace) -> dict:
    normalize_criterion(args.criterion)          # fail before the plant is loaded
    params = parse_values(args.params)
    num, den, response = admittance_of(args.network, params)
    if getattr(args, "plant_family", None) is not None:
        if args.plant is not None:
            raise ParameterError("give --plant or --plant-family, not both")
        family = families.load_plant_family(args.plant_family)
        family.problem = family.problem.with_settings(gamma=args.gamma, road=args.road)
        out = family.report_admittance(num, den, normalize_criterion(args.criterion))
        out.update(network=args.network, params=params)
        return out
    grid, fr = load_plant(args.plant)
    res = evaluate_admittance(num, den, response(fr.omega), grid, fr, args.criterion,
                              args.gamma, args.road)
    out = res.to_dict()
    out["network"] = args.network
    out["params"] = params
    return out


def evaluation_text(out: dict, args: argparse.Namespace) -> str:
    """The criterion's value, the verdict of the stability rule and the worst case."""
    worst = out.get("worst") or {}
    values = ", ".join(f"{k}={v:g}" for k, v in out["params"].items())
    lines = [f"{out['network']} ({values}): {out['criterion']} = {out['J']:.6g}; "
             f"{'stable' if out['stable'] else 'UNSTABLE'} under the stability rule"]
    if worst:
        lines.append(f"  worst case: roll {worst.get('roll_deg')} deg, {worst.get('speed')} m/s, "
                     f"{worst.get('omega', float('nan')):.4g} rad/s")
    stability = out.get("stability") or {}
    if "clause" in stability:
        lines.append(f"  binding clause ({stability['clause']}): margin "
                     f"{stability['margin']:.4g} 1/s at roll {stability['trim']['roll_deg']} deg, "
                     f"{stability['trim']['speed']} m/s")
    if "worst_variant" in out:
        lines.append(f"  over {len(out['variants'])} machines ({out['models']} models): worst "
                     f"{out['worst_variant']}; inadmissible on "
                     f"{', '.join(out['inadmissible']) or 'none'}")
    lines.append("  (details: --json)")
    return "\n".join(lines)
