"""``synth pr-test``: is a real rational function positive-real?

Example::

    synth pr-test --num "1,2" --den "1,1" --json
    {"positive_real": true, "reason": "...", "margin": 0.94...}

Coefficients are comma-separated, highest power first ("1,0,1" is s² + 1).  A list that
starts with a minus sign must be attached with '=': ``--num=-1,2``.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from synth.cli import add_json_flag
from synth.errors import ParameterError
from synth.poly import parse_coefficients
from synth.pr import DEFAULT_RTOL, is_positive_real


def register(subparsers: Any) -> None:
    """Add the ``pr-test`` subcommand."""
    parser = subparsers.add_parser(
        "pr-test",
        help="test whether Y(s) = num(s)/den(s) is positive-real",
        description=(
            "Exact positive-real test of a real rational function (admittance or impedance:\n"
            "Y is PR iff 1/Y is). Coefficients are comma-separated, highest power first,\n"
            "e.g. --num 1,2 --den 1,1 for (s+2)/(s+1); write --num=-1,2 for a leading minus.\n"
            "margin in [-1, 1]: > 0 strictly PR, ~0 on the boundary, < 0 violated."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--num", required=True, help="numerator coefficients a_n,...,a_0")
    parser.add_argument("--den", required=True, help="denominator coefficients d_m,...,d_0")
    parser.add_argument(
        "--rtol", type=float, default=DEFAULT_RTOL,
        help=f"relative tolerance: PR iff margin >= -rtol (default {DEFAULT_RTOL:g})",
    )
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=verdict_text)


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Handler: the verdict, its margin and reason (``PRResult.to_dict``)."""
    num = parse_coefficients(args.num, "--num")
    den = parse_coefficients(args.den, "--den")
    if not (math.isfinite(args.rtol) and 0 <= args.rtol < 1):
        raise ParameterError(f"--rtol must be a finite number in [0, 1), got {args.rtol!r}")
    return is_positive_real(num, den, rtol=args.rtol).to_dict()


def verdict_text(result: dict[str, Any], args: argparse.Namespace) -> str:
    """One line: PR or NOT PR, the margin and the reason."""
    verdict = "PR" if result["positive_real"] else "NOT PR"
    return f"{verdict} (margin {result['margin']:.6g}): {result['reason']}"
