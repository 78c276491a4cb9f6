"""``synth network``: parse, print and compute admittances of networks."""

from __future__ import annotations

import argparse

import sympy

from synth.cli import add_json_flag
from synth.networks import parse_values, resolve_network
from synth.networks.network import SeriesParallelNetwork

EXAMPLES = """\
examples:
  synth network admittance "s(k,c,b)" --params k=100,c=5,b=0.1 --json
  synth network admittance SC-4 --params c1=10,c2=3.333,k=416.67,b=0.6667
  synth network admittance "s(k,c,b)" --symbolic
  synth network info '{"terminals":[0,3],"edges":[[0,1,"k1"],[0,2,"c1"],[1,2,"b"],[1,3,"c2"],[2,3,"k2"]]}'

NETWORK is a name (SC-1 ... SC-4), a series-parallel string such as s(c1,p(c2,k,b))
(s = series, p = parallel; leaves k spring N·m/rad, c damper N·m·s/rad, b inerter kg·m²,
with optional indices), or the JSON graph form {"terminals": [u, v], "edges": [[u, v, name], ...]}.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "network", help="admittance and facts of a spring-damper-inerter network",
        description="Admittance Y(s) = torque / relative angular velocity of a two-terminal network.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="network_command", metavar="ACTION", required=True)

    adm = sub.add_parser("admittance", help="numerator and denominator of Y(s)",
                         description="Y(s) as polynomials in s, highest power first, "
                                     "normalised so the leading denominator coefficient is 1.",
                         epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    adm.add_argument("network", metavar="NETWORK")
    adm.add_argument("--params", default="", help="element values, e.g. k=100,c=5,b=0.1")
    adm.add_argument("--symbolic", action="store_true",
                     help="print the admittance in the element symbols instead of numbers")
    add_json_flag(adm)
    adm.set_defaults(handler=admittance_command, text=admittance_text)

    info = sub.add_parser("info", help="element counts, canonical form, series-parallel or not",
                          epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    info.add_argument("network", metavar="NETWORK")
    add_json_flag(info)
    info.set_defaults(handler=info_command)


def admittance_command(args: argparse.Namespace) -> dict:
    net = resolve_network(args.network)
    if args.symbolic:
        num, den = net.symbolic_admittance()
        result = {"network": str(net), "numerator": [str(c) for c in num.all_coeffs()],
                  "denominator": [str(c) for c in den.all_coeffs()],
                  "expression": str(sympy.factor(num.as_expr() / den.as_expr()))}
    else:
        num, den = net.admittance(parse_values(args.params))
        result = {"network": str(net), "numerator": num.tolist(), "denominator": den.tolist()}
    return result


def admittance_text(result: dict, args: argparse.Namespace) -> str:
    return (f"Y(s) for {result['network']}\n  numerator   {result['numerator']}\n"
            f"  denominator {result['denominator']}")


def info_command(args: argparse.Namespace) -> dict:
    net = resolve_network(args.network)
    sp = net if isinstance(net, SeriesParallelNetwork) else net.to_series_parallel()
    num, den = net.symbolic_admittance()
    result = {
        "network": str(net),
        "elements": list(net.element_names),
        "counts": net.counts(),
        "reactive": net.reactive_count,
        "series_parallel": sp is not None,
        "canonical": str(sp.canonical()) if sp is not None else None,
        "mcmillan_degree": max(num.degree(), den.degree()),
        "graph": net.to_json(),
    }
    return result
