"""Implementation of the public enumeration API re-exported by :mod:`topologies`.

(Kept out of ``__init__`` so ``topologies.api`` imports even where an old editable
install registered ``topologies`` as a namespace package.)
"""

from __future__ import annotations

from typing import Iterator

from topologies.artefact import stored_families
from topologies.enumeration import _Replay, count_networks, iter_networks
from topologies.families import Family, iter_families_of
from topologies.filters import Filters

__all__ = ["iter_networks", "count_networks", "iter_families"]


def iter_families(max_elements: int, *, cached: bool = True, **filters) -> Iterator[Family]:
    """Stream one :class:`Family` per certified admittance family of the networks
    :func:`iter_networks` yields, each as soon as it is complete.

    A family is yielded once no later network can join it (members of larger sizes may
    join families founded earlier), so the order is that of completion, not of size;
    its representative is its first-enumerated (smallest) member.  The networks are
    enumerated twice (the first pass only records signatures); see
    :func:`topologies.families.iter_families_of` and, for how equivalence is decided,
    :mod:`topologies.families`.

    Requests the shipped artefact covers (default filters, ≤ 6 elements; see
    :mod:`topologies.artefact`) are read from it — the same families in the same order,
    in well under a second instead of minutes — unless ``cached`` is False.

    Parameters
    ----------
    max_elements : int
        Largest element count.
    cached : bool, optional
        Read covered requests from the shipped artefact.
    **filters
        The other filters of :func:`~topologies.iter_networks`.

    Returns
    -------
    Iterator[Family]
        One family per certified admittance family, in order of completion.
    """
    f = Filters.make(max_elements, **filters)     # bad filters fail here, not when iterated
    if cached:
        stored = stored_families(f)
        if stored is not None:
            return iter(stored)
    return iter_families_of(_Replay(max_elements, filters))
