"""The candidate networks: every spring–damper–inerter network up to N elements.

Public API (all generators stream; nothing larger than needed is kept)::

    iter_networks(max_elements, *, min_elements=1, series_parallel_only=True,
                  irreducible=True, kinds="kcb", max_per_kind=None, max_reactive=None)
        -> Iterator[Network]          smallest first, each kind-labelled topology once
    count_networks(max_elements, **same) -> dict[int, int]      exact counts by size
    iter_families(max_elements, **same) -> Iterator[Family]     one per admittance family
    describe(network) -> dict         counts, McMillan degree, admittance, dual, key
    canonical_key(network) -> str     exact canonical identifier (database key)
    family_dimension(network) -> int  generic dimension of the admittance family

*Irreducible* networks have no two elements of one kind directly in series or in
parallel.  Networks are identified up to relabelling and reordering of series/parallel
parts (:mod:`topologies.canonical`); admittance families (:mod:`topologies.families`) are
merged only when certified.

Example::

    >>> count_networks(3, kinds="c", irreducible=False)
    {1: 1, 2: 2, 3: 4}
    >>> [str(n) for n in iter_networks(2, kinds="kc")]
    ['k', 'c', 's(k,c)', 'p(k,c)']
"""

from __future__ import annotations

from topologies.api import count_networks, iter_families, iter_networks
from topologies.facts import canonical_key, describe, mcmillan_degree
from topologies.families import Family, family_dimension, same_family
from topologies.filters import Filters

__all__ = ["iter_networks", "count_networks", "iter_families", "describe", "canonical_key",
           "mcmillan_degree", "Family", "same_family", "family_dimension", "Filters"]
