"""One unit of search work: optimise one topology on the cached plant.

A :class:`Task` names a network (text, so it pickles small and identically everywhere)
and its per-topology seed; a :class:`TaskConfig` names the plant cache, the criterion and
the optimiser.  :func:`run_task` is the only function an engine ever runs remotely; it is
a pure function of ``(task, config)`` and the plant files, which is why every engine and
every order of execution gives the same results bit for bit.

Optimisers are referred to by an import path ``"package.module:function"`` with the
signature of :func:`synth.search.methods.optimize_sqp`::

    fn(network, grid, fr, *, criterion, seed, n_starts, max_iter) -> Mapping
        # keys: "J" (float), "params" ({element name: value}), "stable" (bool),
        #       optional "worst" (dict) and anything else (kept in ``detail``)

An optimiser that also takes a ``problem`` keyword is given the worker's
:class:`~synth.design.problem.DesignProblem` of the plant (built once per process).
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from synth.errors import SynthError
from synth.networks import parse
from synth.search.plant_cache import cached_plant, cached_problem
from synth.search.store import ResultRecord

Optimizer = Callable[..., Mapping[str, Any]]


#: ``Task.network`` of a target that is an admittance class, not a network (SC-5).
NO_NETWORK = "-"


@dataclass(frozen=True)
class Task:
    """Optimise ``network`` (series-parallel text or graph JSON) as family ``key``.

    ``target``, when set, is what the optimiser receives instead of the parsed network:
    a design-target name such as ``"SC-2"`` (so the study's hand start is used) or
    ``"SC-5"`` (the PR biquadratic, which has ``network == NO_NETWORK``).  ``optimizer``,
    when set, overrides the config's optimiser for this task.
    """

    key: str
    network: str
    role: str = "search"
    name: str | None = None
    mcmillan_degree: int | None = None
    seed: int = 0
    target: str | None = None
    optimizer: str | None = None
    #: Parent families' optima mapped onto this network (:mod:`synth.search.parents`):
    #: ``((parent key, ((element, value or "open"/"short"), ...)), ...)``, given to the
    #: optimiser as ``warm_starts`` (the runner fills it in from the store; empty: none).
    warm: tuple = ()

    @property
    def order(self) -> tuple:
        """Smallest first: element count, then McMillan degree, then key."""
        size = 0 if self.network == NO_NETWORK else parse(self.network).element_count
        return (size, self.mcmillan_degree or 0, self.key)


@dataclass(frozen=True)
class TaskConfig:
    """Everything but the topology: plant cache path, criterion, optimiser and its budget."""

    plant_path: str
    criterion: str
    optimizer: str
    n_starts: int
    max_iter: int
    extra: tuple[tuple[str, Any], ...] = field(default=())


def task_seed(base_seed: int, key: str) -> int:
    """Per-topology seed from the family key: independent of engine and order."""
    digest = hashlib.sha256(f"{base_seed}:{key}".encode()).digest()
    return int.from_bytes(digest[:4], "big")


def resolve_optimizer(path: str) -> Optimizer:
    """Import ``"package.module:function"`` (raises :class:`SynthError` if absent)."""
    module_name, sep, attr = path.partition(":")
    if not sep:
        raise SynthError(f"optimizer {path!r} must look like 'package.module:function'")
    try:
        fn = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as exc:
        raise SynthError(f"cannot load optimizer {path!r}: {exc}") from None
    return fn


def check_optimizer(path: str) -> Optimizer:
    """:func:`resolve_optimizer`, then check that what it names can be called as an
    optimiser (``fn(network, grid, fr, *, criterion, seed, n_starts, max_iter)``), so a
    wrong ``--optimizer`` is refused before any work, not by every task."""
    import inspect

    fn = resolve_optimizer(path)
    if not callable(fn):
        raise SynthError(f"optimizer {path!r} is a {type(fn).__name__}, not a function")
    try:
        signature = inspect.signature(fn)
    except (TypeError, ValueError):
        return fn                       # no signature to check (some builtins): trust it
    try:
        signature.bind(None, None, None, criterion="Jf", seed=0, n_starts=1, max_iter=1)
    except TypeError as exc:
        raise SynthError(f"optimizer {path!r} is not an optimiser ({exc}); it must take "
                         "(network, grid, fr, *, criterion, seed, n_starts, max_iter)") from None
    return fn


def run_task(task: Task, config: TaskConfig) -> ResultRecord:
    """Optimise one topology and return its result record (the remote entry point).

    Optimiser failures that are the input's fault (:class:`SynthError`,
    ``LinAlgError``) become a ``"failed"`` record carrying the message; anything else
    is a bug and propagates.
    """
    started, cpu_started = time.perf_counter(), time.process_time()
    grid, fr = cached_plant(config.plant_path)
    network = None if task.network == NO_NETWORK else parse(task.network)
    optimize = resolve_optimizer(task.optimizer or config.optimizer)
    extra = dict(config.extra)
    if task.warm:
        extra["warm_starts"] = [(key, dict(values)) for key, values in task.warm]
    if "problem" in inspect.signature(optimize).parameters:
        extra["problem"] = cached_problem(config.plant_path)
    try:
        outcome = optimize(task.target or network, grid, fr, criterion=config.criterion,
                           seed=task.seed, n_starts=config.n_starts, max_iter=config.max_iter,
                           **extra)
        fields = _checked_outcome(outcome, None if network is None else network.element_names)
    except (SynthError, np.linalg.LinAlgError) as exc:
        fields = {"status": "failed", "J": None, "params": {}, "worst": {},
                  "detail": {"error": f"{type(exc).__name__}: {exc}"}}
    # CPU time of this process (what a loaded machine inflates least); timing is the one
    # part of a record that is not compared bit for bit
    fields["detail"].setdefault("timing", {})["cpu_s"] = time.process_time() - cpu_started
    counts = {"k": 0, "c": 0, "b": 0} if network is None else network.counts()
    return ResultRecord(
        family_key=task.key, role=task.role, name=task.name, network=task.network,
        element_count=sum(counts.values()), springs=counts["k"], dampers=counts["c"],
        inerters=counts["b"], mcmillan_degree=task.mcmillan_degree, seed=task.seed,
        elapsed_s=time.perf_counter() - started, **fields)


def _checked_outcome(outcome: Mapping[str, Any], names: tuple[str, ...] | None
                     ) -> dict[str, Any]:
    """Validate an optimiser's answer and turn it into plain, exactly-serialisable fields.

    ``names``: the network's element names (``None`` for a target without a network).
    """
    missing = {"J", "params", "stable"} - set(outcome)
    if missing:
        raise TypeError(f"optimizer result lacks {sorted(missing)}")
    J = float(outcome["J"])
    params = {str(k): float(v) for k, v in dict(outcome["params"]).items()}
    if names is not None and set(params) != set(names):
        raise TypeError(f"optimizer returned values for {sorted(params)}, "
                        f"network has {sorted(names)}")
    stable = bool(outcome["stable"])
    status = "ok" if stable and math.isfinite(J) else "unstable"
    detail = {k: _plain(v) for k, v in outcome.items()
              if k not in ("J", "params", "stable", "worst")}
    return {"status": status, "J": J if math.isfinite(J) else None, "params": params,
            "worst": _plain(outcome.get("worst") or {}), "detail": detail}


def _plain(value: Any) -> Any:
    """Numpy scalars/arrays → Python floats/lists, recursively (exact for float64)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer, int)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, (complex, np.complexfloating)):
        return [float(value.real), float(value.imag)]
    if value is None or isinstance(value, str):
        return value
    return str(value)
