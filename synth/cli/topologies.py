"""``synth topologies``: count, list and draw every candidate network up to N elements."""

from __future__ import annotations

import argparse
import json
import os
import sys

from synth.cli import add_json_flag
from synth.cli._paths import writable_file
from synth.enumeration import check_enumerable, check_families, network_counts
from synth.errors import ParameterError
from synth.networks import parse_values, resolve_network
from topologies import api as topologies    # not the package: see topologies/api.py
from topologies.facts import describe, network_text
from topologies.filters import Filters

EXAMPLES = """\
examples:
  synth topologies --max-elements 4 --count --json           irreducible series-parallel, by size
  synth topologies --max-elements 5 --all --count             bridges and other graphs too
  synth topologies --max-elements 3 --reducible --kinds c --count
  synth topologies --max-elements 3 --format jsonl            one network per line, with its facts
  synth topologies --max-elements 4 --max-reactive 2 --max-c 3 --families --json
  synth topologies --max-elements 5 --families --format jsonl  one family per line, streamed
  synth topologies draw "s(c1,p(c2,k,b))" -o sc4.svg --values c1=10,c2=3.33,k=416.7,b=0.667
  synth topologies draw SC-2 -o sc2.png --style electrical

Networks are irreducible by default: no two elements of one kind directly in series or
in parallel (they would merge into one).  Series-parallel networks print as strings
(s = series, p = parallel; k spring, c damper, b inerter); others as graph JSON
{"terminals": [0, 1], "edges": [[u, v, name], ...]}.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "topologies", help="enumerate, count and draw candidate networks",
        description="Every two-terminal spring-damper-inerter network up to N elements, each "
                    "once up to the symmetries of series and parallel connection (and graph "
                    "isomorphism, terminals swappable).",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--max-elements", type=int, metavar="N", help="largest element count")
    parser.add_argument("--min-elements", type=int, default=1, metavar="N",
                        help="smallest element count (default 1)")
    scope = parser.add_mutually_exclusive_group()
    scope.add_argument("--series-parallel", dest="series_parallel_only", action="store_true",
                       default=True, help="series-parallel networks only (default)")
    scope.add_argument("--all", dest="series_parallel_only", action="store_false",
                       help="also bridges and every other non-series-parallel network")
    red = parser.add_mutually_exclusive_group()
    red.add_argument("--irreducible", dest="irreducible", action="store_true", default=True,
                     help="no same-kind elements directly in series/parallel (default)")
    red.add_argument("--reducible", dest="irreducible", action="store_false",
                     help="keep reducible networks too (e.g. s(c1,c2))")
    parser.add_argument("--kinds", default="kcb", help="allowed kinds, e.g. kc (default kcb)")
    for kind, word in (("k", "springs"), ("c", "dampers"), ("b", "inerters")):
        parser.add_argument(f"--max-{kind}", type=int, metavar="N", help=f"at most N {word}")
    parser.add_argument("--max-reactive", type=int, metavar="N",
                        help="at most N reactive elements (springs plus inerters)")
    parser.add_argument("--count", action="store_true", help="print exact counts by element number")
    parser.add_argument("--families", action="store_true",
                        help="group into certified admittance families (exact certificates; N <= 6 with the "
                             "default filters is read from the shipped artefact in under a second, "
                             "otherwise computed: about 8 CPU-minutes at N = 6), "
                             "streamed with --format jsonl")
    parser.add_argument("--format", choices=("text", "jsonl"), default="text",
                        help="listing format: text (one network per line) or jsonl (with facts)")
    add_json_flag(parser)
    parser.set_defaults(handler=enumerate_command)

    sub = parser.add_subparsers(dest="topologies_command", metavar="ACTION")
    draw = sub.add_parser("draw", help="draw a network to .svg or .png",
                          description="Draw a network with mechanical symbols (zigzag spring, "
                                      "dashpot, inerter) or their electrical analogues.",
                          epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    draw.add_argument("network", metavar="NETWORK", help="SC-1..SC-4, s(...)/p(...) text or graph JSON")
    draw.add_argument("-o", "--output", required=True, help="output file (.svg or .png)")
    draw.add_argument("--values", default="", help="element values, e.g. k=100,c=5,b=0.1")
    draw.add_argument("--style", choices=("mechanical", "electrical"), default="mechanical")
    add_json_flag(draw)
    draw.set_defaults(handler=draw_command)


def _filters(args: argparse.Namespace) -> dict:
    if args.max_elements is None:
        raise ParameterError("--max-elements N is required (or use 'synth topologies draw ...')")
    per_kind = {k: getattr(args, f"max_{k}") for k in "kcb" if getattr(args, f"max_{k}") is not None}
    return dict(min_elements=args.min_elements, series_parallel_only=args.series_parallel_only,
                irreducible=args.irreducible, kinds=args.kinds, max_per_kind=per_kind or None,
                max_reactive=args.max_reactive)


def enumerate_command(args: argparse.Namespace):
    filters = _filters(args)
    f = Filters.make(args.max_elements, **filters)
    if args.count:
        counts = network_counts(f)
        return {"counts": {str(n): c for n, c in counts.items()}, "total": sum(counts.values())}
    if args.families:
        check_families(f)
    else:
        check_enumerable(f)          # refused now, not after hours or all the memory
    out = sys.stdout
    if args.families:
        families = (_family_record(fam, network_text)
                    for fam in topologies.iter_families(args.max_elements, **filters))
        if args.format != "jsonl":
            fams = list(families)
            return {"families": fams, "count": len(fams)}
        try:
            for record in families:     # streamed: one family per line, as it is complete
                out.write(json.dumps(record) + "\n")
                out.flush()
        except BrokenPipeError:
            sys.stdout = open(os.devnull, "w")
        return None
    try:
        for net in topologies.iter_networks(args.max_elements, **filters):
            if args.format == "jsonl":
                out.write(json.dumps(describe(net)) + "\n")
            else:
                out.write((str(net) if net.is_series_parallel else json.dumps(net.to_json())) + "\n")
        out.flush()
    except BrokenPipeError:
        # The reader (e.g. `head`) stopped listening: stop streaming quietly.
        sys.stdout = open(os.devnull, "w")
    return None


def _family_record(fam, network_text) -> dict:
    return {"key": fam.key, "representative": network_text(fam.representative),
            "element_count": fam.element_count, "mcmillan_degree": fam.mcmillan_degree,
            "members": [network_text(m) for m in fam.members]}


def draw_command(args: argparse.Namespace) -> dict:
    from synth.draw import draw_network

    writable_file(args.output, "-o/--output")
    net = resolve_network(args.network)
    values = parse_values(args.values) if args.values else None
    draw_network(net, args.output, values=values, style=args.style)
    return {"network": str(net), "output": args.output, "style": args.style}
