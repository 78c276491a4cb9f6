"""Ladenheim's catalogue: the 108 networks of at most five elements, two reactive.

Step 1, :func:`candidates`: every network of ≤ 5 elements with ≤ 2 reactive elements,
irreducible, no damper-only network but the single damper (148 in Morelli & Smith; this
enumerator also finds the bridge of five dampers).  Step 2, :func:`is_essential`: the
network's admittance family has dimension equal to its element count, which reproduces
Morelli & Smith's 40 exclusions exactly.  The derivation: ``docs/design_notes.md``,
"Ladenheim's catalogue".

Example::

    >>> sum(1 for _ in ladenheim_catalogue())
    108
"""

from __future__ import annotations

from typing import Iterator

from synth.networks.network import Network
from topologies.enumeration import iter_networks
from topologies.families import family_dimension

#: Size limits of the catalogue (elements, reactive elements).
MAX_ELEMENTS = 5
MAX_REACTIVE = 2


def candidates() -> Iterator[Network]:
    """The 148 candidate networks of step 1 (streamed, smallest first)."""
    for net in iter_networks(MAX_ELEMENTS, series_parallel_only=False, max_reactive=MAX_REACTIVE):
        # Ladenheim excludes networks of resistors only (a single damper excepted).
        if net.reactive_count == 0 and net.element_count > 1:
            continue
        yield net


def is_essential(network: Network) -> bool:
    """Whether every element value matters independently (family dimension = element count)."""
    return family_dimension(network) == network.element_count


def ladenheim_catalogue() -> Iterator[Network]:
    """The 108 networks of Ladenheim's catalogue (streamed, smallest first)."""
    return (net for net in candidates() if is_essential(net))


__all__ = ["candidates", "is_essential", "ladenheim_catalogue", "MAX_ELEMENTS", "MAX_REACTIVE"]
