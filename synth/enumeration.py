"""How many series-parallel networks pass the filters, by formula (no tree is built), and
the limits beyond which enumeration is refused instead of running for ever.

A canonical series-rooted tree is a multiset of at least two children, each a leaf or a
parallel-rooted tree (irreducible: each leaf kind at most once), and dually; so the
number ``T[v]`` of series-rooted (equally, parallel-rooted) trees with kind-count vector
``v = (k, c, b)``, ``|v| >= 2``, is the coefficient of ``x^v`` in

    prod_leaves (1 + x^e)   (irreducible; 1 / (1 - x^e) otherwise)
      * prod_{|w| < |v|} (1 - x^w) ^ -T[w]

(a multiset of items all smaller than ``v`` that sum to ``v`` has at least two).  The
filters are monotone, so only admitted vectors are kept.  :func:`series_parallel_counts`
agrees with counting :class:`topologies.series_parallel.SeriesParallelTrees` (tested) and
takes seconds at N = 20 where the enumeration would take years.

It lives outside :mod:`topologies` on purpose: every ``topologies/*.py`` source is part
of the shipped families artefact's version hash, and nothing here changes which families
exist.  The command line (``synth topologies``, ``synth search``) checks its requests
here before enumerating.
"""

from __future__ import annotations

from math import comb

from synth.errors import ParameterError
from topologies.filters import KIND_ORDER, Filters
from topologies.general import count_general

#: Largest element count for anything that enumerates non-series-parallel graphs
#: (``--all``): 8 takes about a minute to count; each more element multiplies it.
GENERAL_LIMIT = 8
#: Largest number of smaller trees a series-parallel enumeration may keep in memory
#: (it keeps every tree below the largest size, about 1 kB each).
STORED_LIMIT = 2_000_000
#: Largest element count :func:`series_parallel_counts` answers (the count then has 23
#: digits, and the time to count grows quickly with the size).
COUNT_LIMIT = 30


def _vectors(f: Filters) -> list[tuple[int, int, int]]:
    out = [(k, c, b) for k in range(f.caps[0] + 1) for c in range(f.caps[1] + 1)
           for b in range(f.caps[2] + 1) if f.admits((k, c, b))]
    return sorted(out, key=lambda v: (sum(v), v))


def series_parallel_trees_by_vector(f: Filters, stop_above: int | None = None
                                    ) -> dict[tuple[int, int, int], int]:
    """``T[v]`` for every admitted vector ``v`` with ``|v| >= 2`` (see the module doc);
    with ``stop_above``, stops after the first size at which twice the running total
    exceeds it (the larger sizes are then missing)."""
    if f.max_elements > COUNT_LIMIT:
        raise ParameterError(f"counting is limited to {COUNT_LIMIT} elements, "
                             f"got {f.max_elements}")
    vectors = _vectors(f)
    admitted = set(vectors)
    H = {v: 0 for v in vectors}
    H[(0, 0, 0)] = 1
    descending = sorted(vectors, key=lambda v: -sum(v))
    leaves = [tuple(int(k == x) for x in KIND_ORDER) for k in f.kinds]
    leaves = [e for e in leaves if e in admitted]

    def multiply(w: tuple[int, int, int], t: int) -> None:
        """H *= (1 - x^w)^-t (t = -1: H *= 1 + x^w), in place, on admitted vectors."""
        for v in descending:
            total, j = 0, 1
            while True:
                u = (v[0] - j * w[0], v[1] - j * w[1], v[2] - j * w[2])
                if min(u) < 0:
                    break
                if t == -1:
                    total += H.get(u, 0) if j == 1 else 0
                    if j == 1:
                        break
                else:
                    total += comb(t + j - 1, j) * H.get(u, 0)
                j += 1
            if total:
                H[v] += total

    for e in leaves:
        multiply(e, -1 if f.irreducible else 1)
    T: dict[tuple[int, int, int], int] = {}
    by_size: dict[int, list] = {}
    for v in vectors:
        by_size.setdefault(sum(v), []).append(v)
    for m in range(2, f.max_elements + 1):
        for v in by_size.get(m, []):
            T[v] = H[v]
        if stop_above is not None and 2 * sum(T.values()) > stop_above:
            break
        for v in by_size.get(m, []):
            if T[v]:
                multiply(v, T[v])
    return T


