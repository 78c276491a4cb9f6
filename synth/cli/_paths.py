"""Check, before any work, that a command's output can be written where the user said.

Every command with ``-o``/``--output``/``--out`` calls :func:`writable_file` or
:func:`writable_dir` on it first, so a missing folder, a directory given for a file, a
file given for a folder or a read-only place is a one-line error at once, not an OSError
after minutes of work.  Nothing is created or changed by the check (a probe file is
made and removed in the target's folder, since permission bits do not tell the truth
for root or on read-only mounts).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from synth.errors import EnvironmentProblem


class OutputPathError(EnvironmentProblem):
    """An output path cannot be written (the option and the reason are named)."""


def _probe(folder: Path, option: str, target: Path) -> None:
    try:
        fd, name = tempfile.mkstemp(prefix=".synth-probe-", dir=folder)
    except OSError as exc:
        raise OutputPathError(f"{option} {target}: cannot write in {folder} "
                              f"({exc.strerror or exc}); choose another path") from None
    os.close(fd)
    os.unlink(name)


def writable_file(path: str | os.PathLike, option: str = "--output") -> Path:
    """``path`` as a Path, after checking a file can be written there (its folder exists
    and is writable; it is not a directory; an existing file is writable)."""
    target = Path(path)
    if str(path) == "":
        raise OutputPathError(f"{option}: empty path; give a file name")
    if target.is_dir():
        raise OutputPathError(f"{option} {target} is a directory; give a file name")
    folder = target.parent
    if not folder.exists():
        raise OutputPathError(f"{option} {target}: folder {folder} does not exist; "
                              "create it first or choose another path")
    if not folder.is_dir():
        raise OutputPathError(f"{option} {target}: {folder} is not a folder")
    if target.exists():
        try:
            with open(target, "ab"):
                pass
        except OSError as exc:
            raise OutputPathError(f"{option} {target} cannot be overwritten "
                                  f"({exc.strerror or exc}); choose another path") from None
    else:
        _probe(folder, option, target)
    return target


def writable_dir(path: str | os.PathLike, option: str = "--output") -> Path:
    """``path`` as a Path, after checking it is (or can be made) a writable folder:
    an existing folder is probed; otherwise its nearest existing ancestor must be a
    writable folder (the command creates the rest)."""
    target = Path(path)
    if str(path) == "":
        raise OutputPathError(f"{option}: empty path; give a folder")
    if target.exists() and not target.is_dir():
        raise OutputPathError(f"{option} {target} is a file, not a folder; "
                              "give a folder (it is created if missing)")
    probe = target
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise OutputPathError(f"{option} {target}: {probe} is a file, not a folder")
    _probe(probe, option, target)
    return target
