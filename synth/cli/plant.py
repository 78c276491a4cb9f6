"""``synth plant``: trims, modes, grids and exports of the motorcycle model."""

from __future__ import annotations

import argparse
from pathlib import Path
import time

from synth.cli import add_json_flag
from synth.cli._paths import writable_file
from synth.cli.plant_calibration import register_cli
from synth.design.closed_loop import closed_loop_matrices
from synth.errors import ParameterError
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, ModelGrid
from synth.networks import parse_values, resolve_network
from synth.plant import Plant, load_parameters, build_grid
from synth.plant.engine import _grid_paths
from synth.plant.export import export_grid
from synth.plant.whipple import benchmark_report
from synth.family import problem as families
from synth.family.spec import resolve_parameter_file

EXAMPLES = """\
examples:
  synth plant trim --params sl2001 --roll 30 --speed 20 --json
  synth plant modes --params sl2001 --roll 0 --speed 40
  synth plant modes --params sl2001 --roll 15 --speed 30 --network c --params-of-network c=6.944
  synth plant build --params sl2001 --grid paper
  synth plant export --params sl2001 -o plant.npz
  synth plant export --params gsxr1000 -o gsxr.npz && synth optimize SC-2 --plant gsxr.npz
  synth plant family -o union.npz && synth search --plant union.npz --max-elements 3 --store s.sqlite
  synth plant whipple --speeds 0,0.5,1,1.5,2,2.5,3,3.5,4,4.5,5,5.5,6,6.5,7,7.5,8,8.5,9,9.5,10 --json

Conventions: SAE axes (x forward, y right, z down); roll and steer positive to the right;
speeds in m/s, roll in degrees.  Parameter sets: gsxr1000 (the shipped calibrated
machine), sl2001 (Sharp & Limebeer 2001, with the study's MF-MC tyres), or a JSON file of
the sl2001 layout.  The steering damper is not part of the plant.
"""


def _common(parser: argparse.ArgumentParser, trim_point: bool = True) -> None:
    parser.add_argument("--params", default="sl2001", metavar="NAME",
                        help="parameter set: gsxr1000 (the shipped calibrated machine, plant v3), gsxr1000_v2, gsxr1000_v1, "
                             "sl2001, a name in synth/data or a JSON path (default sl2001)")
    parser.add_argument("--tyre", default="mfmc", choices=("mfmc", "linear"),
                        help="tyre model (default mfmc, the study's motorcycle Magic Formula)")
    if trim_point:
        parser.add_argument("--roll", type=float, default=0.0, help="trim roll angle, deg")
        parser.add_argument("--speed", type=float, required=True, help="trim speed, m/s")
    add_json_flag(parser)


def _grid_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--grid", default="paper", choices=("paper",),
                        help="model set: paper = Ω, rolls 0,3,…,45 deg × speeds 7,9,…,75 m/s")
    parser.add_argument("--rolls", help="comma-separated roll angles (deg) instead of the grid's")
    parser.add_argument("--speeds", help="comma-separated speeds (m/s) instead of the grid's")


def _floats(text: str | None, default, option: str) -> list[float]:
    if not text:
        return list(default)
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(f"{option} must be comma-separated numbers, got '{text}'") from None


def _grid_axes(args) -> tuple[list[float], list[float]]:
    return (_floats(args.rolls, PAPER_ROLLS_DEG, "--rolls"),
            _floats(args.speeds, PAPER_SPEEDS, "--speeds"))


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "plant", help="motorcycle model: trims, modes, linear-model grids, exports",
        description="The motorcycle model engine (multibody model, MF-MC tyres, steady turns, "
                    "linearisations).", epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="plant_command", metavar="ACTION", required=True)
    fmt = argparse.RawDescriptionHelpFormatter
    # calibrate and plot belong to the calibrated machine (synth.calibration).
    register_cli(sub)

    trim = sub.add_parser("trim", help="steady-turning trim", epilog=EXAMPLES, formatter_class=fmt,
                          description="Solve the steady turn at a roll angle and speed.")
    _common(trim)
    trim.set_defaults(handler=trim_command, text=trim_text)

    modes = sub.add_parser("modes", help="eigenvalues with frequency, damping and mode name",
                           epilog=EXAMPLES, formatter_class=fmt,
                           description="Eigenvalues of the linear model at a trim, optionally "
                                       "with a network T = -Y(s)·sδ in the steering loop.")
    _common(modes)
    modes.add_argument("--network", help="network in the steering loop (e.g. c, SC-2, s(k,c,b))")
    modes.add_argument("--params-of-network", default="", metavar="VALUES",
                       help="element values, e.g. k=100,c=5,b=0.1")
    modes.add_argument("--max-frequency", type=float, default=200.0,
                       help="list modes with |λ| up to this (rad/s; default 200)")
    modes.set_defaults(handler=modes_command, text=modes_text)

    build = sub.add_parser("build", help="trims and linear models over the study's grid (cached)",
                           epilog=EXAMPLES, formatter_class=fmt,
                           description="Build and cache the trims and linear models of Ω.")
    _common(build, trim_point=False)
    _grid_options(build)
    build.add_argument("--workers", type=int, default=None, help="processes (default: CPUs, ≤ 4)")
    build.add_argument("--no-cache", action="store_true",
                       help="rebuild even if cached (the result is stored again)")
    build.set_defaults(handler=build_command)

    export = sub.add_parser("export", help="state space, G and P11 of the grid to an .npz",
                            epilog=EXAMPLES, formatter_class=fmt,
                            description="Export the grid (schema: synth.plant.export).")
    _common(export, trim_point=False)
    export.add_argument("-o", "--output", required=True, help="output .npz path")
    _grid_options(export)
    export.add_argument("--workers", type=int, default=None)
    export.set_defaults(handler=export_command)

    family = sub.add_parser("family", help="a machine family's variants x trims as one grid .npz",
                            epilog=EXAMPLES, formatter_class=fmt,
                            description="Build (or read from the cache) the grids of a machine "
                                        "family's design variants and write their union as a "
                                        "ModelGrid .npz (+ .fr.npz): --plant PATH then designs "
                                        "over the family in every command (search, bound).")
    family.add_argument("family", nargs="?", default="default",
                        help="family file (TOML/JSON; default: synth/data/family_gsxr1000.toml)")
    family.add_argument("-o", "--output", required=True, help="output .npz path")
    family.add_argument("--jobs", type=int, default=2, help="processes building grids (2)")
    add_json_flag(family)
    family.set_defaults(handler=family_command)

    whipple = sub.add_parser("whipple", help="benchmark bicycle eigenvalues (Whipple limit)",
                             epilog=EXAMPLES, formatter_class=fmt,
                             description="Straight-running eigenvalues of the benchmark bicycle "
                                         "(Meijaard et al. 2007) computed by the engine, and its "
                                         "weave and capsize speeds.")
    whipple.add_argument("--speeds", default="0,1,2,3,4,5,6,7,8,9,10",
                         help="comma-separated speeds, m/s")
    add_json_flag(whipple)
    whipple.set_defaults(handler=whipple_command)


