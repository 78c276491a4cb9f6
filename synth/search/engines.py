"""Where tasks run: in this process, in a local process pool, or on Dask distributed.

``SerialEngine``, ``LocalEngine(jobs)`` (a fork-server pool) and ``DaskEngine(scheduler)``
map :func:`synth.search.tasks.run_task` over tasks and yield records as they complete;
results never depend on the engine or on the order of completion.

How it works: ``docs/design_notes.md``, "Search engines".

Example::

    with make_engine("local", jobs=2) as engine:
        for record in engine.map_unordered(tasks, config):
            store.put(scope, record, run_id)
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import heapq
import multiprocessing
import os
import signal
import threading
import uuid
import warnings
from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any, Callable, Collection, Iterator, Mapping, Sequence

import synth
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


def worker_path_env() -> dict[str, str]:
    """Environment that makes pool workers import *this* ``synth`` (and ``topologies``),
    whatever folder the search was started from.

    Python 3.11's fork server is started as ``python -c …`` and ignores the parent's
    ``sys.path``, so the current folder came first on its path: started from a folder
    holding a directory named ``synth`` (a checkout's parent, a project folder), the
    workers imported that instead and died.  ``PYTHONSAFEPATH`` keeps the current folder
    off the path, and the folder this package was imported from goes first on
    ``PYTHONPATH`` (unless it is a site-packages folder, which is on the path anyway)."""
    import site

    root = str(Path(synth.__file__).resolve().parent.parent)
    env = {"PYTHONSAFEPATH": "1"}
    sites = {str(Path(p).resolve()) for p in [*site.getsitepackages(),
                                                site.getusersitepackages()]}
    if root not in sites:
        rest = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p and p != root]
        env["PYTHONPATH"] = os.pathsep.join([root, *rest])
    return env


class EngineError(SynthError, RuntimeError):
    """An engine cannot start or lost a worker."""


class Engine(ABC):
    """Runs tasks; use as a context manager so workers are always released."""

    name: str = "engine"
    workers: int = 1

    def map_unordered(self, tasks: Sequence[Task], config: TaskConfig) -> Iterator[ResultRecord]:
        """Yield one record per task, in completion order (no task waits for another)."""
        return self.map_as_ready(tasks, config, {})

    def map_as_ready(self, tasks: Sequence[Task], config: TaskConfig,
                     waits_for: Mapping[str, Collection[str]],
                     prepare: Callable[[Task], Task] | None = None
                     ) -> Iterator[ResultRecord]:
        """Yield one record per task in completion order; a task is dispatched only after
        every key of ``waits_for[task.key]`` among ``tasks`` has been yielded, as
        ``prepare(task)`` (called then; identity if None).  Keys not among ``tasks`` are
        not waited for (done before).  A cycle or a task that never becomes ready is an
        :class:`EngineError`."""
        prepare = prepare or (lambda t: t)
        ready, blocked, dependants = _dependency_graph(balanced_order(tasks), waits_for)
        running: dict[Any, int] = {}
        pending = len(tasks)
        try:
            while pending:
                while ready and len(running) < self.in_flight():
                    rank, task = heapq.heappop(ready)
                    running[self._submit(prepare(task), config)] = rank
                if not running:
                    raise EngineError(f"{pending} task(s) wait for tasks that never finish "
                                      "(a cycle in waits_for)")
                for handle in self._wait_first(list(running)):
                    running.pop(handle)
                    record = self._result(handle)
                    pending -= 1
                    yield record                  # the caller stores it before resuming
                    for rank in dependants.get(record.family_key, ()):
                        left, task = blocked[rank]
                        blocked[rank] = (left - 1, task)
                        if left == 1:
                            heapq.heappush(ready, (rank, task))
        finally:
            self._cancel(list(running))

    def in_flight(self) -> int:
        """Tasks dispatched at once: one per worker and one queued (so a worker that
        finishes finds its next task waiting)."""
        return self.workers + 1

    @abstractmethod
    def _submit(self, task: Task, config: TaskConfig) -> Any:
        """Start ``run_task(task, config)``; return a handle."""

    @abstractmethod
    def _wait_first(self, handles: list) -> list:
        """Block until at least one of ``handles`` is done; return the done ones."""

    @abstractmethod
    def _result(self, handle: Any) -> ResultRecord:
        """The record of a done handle (raises what the task raised)."""

    def _cancel(self, handles: list) -> None:
        """Drop handles not yet done (generator closed early)."""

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


def _dependency_graph(tasks: Sequence[Task], waits_for: Mapping[str, Collection[str]]
                      ) -> tuple[list, dict[int, tuple[int, Task]], dict[str, list[int]]]:
    """(ready heap of (rank, task), blocked {rank: (keys left, task)}, dependants
    {key: ranks waiting for it}) of ``tasks`` in dispatch order (rank = position)."""
    keys = {t.key for t in tasks}
    ready: list = []
    blocked: dict[int, tuple[int, Task]] = {}
    dependants: dict[str, list[int]] = {}
    for rank, task in enumerate(tasks):
        needs = sorted(set(waits_for.get(task.key, ())) & keys - {task.key})
        if needs:
            blocked[rank] = (len(needs), task)
            for key in needs:
                dependants.setdefault(key, []).append(rank)
        else:
            ready.append((rank, task))
    heapq.heapify(ready)
    return ready, blocked, dependants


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

    def in_flight(self) -> int:
        return 1

    def _submit(self, task: Task, config: TaskConfig) -> cf.Future:
        future: cf.Future = cf.Future()
        try:
            future.set_result(run_task(task, config))
        except Exception as exc:                 # raised again by _result, as a pool would
            future.set_exception(exc)
        return future

    def _wait_first(self, handles: list) -> list:
        return handles

    def _result(self, handle: cf.Future) -> ResultRecord:
        return handle.result()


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
        check_engine_options("local", jobs)
        self.workers = jobs
        self._pool: cf.ProcessPoolExecutor | None = None
        self._saved_env: dict[str, str | None] = {}

    def map_as_ready(self, tasks, config, waits_for, prepare=None):
        self._start(config.plant_path)
        return super().map_as_ready(tasks, config, waits_for, prepare)

    def _submit(self, task: Task, config: TaskConfig) -> cf.Future:
        return self._start(config.plant_path).submit(run_task, task, config)

    def _wait_first(self, handles: list) -> list:
        done, _ = cf.wait(handles, return_when=cf.FIRST_COMPLETED)
        return [h for h in handles if h in done]            # submission order: deterministic

    def _result(self, handle: cf.Future) -> ResultRecord:
        try:
            return handle.result()
        except cf.process.BrokenProcessPool as exc:
            raise EngineError(f"a worker process died: {exc}") from exc

    def _cancel(self, handles: list) -> None:
        for future in handles:
            future.cancel()

    def _start(self, plant_path: str) -> cf.ProcessPoolExecutor:
        if self._pool is None:
            # The fork server and spawned children copy os.environ when they start (workers
            # start lazily, so the variables stay set for the engine's lifetime).
            env = SINGLE_THREAD_ENV | worker_path_env()
            self._saved_env = {k: os.environ.get(k) for k in env}
            os.environ.update(env)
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

    def map_as_ready(self, tasks, config, waits_for, prepare=None):
        self._client.run(_warm_dask_worker, config.plant_path)
        self._batch = uuid.uuid4().hex[:12]
        return super().map_as_ready(tasks, config, waits_for, prepare)

    def in_flight(self) -> int:
        """Two per worker: a remote worker should not wait a round trip for its next task."""
        return 2 * self.workers

    def _submit(self, task: Task, config: TaskConfig):
        future = self._client.submit(run_task, task, config, pure=False,
                                     key=f"synth-search-{self._batch}-{len(self._futures)}")
        self._futures.append(future)
        return future

    def _wait_first(self, handles: list) -> list:
        from distributed import wait

        wait(handles, return_when="FIRST_COMPLETED")
        return [h for h in handles if h.done()]

    def _result(self, handle) -> ResultRecord:
        return handle.result()

    def _cancel(self, handles: list) -> None:
        if self._client is not None:
            self._client.cancel([f for f in handles if not f.done()])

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


def check_engine_options(name: str, jobs: int) -> None:
    """Refuse an unknown engine or a worker count that cannot be run (EngineError), before
    anything is started or written."""
    if name not in ENGINES:
        raise EngineError(f"unknown engine {name!r}; choose one of {ENGINES}")
    if name != "local":
        return
    if jobs < 1:
        raise EngineError(f"--jobs must be at least 1, got {jobs}")
    limit = max(64, 8 * (os.cpu_count() or 1))
    if jobs > limit:
        raise EngineError(f"--jobs {jobs} is more worker processes than this machine can "
                          f"run usefully ({os.cpu_count()} cores; limit {limit})")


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
