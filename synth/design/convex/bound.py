"""The order-n curve: the best J_f found over PR admittances of McMillan degree ≤ n.

Public: :func:`order_best` (the project's one answer per degree: the better of two
chains, what ``synth bound``, the search's order references and paper/ print),
:func:`order_chain` (one chain of degrees 1 … N; ``full=True`` for the curve's settings
with SQP and network starts) and :func:`order_bound` (the general form).  Every point is
a verified feasible design, so the curve is a sequence of upper bounds; no lower bound
is claimed.

How it works: ``docs/design_notes.md``, "The order-n curve, and why SQP stays the method for J_t".
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Iterable, Sequence

import numpy as np

from synth.design.convex.families import DesignFamily, pr_family
from synth.design.convex.iterative import ConvexSettings, problem_for
from synth.design.convex.optimize import (
    best_of_runs, damper_scan, generated_starts, optimize_convex, sqp_warm_start,
)
from synth.design.convex.starts import as_admittance, embed, mcmillan_degree
from synth.design.problem import DesignProblem, as_problem
from synth.errors import InfeasibleError, ParameterError
from synth.lti import FrequencyResponseSet, ModelGrid

__all__ = ["OrderCurve", "order_best", "order_bound", "order_chain", "pad_with_factor", "DIRECT",
           "BALANCED_CHAIN", "best_of_chains"]

#: Settings of the direct degree-n run (``synth bound --order N`` without ``--curve``): the
#: same chain of degrees 1 … N, without the SQP SC-5 and SC-2 … SC-4 starts (minutes of
#: SQP on the shipped plant), with 2 generated starts per degree and only the best of them
#: after screening run on (the continuation starts always run to convergence).
#: It also uses the simpler start selection and PR approximation (no extra notch/random
#: slots, λ = 1: see :func:`synth.design.convex.optimize.generated_starts` and
#: :class:`~synth.design.convex.ConvexSettings` ``pr_balance``): with both, the chain on
#: the shipped plant ends lower at degrees 3 … 6 but costs about twice the time, beyond
#: the 60 s target of degree 6 (benchmarks/bench_convex.py); the curve (``--curve``) uses
#: both.  At most 30 steps per run: since the convex steps hold the modes next to clause
#: (a)'s line (``iterative.mode_rows``) the runs no longer stall early, and the degree-6
#: chain on the shipped plant went from J_f 34.18 in 26 s to 28.97 in 66 s with 80 steps;
#: 30 steps give 30.04 in 47 s (40: 29.97 in 58 s).
DIRECT = {"sqp": None, "network_optima": (), "restarts": 1, "keep": 1,
          "pr_balance": "unit", "extra_classes": False, "max_steps": 30}


@dataclass(frozen=True)
class OrderCurve:
    """The order-n curve: the convex method's best J_f per order.

    Attributes
    ----------
    points : list[dict]
        Per order, a :meth:`ConvexResult.to_dict` with ``"order"`` (upper bounds of the
        order's best J_f, dimensionless).
    saturates_at : int or None
        The first order whose successor improves J_f by less than the saturation tolerance
        (None if the curve does not saturate over the orders run).
    time_s : float
        Wall time of the whole curve (s).
    notes : list[str], optional
        Notes on the run (the best pure damper at degree 0, the chain designs).
    """

    points: list[dict]
    saturates_at: int | None
    time_s: float
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"points": self.points, "saturates_at": self.saturates_at,
                "time_s": self.time_s, "upper_bounds_only": True, "notes": self.notes}


def pad_with_factor(num: np.ndarray, den: np.ndarray, root: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(num·(s + root), den·(s + root)): the same admittance with one more degree."""
    factor = np.array([1.0, root])
    return np.polymul(num, factor), np.polymul(den, factor)


def order_bound(grid: ModelGrid, fr: FrequencyResponseSet, orders: Iterable[int] = range(1, 7),
                gamma: float | None = None, road: str | None = None,
                settings: ConvexSettings | None = None, restarts: int = 3,
                starts: Sequence[Any] = (), saturation_tol: float = 1e-3,
                sqp: Any = "auto", network_optima: Sequence[str] = ("SC-2", "SC-3", "SC-4"),
                seed: int = 0, keep: int = 4, pr_balance: str | None = None,
                extra_classes: bool = True, max_steps: int | None = None) -> OrderCurve:
    """Best J_f over PR admittances of degree ≤ n for every n in ``orders`` (ascending).

    Lower orders needed for the continuation are computed too (from degree 0, the best
    damper if one stabilises), but only ``orders`` are reported.  At every degree n the
    runs start from (always run to convergence): the best design of degree n − 1 embedded
    in degree n by a cancelling factor (s + a ω_s), a ∈ {½, 2} — so the curve is
    non-increasing by construction (checked) —, the caller's ``starts`` (any degree ≤ n;
    (num, den) or (network, values)), and for n ≥ 2 the optimised admittances of
    ``network_optima`` (SC-2 … SC-4 by the convex fixed-structure method, itself
    warm-started from SQP unless ``sqp`` is None) and an SQP SC-5 result (``sqp``: a
    given result; "auto" or "run" computes it with :mod:`synth.design.sqp`'s default
    starts, which include the SQP optima of the nine 3-element networks (minutes on the
    shipped plant); "hand" from SC-5's hand start alone; None skips it); plus
    ``restarts`` + 1
    screened generated starts (:func:`synth.design.convex.optimize.generated_starts`: damper,
    small networks with their boundary structures, random PR starts), of which the
    ``keep`` best after screening run to convergence besides the forced ones.
    ``pr_balance``: if given, replaces ``settings.pr_balance`` (:data:`DIRECT`: "unit").
    ``max_steps``: if given, replaces ``settings.max_steps`` (:data:`DIRECT`: 30).
    ``extra_classes``: the extra notch/random start slots of
    :func:`~synth.design.convex.optimize.generated_starts` at degrees 1 and 2 (above, degree
    n − 1's optimum carries its basin).

    Parameters
    ----------
    grid : ModelGrid or DesignProblem
        The plant's linear models, one per trim; a DesignProblem brings its own
        responses, γ, road and rule.
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` on the design frequencies (not needed with a
        DesignProblem).
    orders : iterable of int, optional
        The McMillan degrees of the curve.
    gamma : float, optional
        J_f's Nyquist weight γ (default 16).
    road : str, optional
        ``"wheelbase"`` (both wheels, the rear delayed by wheelbase/speed; the
        default) or ``"front"``.
    settings : ConvexSettings, optional
        Step and stopping settings of the convex method.
    restarts : int, optional
        Generated starts per degree kept after screening, minus one.
    starts : sequence, optional
        Extra starts of any degree ≤ n.
    saturation_tol : float, optional
        Relative improvement below which the curve saturates.
    sqp : str, result or None, optional
        The SQP SC-5 start: "auto", "run", "hand", a result or None.
    network_optima : sequence of str, optional
        Fixed-structure networks whose optima start degree ≥ 2.
    seed : int, optional
        Seed of the random starts.
    keep : int, optional
        Starts continued after screening besides the forced ones.
    pr_balance : str, optional
        Overrides ``settings.pr_balance``.
    extra_classes : bool, optional
        The extra notch/random start slots at degrees 1 and 2.
    max_steps : int, optional
        Most steps of one run (replaces ``settings.max_steps``).

    Returns
    -------
    OrderCurve
        Verified designs per degree: upper bounds on the best achievable J_f.
    """
    settings = settings or ConvexSettings()
    # keep 4 after screening besides the forced starts: a continuation start screens best
    # but can be stuck at the previous order's optimum, while another reaches a better basin
    settings = replace(settings, keep=max(settings.keep, keep))
    if pr_balance is not None:
        settings = replace(settings, pr_balance=pr_balance)
    if max_steps is not None:
        settings = replace(settings, max_steps=int(max_steps))
    wanted = sorted(set(int(n) for n in orders))
    if not wanted or wanted[0] < 1:
        raise InfeasibleError("orders must be positive integers")
    design = as_problem(grid, fr, gamma, road)  # the loop and bounds built once for all orders
    fr = design.fr
    t0 = time.perf_counter()
    scan = damper_scan(design)
    omega_s = float(np.sqrt(fr.omega.min() * fr.omega.max()))
    prev = (np.array([scan.c]), np.array([1.0])) if scan.stable else None
    extra = [as_admittance(s) for s in starts]
    points, notes = [], []
    best_J = scan.J
    cache: dict = {"scan": scan}       # damper scan and polished networks, computed once
    for n in range(1, wanted[-1] + 1):
        family = pr_family(n)
        prob = problem_for(design, family, settings)
        if n == 2:
            extra += _network_optima(design, network_optima, sqp, notes, family)
        forced = [] if prev is None else [pad_with_factor(*prev, a * omega_s)
                                          for a in (0.5, 2.0)]
        forced = [embed(a, b, n, omega_s, True) for a, b in forced]
        forced += [embed(a, b, n, omega_s, True) for a, b in extra
                   if mcmillan_degree(a, b) <= n]
        # the extra notch/random slots (see generated_starts) where the chain has no
        # better start: degrees 1 and 2; above, degree n − 1's optimum carries its basin
        generated, tried, classes = generated_starts(family, design, prob, restarts,
                                                     seed + n, cache,
                                                     extra_classes=extra_classes and n <= 2)
        try:
            res = best_of_runs(family, design, forced + generated, settings, prob,
                               time.perf_counter(), always=len(forced),
                               classes=[""] * len(forced) + classes)
        except InfeasibleError as exc:
            raise InfeasibleError(f"order {n}: no stabilising start ({exc}); tried "
                                  f"{len(forced)} continuation/given start(s) and {tried}"
                                  ) from None
        if res.J > best_J * (1 + 1e-9):
            raise InfeasibleError(f"internal error: order {n} result {res.J} is worse than "
                                  f"order {n - 1} ({best_J}) although started from it")
        best_J = res.J
        prev = (res.numerator, res.denominator)
        if n in wanted:
            points.append({"order": n, **res.to_dict()})
    saturates = None
    for a, b in zip(points, points[1:]):
        if a["J"] - b["J"] <= saturation_tol * a["J"]:
            saturates = a["order"]
            break
    notes.append(f"degree 0 (best pure damper c = {scan.c:.6g} N·m·s/rad): J_f = {scan.J:.6g}"
                 if scan.stable else "degree 0: no pure damper stabilises the grid")
    return OrderCurve(points, saturates, time.perf_counter() - t0, notes)


def order_chain(grid: ModelGrid, fr: FrequencyResponseSet, order: int, *,
                full: bool = False, settings: ConvexSettings | None = None, seed: int = 0,
                gamma: float | None = None, road: str | None = None) -> OrderCurve:
    """The order-n chain: the best J_f found for every degree n = 1 … ``order``.

    ``full`` False (default): the settings of ``synth bound --order N`` without
    ``--curve`` (:data:`DIRECT`: no SQP SC-5 / SC-2 … SC-4 starts, 2 generated starts per
    degree, the best of them after screening continued, the λ = 1 PR approximation);
    True: the curve's settings (``synth bound --curve``: those network and SQP starts
    too, 4 generated starts plus one notch-like and one random PR start at degrees 1
    and 2, 4 continued, the balanced PR approximation).  Degree n
    always starts from degree n − 1's result embedded by cancelling factors, so the
    chain never rises.  ``settings``: the iteration's (e.g.
    ``ConvexSettings(time_limit=math.inf)`` for results that do not depend on the load).

    Returns an :class:`OrderCurve` whose ``points[n − 1]`` is degree n's result (a
    :meth:`~synth.design.convex.ConvexResult.to_dict` with "order": ``J``, ``worst``,
    ``numerator``, ``denominator`` (physical, highest power first), ``stable``,
    ``steps``, ``time_s``); every point is a verified design (PR by the exact test,
    stable by eigenvalues on every model), hence an upper bound on the best J_f of its
    degree.  Raises :class:`~synth.errors.InfeasibleError` if some degree has no
    stabilising start, :class:`~synth.errors.ParameterError` for an ``order`` that is not
    an integer in 1 … 12.

    Parameters
    ----------
    grid : ModelGrid or DesignProblem
        The plant's linear models, one per trim; a DesignProblem brings its own
        responses, γ, road and rule.
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` on the design frequencies (not needed with a
        DesignProblem).
    order : int
        Highest McMillan degree N.
    full : bool, optional
        The curve's settings, with the SQP and network starts.
    settings : ConvexSettings, optional
        Step and stopping settings of the convex method.
    seed : int, optional
        Seed of the random starts.
    gamma : float, optional
        J_f's Nyquist weight γ (default 16).
    road : str, optional
        ``"wheelbase"`` (both wheels, the rear delayed by wheelbase/speed; the
        default) or ``"front"``.

    Returns
    -------
    OrderCurve
        One chain of degrees 1 … N (each degree starts from the previous optimum).
    """
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) \
            or not 1 <= order <= 12:
        raise ParameterError(f"order must be an integer in 1 … 12, got {order!r}")
    chain = {} if full else dict(DIRECT)
    return order_bound(grid, fr, range(1, int(order) + 1), gamma=gamma, road=road,
                       settings=settings, seed=seed, **chain)


