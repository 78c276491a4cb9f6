"""Grids of a family's machines: one 560-trim :class:`~synth.lti.ModelGrid` per machine.

Each machine's grid is built the way the shipped artefact is
(:func:`synth.calibration.artefact.build_points`: every upright trim, then continuation
in roll), so the nominal member of the default family reproduces
``synth/data/plant_gsxr1000.npz`` exactly (same version key).  Grids are cached on disk
under ``<cache>/family-grids/grid-<version>-<axes>.npz`` (``<cache>`` = ``$SYNTH_CACHE_DIR``
or ``~/.cache/synth``); ``version`` is the plant engine's key of the model code and every
parameter (:data:`synth.plant.MODEL_VERSION`), so a changed parameter is a new entry.
Frequency responses come from the design's disk cache
(:func:`synth.design.cache.frequency_responses`, keyed by the same version).

:func:`build_grids` builds many machines on the local process pool (one machine per
task) and records the time of each build.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from synth.errors import ParameterError
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, FrequencyResponseSet, ModelGrid, version_key
from synth.calibration.artefact import build_points
from synth.family.spec import machine_parameters
from synth.plant import grid_version
from synth.plant.kinematics import cache_dir, generated_module
from synth.search.engines import SINGLE_THREAD_ENV, worker_path_env

__all__ = ["grid_version", "cached_grid", "build_grids", "GridBuild", "stack_grids",
           "stack_responses", "cache_folder"]

SHIPPED = Path(__file__).resolve().parent.parent / "data" / "plant_gsxr1000.npz"


def cache_folder() -> Path:
    return cache_dir() / "family-grids"


def _axes_key(rolls, speeds) -> str:
    return version_key("build_points", list(map(float, rolls)), list(map(float, speeds)))


def _build_chunk(args):
    params, rolls, speeds = args
    grid, _, unreachable = build_points(params, rolls, speeds)
    return grid, unreachable


def pool_context():
    """A fork server (spawn where there is none) for this module's process pools: forking
    a process that already runs threads (BLAS, pool feeders) can deadlock its children
    (observed: both workers of a validation pool blocked on a futex)."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("forkserver")
    return multiprocessing.get_context("spawn")


@contextmanager
def pinned_env():
    """Set, while the block runs, the search workers' environment: BLAS pinned to one
    thread (``synth.search.engines.SINGLE_THREAD_ENV``) and this package first on the
    path.  Fork servers, spawned children and Dask nannies copy it when they start."""

    env = SINGLE_THREAD_ENV | worker_path_env()
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextmanager
def worker_pool(workers: int):
    """A process pool of ``workers`` single-threaded workers (:func:`pinned_env`) on
    :func:`pool_context`."""
    with pinned_env():
        with ProcessPoolExecutor(max_workers=int(workers), mp_context=pool_context()) as pool:
            yield pool


def lookup_grid(params, rolls: Sequence[float] = PAPER_ROLLS_DEG,
                speeds: Sequence[float] = PAPER_SPEEDS) -> tuple[ModelGrid, list] | None:
    """(grid, unreachable) of ``params`` from the disk cache (or the shipped file), or None."""
    rolls, speeds = list(map(float, rolls)), list(map(float, speeds))
    version = grid_version(params)
    path = cache_folder() / f"grid-{version}-{_axes_key(rolls, speeds)}.npz"
    if path.exists():
        try:
            grid = ModelGrid.load(path)
            with np.load(path, allow_pickle=False) as z:
                unreachable = json.loads(str(z["unreachable"]))
            if grid.version == version:
                return grid, unreachable
        except (OSError, KeyError, ValueError):
            return None                                # a damaged entry is rebuilt
    if SHIPPED.exists() and rolls == list(PAPER_ROLLS_DEG) and speeds == list(PAPER_SPEEDS):
        shipped = ModelGrid.load(SHIPPED)
        if shipped.version == version:
            with np.load(SHIPPED, allow_pickle=False) as z:
                return shipped, json.loads(str(z["unreachable"]))
    return None


