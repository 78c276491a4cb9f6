"""Out-of-sample validation: designs evaluated on random machines of a family.

:func:`validate` draws ``n`` machines from the family (seeded; none a design variant),
builds each machine's 560-trim grid (cached, :func:`synth.family.grids.cached_grid`) and
judges every design on it: the stability rule over all trims and the criterion (J_f or
J_t).  Machines are independent tasks, run on the local process pool (``engine="local"``,
``workers`` single-threaded processes, BLAS pinned as the search's workers), on Dask (``engine="dask"``: a ``distributed.LocalCluster`` of
``workers`` single-threaded processes, or ``scheduler`` = an address), or in this
process (``engine="serial"``).  Each task records its wall time (grid build included).

The statistics per design (:func:`statistics`): share of machines stabilised under the
rule, and J's median, 90th percentile and worst over all machines.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from synth.errors import ParameterError
from synth.family.spec import MachineFamily, Machine, design_variants, sample
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS
from synth.design.cache import frequency_responses
from synth.design.criteria import evaluate_admittance
from synth.design.problem import DesignProblem
from synth.family.grids import cached_grid, pinned_env, worker_pool
from synth.family.problem import admittance_of
from synth.family.spec import machine_parameters
from synth.plant.kinematics import cache_dir, generated_module

__all__ = ["Design", "validate", "statistics", "evaluate_machine", "ValidationResult", "ENGINES"]

ENGINES = ("serial", "local", "dask")


@dataclass(frozen=True)
class Design:
    """A named design: a network (name or string) and its element values."""

    name: str
    network: str
    values: dict[str, float]


@dataclass
class ValidationResult:
    """Per machine and design: J and admissibility; per machine: wall seconds."""

    machines: list[Machine]
    designs: list[Design]
    criterion: str
    J: np.ndarray              # (n_machines, n_designs)
    stable: np.ndarray         # (n_machines, n_designs) bool
    seconds: np.ndarray        # (n_machines,) task wall time, grid build included
    cached: np.ndarray         # (n_machines,) bool: grid read from the cache
    wall_s: float
    engine: str
    workers: int
    seed: int
    extra: dict = field(default_factory=dict)

    def statistics(self) -> dict[str, dict[str, float]]:
        return statistics(self)

    def to_dict(self) -> dict[str, Any]:
        return {"criterion": self.criterion, "engine": self.engine, "workers": self.workers,
                "seed": self.seed, "wall_s": self.wall_s, "machines": [m.as_dict() for m in self.machines],
                "designs": [{"name": d.name, "network": d.network, "values": d.values}
                            for d in self.designs],
                "J": self.J.tolist(), "stable": self.stable.tolist(),
                "seconds_per_machine": self.seconds.tolist(), "cached": self.cached.tolist(),
                "statistics": self.statistics()}


def statistics(result: ValidationResult) -> dict[str, dict[str, float]]:
    """Share stabilised and J's median / 90th percentile / worst, per design."""
    out = {}
    for j, d in enumerate(result.designs):
        col = result.J[:, j]
        finite = col[np.isfinite(col)]
        out[d.name] = {
            "stabilised": float(np.mean(result.stable[:, j])) if len(col) else float("nan"),
            "median": float(np.median(finite)) if finite.size else float("nan"),
            "p90": float(np.percentile(finite, 90)) if finite.size else float("nan"),
            "worst": float(finite.max()) if finite.size == col.size and col.size else float("inf"),
            "machines": int(col.size)}
    return out


def evaluate_machine(args) -> dict[str, Any]:
    """One task: build (or read) the machine's grid, judge every design on it.

    The task carries the caller's cache folder: a pool's fork server keeps the environment
    of the moment it started, which can be another folder (measured: with the folder
    changed between two validations in one process, the second one's workers derived the
    kinematics again, and 2 workers were slower than 1)."""
    family, machine, designs, criterion, rolls, speeds, cache = args
    os.environ["SYNTH_CACHE_DIR"] = cache

    start = time.perf_counter()
    grid, _, cached = cached_grid(machine_parameters(family, machine), rolls, speeds, workers=1)
    problem = DesignProblem(grid, frequency_responses(grid))
    J, ok = [], []
    for d in designs:
        num, den = admittance_of(d.network, d.values)
        res = evaluate_admittance(num, den, None, problem, criterion=criterion)
        J.append(float("inf") if res.J is None or not np.isfinite(res.J) else float(res.J))
        ok.append(bool(res.stable))
    return {"J": J, "stable": ok, "seconds": time.perf_counter() - start, "cached": cached,
            "pid": os.getpid()}


def validate(family: MachineFamily, designs: Sequence[Design], n: int = 100, seed: int = 0,
             criterion: str = "Jf", engine: str = "local", workers: int = 2,
             scheduler: str | None = None, machines: Sequence[Machine] | None = None,
             rolls: Sequence[float] = PAPER_ROLLS_DEG,
             speeds: Sequence[float] = PAPER_SPEEDS) -> ValidationResult:
    """Evaluate ``designs`` on ``n`` machines drawn from ``family`` with ``seed`` (or on
    the ``machines`` given), none of them a design variant (see the module docstring)."""
    if engine not in ENGINES:
        raise ParameterError(f"engine must be one of {ENGINES}, got {engine!r}")
    if not designs:
        raise ParameterError("no designs to validate")
    machines = sample(family, n, seed=seed) if machines is None else list(machines)
    design_set = {tuple(round(v, 12) for v in m.values.values()) for m in design_variants(family)}
    for m in machines:
        if tuple(round(v, 12) for v in m.values.values()) in design_set:
            raise ParameterError(f"machine {m.name} is a design variant: not out of sample")
    cache = str(cache_dir())
    tasks = [(family, m, list(designs), criterion, list(rolls), list(speeds), cache)
             for m in machines]
    generated_module()                                   # derive once, before any worker
    start = time.perf_counter()
    if engine == "serial":
        rows = [evaluate_machine(t) for t in tasks]
    elif engine == "local":                 # a pool also for 1 worker: the same workers
        with worker_pool(max(1, int(workers))) as pool:
            rows = list(pool.map(evaluate_machine, tasks))
    else:
        rows = _dask(tasks, workers, scheduler)
    wall = time.perf_counter() - start
    return ValidationResult(
        machines, list(designs), criterion,
        np.array([r["J"] for r in rows], float).reshape(len(rows), len(designs)),
        np.array([r["stable"] for r in rows], bool).reshape(len(rows), len(designs)),
        np.array([r["seconds"] for r in rows], float), np.array([r["cached"] for r in rows], bool),
        wall, engine, int(workers), int(seed))


def _dask(tasks, workers: int, scheduler: str | None):
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise ParameterError("engine 'dask' needs dask[distributed] installed") from exc
    if scheduler:
        client, cluster = Client(scheduler), None
    else:
        with pinned_env():
            cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                                   dashboard_address=None)
        client = Client(cluster)
    try:
        futures = client.map(evaluate_machine, tasks, pure=False)
        return client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
