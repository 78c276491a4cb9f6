"""``python -m synth.cli._artefact``: check or (re)compute the shipped ≤ 6 families artefact
(:mod:`topologies.artefact`)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from topologies.artefact import ARTEFACT_PATH, _document, grouping_version, write

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m synth.cli._artefact",
                                     description="(Re)compute the shipped ≤ 6 families artefact.")
    parser.add_argument("--write", action="store_true", help="compute and write the artefact")
    parser.add_argument("--path", type=Path, default=ARTEFACT_PATH)
    args = parser.parse_args(argv)
    if not args.write:
        doc = _document(args.path, grouping_version())
        print(json.dumps({"path": str(args.path), "current": doc is not None,
                          "version": grouping_version()}))
        return 0
    print(json.dumps(write(args.path)))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