#: The second chain of :func:`order_best`: the direct chain's degrees and seed with the
#: curve's PR approximation (λ = |Y_k|) and its extra notch/random start classes.  Neither
#: chain dominates the other on the shipped plant, so each degree takes the better.
BALANCED_CHAIN = {"pr_balance": "admittance", "extra_classes": True}
#: Seed of the chains of :func:`order_best` (the answer must not depend on a caller's seed).
BEST_SEED = 0


def order_best(grid: ModelGrid, fr: FrequencyResponseSet, order: int, *,
               settings: ConvexSettings | None = None, gamma: float | None = None,
               road: str | None = None) -> OrderCurve:
    """The project's one answer for "the best J_f of a PR admittance of degree ≤ n",
    n = 1 … ``order``: the better verified design of two chains of degrees per degree.

    The chains are :func:`order_chain`'s direct one (:data:`DIRECT`) and the same with
    :data:`BALANCED_CHAIN`; each degree keeps the lower J_f (the direct chain's on a tie),
    and its point says which (``chain_variant``) — a sequence that never increases, since
    both chains never do.  ``synth bound``, the search's order references and paper/ all
    print these points.  Every point is a verified design (PR, the stability rule on
    every model, J_f by the criteria module): an upper bound on the optimum.  ``settings``
    default: :class:`ConvexSettings` without its wall-clock limit (runs stop on their step
    count and tolerance only, so the answer does not depend on the load).

    Parameters
    ----------
    grid : ModelGrid or DesignProblem
        The plant's linear models, one per trim; a DesignProblem brings its own
        responses, γ, road and rule.
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` on the design frequencies (not needed with a
        DesignProblem).
    order : int
        Highest McMillan degree N.
    settings : ConvexSettings, optional
        Step and stopping settings of the convex method.
    gamma : float, optional
        J_f's Nyquist weight γ (default 16).
    road : str, optional
        ``"wheelbase"`` (both wheels, the rear delayed by wheelbase/speed; the
        default) or ``"front"``.

    Returns
    -------
    OrderCurve
        For each degree 1 … N the better of the direct and balanced chains' designs.
    """
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) \
            or not 1 <= order <= 12:
        raise ParameterError(f"order must be an integer in 1 … 12, got {order!r}")
    # no wall-clock limit by default: the answer must not depend on the machine's load
    settings = settings or ConvexSettings(time_limit=math.inf)
    grid = as_problem(grid, fr, gamma, road)      # one design problem for both chains
    fr, gamma, road = grid.fr, grid.gamma, grid.road
    direct = order_chain(grid, fr, int(order), settings=settings, seed=BEST_SEED,
                         gamma=gamma, road=road)
    balanced = order_bound(grid, fr, range(1, int(order) + 1), gamma=gamma, road=road,
                           settings=settings, seed=BEST_SEED, **{**DIRECT, **BALANCED_CHAIN})
    direct = replace(direct, points=[{**p, "chain_variant": "direct"} for p in direct.points])
    return best_of_chains(direct, balanced, "balanced")


