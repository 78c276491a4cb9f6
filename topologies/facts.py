"""What the enumerator says about one network: counts, degree, admittance, dual, key.

The canonical key identifies a kind-labelled topology (element names forgotten):

* series-parallel networks (or graphs that reduce to one): ``"sp:"`` + the canonical
  tree text with bare kind letters, e.g. ``"sp:s(c,p(k,c,b))"``;
* other networks: ``"g:"`` + the canonical network form of
  :mod:`topologies.canonical`, e.g. ``"g:g(0-2=c;0-3=c;1-2=c;1-3=c;2-3=c)"`` for the
  Wheatstone bridge of dampers and ``"g:s(k,g(...))"`` for a bridge in series with a
  spring.

Both identify networks up to relabelling and reordering of series/parallel parts
(exact up to eight elements, see :mod:`topologies.canonical`); use them as database
keys.

Example::

    >>> describe(parse("s(k,c,b)"))["mcmillan_degree"]
    2
"""

from __future__ import annotations

from synth.errors import ParameterError
from synth.networks.network import Network, SeriesParallelNetwork
from topologies.algebra import by_power, ring_admittance
from topologies.canonical import network_form

def as_series_parallel(network: Network) -> SeriesParallelNetwork | None:
    """The series-parallel form of ``network`` if it has one, else None."""
    if isinstance(network, SeriesParallelNetwork):
        return network
    return network.to_graph().to_series_parallel()


def canonical_key(network: Network) -> str:
    """Exact canonical identifier of the kind-labelled topology (see module docstring).

    Parameters
    ----------
    network : Network
        Any network; element names are ignored.

    Returns
    -------
    str
        ``"sp:…"`` for series-parallel networks, ``"g:…"`` otherwise.
    """
    sp = as_series_parallel(network)
    if sp is not None:
        return "sp:" + sp.topology_string()
    return "g:" + network_form(network.to_graph())


def mcmillan_degree(network: Network) -> int:
    """Generic McMillan degree: max degree in s of the coprime symbolic numerator/denominator.

    Parameters
    ----------
    network : Network
        Any network.

    Returns
    -------
    int
        The degree for generic (positive) element values.
    """
    _, num, den = ring_admittance(network)
    return max(max(by_power(num)), max(by_power(den)))


def dual_network(network: Network) -> Network | None:
    """The dual network (Y' = 1/Y with k ↔ b, c' = 1/c), None if the graph is not planar."""
    sp = as_series_parallel(network)
    if sp is not None:
        return sp.dual()
    try:
        return network.to_graph().dual()
    except ParameterError:
        return None


def _coefficients(by: dict) -> list[str]:
    top = max(by)
    return [str(by[p]) if p in by else "0" for p in range(top, -1, -1)]


def network_text(network: Network) -> str | dict:
    """String form for series-parallel networks, graph JSON otherwise."""
    sp = as_series_parallel(network)
    return str(sp) if sp is not None else network.to_json()


def describe(network: Network) -> dict:
    """The facts the enumerator reports about ``network`` (JSON-serialisable).

    Example: ``describe(parse("s(c1,p(c2,k,b))"))["admittance"]["den"]`` is
    ``["b", "c1 + c2", "k"]`` (highest power of s first).

    Parameters
    ----------
    network : Network
        Any network.

    Returns
    -------
    dict
        Network text, canonical key, element counts, McMillan degree, symbolic admittance
        (coefficients highest power first) and dual.
    """
    _, num, den = ring_admittance(network)
    n_by, d_by = by_power(num), by_power(den)
    dual = dual_network(network)
    sp = as_series_parallel(network)
    return {
        "network": network_text(network),
        "key": canonical_key(network),
        "element_count": network.element_count,
        "counts": network.counts(),
        "reactive_count": network.reactive_count,
        "series_parallel": sp is not None,
        "mcmillan_degree": max(max(n_by), max(d_by)),
        "admittance": {
            "num": str(num), "den": str(den),
            # highest power of s first, like every coefficient array in synth
            "num_coefficients": _coefficients(n_by),
            "den_coefficients": _coefficients(d_by),
        },
        "dual": None if dual is None else network_text(dual),
    }


__all__ = ["describe", "canonical_key", "mcmillan_degree", "dual_network", "network_text",
           "as_series_parallel"]
