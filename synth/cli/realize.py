"""``synth realize``: build a spring–damper–inerter network for a positive-real admittance."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from synth.cli import add_json_flag
from synth.cli._options import add_plant_argument
from synth.cli._paths import writable_file
from synth.design.plant_source import load_plant
from synth.design.reduction_check import reduction_plant_check
from synth.errors import ParameterError
from synth.lti import DESIGN_LOG10_RANGE
from synth.poly import parse_coefficients
from synth.realize import ALIASES, METHODS, realize
from synth.realize.result import response

EXAMPLE = """\
examples:
  synth realize --num "5.744,194.1472,0" --den "1,33.8,1142.44" --method catalogue
      → s(b,p(k,c)) with b = 0.1699 kg·m², k = 194.1 N·m/rad, c = 5.744 N·m·s/rad (SC-3)
  synth realize --num "1,1,1" --den "1,1,4" --method bott-duffin --json -o bd.cir --draw bd.svg
      → 8 elements (6 reactive + 2 dampers, series-parallel)
  synth realize --num "1,1,1" --den "1,1,4" --method bott-duffin-rpfg -o rpfg.cir --draw rpfg.svg
      → 7 elements (5 reactive + 2 dampers, a bridge)
  synth realize --num "1,0,3,0" --den "1,0,1" --method foster
  synth realize --method bott-duffin-rpfg --reduce 1e-6
      --num "12.396537167758343,555.3621572111791,12634.687775716873,343138.2598335366"
      --den "1,26.510028315476543,826.0471360944941,8.865283987175432e-06"
      → the pole at -1.07e-8 rad/s moves to 0 (admittance change ≤ 1e-6 on the design band):
        8 elements of ordinary size instead of a 3.9e10 N·m·s/rad damper and 1e17 kg·m²
        inerters; J_f and stability of original and reduced admittance on the plant

--reduce TOL removes near-degenerate features first — roots far below or above the band,
near-cancelling pole-zero pairs, tiny leading/trailing coefficients — as long as Y changes
by at most TOL (relative, max over --band) in total and stays positive real (restored by
the smallest parallel damper if needed, else the step is skipped).  Each step is reported,
the output says "target_realised": "exact" or "reduced", and gives the network's error
against the reduced target (≤ 1e-8) and against the original (on the band and over the
original's verification range).  When something was reduced, J_f and closed-loop
stability of the original and the reduced admittance are evaluated on --plant
(JSON key plant_check); --no-plant-check skips that.

Coefficients are highest power first; Y(s) = num/den is torque/angular velocity
(N·m·s/rad).  Every result is verified at 200 log-spaced frequencies (error reported).
'brune' may need an ideal lever (transformer): it is flagged and 'auto' never returns it.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "realize", help="realise a PR admittance as a network (Foster, Cauer, Brune, "
                        "Bott–Duffin, Bott–Duffin–RPFG, catalogue)",
        description=__doc__, epilog=EXAMPLE, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--num", required=True, help="numerator coefficients, highest power first")
    parser.add_argument("--den", required=True, help="denominator coefficients, highest power first")
    parser.add_argument("--method", default="auto", choices=METHODS + tuple(ALIASES),
                        help="bott-duffin: classic (series-parallel); bott-duffin-rpfg (alias "
                             "pantell): with the Reza–Pantell–Fialkow–Gerst bridge, one reactive "
                             "element fewer per Bott–Duffin step; auto: the smallest verified "
                             "transformerless result")
    parser.add_argument("-o", "--output", help="write the SPICE subcircuit (.cir) or JSON (.json)")
    parser.add_argument("--draw", metavar="FILE", help="draw the network (.svg or .png)")
    parser.add_argument("--style", default="mechanical", choices=("mechanical", "electrical"))
    parser.add_argument("--reduce", type=float, metavar="TOL", default=None,
                        help="reduce a near-degenerate target first, changing Y by at most TOL "
                             "(relative, max over --band), e.g. 1e-6; default: no reduction")
    parser.add_argument("--band", default="design", metavar="LO,HI",
                        help="band of interest for --reduce in rad/s: 'LO,HI', 'design' (the "
                             "J_f design band 10^1.3..10^1.85 rad/s, the default) or 'auto' "
                             "(three decades either side of the median root magnitude)")
    add_plant_argument(parser)
    parser.add_argument("--no-plant-check", action="store_true",
                        help="with --reduce: do not evaluate J_f and stability on the plant")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=realization_text)


