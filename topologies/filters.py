"""Which networks an enumeration keeps: element budget, kinds and reactive count.

Every filter is monotone (a sub-network of an accepted network passes it too), so
enumerators prune partial networks with :meth:`Filters.admits` instead of filtering at
the end.

Example::

    >>> f = Filters.make(5, kinds="kc", max_per_kind={"c": 2})
    >>> f.admits((1, 2, 0)), f.admits((0, 3, 0))
    (True, False)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from synth.errors import ParameterError

#: Kind letters in the order used for count vectors (k, c, b).
KIND_ORDER = "kcb"


@dataclass(frozen=True)
class Filters:
    """Validated enumeration filters; counts are (n_k, n_c, n_b) vectors.

    Build with :meth:`make`, which checks the user's arguments.

    Parameters
    ----------
    max_elements, min_elements : int
        Element-count range.
    kinds : str
        Allowed kind letters, in ``KIND_ORDER`` order.
    caps : tuple of int
        Per-kind maxima (n_k, n_c, n_b); 0 for a kind not allowed.
    max_reactive : int
        Most springs plus inerters.
    series_parallel_only, irreducible : bool
        As in :func:`topologies.iter_networks`.
    """

    max_elements: int
    min_elements: int
    kinds: str                  # allowed kind letters, in KIND_ORDER order
    caps: tuple[int, int, int]  # per-kind maxima (0 for a kind not allowed)
    max_reactive: int
    series_parallel_only: bool
    irreducible: bool

    @classmethod
    def make(cls, max_elements: int, *, min_elements: int = 1, series_parallel_only: bool = True,
             irreducible: bool = True, kinds: str = "kcb",
             max_per_kind: Mapping[str, int] | None = None,
             max_reactive: int | None = None) -> "Filters":
        """Check the user's arguments and build the filter (raises ParameterError).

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
        Filters
        """
        if isinstance(max_elements, bool) or not isinstance(max_elements, int) or max_elements < 1:
            raise ParameterError(f"max_elements must be a positive integer, got {max_elements!r}")
        if isinstance(min_elements, bool) or not isinstance(min_elements, int) or min_elements < 1:
            raise ParameterError(f"min_elements must be a positive integer, got {min_elements!r}")
        if not isinstance(kinds, str) or not kinds or set(kinds) - set(KIND_ORDER):
            raise ParameterError(f"kinds must be a non-empty string of k, c, b; got {kinds!r}")
        allowed = "".join(k for k in KIND_ORDER if k in kinds)
        per_kind = dict(max_per_kind or {})
        unknown = sorted(set(per_kind) - set(KIND_ORDER))
        if unknown:
            raise ParameterError(f"max_per_kind has unknown kind(s) {unknown}; use k, c, b")
        for kind, cap in per_kind.items():
            if isinstance(cap, bool) or not isinstance(cap, int) or cap < 0:
                raise ParameterError(f"max_per_kind[{kind!r}] must be an integer >= 0, got {cap!r}")
        caps = tuple(min(per_kind.get(k, max_elements), max_elements) if k in allowed else 0
                     for k in KIND_ORDER)
        if max_reactive is None:
            max_reactive = max_elements
        if isinstance(max_reactive, bool) or not isinstance(max_reactive, int) or max_reactive < 0:
            raise ParameterError(f"max_reactive must be an integer >= 0, got {max_reactive!r}")
        return cls(max_elements, min_elements, allowed, caps,  # type: ignore[arg-type]
                   max_reactive, bool(series_parallel_only), bool(irreducible))

    def admits(self, counts: tuple[int, int, int]) -> bool:
        """Whether a network (or part of one) with these kind counts can be kept."""
        k, c, b = counts
        return (k <= self.caps[0] and c <= self.caps[1] and b <= self.caps[2]
                and k + b <= self.max_reactive and k + c + b <= self.max_elements)
