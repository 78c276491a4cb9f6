"""Run a topology search: plan the tasks, skip what is stored, optimise the rest, store each.

One task per admittance family plus the references SC-1 … SC-5; each result is stored
as it completes, so a stopped run resumes where it stopped; a
:class:`~synth.search.store.Scope` decides which stored results a run may reuse.

How it works: ``docs/design_notes.md``, "Search runs: plan, resume, scope".

Example::

    spec = SearchSpec(max_elements=4, criterion="Jf", n_starts=4)
    summary = run_search(spec, synthetic_grid(), "results.sqlite", engine="local", jobs=2)
    summary.to_dict()["best"][0]["network"]
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Mapping, Protocol, Sequence

from tqdm import tqdm

from synth import __version__
from synth.design.stability_rule import DEFAULT_RULE
from synth.enumeration import check_families
from synth.errors import SynthError
from synth.lti import FrequencyResponseSet, ModelGrid, version_key
from synth.networks import NAMED_NETWORKS, Network, parse
from synth.search.engines import check_engine_options, make_engine
from synth.search.methods import (
    METHODS, ORDER_OPTIMIZER, REFERENCE_TARGETS, SC5_OPTIMIZER, method_path, order_target,
)
from synth.search.parents import reductions
from synth.search.plant_cache import frequency_key, plant_version, write_plant_cache
from synth.search.store import ResultRecord, ResultStore, Scope, StoreLock, check_store_file
from synth.search.tasks import NO_NETWORK, Task, TaskConfig, check_optimizer, task_seed
import topologies
from topologies import canonical_key, same_family
from topologies.artefact import grouping_version
from topologies.filters import Filters

CRITERIA = ("Jf", "Jt")
#: Part of the result settings when families start from their parents (a changed
#: parent rule or optimiser budget must not reuse results made under the old one).
PARENT_STARTS_VERSION = "parents-2"
#: Part of the result settings: how the order-n references are computed ("chain": one
#: task climbing degrees 1 … N as `synth bound` does, best of two chains per degree,
#: :data:`synth.design.convex.bound.BALANCED_CHAIN`, both under the stability rule since
#: "chain-3"; "chain-1": the direct chain only;
#: before, one cold run per degree).
ORDER_CURVE_VERSION = "chain-3"
#: Packages whose code decides a stored result besides the plant (keyed by its own
#: version) and the settings: a change to any of their sources is a new result scope.
RESULT_CODE_PACKAGES = ("synth.design", "synth.search", "synth.networks")


def result_code_key(packages: Sequence[str] = RESULT_CODE_PACKAGES) -> str:
    """SHA-256 (16 hex) of the sources of ``packages`` (every ``.py`` file, sorted by
    path).  Before it, a changed start rule reused results stored by the old code (the
    paper's search kept ``s(k,c,b)`` at J_f 106.8 after its start was fixed)."""
    import hashlib
    import importlib

    digest = hashlib.sha256()
    for name in packages:
        folder = Path(importlib.import_module(name).__file__).parent
        for path in sorted(folder.rglob("*.py")):
            digest.update(path.relative_to(folder.parent).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


@lru_cache(maxsize=1)
def _this_code_key() -> str:
    """:func:`result_code_key` of the running code (hashed once per process)."""
    return result_code_key()


class SearchError(SynthError, ValueError):
    """A search request is inconsistent (bad options, duplicate families, …)."""


class FamilyLike(Protocol):
    """What the runner needs of an enumerated admittance family."""

    key: str
    representative: Network
    mcmillan_degree: int


@dataclass(frozen=True)
class SearchSpec:
    """What to enumerate and how to optimise each topology.

    Attributes
    ----------
    max_elements : int
        Largest element count (≥ 1).
    series_parallel_only : bool, optional
        Only series-parallel networks (no bridges).
    irreducible : bool, optional
        Only irreducible networks (no two like elements directly in series or parallel).
    kinds : str, optional
        Element letters allowed, from ``"kcb"``.
    max_reactive : int, optional
        Most springs + inerters.
    criterion : str, optional
        ``"Jf"`` or ``"Jt"``.
    method : str, optional
        A built-in optimiser: ``"sqp"`` (the active-set J_f optimiser) or ``"sqp-full"``.
    n_starts : int, optional
        Random starts per topology (≥ 0), besides the optimiser's deterministic ones.
    max_iter : int, optional
        SLSQP iterations per solve (≥ 1).
    seed : int, optional
        The base from which per-topology seeds derive.
    references : bool, optional
        Also optimise the references SC-1 … SC-5 and the order-n curve.
    optimizer : str, optional
        A custom optimiser ``"package.module:function"`` instead of ``method``.
    order_curve : int, optional
        Largest McMillan degree of the order-n references (default min(max_elements, 4);
        J_f with the built-in methods only).
    parent_starts : bool, optional
        Start each family also from its parent families' stored optima.

    Raises
    ------
    SearchError
        An out-of-range value, or an enumeration that cannot finish.
    """

    max_elements: int
    series_parallel_only: bool = True
    irreducible: bool = True
    kinds: str = "kcb"
    max_reactive: int | None = None
    criterion: str = "Jf"
    method: str = "sqp"
    n_starts: int = 8
    max_iter: int = 100
    seed: int = 0
    references: bool = True
    optimizer: str | None = None
    order_curve: int | None = None
    parent_starts: bool = True

    def __post_init__(self) -> None:
        if self.max_elements < 1:
            raise SearchError(f"--max-elements must be at least 1, got {self.max_elements}")
        if self.criterion not in CRITERIA:
            raise SearchError(f"--criterion must be one of {CRITERIA}, got {self.criterion!r}")
        if self.optimizer is None and self.method not in METHODS:
            raise SearchError(f"--method must be one of {sorted(METHODS)}, got {self.method!r}")
        bad = set(self.kinds) - set("kcb")
        if bad or not self.kinds:
            raise SearchError(f"--kinds takes letters from k, c, b; got {self.kinds!r}")
        if self.n_starts < 0 or self.max_iter < 1:
            raise SearchError("--starts must be ≥ 0 and --max-iter ≥ 1")
        if self.order_curve is not None and self.order_curve < 0:
            raise SearchError("--order-curve must be ≥ 0")
        check_families(Filters.make(self.max_elements, kinds=self.kinds,
                                    series_parallel_only=self.series_parallel_only,
                                    irreducible=self.irreducible,
                                    max_reactive=self.max_reactive))
        if self.optimizer is not None:
            check_optimizer(self.optimizer)

    @property
    def curve_orders(self) -> range:
        """McMillan degrees of the order-n curve: ``order_curve`` (default: up to
        min(max_elements, 4)) for J_f with the built-in methods, else none."""
        if self.criterion != "Jf" or self.optimizer is not None:
            return range(0)
        top = min(self.max_elements, 4) if self.order_curve is None else self.order_curve
        return range(1, top + 1)

    @property
    def uses_parent_starts(self) -> bool:
        """Whether families start from their parents' stored optima: J_f with the
        built-in active-set optimiser (the one that takes ``warm_starts``)."""
        return (self.parent_starts and self.optimizer is None and self.method == "sqp"
                and self.criterion == "Jf")

    @property
    def optimizer_path(self) -> str:
        """Import path of the optimiser: ``optimizer`` if given, else the method's."""
        return self.optimizer or method_path(self.method)

    def result_settings(self, fr: FrequencyResponseSet) -> dict[str, Any]:
        """Everything besides plant and criterion that changes a topology's result."""
        return {"synth_version": __version__, "code": _this_code_key(), "method": self.method,
                "optimizer": self.optimizer_path,
                "n_starts": self.n_starts, "max_iter": self.max_iter, "seed": self.seed,
                "frequencies": frequency_key(fr), "n_frequencies": int(len(fr.omega)),
                "parent_starts": PARENT_STARTS_VERSION if self.uses_parent_starts else None,
                "order_curve": ORDER_CURVE_VERSION if self.curve_orders else None,
                # results judged by another stability rule are not reused
                "stability_rule": DEFAULT_RULE.to_dict()}


@dataclass
class SearchSummary:
    """What a run did.

    Attributes
    ----------
    store : str
        The result store's path.
    scope : Scope
        The scope the results were stored under.
    engine : str
        The engine (``"serial"``, ``"local"``, ``"dask"``).
    workers : int
        Its workers.
    planned : int
        Tasks in the plan.
    already_done : int
        Tasks found stored at the start.
    computed : int, optional
        Tasks computed in this run.
    failed : int, optional
        Tasks whose optimiser raised.
    unstable : int, optional
        Tasks without a stable design.
    interrupted : bool, optional
        Whether the run was interrupted before the plan was done.
    elapsed_s : float, optional
        Wall time of the run (s).
    best : list[dict], optional
        The top search results of the scope.
    references : dict[str, float or None], optional
        The references' J (None where no stable design was found).
    """

    store: str
    scope: Scope
    engine: str
    workers: int
    planned: int
    already_done: int
    computed: int = 0
    failed: int = 0
    unstable: int = 0
    interrupted: bool = False
    elapsed_s: float = 0.0
    best: list[dict[str, Any]] = field(default_factory=list)
    references: dict[str, float | None] = field(default_factory=dict)

    @property
    def remaining(self) -> int:
        return self.planned - self.already_done - self.computed

    @property
    def throughput_per_min(self) -> float | None:
        return 60.0 * self.computed / self.elapsed_s if self.elapsed_s > 0 else None

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["scope"] = asdict(self.scope)
        d["remaining"] = self.remaining
        d["throughput_per_min"] = self.throughput_per_min
        return d

    def text(self) -> str:
        """A readable summary (what the CLI prints without --json)."""
        rate = self.throughput_per_min
        lines = [
            f"search {'INTERRUPTED' if self.interrupted else 'complete'}: "
            f"{self.computed} optimised now, {self.already_done} already stored, "
            f"{self.remaining} remaining of {self.planned} "
            f"({self.failed} failed, {self.unstable} without a stable design)",
            f"engine {self.engine} × {self.workers}; {self.elapsed_s:.1f} s"
            + (f"; {rate:.1f} topologies/min" if rate else ""),
            f"plant {self.scope.plant_version}, criterion {self.scope.criterion}, "
            f"settings {self.scope.settings_key}; store {self.store}",
        ]
        refs = ", ".join(f"{k} {v:.4g}" if v is not None else f"{k} –"
                         for k, v in self.references.items())
        if refs:
            lines.append(f"references: {refs}")
        for i, row in enumerate(self.best, 1):
            family = row.get("family")
            lines.append(f"  {i:2d}. J = {row['J']:.5g}  {row['network']}  "
                         f"({row['element_count']} elements)"
                         + (f"; worst variant {family['worst_variant']}" if family else ""))
        return "\n".join(lines)


def search_tasks(spec: SearchSpec, families: Iterable[FamilyLike]) -> list[Task]:
    """One task per family, smallest first; a repeated family key is an error."""
    tasks: dict[str, Task] = {}
    for family in families:
        if family.key in tasks:
            raise SearchError(f"the enumerator yielded family {family.key!r} twice")
        tasks[family.key] = Task(key=family.key, network=network_text(family.representative),
                                 mcmillan_degree=int(family.mcmillan_degree),
                                 seed=task_seed(spec.seed, family.key))
    return sorted(tasks.values(), key=lambda t: t.order)


def reference_tasks(spec: SearchSpec) -> list[Task]:
    """SC-1 … SC-5 and the order-n curve, with the search's settings (seeds from names).

    SC-1 … SC-4 go to the optimiser by name (so it uses the study's hand starts).  SC-5
    (the PR biquadratic) and the order-n points have no network; with the built-in
    methods SC-5 is the better of SQP and the convex method, and one task ("order-N", N
    the curve's top degree) climbs the chain of degrees 1 … N by the convex method over
    all PR admittances of degree ≤ n, as ``synth bound --order N`` does; its lower
    degrees are stored as their own order-n references.  A custom ``optimizer`` gets
    SC-1 … SC-5 by name and no order-n curve.
    """
    builtin = spec.optimizer is None
    tasks = []
    for name in REFERENCE_TARGETS:
        key = f"reference:{name}"
        tasks.append(Task(key=key, network=NAMED_NETWORKS.get(name, NO_NETWORK),
                          role="reference", name=name, target=name,
                          mcmillan_degree=2 if name == "SC-5" else None,
                          seed=task_seed(spec.seed, key),
                          optimizer=SC5_OPTIMIZER if name == "SC-5" and builtin else None))
    if spec.curve_orders:
        # one task climbs the whole chain 1 … N (as `synth bound --order N`); the runner
        # stores each degree as its own order-n reference (chain_records)
        n = spec.curve_orders[-1]
        key = f"reference:order-{n}"
        tasks.append(Task(key=key, network=NO_NETWORK, role="reference", name=f"order-{n}",
                          target=order_target(n), mcmillan_degree=n,
                          seed=task_seed(spec.seed, key), optimizer=ORDER_OPTIMIZER))
    return tasks


def merge_named_references(spec: SearchSpec, tasks: Sequence[Task],
                           references: Sequence[Task]) -> tuple[list[Task], list[Task]]:
    """Fold SC-1 … SC-4 into the search tasks of their admittance families.

    A family task whose network is certified to be in the same admittance family as
    SC-k (:func:`topologies.same_family`) becomes SC-k's task: SC-k's network as the
    family's representative, ``name`` "SC-k" and ``target`` "SC-k" (so the optimiser adds
    the study's hand start to the family's random starts), same key and seed.  Its
    separate reference task is dropped, so each is optimised once.  Returns (search
    tasks, remaining reference tasks).
    """
    out = list(tasks)
    rest = []
    for ref in references:
        net = NAMED_NETWORKS.get(ref.name or "")
        hit = None
        if net is not None and ref.optimizer is None:
            named = parse(net)
            hit = next((i for i, t in enumerate(out)
                        if t.role == "search" and t.name is None and t.network != NO_NETWORK
                        and _same_counts(t.network, named)
                        and same_family(parse(t.network), named)), None)
        if hit is None:
            rest.append(ref)
        else:
            out[hit] = replace(out[hit], network=net, name=ref.name, target=ref.name)
    return out, rest


def _same_counts(text: str, network: Network) -> bool:
    """Equal element counts of each kind (necessary for one family; cheap to test first)."""
    return parse(text).counts() == network.counts()


def network_text(network: Network) -> str:
    """Series-parallel text when the network has it, else its graph JSON."""
    if network.is_series_parallel and hasattr(network, "root"):
        return str(network)
    return json.dumps(network.to_json(), separators=(",", ":"))


def enumerate_families(spec: SearchSpec) -> Iterable[FamilyLike]:
    """The enumerator's families for ``spec``."""
    return topologies.iter_families(spec.max_elements, series_parallel_only=spec.series_parallel_only,
                         irreducible=spec.irreducible, kinds=spec.kinds,
                         max_reactive=spec.max_reactive)


def run_search(spec: SearchSpec, grid: ModelGrid, store_path: str | Path, *,
               engine: str = "local", jobs: int = 2, scheduler: str | None = None,
               progress: bool = True, families: Iterable[FamilyLike] | None = None,
               fr: FrequencyResponseSet | None = None) -> SearchSummary:
    """Optimise every family not yet stored for this plant, criterion and settings.

    ``families`` defaults to :func:`enumerate_families`; ``fr`` to the grid's response at
    the design frequencies.  Ctrl-C abandons running work, closes the run as
    "interrupted" and returns the summary with ``interrupted=True``.

    Parameters
    ----------
    spec : SearchSpec
        What to search: sizes, kinds, criterion, optimiser, starts.
    grid : ModelGrid
        The plant's linear models.
    store_path : str or Path
        The SQLite result store (created, or resumed).
    engine : str, optional
        ``"local"`` (process pool), ``"serial"`` or ``"dask"``.
    jobs : int, optional
        Worker processes of the local engine.
    scheduler : str, optional
        Dask scheduler address (default: a loopback cluster).
    progress : bool, optional
        Show progress bars on stderr.
    families : iterable, optional
        The families to search (default: the enumerator's for ``spec``).
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` (default: from the cache).

    Returns
    -------
    SearchSummary
        What was computed, skipped and found; ``to_dict()`` and ``text()``.
    """
    check_engine_options(engine, jobs)          # before the store or the plant cache
    fr = FrequencyResponseSet.from_grid(grid) if fr is None else fr
    settings = spec.result_settings(fr)
    scope = Scope(plant_version(grid), spec.criterion, version_key(settings))
    store_path = Path(store_path)
    if store_path.exists():
        check_store_file(store_path)          # refused before a lock or a .plant/ appears
    # one search per store (the lock names its owner); the store is checked to be ours
    # before the plant cache is written beside it
    with StoreLock(store_path), ResultStore(store_path) as store:
        plant_dir = write_plant_cache(grid, fr, store_path.with_name(store_path.name + ".plant"))
        config = TaskConfig(plant_path=str(plant_dir), criterion=spec.criterion,
                            optimizer=spec.optimizer_path, n_starts=spec.n_starts,
                            max_iter=spec.max_iter)
        plan = _plan(spec, store, families, progress)
        if spec.references:
            plan, refs = merge_named_references(spec, plan, reference_tasks(spec))
            plan = refs + plan
        done = store.done_keys(scope)
        pending = [t for t in plan if t.key not in done]
        parents = (_ParentStarts(pending, store, scope, {t.key for t in plan})
                   if spec.uses_parent_starts else None)
        with make_engine(engine, jobs=jobs, scheduler=scheduler) as eng:
            summary = SearchSummary(store=str(store_path), scope=scope, engine=eng.name,
                                    workers=eng.workers, planned=len(plan),
                                    already_done=len(plan) - len(pending))
            run_id = store.begin_run(scope, settings | {"engine": eng.name})
            try:
                _execute(eng, pending, parents, config, store, scope, run_id, summary,
                         progress)
            except BaseException:
                store.finish_run(run_id, "failed")
                raise
        store.finish_run(run_id, "interrupted" if summary.interrupted else "complete")
        _summarise_store(store, scope, summary)
    return summary


def _plan(spec: SearchSpec, store: ResultStore, families: Iterable[FamilyLike] | None,
          progress: bool) -> list[Task]:
    """The search tasks: from ``families`` if given, else the enumerator's, cached in the
    store under the enumeration options and the enumerator's source fingerprint."""
    if families is not None:
        return search_tasks(spec, families)
    key = version_key("plan", spec.max_elements, spec.series_parallel_only, spec.irreducible,
                      sorted(spec.kinds), spec.max_reactive, spec.seed,
                      enumerator_fingerprint())
    saved = store.load_plan(key)
    if saved is not None:
        return [Task(**t) for t in saved]
    found = tqdm(enumerate_families(spec), desc="enumerating families", unit="family",
                 file=sys.stderr, disable=not progress, leave=False)
    tasks = search_tasks(spec, found)
    # warm starts are filled in at run time from the store, never saved with the plan
    store.save_plan(key, [{k: v for k, v in asdict(t).items() if k != "warm"}
                          for t in tasks])
    return tasks


def enumerator_fingerprint() -> str:
    """The enumerator's and the grouping's code version
    (:func:`topologies.artefact.grouping_version`): a changed enumerator never reuses a
    plan, an edit of their documentation keeps it."""
    return grouping_version()


class _ParentStarts:
    """Which pending task waits for which, and its warm starts when it is dispatched.

    A search task of ≥ 2 elements waits for its parent families (:func:`parent_keys`)
    that are pending in this run; when they are stored it is given their optima
    (:func:`parent_warm_starts`, from the run's copy of the stored search results,
    updated as each record is stored).  Since a parent always has fewer elements and its
    stored result is all the child's start depends on, the warm starts — hence the
    results — are those of a run in waves of one element count, on every engine, in any
    order of completion and after a resume; but no worker idles at a wave's end."""

    def __init__(self, pending: Sequence[Task], store: ResultStore, scope: Scope,
                 planned: set[str]):
        self.planned = planned
        self.stored = {r.family_key: r for r in store.results(scope, role="search")
                       if r.family_key in planned}
        keys = {t.key for t in pending}
        self.waits_for = {t.key: parent_keys(t) & keys for t in pending
                          if t.role == "search" and t.order[0] >= 2}

    def prepare(self, task: Task) -> Task:
        if task.key not in self.waits_for:
            return task
        return replace(task, warm=parent_warm_starts(task, self.stored))

    def stored_record(self, record: ResultRecord) -> None:
        if record.role == "search" and record.family_key in self.planned:
            self.stored[record.family_key] = record


def parent_keys(task: Task) -> set[str]:
    """Family keys of ``task``'s parents (its network's reductions; empty for targets
    without a series-parallel network)."""
    if task.network == NO_NETWORK or task.network.startswith("{"):
        return set()
    return {canonical_key(red.network) for red in reductions(parse(task.network))}


def parent_warm_starts(task: Task, stored: Mapping[str, ResultRecord]) -> tuple:
    """The ``Task.warm`` of ``task``: for each reduction of its network
    (:func:`synth.search.parents.reductions`) whose family has a stored result of
    matching topology, that optimum mapped onto ``task``'s elements (duplicates once);
    a parent stored without a stable design gives ``(key, ())`` (no start, but the
    optimiser learns that it was tried)."""
    if task.role != "search" or task.network == NO_NETWORK or task.network.startswith("{"):
        return ()
    out: list = []
    for red in reductions(parse(task.network)):
        record = stored.get(canonical_key(red.network))
        if record is None:
            continue
        if record.status != "ok":
            item = (record.family_key, ())
            if item not in out:
                out.append(item)
            continue
        values = red.child_values(record.params, parse(record.network))
        if values is None:
            continue
        item = (record.family_key, tuple(sorted(values.items())))
        if item not in out:
            out.append(item)
    return tuple(out)


def _execute(eng, pending: Sequence[Task], parents: "_ParentStarts | None", config: TaskConfig,
             store: ResultStore, scope: Scope, run_id: int, summary: SearchSummary,
             progress: bool) -> None:
    """Run ``pending`` on ``eng`` (each family once its parents are stored, when
    ``parents`` is given), storing each record as it arrives (an order chain's lower
    degrees first, :func:`chain_records`)."""
    started = time.perf_counter()
    bar = tqdm(total=summary.planned, initial=summary.already_done, unit="topology",
               desc="search", file=sys.stderr, disable=not progress, dynamic_ncols=True,
               smoothing=0.1)
    best = None
    done = store.done_keys(scope)
    derived = 0                       # rows stored besides the tasks' own (order chain)
    records = (eng.map_as_ready(pending, config, parents.waits_for, parents.prepare)
               if parents is not None else eng.map_unordered(pending, config))
    try:
        for record in records:
            for extra in chain_records(record):
                if extra.family_key not in done:
                    store.put(scope, extra, run_id)
                    done.add(extra.family_key)
                    derived += 1
            store.put(scope, record, run_id)
            if parents is not None:
                parents.stored_record(record)
            _count(summary, record)
            if (record.role == "search" and record.J is not None
                    and record.status == "ok"):
                best = record.J if best is None else min(best, record.J)
                bar.set_postfix(best_J=f"{best:.4g}", refresh=False)
            bar.update(1)
    except KeyboardInterrupt:
        summary.interrupted = True
        eng.abandon()
        # Ctrl-C handled as a row's COMMIT returns skips _count: count what was stored
        # (derived rows are not tasks; a chain's own row may not be stored yet)
        counts = store.run_counts(run_id)
        summary.computed = max(0, sum(counts.values()) - derived)
        summary.failed, summary.unstable = counts["failed"], counts["unstable"]
    finally:
        summary.elapsed_s = time.perf_counter() - started
        bar.close()


def chain_records(record: ResultRecord) -> list[ResultRecord]:
    """The lower degrees of an order-chain record (:func:`synth.search.methods.optimize_order`:
    ``detail["chain"]``), each as its own ``order-n`` reference record, lowest first; [] for
    any other record.  A failed chain fails its lower degrees too (they are part of it)."""
    if record.role != "reference" or not (record.name or "").startswith("order-"):
        return []
    top = record.mcmillan_degree or 0
    if record.status == "failed":
        points = [{"order": n, "failed": True} for n in range(1, top)]
    else:
        points = list(record.detail.get("chain") or [])
    times = list((record.detail.get("timing") or {}).get("chain_time_s") or [])
    out = []
    for i, p in enumerate(points):
        n = int(p["order"])
        if p.get("failed"):
            status, J = "failed", None
            detail = {"error": record.detail.get("error"), "chain_of": record.family_key}
        else:
            ok = bool(p["stable"]) and math.isfinite(p["J"])
            status, J = ("ok" if ok else "unstable"), (float(p["J"]) if ok else None)
            detail = {"method": "convex", "numerator": p["numerator"],
                      "denominator": p["denominator"], "chain_of": record.family_key,
                      "chain_variant": p.get("chain_variant"),
                      "timing": {"time_s": times[i] if i < len(times) else None}}
        out.append(replace(record, family_key=f"reference:order-{n}", name=f"order-{n}",
                           mcmillan_degree=n, status=status, J=J,
                           worst=dict(p.get("worst") or {}), params={}, detail=detail,
                           elapsed_s=0.0))
    return out


def _count(summary: SearchSummary, record: ResultRecord) -> None:
    summary.computed += 1
    if record.status == "failed":
        summary.failed += 1
    elif record.status == "unstable":
        summary.unstable += 1


def _summarise_store(store: ResultStore, scope: Scope, summary: SearchSummary,
                     top: int = 5) -> None:
    ok = [r for r in store.results(scope, role="search") if r.status == "ok"]
    summary.best = [{"network": r.network, "J": r.J, "element_count": r.element_count,
                     "params": r.params} for r in ok[:top]]
    # SC-1 … SC-4 may be stored as their families' search results (merge_named_references)
    summary.references = {r.name: r.J for r in store.results(scope, role=None)
                          if r.role == "reference" or r.name in REFERENCE_TARGETS}
