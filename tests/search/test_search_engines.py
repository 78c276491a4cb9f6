"""Engines hand out work smallest element count first, longest expected first within one."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import search_fakes
from search_fakes import TOY
from synth.lti import FrequencyResponseSet
from synth.search.engines import (
    SINGLE_THREAD_ENV, LocalEngine, SerialEngine, balanced_order,
)
from synth.search.plant_cache import write_plant_cache
from synth.search.runner import SearchSpec, search_tasks
from synth.search.tasks import NO_NETWORK, Task, TaskConfig

pytestmark = pytest.mark.filterwarnings("ignore:the serial engine")


def thread_probe(subject, grid, fr, **options):
    """The toy optimiser, reporting the worker's environment and its OS thread count
    (OpenBLAS starts one thread per core at import unless pinned to one)."""
    out = search_fakes.toy_optimizer(subject, grid, fr, **options)
    out["probe"] = {"threads": len(os.listdir("/proc/self/task")),
                    "env": {k: os.environ.get(k) for k in SINGLE_THREAD_ENV}}
    return out


def _config(tmp_path: Path, grid, optimizer: str = TOY) -> TaskConfig:
    fr = FrequencyResponseSet.from_grid(grid)
    cache = write_plant_cache(grid, fr, tmp_path / "plant")
    return TaskConfig(plant_path=str(cache), criterion="Jf", optimizer=optimizer, n_starts=1,
                      max_iter=2)


def test_balanced_order_keeps_sizes_ascending_and_puts_high_degrees_first():
    tasks = search_tasks(SearchSpec(max_elements=4), search_fakes.fake_families())
    sc5 = Task(key="reference:SC-5", network=NO_NETWORK, role="reference", mcmillan_degree=2)
    ordered = balanced_order(tasks + [sc5])
    assert ordered[0] is sc5                              # no network: starts at once
    keys = [(t.order[0], -(t.mcmillan_degree or 0)) for t in ordered]
    assert keys == sorted(keys)
    assert sorted(map(id, ordered)) == sorted(map(id, tasks + [sc5]))
    # the runner's plan has low degrees first within a size: this is a real reordering
    assert [t.key for t in ordered[1:]] != [t.key for t in tasks]


def test_balanced_order_keeps_the_given_order_among_equals():
    a, b = (Task(key=k, network="s(k,c)", mcmillan_degree=1) for k in ("z", "a"))
    assert [t.key for t in balanced_order([a, b])] == ["z", "a"]


def test_a_one_worker_pool_runs_tasks_in_balanced_order(tmp_path: Path, grid):
    tasks = search_tasks(SearchSpec(max_elements=4), search_fakes.fake_families())
    config = _config(tmp_path, grid)
    expected = [t.key for t in balanced_order(tasks)]
    with LocalEngine(1) as engine:                        # one worker: completion = queue order
        assert [r.family_key for r in engine.map_unordered(tasks, config)] == expected
    assert [r.family_key for r in SerialEngine().map_unordered(tasks, config)] == expected


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux /proc")
def test_pool_workers_run_numpy_on_one_thread(tmp_path: Path, grid):
    """BLAS pinned before numpy is imported: the workers (forked from a server that
    imported numpy with the pinned environment) have no BLAS threads besides their own."""
    tasks = search_tasks(SearchSpec(max_elements=2), search_fakes.fake_families())
    config = _config(tmp_path, grid, "test_search_engines:thread_probe")
    with LocalEngine(2) as engine:
        probes = [r.detail["probe"] for r in engine.map_unordered(tasks, config)]
    assert all(p["env"] == SINGLE_THREAD_ENV for p in probes)
    assert {p["threads"] for p in probes} == {1}
