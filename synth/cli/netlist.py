"""``synth netlist``: export a network with element values as a SPICE or JSON netlist."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from synth.cli import add_json_flag
from synth.cli._paths import writable_file
from synth.errors import EnvironmentProblem, ParameterError
from synth.netlist import read_netlist, to_json_netlist, to_spice
from synth.networks import HAND_DESIGNS, parse_values, resolve_network
from synth.networks.named import _normalize_name

EXAMPLE = """\
examples:
  synth netlist SC-3 --params k=194.15,c=5.744,b=0.1699 -o sc3.cir
  synth netlist "s(c1,p(c2,k,b))" --params c1=10,c2=3.33,k=416.67,b=0.667 --json
  synth netlist SC-4 --hand-design -o sc4.json        # JSON netlist (by extension)
  synth netlist --read sc3.cir --json                  # import a netlist back

Force-current analogy: spring k -> inductor L = 1/k (H), damper c -> resistor R = 1/c (Ohm),
inerter b -> capacitor C = b (F); ports t1, t2; admittance I/V = torque/angular velocity.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "netlist", help="export a network as a SPICE subcircuit or JSON netlist",
        description=__doc__, epilog=EXAMPLE, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("network", nargs="?",
                        help="SC-1..SC-4, a network string such as 's(k,c,b)', or graph JSON")
    parser.add_argument("--params", default="",
                        help="element values name=value,... (k N·m/rad, c N·m·s/rad, b kg·m²)")
    parser.add_argument("--hand-design", action="store_true",
                        help="use the study's published hand design (SC-3, SC-4)")
    parser.add_argument("--name", default="compensator", help="subcircuit name")
    parser.add_argument("-o", "--output", help="write the netlist here (.json → JSON form)")
    parser.add_argument("--read", metavar="FILE", help="import a SPICE/JSON netlist instead")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=netlist_text)


def run(args: argparse.Namespace) -> dict | str:
    if args.output:
        writable_file(args.output, "-o/--output")
    if args.read:
        try:
            text = Path(args.read).read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise ParameterError(f"--read {args.read}: not a text netlist (SPICE or JSON)") from None
        except OSError as exc:
            raise EnvironmentProblem(f"--read {args.read}: {exc.strerror or exc}") from None
        network, values = read_netlist(text)
        text = to_spice(network, values, args.name)
    else:
        if not args.network:
            raise ParameterError("give a NETWORK (or --read FILE)")
        network = resolve_network(args.network)
        values = parse_values(args.params)
        if args.hand_design:
            key = _normalize_name(args.network)
            if key not in HAND_DESIGNS:
                raise ParameterError(f"no published hand design for {args.network!r}; "
                                     f"known: {sorted(HAND_DESIGNS)}")
            values = {**HAND_DESIGNS[key], **values}
        text = to_spice(network, values, args.name)
    as_json = to_json_netlist(network, values)
    if args.output:
        path = Path(args.output)
        path.write_text(json.dumps(as_json, indent=2) + "\n" if path.suffix == ".json" else text)
    return {**as_json, "spice": text, "output": args.output}


def netlist_text(result: dict, args: argparse.Namespace) -> str:
    """The SPICE text, or where it was written."""
    return f"wrote {result['output']}" if result["output"] else result["spice"].rstrip("\n")
