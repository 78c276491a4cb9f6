"""``synth evaluate``: J_t, J_f or the stability verdict of a network over the plant grid."""

from __future__ import annotations

import argparse

from synth.cli import add_json_flag
from synth.design.criteria import CRITERIA, GAMMA, ROADS, evaluate_admittance, normalise_criterion
from synth.design.parameterisation import BiquadraticParameterisation, design_target
from synth.design.plant_source import add_plant_argument, add_plant_family_argument, load_plant
from synth.errors import ParameterError
from synth.networks import Biquadratic, parse_values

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
    parser.set_defaults(handler=evaluate_command)


def admittance_from(network: str, params: dict) -> tuple:
    """(num, den, response function) for NETWORK and its parameters."""
    target = design_target(network)
    if isinstance(target, BiquadraticParameterisation) and set(params) == {
            "a2", "a1", "a0", "d2", "d1", "d0"}:
        bq = Biquadratic(**params)
        if min(params.values()) < 0 or not (params["d2"] > 0 or params["d1"] > 0 or
                                             params["d0"] > 0):
            raise ParameterError("SC-5 coefficients must be non-negative with some d_i > 0")
        _require_pr(bq)
        return bq.numerator, bq.denominator, bq.frequency_response
    z = target.z_from(params)
    if isinstance(target, BiquadraticParameterisation):
        _require_pr(target.biquadratic(z))
    num, den = target.admittance(z)
    return num, den, lambda omega: target.response(z[None, :], omega)[0]


def evaluate_command(args: argparse.Namespace) -> dict:
    normalise_criterion(args.criterion)          # fail before the plant is loaded
    params = parse_values(args.params)
    num, den, response = admittance_from(args.network, params)
    if getattr(args, "plant_family", None) is not None:
        if args.plant is not None:
            raise ParameterError("give --plant or --plant-family, not both")
        from synth.family.problem import load_plant_family
        family = load_plant_family(args.plant_family)
        problem = family.problem.with_settings(gamma=args.gamma, road=args.road)
        family.problem = problem
        out = family.report_admittance(num, den, normalise_criterion(args.criterion))
        out.update(network=args.network, params=params)
        return out
    grid, fr = load_plant(args.plant)
    res = evaluate_admittance(num, den, response(fr.omega), grid, fr, args.criterion,
                              args.gamma, args.road)
    out = res.to_dict()
    out["network"] = args.network
    out["params"] = params
    return out


def _require_pr(bq: Biquadratic) -> None:
    """SC-5 means a positive-real biquadratic: refuse others with the theorem's margin."""
    margin = bq.pr_margin()
    if margin < -1e-12 * max(bq.a1 * bq.d1, 1e-300):
        raise ParameterError(f"SC-5 must be positive-real: a1·d1 − (√(a0·d2) − √(a2·d0))² = "
                             f"{margin:.4g} < 0")
