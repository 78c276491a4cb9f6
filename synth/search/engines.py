"""Where tasks run: in this process, in a local process pool, or on Dask distributed.

Every engine maps :func:`synth.search.tasks.run_task` over tasks and yields result
records as they complete.  Tasks are submitted in :func:`balanced_order` — smallest
element count first, as the runner plans them, and within one element count the
longest expected first — and handed out one at a time from a queue (first-in,
first-out) as workers become free, so the run ends on short tasks instead of one worker
finishing a long one while the other idles.  Workers open the plant by path once per process
(:func:`synth.search.plant_cache.cached_plant`); nothing but the small task and config
objects crosses process boundaries.

* ``SerialEngine`` — in this process, in order (debugging, tiny runs).
* ``LocalEngine(jobs)`` — a fork-server process pool (modules pre-imported once, workers
  fork from a process without threads); workers pin BLAS to one thread
  (no oversubscription on a 2-core runner) and ignore SIGINT so that Ctrl-C reaches only
  the parent, which then cancels what is queued and terminates the pool.
* ``DaskEngine(scheduler)`` — Dask distributed; a loopback ``LocalCluster`` when no
  scheduler address is given.  With a remote scheduler the plant cache path must be
  readable by every worker (shared file system).

Example::

    with make_engine("local", jobs=2) as engine:
        for record in engine.map_unordered(tasks, config):
            store.put(scope, record, run_id)
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import signal
import threading
import uuid
import warnings
from abc import ABC, abstractmethod
from typing import Iterator, Sequence

from synth.errors import SynthError
from synth.search.plant_cache import cached_plant
from synth.search.store import ResultRecord
from synth.search.tasks import Task, TaskConfig, run_task

#: Environment that keeps every BLAS/OpenMP library of a worker on one thread, and the
#: closed-loop eigenvalue solver too (synth.design.closed_loop.eig_threads): the pool
#: already has one process per core.
SINGLE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                     "MKL_NUM_THREADS": "1", "VECLIB_MAXIMUM_THREADS": "1",
                     "NUMEXPR_NUM_THREADS": "1", "SYNTH_EIG_THREADS": "1"}

ENGINES = ("serial", "local", "dask")


class EngineError(SynthError, RuntimeError):
    """An engine cannot start or lost a worker."""


class Engine(ABC):
    """Runs tasks; use as a context manager so workers are always released."""

    name: str = "engine"
    workers: int = 1

    @abstractmethod
    def map_unordered(self, tasks: Sequence[Task], config: TaskConfig) -> Iterator[ResultRecord]:
        """Yield one record per task, in completion order."""

    def abandon(self) -> None:
        """Drop queued and running work at once (Ctrl-C); the engine is closed after."""
        self.close()

    def close(self) -> None:
        """Release workers (idempotent)."""

    def __enter__(self) -> "Engine":
        return self

    def __exit__(self, exc_type, *_: object) -> None:
        if exc_type is not None:
            self.abandon()
        else:
            self.close()


def expected_cost(task: Task) -> int:
    """A rank of a task's expected optimisation time among tasks of its element count
    (larger: longer).  The McMillan degree: the closed loop has that many more states,
    and on the shipped plant the mean CPU time per family rises with it at 3, 4 and 5
    elements (measured in bench_search's sample; individual families scatter widely)."""
    return task.mcmillan_degree or 0


def balanced_order(tasks: Sequence[Task]) -> list[Task]:
    """``tasks`` by element count (smallest first, the runner's order; targets without a
    network, such as SC-5 and the order-n curve, count as 0 and so start at once), and
    within one count longest expected first (:func:`expected_cost`); ties keep the
    given order.  Results never depend on the order, only the run's tail does."""
    position = {id(t): i for i, t in enumerate(tasks)}
    return sorted(tasks, key=lambda t: (t.order[0], -expected_cost(t), position[id(t)]))


def blas_pinned() -> bool:
    """Whether this process was asked for single-threaded BLAS/OpenMP (environment)."""
    return all(os.environ.get(k) == "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"))


def _warn_unless_pinned(engine: str) -> None:
    if not blas_pinned():
        warnings.warn(
            f"the {engine} engine computes in this process, whose BLAS may use several "
            "threads; results can then differ in the last bits from the local and Dask "
            "worker processes (which use one).  Set OMP_NUM_THREADS=1 "
            "OPENBLAS_NUM_THREADS=1 before starting Python for bit-for-bit agreement.",
            RuntimeWarning, stacklevel=3)


class SerialEngine(Engine):
    """Runs every task in this process, in submission order.

    Bit-for-bit agreement with the pool engines needs this process's BLAS on one thread
    (see :func:`blas_pinned`); a warning says so otherwise.
    """

    name = "serial"

    def __init__(self) -> None:
        _warn_unless_pinned("serial")

    def map_unordered(self, tasks: Sequence[Task], config: TaskConfig) -> Iterator[ResultRecord]:
        for task in balanced_order(tasks):
            yield run_task(task, config)


def _init_local_worker(plant_path: str) -> None:
    """Pool initializer: ignore Ctrl-C (the parent handles it) and open the plant once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    cached_plant(plant_path)


#: Imported once by the fork server, so each worker starts without re-importing them.
PRELOAD = ("numpy", "scipy.optimize", "synth.search.tasks", "synth.search.methods",
           "synth.search.active_set", "synth.design.sqp")


def _worker_context() -> multiprocessing.context.BaseContext:
    """A fork-server context (workers fork from a clean, pre-imported server process:
    no threads inherited, no per-worker import cost); spawn where there is no fork server."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(list(PRELOAD))
        return ctx
    return multiprocessing.get_context("spawn")


