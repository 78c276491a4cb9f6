"""``synth robustness``: stable ranges (Table 5), damping sensitivities, loop margins."""

from __future__ import annotations

import argparse

import numpy as np

from synth.calibration.parameter_set import parameters_of
from synth.cli import add_json_flag
from synth.cli._options import add_plant_argument
from synth.design import robustness as R
from synth.design.parameterization import NOMINAL_DAMPER, design_target
from synth.design.plant_source import load_plant
from synth.errors import ParameterError
from synth.networks import parse_values
from synth.plant.perturb import read, scalar_names, trim_builder
from synth.plant.synthetic import SyntheticParameters, synthetic_grid

EXAMPLES = """\
examples:
  synth robustness SC-1 --params c=6.944 --plant synthetic --json
  synth robustness SC-3 --params b=0.1699,k=194.14,c=5.744 --plant synthetic --only c
  synth robustness SC-2 --params k=526,c=8.9,b=0.28 --sensitivity --trim 45,7 --plant synthetic
  synth robustness SC-2 --params k=526,c=8.9,b=0.28 --margins --plant synthetic:small
  synth robustness SC-1 --params c=6.944 --no-ranges --trim 30,40 \
      --plant-parameters twist_stiffness,twist_damping,steer_axis_angle
  synth robustness SC-2 --params k=526,c=8.9,b=0.28 --no-ranges --figures figs --plant synthetic

Stable ranges: each parameter alone is moved from its value until the stability rule
first fails at a trim of the grid ((a) a mode with |Im| > 1 rad/s above Re = -0.001 1/s,
or (b) a slow mode beyond the nominal damper's, plus 0.05 1/s); each end reports that trim
(roll deg, speed m/s), the crossing mode's frequency (rad/s) and the clause; "min":
null means stable down to the search limit (value/1e4).  --sensitivity: change of the
wobble (or --mode weave) damping ratio for a 0.01 % rise of each parameter at --trim.
--margins: gain margin, phase margin and closest approach of L = jωYG to -1 per trim.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "robustness", help="stable parameter ranges, damping sensitivities, loop margins",
        description="Robustness of a designed network over the plant grid, as in the study.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("network", metavar="NETWORK", help="SC-1..SC-5 or a network string")
    parser.add_argument("--params", required=True, help="design values, e.g. c=6.944")
    parser.add_argument("--only", default=None, help="comma-separated parameters for the ranges")
    parser.add_argument("--no-ranges", action="store_true", help="skip the stable ranges")
    parser.add_argument("--sensitivity", action="store_true",
                        help="damping-ratio sensitivities at --trim")
    parser.add_argument("--trim", default=None, metavar="ROLL,SPEED",
                        help="trim for --sensitivity, e.g. 45,7 (deg, m/s)")
    parser.add_argument("--mode", default="wobble", choices=("wobble", "weave"))
    parser.add_argument("--plant-parameters", default=None, metavar="NAMES",
                        help="comma-separated motorcycle parameters (e.g. twist_stiffness,"
                             "twist_damping,steer_axis_angle, or dotted paths such as masses.steer, "
                             "inertias.steer.zz, points.p3.x, front.crown_radius): sensitivity "
                             "of the --mode damping "
                             "ratio at --trim to a 0.01 %% rise of each (Fig 30); rebuilds the "
                             "trim with the plant engine (synthetic plant: its own parameters)")
    parser.add_argument("--margins", action="store_true",
                        help="gain/phase margins and Nyquist distance per trim")
    parser.add_argument("--figures", default=None, metavar="DIR",
                        help="write the study's figures (J_t and road-forcing surfaces, root "
                             "loci, Nyquist, road-forcing Bode) for the network and the "
                             "nominal damper as PNGs in DIR")
    add_plant_argument(parser)
    add_json_flag(parser)
    parser.set_defaults(handler=robustness_command)


def robustness_command(args: argparse.Namespace) -> dict:
    params = parse_values(args.params)
    trim = None
    if args.sensitivity or args.plant_parameters:
        if not args.trim:
            raise ParameterError("--sensitivity and --plant-parameters need --trim ROLL,SPEED "
                                 "(deg, m/s)")
        try:
            roll, speed = (float(x) for x in args.trim.split(","))
        except ValueError:
            raise ParameterError(f"--trim must be ROLL,SPEED, got {args.trim!r}") from None
        trim = (roll, speed)
    grid, fr = load_plant(args.plant)
    out: dict = {"network": args.network, "params": params}
    if not args.no_ranges:
        names = [n.strip() for n in args.only.split(",")] if args.only else None
        out["ranges"] = R.stable_ranges(args.network, params, grid, names=names)["ranges"]
    if trim is not None and args.sensitivity:
        out["sensitivity"] = R.damping_sensitivities(args.network, params, grid, trim[0], trim[1],
                                                     mode=args.mode)
    if args.plant_parameters:
        names = [n.strip() for n in args.plant_parameters.split(",") if n.strip()]
        build, base = _plant_builder(args.plant, trim, names)
        out["plant_sensitivity"] = R.plant_parameter_sensitivities(
            build, base, names, args.network, params, mode=args.mode)
    if args.margins:
        out["margins"] = R.loop_margins(args.network, params, grid)
    if args.figures:
        from synth.design.figures import write_figures
        target = design_target(args.network)
        designs = {target.label: target.admittance(target.z_from(params)),
                   f"damper {NOMINAL_DAMPER}": (np.array([NOMINAL_DAMPER]), np.array([1.0]))}
        out["figures"] = write_figures(grid, fr, designs, args.figures)
    return out


def _plant_builder(plant: str | None, trim: tuple[float, float], names: list[str]):
    """(params → one-trim ModelGrid, base values of ``names``) for the chosen plant."""
    roll, speed = trim
    if plant in ("synthetic", "synthetic:small"):
        from dataclasses import asdict

        base = asdict(SyntheticParameters())
        build = lambda p: synthetic_grid((roll,), (speed,), SyntheticParameters(**p))  # noqa: E731
    elif plant is None:
        params = parameters_of()
        known = scalar_names(params)
        base = {n: read(params, n) for n in names if n in known}
        build = trim_builder(params, roll, speed)
    else:
        raise ParameterError("--plant-parameters works with the shipped plant (no --plant) or "
                             "--plant synthetic; an exported grid carries no parameters")
    unknown = [n for n in names if n not in base]
    if unknown:
        raise ParameterError(f"unknown or non-scalar plant parameter(s) {unknown}; dotted "
                             "paths such as twist_stiffness, masses.steer, inertias.steer.zz, "
                             "points.p3.x, front.crown_radius (synth.plant.perturb)")
    return build, {n: base[n] for n in names}