def series_parallel_counts(f: Filters) -> dict[int, int]:
    """Number of series-parallel networks of each element count ``min..max`` passing ``f``
    (series and parallel roots; leaves at 1), as :meth:`SeriesParallelTrees.count`."""
    T = series_parallel_trees_by_vector(f)
    counts = {}
    for n in range(f.min_elements, f.max_elements + 1):
        if n == 1:
            counts[n] = sum(1 for k in f.kinds
                            if f.admits(tuple(int(k == x) for x in KIND_ORDER)))
        else:
            counts[n] = 2 * sum(t for v, t in T.items() if sum(v) == n)
    return counts


def network_counts(f: Filters) -> dict[int, int]:
    """Number of networks of each element count ``min..max`` passing ``f``.

    Series-parallel networks are counted by formula (:func:`series_parallel_counts`, any
    size up to :data:`COUNT_LIMIT`, nothing built); the others (``f`` not
    series-parallel only) have no formula and are counted by enumeration
    (:func:`topologies.general.count_general`), up to :data:`GENERAL_LIMIT` elements.

    Parameters
    ----------
    f : topologies.filters.Filters
        The filters (element counts, kinds, reducibility, series-parallel only).

    Returns
    -------
    dict[int, int]
        Element count → number of networks.

    Raises
    ------
    ParameterError
        Counting non-series-parallel networks beyond :data:`GENERAL_LIMIT` elements.
    """
    if not f.series_parallel_only and f.max_elements > GENERAL_LIMIT:
        raise ParameterError(
            f"counting non-series-parallel networks (--all) is limited to {GENERAL_LIMIT} "
            f"elements (no formula: they are enumerated), got {f.max_elements}")
    counts = series_parallel_counts(f)
    if not f.series_parallel_only:
        counts = {n: c + count_general(n, f) for n, c in counts.items()}
    return counts


def check_enumerable(f: Filters, *, what: str = "enumerating") -> None:
    """Refuse (ParameterError naming the limit) an enumeration that cannot finish: graphs
    beyond :data:`GENERAL_LIMIT` elements, or one keeping more than
    :data:`STORED_LIMIT` smaller series-parallel trees in memory."""
    if not f.series_parallel_only and f.max_elements > GENERAL_LIMIT:
        raise ParameterError(
            f"{what} non-series-parallel networks (--all) is limited to {GENERAL_LIMIT} "
            f"elements, got {f.max_elements}; use --series-parallel or fewer elements")
    if f.max_elements > COUNT_LIMIT:
        raise ParameterError(f"{what} is limited to {COUNT_LIMIT} elements, "
                             f"got {f.max_elements}")
    T = series_parallel_trees_by_vector(f, stop_above=STORED_LIMIT)
    stored = 2 * sum(t for v, t in T.items() if sum(v) < f.max_elements)
    if stored > STORED_LIMIT:
        largest = max((n for n in range(2, f.max_elements + 1)
                       if 2 * sum(t for v, t in T.items() if sum(v) < n) <= STORED_LIMIT),
                      default=1)
        raise ParameterError(
            f"{what} {f.max_elements} elements would keep more than {STORED_LIMIT:,} smaller "
            f"networks in memory; with these filters at most {largest} elements "
            "can be enumerated (--count answers any size up to "
            f"{COUNT_LIMIT} by formula)")


#: Largest element count grouped into certified families when not read from the shipped
#: artefact (6 elements take minutes of CPU; each more element several times that).
FAMILY_LIMIT = 8


def check_families(f: Filters) -> None:
    """Refuse a family grouping (``--families``, ``synth search``) that cannot finish:
    :func:`check_enumerable`, and at most :data:`FAMILY_LIMIT` elements."""
    if f.max_elements > FAMILY_LIMIT:
        raise ParameterError(f"grouping into certified families is limited to {FAMILY_LIMIT} "
                             f"elements (--max-elements), got {f.max_elements}")
    check_enumerable(f, what="grouping into families")