class LocalEngine(Engine):
    """A pool of ``jobs`` worker processes on this machine."""

    name = "local"

    def __init__(self, jobs: int):
        if jobs < 1:
            raise EngineError(f"--jobs must be at least 1, got {jobs}")
        self.workers = jobs
        self._pool: cf.ProcessPoolExecutor | None = None
        self._saved_env: dict[str, str | None] = {}

    def map_unordered(self, tasks: Sequence[Task], config: TaskConfig) -> Iterator[ResultRecord]:
        pool = self._start(config.plant_path)
        # The executor feeds workers from its queue one task at a time (chunks of 1)
        futures = [pool.submit(run_task, task, config) for task in balanced_order(tasks)]
        try:
            for future in cf.as_completed(futures):
                try:
                    yield future.result()
                except cf.process.BrokenProcessPool as exc:
                    raise EngineError(f"a worker process died: {exc}") from exc
        finally:
            for future in futures:
                future.cancel()

    def _start(self, plant_path: str) -> cf.ProcessPoolExecutor:
        if self._pool is None:
            # The fork server and spawned children copy os.environ when they start (workers
            # start lazily, so the variables stay set for the engine's lifetime).
            self._saved_env = {k: os.environ.get(k) for k in SINGLE_THREAD_ENV}
            os.environ.update(SINGLE_THREAD_ENV)
            self._pool = cf.ProcessPoolExecutor(
                max_workers=self.workers, mp_context=_worker_context(),
                initializer=_init_local_worker, initargs=(plant_path,))
        return self._pool

    def abandon(self) -> None:
        pool = self._pool
        if pool is not None:
            # The executor offers no public way to stop running tasks; its process handles
            # are the documented-in-source ``_processes`` mapping.
            processes = list(getattr(pool, "_processes", {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                if process.is_alive():
                    process.terminate()
            for process in processes:
                process.join(timeout=5)
        self._pool = None
        self._restore_env()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        self._restore_env()

    def _restore_env(self) -> None:
        for key, value in self._saved_env.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        self._saved_env = {}


@contextlib.contextmanager
def _sigint_ignored_by_children():
    """Start child processes with SIGINT ignored (the disposition survives fork and exec),
    so a terminal's Ctrl-C reaches only this process, which then shuts them down."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _warm_dask_worker(plant_path: str) -> bool:
    cached_plant(plant_path)
    return True


class DaskEngine(Engine):
    """Dask distributed: connect to ``scheduler`` or start a loopback LocalCluster.

    ``processes=False`` runs the local cluster's workers as threads of this process
    (used by tests; the serial engine's caveat on BLAS threads applies); the default
    starts ``n_workers`` worker processes with single-threaded BLAS, as Dask's nanny does
    for remote workers by default (``distributed.nanny.pre-spawn-environ``), so results
    match the local pool bit for bit.
    """

    name = "dask"

    def __init__(self, scheduler: str | None = None, n_workers: int = 2,
                 processes: bool = True):
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:
            raise EngineError("the dask engine needs 'dask[distributed]' installed "
                              "(pip install 'synth[dask]')") from exc
        self._cluster = None
        if not processes and not scheduler:
            _warn_unless_pinned("thread-based dask")
        if scheduler:
            self._client = Client(scheduler, timeout="30s")
        else:
            # Processes talk over TCP bound to loopback; threads use the in-process transport.
            network = ({"host": "127.0.0.1", "scheduler_port": 0, "env": SINGLE_THREAD_ENV}
                       if processes else {})
            with _sigint_ignored_by_children():
                self._cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1,
                                             processes=processes, dashboard_address=None,
                                             **network)
            self._client = Client(self._cluster)
        self.workers = max(1, len(self._client.scheduler_info().get("workers", {})))
        self._futures: list = []

    def map_unordered(self, tasks: Sequence[Task], config: TaskConfig) -> Iterator[ResultRecord]:
        from distributed import as_completed

        self._client.run(_warm_dask_worker, config.plant_path)
        tasks = balanced_order(tasks)
        n = len(tasks)
        batch = uuid.uuid4().hex[:12]
        self._futures = [
            self._client.submit(run_task, task, config, pure=False, priority=n - i,
                                key=f"synth-search-{batch}-{i}")
            for i, task in enumerate(tasks)]
        try:
            for future in as_completed(self._futures):
                yield future.result()
        finally:
            self._client.cancel([f for f in self._futures if not f.done()])

    def abandon(self) -> None:
        if self._futures:
            self._client.cancel(self._futures)
            self._futures = []
        self.close()

    def close(self) -> None:
        if getattr(self, "_client", None) is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def make_engine(name: str, jobs: int = 2, scheduler: str | None = None) -> Engine:
    """``"serial"``, ``"local"`` (``jobs`` processes) or ``"dask"`` (``scheduler`` or a
    LocalCluster of ``jobs`` workers)."""
    if name == "serial":
        return SerialEngine()
    if name == "local":
        return LocalEngine(jobs)
    if name == "dask":
        return DaskEngine(scheduler=scheduler, n_workers=jobs)
    raise EngineError(f"unknown engine {name!r}; choose one of {ENGINES}")
