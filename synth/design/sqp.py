"""The study's SQP optimisations: minimise J_t or J_f over a network's parameters.

Formulation (epigraph, so SLSQP sees smooth constraints instead of a max):

    minimise  t/t₀   over  (z, t),  z = log parameters (passivity by construction; SC-5:
              square roots of the biquadratic's scaled coefficients)
    J_f:  t − J_m(z) ≥ 0 for every model m,  J_m = max_ω W/|1 + jωYG|   (analytic gradient)
    J_t:  t·ζ_i − √(1 − ζ_i²) ≥ 0 for every mode with Im λ_i > 4 (⇔ tan φ_i ≤ t, and
          finite even for unstable modes), taken per model as the minimum over its modes
    stability: bound_i − Re λ_i ≥ 0 for every mode, per model the minimum — the rule of
          :mod:`synth.design.stability_rule` (bound −σ for |Im λ| > 1 rad/s, the slow-mode
          bound max(0, ρ_nom) + τ below), less a slack of 1e-5 1/s
    SC-5: the spec's PR theorem a1·d1 ≥ (√(a0 d2) − √(a2 d0))² on square-root coefficient
          variables that may be exactly 0, so the degenerate biquadratics are included
          (see :class:`~synth.design.parameterisation.BiquadraticParameterisation`)

The epigraph problem, one SLSQP run and the independent verification are the
optimisation core of :mod:`synth.design.epigraph`, shared with the search's active-set
optimiser; this module adds the multi-start, the constraint generation over trims, the
polishing restarts and SC-5's boundary starts.

Eigenvalue gradients come from first-order perturbation theory, only for the mode each
constraint picks per model (its right/left eigenvectors by inverse iteration; the matrix
derivative is a forward difference of the cheap Hessenberg assembly, step 1e-6 in the
variables); the closed-loop eigenvalues of each z are computed once and shared
by the J_t and stability constraints.  For J_f the stability constraints are first left
out and only enforced (second SLSQP run) if the unconstrained optimum is unstable.  Every start's final point
is re-evaluated independently with :func:`synth.design.criteria.evaluate_admittance`;
that verdict, not SLSQP's flag, decides feasibility.

J_f runs use constraint generation over trims (:func:`_slsqp_active_trims`): SLSQP sees
the J_f and stability constraints of a few active trims only, every trim is checked after
each run and violators are added; the stored J is still the exact maximum over all
56,000 (model, frequency) pairs and stability is checked on all 560 models.  A feasible
J_f result is restarted from where it ended while that improves it (:func:`_polish`).

SC-5's default starts on J_f: the boundary networks (:data:`SC5_BOUNDARY_NETWORKS`) are
screened on value grids by the batched J_f and stability (:func:`_screen_network`); only
the best :data:`SCREEN_NETWORKS` are optimised, and their optima start SC-5 (first, best
first).  A later start whose relaxed optimum is unstable and no better than an earlier
verified result skips its stability phase (early stop, reported in its message).
Measured on the shipped plant (``synth optimize SC-5 --criterion Jf --method sqp``,
2 cores, load 8.8): 20.5 s CPU, J_f = 24.8920365 (before: 174 s CPU, J_f = 24.8920403).

Multi-start: the hand start (see :func:`synth.design.parameterisation.hand_start`), then
``n_random`` spread random starts (log-uniform within a factor ``spread`` of the generic
start, rescaled to |Y(j·33.8)| = 6.944), drawn from ``numpy.random.default_rng(seed)``,
so results are deterministic for a fixed seed.

Example::

    res = optimize_network("SC-2", grid, fr, criterion="Jf", n_random=2, seed=0)
    res.to_dict()   # {"network": "SC-2", "params": {...}, "J": .., "worst": {..}, "starts": [..]}
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from synth.design.closed_loop import closed_loop_hessenberg, hessenberg_eigenvalues
from synth.design.criteria import (
    CriterionResult, jf_from_response, normalise_criterion, stability,
)
from synth.design.epigraph import (
    OPTIMISER_SLACK, EpigraphProblem, evaluate_point, solve_slsqp, verify,
)
from synth.design.problem import DesignProblem, as_problem
from synth.design.stability_rule import StabilityRule, model_margins
from synth.design.parameterisation import (
    BiquadraticParameterisation, Parameterisation, design_target, hand_start,
)
from synth.errors import InfeasibleError, ParameterError, SynthError
from synth.lti import FrequencyResponseSet, ModelGrid

#: Networks whose admittances lie in SC-5's set, most on its boundary (d0 = 0, a2 = 0,
#: a0 = 0 or d2 = 0): SC-2 … SC-4 and every other series-parallel arrangement of one
#: spring, one damper and one inerter.  SC-5's default J_t starts include each one's SQP
#: optimum (from its hand start), so SC-5's J_t ≤ the best of them by construction; on
#: J_f only the best screened ones are optimised (see :func:`_boundary_starts`).
SC5_BOUNDARY_NETWORKS = ("SC-2", "SC-3", "SC-4", "s(c,p(k,b))", "s(k,p(c,b))", "p(k,s(c,b))",
                         "p(c,s(k,b))", "p(b,s(k,c))", "p(k,c,b)")


@dataclass
class StartOutcome:
    """What one start did: where it began and ended, and the independent verdict there."""

    label: str
    start: dict[str, float]
    start_J: float | None
    start_stable: bool
    params: dict[str, float]
    J: float | None
    stable: bool
    success: bool
    message: str
    iterations: int
    evaluations: int
    elapsed_s: float
    worst: dict = field(default_factory=dict)
    unstable_mode: dict | None = None

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class OptimizationResult:
    """The best stable outcome over all starts (``stable`` False if none stabilised)."""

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


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


#: Constraint generation over trims (J_f only; J_t keeps every trim).  The SLSQP sees
#: * the J_f constraints t ≥ J_m of the trims with J_m within JF_BAND of the largest at the
#:   start (at least JF_INITIAL trims, the largest first), and
#: * with stability enforced, the stability constraints of the STAB_INITIAL trims least
#:   stable at the relaxed optimum (plus STAB_INITIAL // 2 least stable at the start);
#: after each run every trim is checked and up to ACTIVE_ADD violators of each kind
#: (J_m > t, or Re λ > −ε) are added, worst first, for at most ACTIVE_ROUNDS runs.  At a
#: minimax optimum only a handful of trims are active (the shipped plant: wobble and weave
#: at the grid's edges), so each iteration's QP and eigenvalues are a few % of the grid's.
JF_BAND = 0.2
JF_INITIAL = 24
STAB_INITIAL = 8
ACTIVE_ADD = 8
ACTIVE_ROUNDS = 10
#: A trim violates the J_f epigraph when J_m > t (1 + this): SLSQP's own feasibility tolerance.
JF_VIOLATION_RTOL = 1e-9


def _least_stable(problem: EpigraphProblem, z: np.ndarray, count: int) -> list[int]:
    """Indices of the ``count`` models with the smallest stability margin at ``z`` (all models)."""
    problem.set_active(None)
    return np.argsort(problem.stability_margins(z), kind="stable")[:count].tolist()


def _initial_jf_trims(problem: EpigraphProblem, z: np.ndarray) -> set[int]:
    Jm = problem.jf_all(z)
    order = np.argsort(-Jm, kind="stable")
    band = int(np.count_nonzero(Jm >= (1.0 - JF_BAND) * Jm.max()))
    return set(order[:max(JF_INITIAL, band)].tolist())


def _slsqp_active_trims(problem: EpigraphProblem, v0: np.ndarray, max_iter: int, relaxed: np.ndarray
                        ) -> tuple[Any, int, str]:
    """SLSQP on growing sets of active trims (see :data:`JF_BAND`); returns (last solution,
    total iterations, a note on the active sets).  The caller verifies the final point on
    the whole grid independently."""
    enforce = problem.enforce_stability
    jf_set = _initial_jf_trims(problem, v0[:-1])
    stab: set[int] = set()
    if enforce:
        stab = set(_least_stable(problem, relaxed, STAB_INITIAL))
        stab |= set(_least_stable(problem, v0[:-1], STAB_INITIAL // 2))
    v, nit, sol, rounds = np.array(v0, float), 0, None, 0
    try:
        for rounds in range(1, ACTIVE_ROUNDS + 1):
            problem.set_jf_active(sorted(jf_set))
            problem.set_active(sorted(stab) if enforce else None)
            # one iteration budget (max_iter) for all rounds together, at least 10 per round
            sol = solve_slsqp(problem, v, max(10, max_iter - nit))
            nit += int(sol.nit)
            z, t = sol.x[:-1], sol.x[-1] * problem.t0
            Jm = problem.jf_all(z)
            new_jf = [int(i) for i in np.argsort(-Jm, kind="stable")
                      if Jm[i] > t * (1 + JF_VIOLATION_RTOL) and int(i) not in jf_set][:ACTIVE_ADD]
            new_stab: list[int] = []
            if enforce:
                problem.set_active(None)
                margins = problem.stability_margins(z)
                new_stab = [int(i) for i in np.argsort(margins, kind="stable")
                            if margins[i] < 0 and int(i) not in stab][:ACTIVE_ADD]
            if not (new_jf or new_stab) or nit >= max_iter:
                break
            jf_set |= set(new_jf)
            stab |= set(new_stab)
            # warm start from the end point if it improved J_f over the whole grid (and, with
            # stability enforced, is stable); else from v0 again: an end point found without
            # some trims can lie far inside their bad region (p(k,s(c,b)) on the shipped
            # plant, always warm: 41.3 instead of 24.9)
            J_start = problem.jf_all(v0[:-1]).max()
            stable_end = not enforce or margins.min() >= -OPTIMISER_SLACK
            v = (np.append(z, Jm.max() / problem.t0) if Jm.max() < J_start and stable_end
                 else np.array(v0, float))
    finally:
        problem.set_jf_active(None)
        problem.set_active(None)
    note = f"{len(jf_set)} J_f trims" + (f", {len(stab)} stability trims" if enforce else "")
    return sol, nit, f"{note}, {rounds} round(s)"


#: After a feasible J_f run, SLSQP is restarted from where it ended (fresh quasi-Newton
#: model) up to POLISH_ROUNDS times while J drops by more than POLISH_RTOL relative: on the
#: epigraph of a max over 560 trims it often stops early (SC-2 on the shipped plant:
#: 28.3575 after the first run, 28.3318 after one restart).
POLISH_ROUNDS = 3
POLISH_RTOL = 1e-7
#: A start whose result is more than this (relative) above an earlier start's verified
#: best is not polished: restarts gain ~0.1–1 % (measured), not enough to matter.
POLISH_WITHIN = 0.02


def _solve(problem: EpigraphProblem, v0: np.ndarray, max_iter: int, enforce: bool,
           relaxed: np.ndarray) -> tuple[np.ndarray, bool, str, int, str]:
    """One SLSQP solve from v0: (z, success, message, iterations, note).  J_f with
    ``enforce``: stability on the active trims, ``relaxed`` seeding them."""
    problem.enforce_stability = enforce
    try:
        if problem.criterion == "Jf":
            sol, nit, active = _slsqp_active_trims(problem, v0, max_iter, relaxed)
            note = f" (active trims: {active})"
        else:
            sol, note = solve_slsqp(problem, v0, max_iter), ""
            nit = int(sol.nit)
        return sol.x[:-1], bool(sol.success), str(sol.message), nit, note
    except (SynthError, np.linalg.LinAlgError, ValueError) as exc:
        return v0[:-1], False, f"optimiser failed: {exc}", 0, ""


def _polish(problem: EpigraphProblem, z: np.ndarray, final: CriterionResult, max_iter: int
            ) -> tuple[np.ndarray, CriterionResult, int, int]:
    """J_f: restart SLSQP from a verified feasible z (see :data:`POLISH_ROUNDS`), relaxed
    first and, if that ends unstable, with the stability constraints on active trims.
    Returns (z, evaluation, iterations, restarts that improved)."""
    nit_total, gained = 0, 0
    for _ in range(POLISH_ROUNDS):
        problem.t0 = final.J                       # τ = 1 at the restart, as for a fresh start
        v = np.append(z, 1.0)
        best = None
        for enforce in (False, True):
            zn, _, _, nit, _ = _solve(problem, v, max_iter, enforce, z)
            nit_total += nit
            cand, ok = verify(problem, zn)
            if ok:
                best = (zn, cand)
                break
        if best is None or not best[1].J < final.J * (1 - POLISH_RTOL):
            break
        z, final = best
        gained += 1
    return z, final, nit_total, gained


#: A start that ends outside the stability rule by less than this margin (1/s) gets one
#: more constrained run from its end point (see :func:`_run_start`).
REPAIR_MARGIN = 0.05


def _repairable(final: CriterionResult) -> bool:
    st = final.stability
    return st is not None and not st.admissible and st.margin > -REPAIR_MARGIN


def _run_start(problem: EpigraphProblem, label: str, z0: np.ndarray, max_iter: int) -> StartOutcome:
    """One SLSQP run.  For J_f the stability constraints are first left out (J_f alone is
    ~100× cheaper than the eigenvalues); if the independent check finds the result stable,
    the constraints were inactive there and it is also a local optimum of the constrained
    problem; otherwise the run is repeated from the same start with them enforced on the
    active trims only (:func:`_slsqp_active_trims`).  A feasible J_f result is then
    polished by restarts (:func:`_polish`)."""
    target = problem.target
    t_start = time.perf_counter()
    ev0 = problem.evaluations
    start_eval, start_ok = verify(problem, z0)
    J0 = start_eval.J if (start_eval.stable and math.isfinite(start_eval.J)) else None
    problem.t0 = J0 if J0 is not None else (
        max(start_eval.J, 1.0) if math.isfinite(start_eval.J) else 1e3)
    v0 = np.append(z0, 1.0 if J0 is not None else 2.0)
    phases = [False, True] if problem.criterion == "Jf" else [True]
    nit_total, note = 0, ""
    z = z0
    early = ""
    for enforce in phases:
        z, success, message, nit, note = _solve(problem, v0, max_iter, enforce, z)
        nit_total += nit
        final, feasible = verify(problem, z)
        if feasible:
            break
        incumbent = problem.incumbent
        if not enforce and incumbent is not None and final.J >= incumbent:
            # early stop: the relaxed optimum is unstable and already no better than a
            # feasible result of an earlier start; adding constraints from the same start
            # is not expected to end lower (a heuristic, reported as such)
            early = (f"; stopped early: relaxed optimum J = {final.J:.6g} (unstable) ≥ best "
                     f"so far {incumbent:.6g}, stability phase skipped")
            break
    repaired = ""
    if not feasible and not early and problem.enforce_stability and _repairable(final):
        # the budget ran out just outside the rule (typically a few 1e-4 1/s on one trim):
        # one more constrained run from the end point, with a fresh budget
        problem.t0 = max(final.J, 1e-9) if math.isfinite(final.J) else problem.t0
        z2, success, message, nit, note = _solve(problem, np.append(z, 1.0), max_iter, True, z)
        nit_total += nit
        cand, ok = verify(problem, z2)
        if ok:
            z, final, feasible = z2, cand, True
            repaired = "; repaired by one more constrained run from its end point"
    mode = ("stability constraints enforced" if problem.enforce_stability
            else "stability constraints not enforced" if early
            else "stability constraints inactive (verified)") + note + early + repaired
    far = problem.incumbent is not None and final.J > problem.incumbent * (1 + POLISH_WITHIN)
    if feasible and problem.criterion == "Jf" and far:
        mode += f"; not polished (more than {POLISH_WITHIN:.0%} above the best so far)"
    elif feasible and problem.criterion == "Jf":
        z, final, nit, gained = _polish(problem, z, final, max_iter)
        nit_total += nit
        if gained:
            mode += f"; improved by {gained} restart(s)"
    if J0 is not None and start_ok and not (feasible and final.J <= J0):
        # never report worse than a feasible start: SLSQP can end worse (or infeasible)
        mode += (f"; kept the start (SLSQP ended at J = {final.J:.6g})" if feasible
                 else "; kept the start (SLSQP ended infeasible)")
        z, final, feasible = z0, start_eval, True
    lo, hi = target.bounds
    at_bounds = [name for name, zi in zip(target.names, z) if zi <= lo + 1e-6 or zi >= hi - 1e-6]
    return StartOutcome(
        label=label, start=target.params(z0), start_J=J0, start_stable=start_eval.stable,
        params=target.params(z), J=_finite(final.J), stable=bool(feasible), success=success,
        message=f"{message}; {mode}" + (f"; at bounds: {at_bounds}" if at_bounds else ""),
        iterations=nit_total, evaluations=problem.evaluations - ev0,
        elapsed_s=time.perf_counter() - t_start, worst=dict(final.worst),
        unstable_mode=None if final.stability is None or final.stability.stable
        else final.stability.to_dict())


def _screened_random_starts(target: Parameterisation, design: DesignProblem, criterion: str,
                            rng: np.random.Generator, n_random: int, spread: float,
                            screen: int | None) -> list[tuple[str, np.ndarray]]:
    """``n_random`` starts picked from a pool of random candidates (deterministic in rng).

    The pool is ranked by the criterion (J_f batched, no stability; J_t with its
    eigenvalues); candidates are then taken in rank order, stable ones first (stability is
    checked by eigenvalues only for as many as needed), and spread apart: a candidate
    within a factor 1.5 in every parameter of one already taken is skipped.
    """
    if n_random == 0:
        return []
    pool_size = max(screen if screen is not None else
                    (16 if criterion == "Jf" else 3) * n_random, n_random)
    pool = np.clip(np.array(target.random_starts(rng, pool_size, spread)), *target.bounds)
    if criterion == "Jf":
        score = jf_from_response(target.response(pool, design.fr.omega), design).J
        stable_of = {}
    else:
        score, stable_of = np.empty(pool_size), {}
        for i, z in enumerate(pool):
            res = evaluate_point(target, z, design, "Jt")
            score[i] = res.J
            stable_of[i] = res.stable
    order = np.argsort(score, kind="stable")
    chosen: list[int] = []
    fallback: list[int] = []
    for i in order:
        if len(chosen) == n_random:
            break
        if any(np.all(np.abs(pool[i] - pool[j]) < math.log(1.5)) for j in chosen + fallback):
            continue
        if i not in stable_of:
            num, den = target.admittance(pool[i])
            stable_of[i] = stability(design, num, den).stable
        (chosen if stable_of[i] else fallback).append(int(i))
    picked = (chosen + fallback)[:n_random]
    return [(f"random {k} (best of {pool_size} screened)", pool[i]) for k, i in enumerate(picked)]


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


def _boundary_starts(target: BiquadraticParameterisation, design: DesignProblem,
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
    """SQP (SLSQP) minimisation of ``criterion`` ("Jt" or "Jf") over a network's parameters.

    ``network``: 'SC-1'…'SC-5', a network string, a Network or a Parameterisation.
    ``grid``: a :class:`~synth.design.problem.DesignProblem` (``fr``, ``gamma``, ``road``
    and ``rule`` default to its own), or a ModelGrid with its ``fr`` (defaults γ = 16,
    the wheelbase road, :data:`~synth.design.stability_rule.DEFAULT_RULE`).
    ``starts``: explicit start parameter dicts (default: the hand start, and for SC-5 also
    the optima of boundary networks — on J_t all of :data:`SC5_BOUNDARY_NETWORKS`, on J_f
    the :data:`SCREEN_NETWORKS` best screened, listed in the result's ``screening`` — so
    SC-5 is never worse than those: a start's outcome is never worse than its feasible
    start point); ``n_random``
    spread random starts are added, each the best of a screened pool (``screen``
    candidates in all, default 16·n_random for J_f — screened by the cheap batched J_f —
    and 3·n_random for J_t — screened by J_t): stable candidates first, then by value.  Returns the best start whose independently
    re-evaluated final point is stable (and PR for SC-5).  If none is, raises
    :class:`InfeasibleError` (or, with ``raise_if_infeasible=False``, returns the least
    bad outcome with ``stable=False``).  ``boundary_results``: SC-5 only, already computed
    optima of some of :data:`SC5_BOUNDARY_NETWORKS` (by name) to start from instead of
    re-optimising them (e.g. the SC-2 … SC-4 rows of the study's tables).
    """
    t_begin = time.perf_counter()
    criterion = normalise_criterion(criterion)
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
    if starts is None and isinstance(target, BiquadraticParameterisation):
        screening = [] if criterion == "Jf" else None
        boundary = _boundary_starts(target, design, criterion, max_iter, boundary_results,
                                    screening)
        # J_f: the boundary optima first, best first, so early stopping has an incumbent
        start_list = boundary + start_list if criterion == "Jf" else start_list + boundary
    rng = np.random.default_rng(seed)
    start_list += _screened_random_starts(target, design, criterion, rng, n_random, spread,
                                          screen)

    outcomes = []
    problem.incumbent = None
    for label, z0 in start_list:
        outcomes.append(_run_start(problem, label, z0, max_iter))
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
