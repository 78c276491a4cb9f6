"""The plant as workers see it: a directory of ``.npy`` arrays, memory-mapped once per process.

The runner writes the :class:`~synth.lti.ModelGrid` and its design
:class:`~synth.lti.FrequencyResponseSet` once (:func:`write_plant_cache`); every worker
process — local pool or Dask — opens it by path on first use (:func:`cached_plant`) with
``numpy.load(mmap_mode="r")``, so the plant is never pickled per task, pages are shared
between processes through the OS cache, and an optimiser that tries to modify the plant
fails loudly (the arrays are read-only).

Layout of ``<root>/<plant_key>/``: ``grid.<field>.npy``, ``fr.<field>.npy`` and
``meta.json`` (plant version, grid states/outputs).  ``plant_key`` hashes the plant
version and the frequency grid, so two plants never share a directory.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from synth.design.problem import DesignProblem
from synth.errors import SynthError
from synth.lti import FrequencyResponseSet, ModelGrid, version_key

_GRID_FIELDS = ("A", "B", "C", "D", "roll_deg", "speed", "wheelbase")
_FR_FIELDS = ("omega", "G", "P_front", "P_rear", "roll_deg", "speed", "wheelbase")


class PlantCacheError(SynthError, RuntimeError):
    """A plant cache directory is missing, incomplete or inconsistent."""


def plant_version(grid: ModelGrid) -> str:
    """The version key recorded with every result: ``grid.version``, or a content hash.

    An ``"unversioned"`` grid is identified by the SHA-256 of its arrays so that two
    different unversioned plants can never be mixed in one store.
    """
    if grid.version and grid.version != "unversioned":
        return grid.version
    digest = version_key(*[np.ascontiguousarray(getattr(grid, f)).tobytes().hex()
                           for f in _GRID_FIELDS])
    return f"content-{digest}"


def frequency_key(fr: FrequencyResponseSet) -> str:
    """A short hash of the design frequencies (part of a search's settings)."""
    return version_key(np.asarray(fr.omega, dtype=float).tobytes().hex())


def write_plant_cache(grid: ModelGrid, fr: FrequencyResponseSet, root: str | Path) -> Path:
    """Write ``grid`` and ``fr`` under ``root`` (atomically) and return the directory.

    An existing complete directory for the same plant key is reused as it is.
    """
    if len(grid) != len(fr):
        raise PlantCacheError(f"grid has {len(grid)} models but the responses {len(fr)}")
    root = Path(root)
    target = root / f"{_safe(plant_version(grid))}-{frequency_key(fr)}"
    if (target / "meta.json").exists():
        return target
    root.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".plant-", dir=root))
    try:
        for f in _GRID_FIELDS:
            np.save(tmp / f"grid.{f}.npy", np.ascontiguousarray(getattr(grid, f)))
        for f in _FR_FIELDS:
            np.save(tmp / f"fr.{f}.npy", np.ascontiguousarray(getattr(fr, f)))
        meta = {"version": plant_version(grid), "grid_version": grid.version,
                "fr_version": fr.version, "states": list(grid.states),
                "outputs": list(grid.outputs)}
        (tmp / "meta.json").write_text(json.dumps(meta, indent=1))
        try:
            os.replace(tmp, target)
        except OSError:
            if not (target / "meta.json").exists():   # lost a race only if nobody won
                raise
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return target


def load_plant_cache(path: str | Path) -> tuple[ModelGrid, FrequencyResponseSet]:
    """Open a plant cache directory with every array memory-mapped read-only."""
    path = Path(path)
    meta_file = path / "meta.json"
    if not meta_file.exists():
        raise PlantCacheError(f"{path} is not a plant cache (no meta.json)")
    meta = json.loads(meta_file.read_text())

    def arr(name: str) -> np.ndarray:
        file = path / f"{name}.npy"
        if not file.exists():
            raise PlantCacheError(f"plant cache {path} lacks {file.name}")
        return np.load(file, mmap_mode="r", allow_pickle=False)

    grid = ModelGrid(**{f: arr(f"grid.{f}") for f in _GRID_FIELDS}, version=meta["grid_version"],
                     states=tuple(meta["states"]), outputs=tuple(meta["outputs"]))
    fr = FrequencyResponseSet(**{f: arr(f"fr.{f}") for f in _FR_FIELDS},
                              version=meta["fr_version"])
    return grid, fr


@functools.lru_cache(maxsize=4)
def cached_plant(path: str) -> tuple[ModelGrid, FrequencyResponseSet]:
    """:func:`load_plant_cache`, once per process and path (what workers call)."""
    return load_plant_cache(path)


@functools.lru_cache(maxsize=4)
def cached_problem(path: str) -> DesignProblem:
    """The :class:`~synth.design.problem.DesignProblem` of a plant cache, once per process
    and path: its steering loop and the stability rule's bounds are built once per worker,
    not once per task."""
    return DesignProblem(*cached_plant(path))


def _safe(text: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in text)[:80]
