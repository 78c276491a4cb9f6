"""The runner: one task per family, smallest first, resumable, identical across engines."""

from __future__ import annotations

import random

import pytest

import search_fakes
from search_fakes import TOY
from synth.search.runner import SearchError, SearchSpec, run_search, search_tasks
from synth.search.store import ResultStore
from synth.search.tasks import task_seed

# The toy optimiser is elementwise numpy: BLAS threading cannot change its results.
pytestmark = pytest.mark.filterwarnings("ignore:the (serial|thread-based dask) engine")

SPEC = SearchSpec(max_elements=4, n_starts=2, max_iter=20, optimizer=TOY)


def stored(path, scope, role=None):
    with ResultStore(path) as s:
        return {r.family_key: r for r in s.results(scope, role=role)}


def test_tasks_are_smallest_first_with_seeds_from_the_family_key(families):
    tasks = search_tasks(SPEC, families)
    sizes = [t.order[:2] for t in tasks]
    assert sizes == sorted(sizes)
    shuffled = families[:]
    random.Random(1).shuffle(shuffled)
    assert search_tasks(SPEC, shuffled) == tasks
    assert all(t.seed == task_seed(SPEC.seed, t.key) for t in tasks)
    assert len({t.seed for t in tasks}) == len(tasks)


def test_a_family_yielded_twice_is_an_error(families):
    with pytest.raises(SearchError, match="twice"):
        search_tasks(SPEC, families + families[:1])


def test_every_family_and_reference_is_stored_once(tmp_path, grid, families):
    summary = run_search(SPEC, grid, tmp_path / "r.sqlite", engine="serial",
                         families=families, progress=False)
    rows = stored(tmp_path / "r.sqlite", summary.scope)
    # SC-1…SC-4 are families of the fakes: optimised once, as those families
    assert set(rows) == {f.key for f in families} | {"reference:SC-5"}
    assert summary.computed == summary.planned == len(rows) and not summary.interrupted
    named = {r.name: r for r in rows.values() if r.name}
    assert named["SC-2"].network == "s(k,c,b)" and named["SC-2"].role == "search"
    assert set(summary.references) == {"SC-1", "SC-2", "SC-3", "SC-4", "SC-5"}
    assert rows["reference:SC-5"].element_count == 0 and "omega1" in rows["reference:SC-5"].params
    assert summary.best[0]["J"] == min(r.J for r in rows.values() if r.role == "search")


def test_a_second_run_skips_everything_done(tmp_path, grid, families):
    first = run_search(SPEC, grid, tmp_path / "r.sqlite", engine="serial",
                       families=families[:5], progress=False)
    second = run_search(SPEC, grid, tmp_path / "r.sqlite", engine="serial",
                        families=families, progress=False)
    # first: SC-1 is the damper family; SC-2…SC-4 are references of their own.  second:
    # their families are searched, so those three reference tasks are no longer planned
    assert first.planned == 5 + 4
    assert second.already_done == first.planned - 3
    assert second.computed == len(families) - 5
    assert second.planned == len(families) + 1


def test_other_criterion_or_settings_never_reuse_results(tmp_path, grid, families):
    path = tmp_path / "r.sqlite"
    a = run_search(SPEC, grid, path, engine="serial", families=families, progress=False)
    b = run_search(SearchSpec(max_elements=4, n_starts=3, max_iter=20, optimizer=TOY), grid,
                   path, engine="serial", families=families, progress=False)
    c = run_search(SearchSpec(max_elements=4, n_starts=2, max_iter=20, optimizer=TOY,
                              criterion="Jt"), grid, path, engine="serial",
                   families=families, progress=False)
    assert b.already_done == 0 and c.already_done == 0
    assert len({a.scope, b.scope, c.scope}) == 3
    assert len(stored(path, a.scope)) == a.planned


def test_another_plant_version_never_reuses_results(tmp_path, families):
    from synth.plant.synthetic import synthetic_grid

    path = tmp_path / "r.sqlite"
    a = run_search(SPEC, synthetic_grid(), path, engine="serial", families=families,
                   progress=False)
    b = run_search(SPEC, synthetic_grid(speeds=(20, 60)), path, engine="serial",
                   families=families, progress=False)
    assert a.scope.plant_version != b.scope.plant_version and b.already_done == 0


def test_input_caused_failures_are_stored_and_not_retried(tmp_path, grid, families):
    spec = SearchSpec(max_elements=4, n_starts=1, max_iter=5,
                      optimizer="search_fakes:failing_optimizer")
    s = run_search(spec, grid, tmp_path / "r.sqlite", engine="serial", families=families,
                   progress=False)
    rows = stored(tmp_path / "r.sqlite", s.scope)
    failed = [r for r in rows.values() if r.status == "failed"]
    assert failed and all((r.inerters > 0 or r.name == "SC-5") and "InfeasibleError" in r.detail["error"]
                          for r in failed)
    assert s.failed == len(failed)
    again = run_search(spec, grid, tmp_path / "r.sqlite", engine="serial", families=families,
                       progress=False)
    assert again.computed == 0


def test_a_malformed_optimizer_result_fails_loudly(tmp_path, grid, families):
    spec = SearchSpec(max_elements=4, optimizer="search_fakes:buggy_optimizer")
    with pytest.raises(TypeError, match="lacks"):
        run_search(spec, grid, tmp_path / "r.sqlite", engine="serial", families=families,
                   progress=False)
    with ResultStore(tmp_path / "r.sqlite") as s:
        assert s.runs()[-1]["status"] == "failed"


