"""Disk cache of frequency responses: computed once per plant version, memory-mapped.

``frequency_responses(grid)`` returns the :class:`~synth.lti.FrequencyResponseSet` of
``grid`` on the design frequencies.  The first call computes it and writes
``<cache_dir>/<key>/{omega,G,P_front,P_rear,roll_deg,speed,wheelbase}.npy``; later calls
(also in other processes) memory-map those files (``mmap_mode="r"``).  Within a process
the set is also kept in memory, so each plant is loaded once.

The key hashes the grid's ``version`` and the frequencies; a grid whose version is
``"unversioned"`` is never cached on disk (its contents are unknown).  The cache
directory is ``$SYNTH_CACHE_DIR`` or ``~/.cache/synth``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from synth.lti import FrequencyResponseSet, ModelGrid, design_frequencies, version_key

_FIELDS = ("omega", "G", "P_front", "P_rear", "roll_deg", "speed", "wheelbase")
_MEMORY: dict[str, FrequencyResponseSet] = {}


def default_cache_dir() -> Path:
    return Path(os.environ.get("SYNTH_CACHE_DIR", Path.home() / ".cache" / "synth"))


def frequency_responses(grid: ModelGrid, omega: np.ndarray | None = None,
                        cache_dir: str | Path | None = None) -> FrequencyResponseSet:
    """The frequency-response set of ``grid`` (rad/s frequencies, default the design set).

    Parameters
    ----------
    grid : ModelGrid
        The plant's linear models.
    omega : numpy.ndarray, optional
        Frequencies in rad/s (default the design frequencies).
    cache_dir : str or Path, optional
        Cache folder (default ``$SYNTH_CACHE_DIR`` or ``~/.cache/synth``).

    Returns
    -------
    FrequencyResponseSet
        G, P_front and P_rear on ``omega``, memory-mapped from the cache.
    """
    omega = design_frequencies() if omega is None else np.asarray(omega, dtype=float)
    if grid.version == "unversioned":
        return FrequencyResponseSet.from_grid(grid, omega)
    key = "fr-" + version_key(grid.version, omega.tolist(), len(grid))
    if key in _MEMORY:
        return _MEMORY[key]
    folder = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    path = folder / key
    fr = _load(path, grid.version)
    if fr is None:
        fr = FrequencyResponseSet.from_grid(grid, omega)
        _store(path, fr)
    _MEMORY[key] = fr
    return fr


def _load(path: Path, version: str) -> FrequencyResponseSet | None:
    try:
        meta = json.loads((path / "meta.json").read_text())
        if meta.get("version") != version:
            return None
        arrays = {f: np.load(path / f"{f}.npy", mmap_mode="r") for f in _FIELDS}
    except (OSError, ValueError):
        return None
    return FrequencyResponseSet(version=version, **arrays)


def _store(path: Path, fr: FrequencyResponseSet) -> None:
    """Write atomically-enough (meta.json last); failures leave the cache unused, not broken."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        for f in _FIELDS:
            tmp = path / f"{f}.tmp.npy"
            np.save(tmp, np.asarray(getattr(fr, f)))
            tmp.replace(path / f"{f}.npy")
        (path / "meta.json").write_text(json.dumps({"version": fr.version}))
    except OSError:
        pass