def best_of_chains(first: OrderCurve, second: OrderCurve, name: str) -> OrderCurve:
    """Per degree the better verified point of two chains (``first``'s on a tie); the
    second's points are labelled ``chain_variant`` = ``name``."""
    points = [_better(a, {**b, "chain_variant": name})
              for a, b in zip(first.points, second.points)]
    notes = [f"degree {p['order']}: the {p['chain_variant']} chain's design "
             f"({a.get('chain_variant')} {a['J']:.6g}, {name} {b['J']:.6g})"
             for p, a, b in zip(points, first.points, second.points)]
    saturates = next((a["order"] for a, b in zip(points, points[1:])
                      if a["J"] - b["J"] <= 1e-3 * a["J"]), None)
    return OrderCurve(points, saturates, first.time_s + second.time_s,
                      notes + list(first.notes))


def _better(a: dict, b: dict) -> dict:
    """The admissible point of lower J_f (``a`` on a tie)."""
    def key(p: dict) -> tuple[bool, float]:
        finite = bool(p.get("stable")) and np.isfinite(p["J"])
        return (not finite, p["J"] if finite else np.inf)
    return b if key(b) < key(a) else a


def _network_optima(design: DesignProblem, names: Sequence[str], sqp: Any, notes: list[str],
                    family: DesignFamily) -> list[tuple[np.ndarray, np.ndarray]]:
    """Optimised admittances of fixed networks (convex, SQP-warm-started) and of SQP SC-5,
    as starts for degree ≥ 2; failures are noted, not raised (they are only starts)."""
    out = []
    for name in names:
        try:
            r = optimize_convex(name, design, sqp=None if sqp is None else "auto")
        except InfeasibleError as exc:
            notes.append(f"start {name}: {exc}")
            continue
        out.append((r.numerator, r.denominator))
        notes.append(f"start {name} (convex, fixed structure): J_f = {r.J:.6g}")
    info, sc5 = sqp_warm_start(family, design, "run" if sqp == "auto" else sqp)
    if info is not None:
        notes.append(f"start SC-5 by SQP ({info['source']}): J_f = {info['J']}, "
                     f"{'stable' if info['stable'] else 'not stable: not used'}")
    return out + sc5