def test_bad_options_are_refused():
    with pytest.raises(SearchError, match="max-elements"):
        SearchSpec(max_elements=0)
    with pytest.raises(SearchError, match="kinds"):
        SearchSpec(max_elements=3, kinds="kx")
    with pytest.raises(SearchError, match="criterion"):
        SearchSpec(max_elements=3, criterion="J")


def test_the_local_pool_gives_the_serial_results_bit_for_bit(tmp_path, grid, families):
    serial = run_search(SPEC, grid, tmp_path / "s.sqlite", engine="serial", families=families,
                        progress=False)
    pooled = run_search(SPEC, grid, tmp_path / "p.sqlite", engine="local", jobs=2,
                        families=families, progress=False)
    assert pooled.workers == 2 and pooled.scope == serial.scope
    a, b = stored(tmp_path / "s.sqlite", serial.scope), stored(tmp_path / "p.sqlite", pooled.scope)
    assert a.keys() == b.keys()
    assert all(a[k].same_result(b[k]) for k in a)


def test_references_and_order_curve_plan():
    from synth.search.methods import ORDER_OPTIMIZER, SC5_OPTIMIZER
    from synth.search.runner import reference_tasks

    builtin = reference_tasks(SearchSpec(max_elements=6))
    names = [t.name for t in builtin]
    # one task climbs the order chain to its top degree (the lower ones are stored from it)
    assert names == ["SC-1", "SC-2", "SC-3", "SC-4", "SC-5", "order-4"]
    by_name = {t.name: t for t in builtin}
    assert by_name["SC-5"].optimizer == SC5_OPTIMIZER and by_name["SC-2"].optimizer is None
    assert by_name["order-4"].optimizer == ORDER_OPTIMIZER
    assert by_name["order-4"].target == "order:4" and by_name["order-4"].mcmillan_degree == 4
    assert [t.name for t in reference_tasks(SearchSpec(max_elements=2))][-1:] == ["order-2"]
    assert len(reference_tasks(SearchSpec(max_elements=6, order_curve=0))) == 5
    assert len(reference_tasks(SearchSpec(max_elements=6, criterion="Jt"))) == 5
    custom = reference_tasks(SearchSpec(max_elements=6, optimizer=TOY))
    assert len(custom) == 5 and all(t.optimizer is None for t in custom)


def test_in_process_engines_warn_unless_blas_is_pinned(monkeypatch):
    from synth.search.engines import SerialEngine

    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "4")
    with pytest.warns(RuntimeWarning, match="last bits"):
        SerialEngine()
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")
    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        SerialEngine()


def test_the_enumeration_is_cached_in_the_store(tmp_path, grid, monkeypatch):
    import search_fakes
    from synth.search import runner

    calls = []

    def fake_enumerate(spec):
        calls.append(spec.max_elements)
        return search_fakes.fake_families()

    monkeypatch.setattr(runner, "enumerate_families", fake_enumerate)
    path = tmp_path / "r.sqlite"
    first = run_search(SPEC, grid, path, engine="serial", progress=False)
    again = run_search(SPEC, grid, path, engine="serial", progress=False)
    assert calls == [4] and again.planned == first.planned and again.computed == 0
    run_search(SearchSpec(max_elements=3, n_starts=2, max_iter=20, optimizer=TOY), grid, path,
               engine="serial", progress=False)
    assert calls == [4, 3]                                   # other options: enumerate
    monkeypatch.setattr(runner, "enumerator_fingerprint", lambda: "changed")
    run_search(SPEC, grid, path, engine="serial", progress=False)
    assert calls == [4, 3, 4]                                # changed enumerator: enumerate


def test_named_references_are_optimised_once_as_their_families(tmp_path, grid, families):
    from synth.search.runner import merge_named_references, reference_tasks

    tasks = search_tasks(SPEC, families)
    merged, refs = merge_named_references(SPEC, tasks, reference_tasks(SPEC))
    assert [r.name for r in refs] == ["SC-5"] and len(merged) == len(tasks)
    by_name = {t.name: t for t in merged if t.name}
    assert set(by_name) == {"SC-1", "SC-2", "SC-3", "SC-4"}
    for name, task in by_name.items():
        old = next(t for t in tasks if t.key == task.key)   # same family, key and seed
        assert task.target == name and task.seed == old.seed and task.role == "search"
    # s(c2,p(c1,b,k)) is SC-4 with its dampers renamed: found by family, not by text
    renamed = search_fakes.fake_families(["c", "s(c2,p(c1,b,k))"])
    merged, refs = merge_named_references(SPEC, search_tasks(SPEC, renamed),
                                          reference_tasks(SPEC))
    assert [r.name for r in refs] == ["SC-2", "SC-3", "SC-5"]
    assert {t.name for t in merged} == {"SC-1", "SC-4"}


def test_the_plan_key_is_the_grouping_code_version_blind_to_documentation():
    """A plan is keyed by :func:`topologies.artefact.grouping_version`: an edit of a
    docstring or a comment keeps the plan, an edit of the code replaces it."""
    from synth.search import runner
    from topologies.artefact import _code_units, grouping_version

    src = 'def f(x):\n    """Doc."""\n    return x + 1  # why\n'
    edited = 'def f(x):\n    """Another doc."""\n    # a comment\n    return x + 1\n'
    changed = 'def f(x):\n    """Doc."""\n    return x + 2\n'
    assert _code_units(src) == _code_units(edited) != _code_units(changed)
    assert runner.enumerator_fingerprint() == grouping_version()
