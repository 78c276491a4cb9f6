"""The ``synth`` command line.

Each subcommand lives in its own module in this package and exposes
``register(subparsers) -> None``; modules are discovered automatically, so adding a
subcommand never touches this file.  A subcommand's handler receives the parsed
``argparse.Namespace`` and returns data (or ``None``); :func:`main` prints it, as JSON
with ``--json`` and otherwise as text: the command's formatter
(``set_defaults(text=fn)``, ``fn(result, args) -> str``) or a readable listing.
"""

from synth.cli._main import (
    Handler, add_json_flag, build_parser, describe_failure, emit, finite_float, main, render_text,
)

__all__ = ["main", "build_parser", "add_json_flag", "emit", "describe_failure", "finite_float",
           "Handler", "render_text"]