def parse_band(text: str) -> tuple[float, float] | None:
    """``--band``: 'design' → the J_f design band, 'auto' → None (realize's default),
    'LO,HI' → (LO, HI) rad/s.  Raises ParameterError otherwise."""
    key = text.strip().lower()
    if key == "design":
        return 10.0 ** DESIGN_LOG10_RANGE[0], 10.0 ** DESIGN_LOG10_RANGE[1]
    if key == "auto":
        return None
    values = parse_coefficients(text, "--band")
    if values.size != 2 or not (0 < values[0] < values[1]):
        raise ParameterError(f"--band must be 'LO,HI' with 0 < LO < HI (rad/s), 'design' or "
                             f"'auto'; got {text!r}")
    return float(values[0]), float(values[1])


def plant_check(result, plant: str | None) -> dict:
    """The plant check of a reduced realisation
    (:func:`synth.design.reduction_check.reduction_plant_check`) on ``--plant``."""
    grid, fr = load_plant(plant)
    y = None if result.network is None else response(result.network, result.values, fr.omega)
    return reduction_plant_check(result.reduction.original, result.target, grid, fr,
                                 network_response=y)


def run(args: argparse.Namespace) -> dict:
    if args.output:
        writable_file(args.output, "-o/--output")
    if args.draw:
        writable_file(args.draw, "--draw")
    band = parse_band(args.band) if args.reduce is not None else None
    result = realize(parse_coefficients(args.num, "--num"), parse_coefficients(args.den, "--den"),
                     method=args.method, reduce=args.reduce, band=band)
    out = result.to_dict()
    if result.reduction is not None and not args.no_plant_check:
        out["plant_check"] = plant_check(result, args.plant)
    out["spice"] = result.spice()
    if args.output:
        path = Path(args.output)
        path.write_text(json.dumps(out, indent=2) + "\n" if path.suffix == ".json" else out["spice"])
        out["output"] = str(path)
    if args.draw:
        if result.network is None:
            raise ParameterError("a Brune network with ideal transformers cannot be drawn as a "
                                 "spring–damper–inerter network; use --method bott-duffin")
        from synth.draw import draw_network

        draw_network(result.network, args.draw, values=result.values, style=args.style)
        out["drawing"] = args.draw
    return out


def realization_text(out: dict, args: argparse.Namespace) -> str:
    """The network, its element values, the checks and the notes."""
    lines = [f"network: {out['network'] if out['network'] is not None else out['description']}",
             f"method: {out['method']}   elements: {out['element_count']} "
             f"(reactive {out['reactive_count']})   verification error: "
             f"{out['verification_error']:.2e}"]
    lines += [f"  {e['name']} = {e['value']:.6g} {e['unit']}" for e in out["elements"]]
    if args.reduce is not None:
        lines.append(f"target realised: {out['target_realised']}")
    if out["reduction"] is not None:
        err = out["error_vs_original"]
        lines.append(f"error vs original: {err['band']:.2e} on {err['band_rad_s'][0]:.4g}–"
                     f"{err['band_rad_s'][1]:.4g} rad/s, {err['verification_range']:.2e} over "
                     "the original's verification frequencies" if err["verification_range"]
                     is not None else f"error vs original: {err['band']:.2e} on the band")
    if "plant_check" in out:
        pc = out["plant_check"]
        lines.append("on the plant: " + ", ".join(
            f"{k} J_f = {v['Jf']:.6g} ({'stable' if v['stable'] else 'UNSTABLE'})"
            for k, v in pc.items() if isinstance(v, dict))
            + f"; J_f relative change {pc['Jf_relative_change']:.2e}")
    lines += [f"note: {n}" for n in out["notes"]]
    if args.output:
        lines.append(f"wrote {args.output}")
    return "\n".join(lines)
