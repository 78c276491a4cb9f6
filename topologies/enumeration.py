"""The network enumeration: :func:`iter_networks` and :func:`count_networks`."""

from __future__ import annotations

from typing import Iterator, Mapping

from synth.networks.network import Network
from topologies.filters import Filters
from topologies.general import count_general, general_networks
from topologies.series_parallel import SeriesParallelTrees

__all__ = ["iter_networks", "count_networks"]


def iter_networks(max_elements: int, *, min_elements: int = 1, series_parallel_only: bool = True,
                  irreducible: bool = True, kinds: str = "kcb",
                  max_per_kind: Mapping[str, int] | None = None,
                  max_reactive: int | None = None) -> Iterator[Network]:
    """Stream every network passing the filters, smallest element count first.

    Within one size: series-parallel networks (series roots, then parallel), then —
    with ``series_parallel_only=False`` — the non-series-parallel ones.

    Parameters
    ----------
    max_elements : int
        Largest element count (≥ 1).
    min_elements : int, optional
        Smallest element count (≥ 1).
    series_parallel_only : bool, optional
        Only series-parallel networks; False adds bridges and other graphs.
    irreducible : bool, optional
        Leave out networks with two elements of one kind directly in series or parallel.
    kinds : str, optional
        Allowed element kinds, letters of ``"kcb"`` (spring, damper, inerter).
    max_per_kind : mapping of str to int, optional
        Most elements of a kind, e.g. ``{"c": 2}``.
    max_reactive : int, optional
        Most reactive elements (springs plus inerters).

    Returns
    -------
    Iterator[Network]
        Each kind-labelled topology once.

    Raises
    ------
    ParameterError
        For a bad filter (raised at the call, not when iterated).
    """
    filters = Filters.make(max_elements, min_elements=min_elements,
                           series_parallel_only=series_parallel_only, irreducible=irreducible,
                           kinds=kinds, max_per_kind=max_per_kind, max_reactive=max_reactive)
    return _stream(filters)


def _stream(filters: Filters) -> Iterator[Network]:
    trees = SeriesParallelTrees(filters)
    for n in range(filters.min_elements, filters.max_elements + 1):
        yield from trees.networks(n)
        if not filters.series_parallel_only:
            yield from general_networks(n, filters)


def count_networks(max_elements: int, **filters) -> dict[int, int]:
    """Exact number of networks :func:`iter_networks` yields, by element count.

    Counts the same generator without building the networks of the largest size.

    Parameters
    ----------
    max_elements : int
        Largest element count.
    **filters
        The other filters of :func:`iter_networks`.

    Returns
    -------
    dict of int to int
        Element count → number of networks.
    """
    f = Filters.make(max_elements, **filters)
    trees = SeriesParallelTrees(f)
    counts = {}
    for n in range(f.min_elements, f.max_elements + 1):
        counts[n] = trees.count(n) + (0 if f.series_parallel_only else count_general(n, f))
    return counts


class _Replay:
    """A re-iterable enumeration: every ``iter()`` runs :func:`iter_networks` afresh."""

    def __init__(self, max_elements: int, filters: dict):
        self.max_elements, self.filters = max_elements, filters

    def __iter__(self) -> Iterator[Network]:
        return iter_networks(self.max_elements, **self.filters)
