"""The study's SQP optimisations: minimise J_t or J_f over a network's parameters.

:func:`optimize_network` runs the study's multi-start (the hand start, then ``n_random``
screened random starts from ``numpy.random.default_rng(seed)``, and for SC-5 the
boundary networks :data:`SC5_BOUNDARY_NETWORKS`) on the optimisation core shared with
the search (:mod:`synth.design.epigraph`, :mod:`synth.design.active_trims`,
:mod:`synth.design.multistart`).  The formulation (epigraph form, log parameters, SC-5 on
the PR test of ``docs/problem.md``) is in ``docs/design_notes.md``, "SQP's formulation".

Example::

    res = optimize_network("SC-2", grid, fr, criterion="Jf", n_random=2, seed=0)
    res.to_dict()   # {"network": "SC-2", "params": {...}, "J": .., "worst": {..}, "starts": [..]}
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from synth.design.closed_loop import closed_loop_hessenberg, hessenberg_eigenvalues
from synth.design.criteria import (
    CriterionResult, jf_from_response, normalize_criterion, stability,
)
from synth.design.epigraph import EpigraphProblem, evaluate_point
from synth.design.multistart import StartOutcome, run_start, screen_starts
from synth.design.problem import DesignProblem, as_problem
from synth.design.stability_rule import StabilityRule, model_margins
from synth.design.parameterization import (
    BiquadraticParameterization, design_target, hand_start,
)
from synth.errors import InfeasibleError, ParameterError
from synth.lti import FrequencyResponseSet, ModelGrid

#: Networks whose admittances lie in SC-5's set, most on its boundary (d0 = 0, a2 = 0,
#: a0 = 0 or d2 = 0): SC-2 … SC-4 and every other series-parallel arrangement of one
#: spring, one damper and one inerter.  SC-5's default J_t starts include each one's SQP
#: optimum (from its hand start), so SC-5's J_t ≤ the best of them by construction; on
#: J_f only the best screened ones are optimised (see :func:`_boundary_starts`).
SC5_BOUNDARY_NETWORKS = ("SC-2", "SC-3", "SC-4", "s(c,p(k,b))", "s(k,p(c,b))", "p(k,s(c,b))",
                         "p(c,s(k,b))", "p(b,s(k,c))", "p(k,c,b)")


@dataclass
class OptimizationResult:
    """The best stable outcome over all starts (``stable`` False if none stabilised).

    Attributes
    ----------
    network : str
        The network optimised (its name or its grammar text).
    criterion : str
        ``"Jt"`` or ``"Jf"``.
    params : dict[str, float]
        The best parameter values (k N·m/rad, c N·m·s/rad, b kg·m²; SC-5: the
        biquadratic's coefficients).
    J : float or None
        The criterion there (dimensionless; None when no start gave a defined value).
    worst : dict
        Where J is attained: ``{"roll_deg", "speed", "omega"}`` (deg, m/s, rad/s).
    stable : bool
        The stability rule's verdict on every model.
    starts : list[StartOutcome]
        Every start, in the order run.
    elapsed_s : float
        Wall time of the whole optimisation (s).
    evaluation : CriterionResult, optional
        The independent evaluation of the best point.
    coefficients : dict, optional
        The admittance's coefficients ``{"num", "den"}``, highest power first (SC-5).
    unstable_mode : dict, optional
        The stability rule's binding mode when no start satisfies the rule.
    screening : list, optional
        SC-5 on J_f: each boundary network's screening (see :func:`_screen_network`).
    """

    network: str
    criterion: str
    params: dict[str, float]
    J: float | None
    worst: dict
    stable: bool
    starts: list[StartOutcome]
    elapsed_s: float
    evaluation: CriterionResult | None = None
    coefficients: dict | None = None
    unstable_mode: dict | None = None
    #: SC-5 on J_f: each boundary network's screening (see :func:`_screen_network`)
    screening: list | None = None

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"network": self.network, "criterion": self.criterion,
                               "params": dict(self.params), "J": self.J, "worst": dict(self.worst),
                               "stable": self.stable,
                               "starts": [s.to_dict() for s in self.starts],
                               "elapsed_s": self.elapsed_s}
        if self.coefficients is not None:
            out["admittance"] = self.coefficients
        if self.unstable_mode is not None:
            out["unstable_mode"] = self.unstable_mode
        if self.screening is not None:
            out["screening"] = [dict(s) for s in self.screening]
        if self.evaluation is not None and self.evaluation.detail.get("ties"):
            out["worst_ties"] = list(self.evaluation.detail["ties"])
        return out


#: SC-5 on J_f: the boundary networks are only *starts*, so instead of optimising all
#: nine, each is screened: its elements on a log grid (SCREEN_POINTS_3 values per element
#: for three elements, SCREEN_POINTS_4 for four) within a factor SCREEN_SPAN either side of
#: its hand/generic start, ranked by the batched J_f, the best SCREEN_STABLE_CHECKS checked
#: for stability on every model.  The SCREEN_NETWORKS networks with the best stable screened
#: points are then optimised by SQP from there, and their optima are SC-5's starts.
SCREEN_SPAN = 30.0
SCREEN_POINTS_3 = 10
SCREEN_POINTS_4 = 6
SCREEN_STABLE_CHECKS = 6
SCREEN_SENTINEL_CHECKS = 200
SCREEN_NETWORKS = 3


def _screen_network(name: str, design: DesignProblem, sentinels: list[int] | None = None
                    ) -> dict:
    """Best stable point of network ``name`` on its screening grid (see :data:`SCREEN_SPAN`):
    {"network", "J", "params", "vectors", "checked"}; "J" None if no checked point is stable.

    Candidates are taken in J_f order; each is first checked on the ``sentinels`` trims
    only (cheap), and the first to pass is checked on every model; a trim that fails that
    full check joins ``sentinels`` (shared across networks, so the grid's least stable trims
    are soon all sentinels).  At most SCREEN_STABLE_CHECKS full checks per network."""
    sentinels = [] if sentinels is None else sentinels
    fr, rule, bounds = design.fr, design.rule, design.slow_bound
    net = design_target(name)
    n = net.size
    points = SCREEN_POINTS_3 if n <= 3 else SCREEN_POINTS_4
    axis = np.linspace(-math.log(SCREEN_SPAN), math.log(SCREEN_SPAN), points)
    centre = net.z_from(hand_start(net)[1])
    Z = centre + np.stack(np.meshgrid(*[axis] * n, indexing="ij"), -1).reshape(-1, n)
    Z = np.clip(Z, *net.bounds)
    with np.errstate(divide="ignore", invalid="ignore"):
        Y = net.response(Z, fr.omega)
    ok = np.all(np.isfinite(Y), axis=1)          # a pole exactly on a design frequency
    J = np.full(len(Z), np.inf)
    J[ok] = jf_from_response(Y[ok], design).J
    out = {"network": name, "J": None, "params": None, "vectors": int(len(Z)), "checked": 0}
    for i in np.argsort(J, kind="stable")[:SCREEN_SENTINEL_CHECKS]:
        if not np.isfinite(J[i]) or out["checked"] >= SCREEN_STABLE_CHECKS:
            break
        num, den = net.admittance(Z[i])
        if sentinels:
            ev = hessenberg_eigenvalues(closed_loop_hessenberg(design, num, den, sentinels), 1)
            if np.any(model_margins(ev, bounds[sentinels], rule)[0] < 0):
                continue
        out["checked"] += 1
        verdict = stability(design, num, den)
        if verdict.stable:
            out.update(J=float(J[i]), params=net.params(Z[i]))
            break
        sentinels.append(verdict.model_index)
    return out


def _boundary_starts(target: BiquadraticParameterization, design: DesignProblem,
                     criterion: str, max_iter: int,
                     known: Mapping[str, "OptimizationResult"] | None = None,
                     screening: list | None = None) -> list[tuple[str, np.ndarray]]:
    """SC-5 starts at the SQP optima of boundary networks, each written as a biquadratic
    (exactly: zero coefficients stay zero); networks that no start stabilises are skipped.

    J_t: every one of :data:`SC5_BOUNDARY_NETWORKS`, from its hand start.  J_f: the
    :data:`SCREEN_NETWORKS` best screened ones (:func:`_screen_network`), from their
    screened points; each network's screening is appended to ``screening``.  Either way a
    network in ``known`` (already optimised on this criterion) is used as given."""
    known = known or {}
    names = list(SC5_BOUNDARY_NETWORKS)
    run_from: dict[str, list | None] = {n: None for n in names}
    if criterion == "Jf":
        sentinels: list[int] = []
        screened = [_screen_network(n, design, sentinels) for n in names
                    if not (n in known and known[n].criterion == criterion)]
        ranked = sorted((s for s in screened if s["J"] is not None), key=lambda s: s["J"])
        chosen = {s["network"] for s in ranked[:SCREEN_NETWORKS]}
        for s in screened:
            s["optimised"] = s["network"] in chosen
            if screening is not None:
                screening.append(s)
        names = [n for n in names if n in chosen or (n in known and known[n].criterion == criterion)]
        run_from = {s["network"]: [s["params"]] for s in ranked[:SCREEN_NETWORKS]}
    out = []
    for name in names:
        res = known.get(name)
        if res is None or res.criterion != criterion:
            res = optimize_network(name, design, criterion=criterion,
                                   starts=run_from.get(name), n_random=0, max_iter=max_iter,
                                   raise_if_infeasible=False)
        if not res.stable:
            continue
        num, den = design_target(name).admittance(design_target(name).z_from(res.params))
        # no timing in the label: labels are stored with results that must repeat bit for bit
        out.append((res.J, f"{name} optimum as SC-5 ({criterion} = {res.J:.6g})",
                    target.z_from_coefficients(num, den)))
    if criterion == "Jf":
        out.sort(key=lambda o: o[0])
    return [(label, z) for _, label, z in out]


def _rule_margin(outcome: StartOutcome) -> float:
    """The stability rule's margin of an outcome (1/s; −inf when unknown): larger is better."""
    margin = (outcome.unstable_mode or {}).get("margin")
    return -math.inf if margin is None else float(margin)


def optimize_network(network: Any, grid: "ModelGrid | DesignProblem",
                     fr: FrequencyResponseSet | None = None,
                     criterion: str = "Jf", starts: Sequence[Mapping[str, float]] | None = None,
                     n_random: int = 4, seed: int = 0, max_iter: int = 100,
                     gamma: float | None = None, road: str | None = None, spread: float = 10.0,
                     rule: StabilityRule | None = None,
                     raise_if_infeasible: bool = True, screen: int | None = None,
                     boundary_results: Mapping[str, OptimizationResult] | None = None
                     ) -> OptimizationResult:
    """SQP (SLSQP) minimisation of ``criterion`` over a network's parameters.

    The hand start (for SC-5 also the optima of boundary networks, so SC-5 is never worse
    than those: a start's outcome is never worse than its feasible start point) and
    ``n_random`` screened random starts are run; the result is the best start whose
    independently re-evaluated final point satisfies the stability rule (and is PR for SC-5).

    Parameters
    ----------
    network : str or Network or Parameterization
        ``"SC-1"`` … ``"SC-5"``, a network string such as ``"s(k,c,b)"``, a Network or a
        Parameterization.
    grid : ModelGrid or DesignProblem
        The plant: a :class:`~synth.design.problem.DesignProblem` (``fr``, ``gamma``,
        ``road`` and ``rule`` default to its own), or a ModelGrid with its ``fr``.
    fr : FrequencyResponseSet, optional
        The plant's responses on the design frequencies (rad/s); needed for J_f with a bare
        ModelGrid.
    criterion : str, optional
        ``"Jt"`` or ``"Jf"`` (default).
    starts : sequence of dict, optional
        Explicit start parameter values (k N·m/rad, c N·m·s/rad, b kg·m²), instead of the
        hand start and SC-5's boundary starts.
    n_random : int, optional
        Random starts added (≥ 0), each the best of a screened pool: stable candidates
        first, then by value.
    seed : int, optional
        Seed of ``numpy.random.default_rng`` for the random starts.
    max_iter : int, optional
        SLSQP iterations per solve (≥ 1).
    gamma : float, optional
        J_f's Nyquist weight γ (default 16, or the DesignProblem's).
    road : str, optional
        ``"both"`` (the wheelbase-delayed road, default) or ``"front"``.
    spread : float, optional
        Random candidates lie within this factor of the generic start.
    rule : StabilityRule, optional
        The stability rule (default :data:`~synth.design.stability_rule.DEFAULT_RULE`).
    raise_if_infeasible : bool, optional
        If no start satisfies the rule: raise :class:`InfeasibleError` (default), or
        return the least bad outcome with ``stable=False``.
    screen : int, optional
        Candidates screened for the random starts (default 16·n_random for J_f, screened by
        the batched J_f, and 3·n_random for J_t, screened by J_t).
    boundary_results : mapping of str to OptimizationResult, optional
        SC-5 only: already computed optima of some of :data:`SC5_BOUNDARY_NETWORKS` (by
        name) to start from instead of re-optimising them (e.g. the SC-2 … SC-4 rows of the
        study's tables).  On J_t all boundary networks are started from, on J_f the
        :data:`SCREEN_NETWORKS` best screened (listed in the result's ``screening``).

    Returns
    -------
    OptimizationResult
        The best stable outcome, with every start's.

    Raises
    ------
    InfeasibleError
        No start satisfies the stability rule (with ``raise_if_infeasible``).
    ParameterError
        An unknown criterion, ``n_random < 0``, ``max_iter < 1``, or J_f without responses.
    """
    t_begin = time.perf_counter()
    criterion = normalize_criterion(criterion)
    if criterion == "stability":
        raise ParameterError("optimise 'Jt' or 'Jf'; 'stability' is a constraint, not a criterion")
    design = as_problem(grid, fr, gamma, road, rule)
    if criterion == "Jf" and design.fr is None:
        raise ParameterError("J_f needs the plant's frequency-response cache")
    if n_random < 0 or max_iter < 1:
        raise ParameterError("n_random must be ≥ 0 and max_iter ≥ 1")
    target = design_target(network)
    rule = design.rule
    problem = EpigraphProblem(target, design, criterion)

    start_list: list[tuple[str, np.ndarray]] = []
    if starts is None:
        label, params = hand_start(target)
        start_list.append((label, target.z_from(params)))
    else:
        for i, params in enumerate(starts):
            start_list.append((f"given {i}", target.z_from(params)))
    screening: list | None = None
    if starts is None and isinstance(target, BiquadraticParameterization):
        screening = [] if criterion == "Jf" else None
        boundary = _boundary_starts(target, design, criterion, max_iter, boundary_results,
                                    screening)
        # J_f: the boundary optima first, best first, so early stopping has an incumbent
        start_list = boundary + start_list if criterion == "Jf" else start_list + boundary
    rng = np.random.default_rng(seed)
    start_list += [(label, z) for label, z, _ in
                   screen_starts(target, design, criterion, rng, n_random, spread=spread,
                                 pool_size=screen)]

    outcomes = []
    problem.incumbent = None
    for label, z0 in start_list:
        outcomes.append(run_start(problem, label, z0, max_iter))
        if outcomes[-1].stable and outcomes[-1].J is not None:
            problem.incumbent = min(outcomes[-1].J, problem.incumbent or math.inf)
    good = [o for o in outcomes if o.stable]
    elapsed = time.perf_counter() - t_begin
    if not good:
        msg = (f"no start found parameters of {target.label} that satisfy the stability rule "
               f"at every model ({rule.describe()}); tried {len(outcomes)} start(s)")
        modes = [o for o in outcomes if o.unstable_mode is not None]
        if modes:
            least = max(modes, key=_rule_margin)
            u = least.unstable_mode
            msg += (f"; closest ({least.label}, {least.params}): clause ({u['clause']}) fails "
                    f"for the mode {u['eigenvalue'][0]:.3g}{u['eigenvalue'][1]:+.3g}j 1/s at "
                    f"roll {u['trim']['roll_deg']:g} deg, {u['trim']['speed']:g} m/s "
                    f"(bound Re λ ≤ {u['bound']:.3g})")
        kinds = getattr(getattr(target, "network", None), "counts", lambda: {})()
        if kinds and kinds.get("c", 0) == 0:
            msg += "; the network has no damper (it is lossless and cannot dissipate energy)"
        if raise_if_infeasible:
            raise InfeasibleError(msg)
        best = max(outcomes, key=_rule_margin)
        return OptimizationResult(target.label, criterion, best.params, best.J, best.worst,
                                  False, outcomes, elapsed, unstable_mode=best.unstable_mode,
                                  screening=screening)
    best = min(good, key=lambda o: o.J)
    z = target.z_from(best.params)
    evaluation = evaluate_point(target, z, design, criterion)
    num, den = target.admittance(z)
    lead = den[np.flatnonzero(den)[0]]                 # report a monic denominator
    num, den = num / lead, den / lead
    return OptimizationResult(
        network=target.label, criterion=criterion, params=best.params, J=best.J,
        worst=dict(evaluation.worst), stable=True, starts=outcomes,
        elapsed_s=time.perf_counter() - t_begin, evaluation=evaluation,
        coefficients={"num": num.tolist(), "den": den.tolist()}, screening=screening)