def cached_grid(params, rolls: Sequence[float] = PAPER_ROLLS_DEG,
                speeds: Sequence[float] = PAPER_SPEEDS, workers: int = 1,
                cache: bool = True) -> tuple[ModelGrid, list[dict], bool]:
    """(grid, unreachable trims, whether it came from the cache) of one parameter set.

    ``workers`` processes split the speeds (exact: each speed's roll continuation is
    independent).  The shipped plant file is used when the version matches it."""
    rolls, speeds = list(map(float, rolls)), list(map(float, speeds))
    if not rolls or not speeds:
        raise ParameterError("a grid needs at least one roll angle and one speed")
    version = grid_version(params)
    path = cache_folder() / f"grid-{version}-{_axes_key(rolls, speeds)}.npz"
    if cache:
        found = lookup_grid(params, rolls, speeds)
        if found is not None:
            return found[0], found[1], True
    generated_module()                                 # derive once, before any worker
    workers = max(1, min(int(workers), len(speeds)))
    chunks = [sorted(speeds[i::workers]) for i in range(workers)]
    if workers == 1:
        parts = [_build_chunk((params, rolls, speeds))]
    else:
        with worker_pool(workers) as pool:
            parts = list(pool.map(_build_chunk, [(params, rolls, c) for c in chunks]))
    by_point, unreachable = {}, []
    for grid, unr in parts:
        unreachable += unr
        for i in range(len(grid)):
            by_point[(float(grid.speed[i]), float(grid.roll_deg[i]))] = grid.model(i)
    models = [by_point[(v, r)] for v in speeds for r in rolls if (v, r) in by_point]
    grid = ModelGrid.stack(models, version=version)
    if cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.stem + f".tmp{os.getpid()}.npz")
        meta = json.dumps({"version": grid.version, "states": list(grid.states),
                           "outputs": list(grid.outputs)})
        np.savez_compressed(tmp, A=grid.A, B=grid.B, C=grid.C, D=grid.D, roll_deg=grid.roll_deg,
                            speed=grid.speed, wheelbase=grid.wheelbase, meta=np.array(meta),
                            unreachable=np.array(json.dumps(unreachable)))
        os.replace(tmp, path)
    return grid, unreachable, False


@dataclass(frozen=True)
class GridBuild:
    """One machine's grid with its build record (``seconds`` of wall time in the worker,
    ``cached`` if read from the disk cache)."""

    name: str
    grid: ModelGrid
    unreachable: list
    seconds: float
    cached: bool


def _machine_task(args) -> GridBuild:
    family, machine, rolls, speeds, cache = args
    start = time.perf_counter()
    grid, unreachable, cached = cached_grid(machine_parameters(family, machine), rolls, speeds,
                                            workers=1, cache=cache)
    return GridBuild(machine.name, grid, unreachable, time.perf_counter() - start, cached)


def build_grids(family, machines, rolls: Sequence[float] = PAPER_ROLLS_DEG,
                speeds: Sequence[float] = PAPER_SPEEDS, workers: int = 1,
                cache: bool = True) -> list[GridBuild]:
    """The grids of ``machines`` (members of ``family``), in order, built on ``workers``
    local processes (one machine per task), each cached on disk."""

    out: list[GridBuild | None] = [None] * len(machines)
    if cache:                                          # cached grids: read here, no pool
        for i, m in enumerate(machines):
            start = time.perf_counter()
            found = lookup_grid(machine_parameters(family, m), rolls, speeds)
            if found is not None:
                out[i] = GridBuild(m.name, found[0], found[1], time.perf_counter() - start, True)
    missing = [i for i, b in enumerate(out) if b is None]
    tasks = [(family, machines[i], list(rolls), list(speeds), cache) for i in missing]
    if workers <= 1 or len(tasks) <= 1:
        built = [_machine_task(t) for t in tasks]
    else:
        generated_module()
        with worker_pool(workers) as pool:
            built = list(pool.map(_machine_task, tasks))
    for i, b in zip(missing, built):
        out[i] = b
    return out


def stack_grids(grids: Sequence[ModelGrid]) -> ModelGrid:
    """One grid holding every model of ``grids`` in order (version: a key of theirs)."""
    if not grids:
        raise ParameterError("no grids to stack")
    sizes = {g.state_count for g in grids}
    if len(sizes) != 1:
        raise ParameterError(f"grids have different state sizes {sorted(sizes)}")
    cat = lambda name: np.concatenate([getattr(g, name) for g in grids])  # noqa: E731
    return ModelGrid(A=cat("A"), B=cat("B"), C=cat("C"), D=cat("D"), roll_deg=cat("roll_deg"),
                     speed=cat("speed"), wheelbase=cat("wheelbase"),
                     version=version_key("union", [g.version for g in grids]),
                     states=grids[0].states, outputs=grids[0].outputs)


def stack_responses(responses: Sequence[FrequencyResponseSet], version: str) -> FrequencyResponseSet:
    """The responses of ``stack_grids`` (same frequencies required)."""
    omega = responses[0].omega
    for fr in responses[1:]:
        if fr.omega.shape != omega.shape or not np.allclose(fr.omega, omega):
            raise ParameterError("responses on different frequencies cannot be stacked")
    cat = lambda name: np.concatenate([np.asarray(getattr(f, name)) for f in responses])  # noqa: E731
    return FrequencyResponseSet(omega=np.asarray(omega), G=cat("G"), P_front=cat("P_front"),
                                P_rear=cat("P_rear"), roll_deg=cat("roll_deg"), speed=cat("speed"),
                                wheelbase=cat("wheelbase"), version=version)
