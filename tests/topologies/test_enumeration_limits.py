"""Sizes beyond what can be enumerated (#20): counted by formula where one exists,
refused with the limit otherwise, at once."""

from __future__ import annotations

import json
import time

import pytest

from synth.cli import main
from synth.enumeration import (FAMILY_LIMIT, GENERAL_LIMIT, check_enumerable,
                               network_counts, series_parallel_counts)
from synth.errors import ParameterError
from topologies.filters import Filters
from topologies.series_parallel import SeriesParallelTrees

FILTERS = [dict(kinds=k, irreducible=i, max_per_kind=m, max_reactive=r)
           for k in ("kcb", "c", "kc", "cb") for i in (True, False)
           for m in (None, {"c": 2}) for r in (None, 2)]


@pytest.mark.parametrize("options", FILTERS, ids=str)
def test_formula_equals_the_enumerator(options):
    n = 6 if len(options["kinds"]) == 3 else 8
    f = Filters.make(n, **options)
    trees = SeriesParallelTrees(f)
    assert series_parallel_counts(f) == {m: trees.count(m) for m in range(1, n + 1)}


def test_network_counts_equal_the_enumerator_with_and_without_bridges():
    from topologies.enumeration import count_networks

    for sp_only in (True, False):
        options = dict(series_parallel_only=sp_only, kinds="kc", irreducible=False)
        assert network_counts(Filters.make(5, **options)) == count_networks(5, **options)
    with pytest.raises(ParameterError, match="limited to"):
        network_counts(Filters.make(GENERAL_LIMIT + 1, series_parallel_only=False))


def test_known_counts_at_the_default_filters():
    counts = series_parallel_counts(Filters.make(10))
    assert [counts[n] for n in range(1, 7)] == [3, 6, 20, 90, 432, 2202]   # sum 2753 (artefact)
    assert counts[10] == 2075196


def test_count_far_beyond_enumeration_is_answered_at_once(capsys):
    started = time.monotonic()
    assert main(["topologies", "--max-elements", "20", "--count", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["counts"]["20"] == 140928304815018
    assert time.monotonic() - started < 30


@pytest.mark.parametrize("argv, fragment", [
    (["topologies", "--max-elements", "1000000000", "--count"], "limited to 30"),
    (["topologies", "--max-elements", str(GENERAL_LIMIT + 1), "--all", "--count"],
     f"limited to {GENERAL_LIMIT}"),
    (["topologies", "--max-elements", "14"], "at most 10 elements"),
    (["topologies", "--max-elements", str(GENERAL_LIMIT + 1), "--all"], f"limited to {GENERAL_LIMIT}"),
    (["topologies", "--max-elements", str(FAMILY_LIMIT + 1), "--families"],
     f"limited to {FAMILY_LIMIT}"),
])
def test_impossible_sizes_are_refused_with_the_limit(argv, fragment, capsys):
    started = time.monotonic()
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and fragment in err and len(err.strip().splitlines()) == 1, err
    assert time.monotonic() - started < 20


def test_search_beyond_the_family_limit_is_refused_before_the_store(tmp_path, capsys):
    store = tmp_path / "r.sqlite"
    code = main(["search", "--max-elements", "1000000", "--plant", "synthetic:small",
                 "--store", str(store)])
    err = capsys.readouterr().err
    assert code == 2 and f"limited to {FAMILY_LIMIT}" in err
    assert list(tmp_path.iterdir()) == []


def test_check_enumerable_accepts_what_streams():
    check_enumerable(Filters.make(10))
    check_enumerable(Filters.make(25, kinds="c"))        # irreducible one kind: tiny
    with pytest.raises(ParameterError):
        check_enumerable(Filters.make(11))
