"""How much work a paper run does: the ``full``, ``quick`` and ``tiny`` modes.

``quick`` is what ``synth paper --quick`` runs (its target: ≤ 10 min on 2 cores on the
shipped plant; measured times in ``paper/README.md``); ``full`` is the default; ``tiny``
exists for the tests (the synthetic plant's small grid).  Every setting is written into the report's results, so
the report states how its numbers were obtained.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from synth.errors import ParameterError

MODES = ("full", "quick", "tiny")


@dataclass(frozen=True)
class PaperSettings:
    """Work per section.

    Attributes
    ----------
    mode : str
        ``"full"``, ``"quick"`` or ``"tiny"``.
    sqp_random_starts : int
        SQP's random starts (besides the hand start).
    sqp_max_iter : int
        SQP's iterations per solve.
    convex_restarts : int
        Generated convex starts beyond the damper start.
    orders : tuple[int, ...]
        McMillan degrees of the order-n curve.
    search_max_elements : int
        Largest element count of the topology search.
    search_starts : int
        Random starts per network of the topology search.
    range_rtol : float
        Relative tolerance of the Table 5 boundaries.
    search_jobs : int, optional
        Worker processes of the search.
    dpi : int, optional
        PNG resolution of the figures (dots per inch).
    seed : int, optional
        The seed of every random start.
    sqp_rescue_starts : int, optional
        Random starts of a second SQP run for a network none of whose starts ended
        admissible (0: none; see :func:`synth.design.tables.study_tables`).
    """

    mode: str
    sqp_random_starts: int
    sqp_max_iter: int
    convex_restarts: int
    orders: tuple[int, ...]
    search_max_elements: int
    search_starts: int
    range_rtol: float
    search_jobs: int = 2
    dpi: int = 90
    seed: int = 0
    sqp_rescue_starts: int = 0

    def to_dict(self) -> dict:
        d = asdict(self)
        d["orders"] = list(self.orders)
        return d


def settings_for(mode: str, jobs: int = 2) -> PaperSettings:
    """The settings of a mode.

    Parameters
    ----------
    mode : str
        ``"full"``, ``"quick"`` or ``"tiny"``.
    jobs : int, optional
        Worker processes of the search (``"tiny"`` always uses 1).

    Returns
    -------
    PaperSettings
        The mode's settings.

    Raises
    ------
    ParameterError
        An unknown mode (a ValueError too).
    """
    if mode == "full":
        return PaperSettings("full", sqp_random_starts=4, sqp_max_iter=100, convex_restarts=5,
                             orders=(1, 2, 3, 4, 5, 6), search_max_elements=5, search_starts=4,
                             range_rtol=1e-5, search_jobs=jobs)
    if mode == "quick":
        return PaperSettings("quick", sqp_random_starts=0, sqp_max_iter=50, convex_restarts=1,
                             orders=(1, 2, 3), search_max_elements=3, search_starts=1,
                             range_rtol=1e-3, search_jobs=jobs, sqp_rescue_starts=4)
    if mode == "tiny":
        return PaperSettings("tiny", sqp_random_starts=0, sqp_max_iter=25, convex_restarts=0,
                             orders=(1, 2), search_max_elements=2, search_starts=0,
                             range_rtol=1e-2, search_jobs=1, dpi=60)
    raise ParameterError(f"paper mode must be one of {MODES}, got {mode!r}")
