"""The ``synth`` entry point: the parser built from the subcommand modules, and the
one place a command's result is printed and its failure reported."""


from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

from synth import __version__
from synth.errors import SynthError, exit_code_of

Handler = Callable[[argparse.Namespace], Any]


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    """Give ``parser`` the ``--json`` flag every subcommand has."""
    parser.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="synth",
        description=(
            "Passive mechanical network synthesis for motorcycle steering compensators.\n"
            "Networks are written s(...) for series, p(...) for parallel, with leaves k (spring,\n"
            "N·m/rad), c (damper, N·m·s/rad) and b (inerter, kg·m²), e.g. SC-4 = s(c1,p(c2,k,b)).\n"
            "Run 'synth COMMAND --help' for each command."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"synth {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the full traceback of an error (also accepted after COMMAND)")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_info in sorted(pkgutil.iter_modules([str(Path(__file__).parent)]),
                              key=lambda m: m.name):
        if module_info.name.startswith("_"):
            continue
        module = importlib.import_module(f"synth.cli.{module_info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(subparsers)
    _finite_floats(parser)
    return parser


def finite_float(text: str) -> float:
    """argparse type of every float option: a finite number (``nan``/``inf`` refused)."""
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def _finite_floats(parser: argparse.ArgumentParser) -> None:
    """Make every ``type=float`` option of ``parser`` and its subcommands :func:`finite_float`
    (so no NaN or infinity reaches a solver from an option)."""
    for action in parser._actions:
        if action.type is float:
            action.type = finite_float
        if isinstance(action, argparse._SubParsersAction):
            for sub in set(action.choices.values()):
                _finite_floats(sub)


def emit(result: Any, as_json: bool, text: Callable[[Any, Any], str] | None = None,
         args: argparse.Namespace | None = None) -> None:
    """Print a handler's result: JSON with ``--json``, otherwise text.

    ``result`` is None (nothing to print), a string, JSON-serialisable data, or an object
    with ``to_dict()`` (and optionally ``text()``).  The text is ``text(result, args)``
    when the command registered a formatter (``set_defaults(text=...)``), else the
    object's ``text()``, else the string, else a readable listing of the data.
    """
    if result is None:
        return
    if as_json:
        data = result.to_dict() if hasattr(result, "to_dict") else result
        json.dump(data, sys.stdout, indent=2, default=_json_default)
        sys.stdout.write("\n")
        return
    if text is not None:
        out = text(result, args)
    elif hasattr(result, "text"):
        out = result.text()
    elif isinstance(result, str):
        out = result
    else:
        out = render_text(result.to_dict() if hasattr(result, "to_dict") else result)
    if out:
        print(out)


def render_text(data: Any, indent: int = 0) -> str:
    """A readable listing of JSON-like data: ``key: value`` lines, nested blocks indented."""
    pad = "  " * indent
    if isinstance(data, dict):
        lines = []
        for key, value in data.items():
            if _scalar(value) or (isinstance(value, (list, tuple)) and all(map(_scalar, value))
                                  and len(value) <= 12):
                lines.append(f"{pad}{key}: {_word(value)}")
            elif not value:
                lines.append(f"{pad}{key}: {_word(value)}")
            else:
                lines.append(f"{pad}{key}:")
                lines.append(render_text(value, indent + 1))
        return "\n".join(lines)
    if isinstance(data, (list, tuple)):
        lines = []
        for item in data:
            if _scalar(item) or (isinstance(item, (list, tuple)) and all(map(_scalar, item))):
                lines.append(f"{pad}- {_word(item)}")
            else:
                block = render_text(item, indent + 1).split("\n")
                lines.append(f"{pad}- {block[0].lstrip()}")
                lines.extend(block[1:])
        return "\n".join(lines)
    return pad + _word(data)


def _scalar(value: Any) -> bool:
    return value is None or isinstance(value, (str, int, float, bool, complex))


def _word(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return {True: "yes", False: "no", None: "-"}[value]
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_word(v) for v in value) + "]" if value else "[]"
    if isinstance(value, dict):
        return "{}"
    return str(value)


def _json_default(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, complex):
        return [obj.real, obj.imag]
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; every failure ends in one line on stderr and exit 2 (bad input) or
    1 (environment, or an internal error), with the traceback only under ``--debug``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Handler | None = getattr(args, "handler", None)
    if handler is None:
        parser.print_help()
        return 0
    as_json = getattr(args, "json", False)
    try:
        result = handler(args)
        emit(result, as_json, getattr(args, "text", None), args)
    except BrokenPipeError:  # output piped into head & co.
        sys.stderr.close()
    except KeyboardInterrupt:
        print(f"synth {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the one place every failure is reported
        if debug:
            raise
        code, message = describe_failure(exc)
        message = " ".join(line.strip() for line in message.splitlines()) or type(exc).__name__
        if as_json:
            json.dump({"error": type(exc).__name__, "message": message}, sys.stdout, indent=2)
            sys.stdout.write("\n")
        print(f"synth {args.command}: error: {message}", file=sys.stderr)
        return code
    return 0


def describe_failure(exc: BaseException) -> tuple[int, str]:
    """Exit status and one-line message for an exception that reached the command line:
    :class:`SynthError` 2 (1 for :class:`~synth.errors.EnvironmentProblem`), an OSError or
    SQLite error 1 (the file named), anything else 1 as an internal error."""
    import sqlite3

    if isinstance(exc, SynthError):
        return exit_code_of(exc), str(exc)
    if isinstance(exc, RecursionError):
        return 2, "the input is nested too deeply to process; simplify it"
    if isinstance(exc, MemoryError):
        return 1, "out of memory; ask for less work (e.g. a smaller --max-elements)"
    if isinstance(exc, sqlite3.Error):
        return 1, (f"SQLite: {exc} (the store is damaged or not a synth result store; "
                   "choose another --store)")
    if isinstance(exc, OSError):
        where = f": {exc.filename}" if exc.filename else ""
        return 1, f"{exc.strerror or exc}{where}; check the path and its permissions"
    text = str(exc).splitlines()[0] if str(exc) else ""
    return 1, (f"internal error ({type(exc).__name__}: {text}); "
               "rerun with --debug for the traceback and report it")

