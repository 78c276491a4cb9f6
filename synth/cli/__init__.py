"""The ``synth`` command line.

Each subcommand lives in its own module in this package and exposes
``register(subparsers) -> None``; modules are discovered automatically, so adding a
subcommand never touches this file.  A subcommand's handler receives the parsed
``argparse.Namespace`` and returns a JSON-serialisable object (printed with ``--json``)
or ``None``; it prints its own human-readable output otherwise.
"""

from synth.cli._main import (
    Handler, add_json_flag, build_parser, describe_failure, emit, finite_float, main,
)

__all__ = ["main", "build_parser", "add_json_flag", "emit", "describe_failure", "finite_float",
           "Handler"]