def _parameters(args):
    """The parameter set ``--params`` names: a name (gsxr1000 = the shipped calibrated
    machine) or a JSON path (:func:`synth.family.spec.resolve_parameter_file`), with the
    chosen tyre model."""
    if Path(args.params).name == "gsxr1000.json":
        raise ParameterError("gsxr1000.json holds the machine's published facts, not a parameter "
                             "set; the shipped machine is '--params gsxr1000'")
    if args.params in ("whipple", "whipple_benchmark"):
        return load_parameters(args.params)
    return load_parameters(str(resolve_parameter_file(args.params)), tyre=args.tyre)


def _plant(args):
    return Plant(_parameters(args))


def trim_command(args) -> dict:
    plant = _plant(args)
    trim = plant.trim(args.roll, args.speed)
    return {"params": plant.params.name, "version": plant.version, "trim": trim.summary()}


def trim_text(result: dict, args) -> str:
    lines = [f"steady turn of {result['params']}: roll {args.roll:g} deg, speed {args.speed:g} m/s"]
    for key, value in result["trim"].items():
        lines.append(f"  {key:24s} {value}")
    return "\n".join(lines)


def _compensator(args):
    if not args.network:
        return None
    network = resolve_network(args.network)
    values = parse_values(args.params_of_network)
    return network.admittance(values)


def modes_command(args) -> dict:
    # The loop closure belongs to design (one implementation, exact for improper Y).

    plant = _plant(args)
    trim = plant.trim(args.roll, args.speed)
    model = plant.linear_model(args.roll, args.speed, trim=trim)
    compensator = _compensator(args)
    A = (None if compensator is None
         else closed_loop_matrices(ModelGrid.stack([model]), *compensator)[0])
    modes = plant.modes(args.roll, args.speed, A=A, trim=trim)
    listed = [m.as_dict() for m in modes if m.natural_frequency <= args.max_frequency]
    return {"params": plant.params.name, "roll_deg": args.roll, "speed": args.speed,
            "network": args.network, "modes": listed}


def modes_text(result: dict, args) -> str:
    lines = [f"{'mode':18s} {'Re λ (1/s)':>12s} {'Im λ (rad/s)':>13s} {'ζ':>8s}"]
    for m in result["modes"]:
        re, im = m["eigenvalue"]
        lines.append(f"{m['name']:18s} {re:12.3f} {im:13.3f} {m['damping_ratio']:8.4f}")
    return "\n".join(lines)


def build_command(args) -> dict:
    params = _parameters(args)
    rolls, speeds = _grid_axes(args)
    start = time.perf_counter()
    grid, _ = build_grid(params, rolls, speeds, workers=args.workers, refresh=args.no_cache)
    _, path, _ = _grid_paths(params, rolls, speeds)
    return {"params": params.name, "version": grid.version, "models": len(grid),
            "states": grid.state_count, "cache": str(path),
            "seconds": round(time.perf_counter() - start, 3)}


def export_command(args) -> dict:
    writable_file(args.output, "-o/--output")
    params = _parameters(args)
    rolls, speeds = _grid_axes(args)
    grid, _ = build_grid(params, rolls, speeds, workers=args.workers)
    return export_grid(grid, args.output)


def family_command(args) -> dict:
    writable_file(args.output, "-o/--output")
    start = time.perf_counter()
    fam = families.load_plant_family(args.family, workers=args.jobs)
    out = families.save_union(fam, args.output)
    out["seconds"] = round(time.perf_counter() - start, 3)
    return out


def whipple_command(args) -> dict:
    return benchmark_report(_floats(args.speeds, (), "--speeds"))
