"""One start of an optimisation, and the choice of starts: shared by SQP and the search.

:func:`run_start` is the local optimisation from one start and :func:`screen_starts`
the screened random starts; the steps of each are in ``docs/design_notes.md``, "The
optimisation core".  The verdict is always the independent one of
:func:`synth.design.epigraph.verify`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from synth.design.active_trims import ActiveTrims, describe_sets, solve_on_active_trims
from synth.design.criteria import CriterionResult, jf_from_response, stability
from synth.design.epigraph import EpigraphProblem, evaluate_point, solve_slsqp, verify
from synth.design.parameterization import Parameterization, hand_start
from synth.design.problem import DesignProblem
from synth.errors import SynthError

__all__ = ["StartOutcome", "run_start", "screen_starts", "jf_scores", "POLISH_ROUNDS", "POLISH_RTOL",
           "POLISH_WITHIN", "REPAIR_MARGIN", "DISTINCT_FACTOR", "RESONANCE_NUDGE"]

#: After a feasible J_f run, SLSQP is restarted from where it ended (fresh quasi-Newton
#: model) up to POLISH_ROUNDS times while J drops by more than POLISH_RTOL relative: on
#: the epigraph of a max over 560 trims it often stops early.
POLISH_ROUNDS = 3
POLISH_RTOL = 1e-7
#: A start whose result is more than this (relative) above an earlier start's verified
#: best is not polished: restarts gain ~0.1–1 %, not enough to matter.
POLISH_WITHIN = 0.02
#: A start that ends outside the stability rule by less than this margin (1/s) gets one
#: more constrained run from its end point.
REPAIR_MARGIN = 0.05
#: Two starts closer than this factor in every value are the same start.
DISTINCT_FACTOR = 1.5
#: Largest shift (log value; element i of n moves by i/n of it) of a candidate whose
#: admittance has a pole exactly on a design frequency.
RESONANCE_NUDGE = 0.01


@dataclass
class StartOutcome:
    """What one start did: where it began and ended, and the independent verdict there.

    Parameter values are in their element units (k N·m/rad, c N·m·s/rad, b kg·m²; SC-5:
    the biquadratic's coefficients).

    Attributes
    ----------
    label : str
        Which start: ``"hand"``, ``"random 3"``, a boundary network's name, ….
    start : dict[str, float]
        The start's parameter values.
    start_J : float or None
        The criterion at the start (None if undefined there).
    start_stable : bool
        The stability rule's verdict at the start.
    params : dict[str, float]
        The parameter values it ended at.
    J : float or None
        The criterion there, by the independent verdict (None if undefined).
    stable : bool
        The stability rule's verdict there.
    success : bool
        Whether SLSQP reported success.
    message : str
        SLSQP's message (and notes of repairs or a kept start).
    iterations : int
        SLSQP iterations, all solves together.
    evaluations : int
        Objective evaluations, all solves together.
    elapsed_s : float
        Wall time of the start (s).
    worst : dict, optional
        Where J is attained: ``{"roll_deg", "speed", "omega"}`` (deg, m/s, rad/s).
    unstable_mode : dict, optional
        The stability rule's binding mode when the end point fails the rule.
    rounds : int, optional
        J_f: solve/check rounds of constraint generation over trims, all solves together.
    """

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
    #: J_f: solve/check rounds of constraint generation over trims, all solves together
    rounds: int = 0

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _solve(problem: EpigraphProblem, v0: np.ndarray, max_iter: int, enforce: bool,
           relaxed: np.ndarray, trims: ActiveTrims | None
           ) -> tuple[np.ndarray, bool, str, int, str, int]:
    """One solve from v0: (z, success, message, iterations, note, rounds).  J_f by constraint
    generation over trims (``trims`` shared with other starts, or fresh), the sets seeded
    at v0 and ``relaxed`` (:meth:`ActiveTrims.seed`); J_t on every trim."""
    problem.enforce_stability = enforce
    try:
        if problem.criterion == "Jf":
            sets = trims if trims is not None else ActiveTrims()
            sets.seed(problem, v0[:-1], relaxed)
            out = solve_on_active_trims(problem, v0, max_iter, sets)
            note = f" (active trims: {describe_sets(sets, enforce)}, {out.rounds} round(s))"
            return out.z, out.success, out.message, out.iterations, note, out.rounds
        sol = solve_slsqp(problem, v0, max_iter)
        return sol.x[:-1], bool(sol.success), str(sol.message), int(sol.nit), "", 1
    except (SynthError, np.linalg.LinAlgError, ValueError) as exc:
        return v0[:-1], False, f"optimiser failed: {exc}", 0, "", 0


def _polish(problem: EpigraphProblem, z: np.ndarray, final: CriterionResult, max_iter: int,
            trims: ActiveTrims | None = None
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
            zn, _, _, nit, _, _ = _solve(problem, v, max_iter, enforce, z, trims)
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


def _repairable(final: CriterionResult) -> bool:
    st = final.stability
    return st is not None and not st.admissible and st.margin > -REPAIR_MARGIN


def run_start(problem: EpigraphProblem, label: str, z0: np.ndarray, max_iter: int,
              trims: ActiveTrims | None = None, *, relaxed_first: bool = True
              ) -> StartOutcome:
    """A local optimisation from ``z0``, judged independently at its end.

    Parameters
    ----------
    problem : EpigraphProblem
        Its ``incumbent`` (best verified J of earlier starts, or None) enables the early
        stop of a start whose relaxed J_f optimum is unstable and no better.
    label : str
        The start's name in the outcome.
    z0 : ndarray
        The start (the parameterisation's variables).
    max_iter : int
        SLSQP iterations per solve.
    trims : ActiveTrims, optional
        Active sets shared with other starts (the search's); default fresh per solve.
    relaxed_first : bool
        J_f: first solve without the stability constraints (J_f alone is ~100× cheaper
        than the eigenvalues; if its optimum satisfies the rule, the constraints were
        inactive there and it is also a local optimum of the constrained problem).

    Returns
    -------
    StartOutcome
        Never worse than a feasible start: if SLSQP ends worse or infeasible, the start
        is kept.
    """
    target = problem.target
    t_start = time.perf_counter()
    ev0 = problem.evaluations
    start_eval, start_ok = verify(problem, z0)
    J0 = start_eval.J if (start_eval.stable and math.isfinite(start_eval.J)) else None
    problem.t0 = J0 if J0 is not None else (
        max(start_eval.J, 1.0) if math.isfinite(start_eval.J) else 1e3)
    v0 = np.append(z0, 1.0 if J0 is not None else 2.0)
    phases = ([False, True] if relaxed_first else [True]) if problem.criterion == "Jf" else [True]
    nit_total, rounds, note, early = 0, 0, "", ""
    z = z0
    for enforce in phases:
        z, success, message, nit, note, r = _solve(problem, v0, max_iter, enforce, z, trims)
        nit_total, rounds = nit_total + nit, rounds + r
        final, feasible = verify(problem, z)
        if feasible:
            break
        if trims is not None and final.stability is not None and not final.stability.stable:
            trims.stability.add(int(final.stability.model_index))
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
        z2, success, message, nit, note, r = _solve(problem, np.append(z, 1.0), max_iter, True,
                                                    z, trims)
        nit_total, rounds = nit_total + nit, rounds + r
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
        z, final, nit, gained = _polish(problem, z, final, max_iter, trims)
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
        else final.stability.to_dict(), rounds=rounds)


def jf_scores(target: Parameterization, design: DesignProblem, cands: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """(J_f of each candidate on all pairs, inf where Y is not finite; the candidates, those
    with a pole exactly on a design frequency nudged off it once)."""
    cands = np.array(cands, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        Y = target.response(cands, design.fr.omega)
    bad = ~np.all(np.isfinite(Y), axis=1)
    if bad.any():
        # a pole of Y exactly on a design frequency (the generic start of p(c,s(k,b)) has
        # k/b = 1000, resonating at 10^1.5 rad/s): move it off.  (A zero there, as
        # s(b1,p(k,b2))'s, is finite: Y = 0, the open-circuit limit.)
        cands[bad] += RESONANCE_NUDGE * np.arange(1, target.size + 1) / target.size
        with np.errstate(divide="ignore", invalid="ignore"):
            Y[bad] = target.response(cands[bad], design.fr.omega)
        bad = ~np.all(np.isfinite(Y), axis=1)
    score = np.full(len(cands), np.inf)
    if (~bad).any():
        score[~bad] = jf_from_response(Y[~bad], design).J
    return score, cands


def screen_starts(target: Parameterization, design: DesignProblem, criterion: str,
                  rng: np.random.Generator, n_random: int, *, spread: float = 10.0,
                  pool_size: int | None = None, include_hand: bool = False,
                  prefer_stable: bool = True) -> list[tuple[str, np.ndarray, float]]:
    """Starts picked from a pool of random candidates (deterministic in ``rng``).

    Parameters
    ----------
    target : Parameterization
        The network's variables.
    design : DesignProblem
        The plant (J_f needs its frequency responses).
    criterion : {"Jf", "Jt"}
        How the pool is ranked: J_f batched (no eigenvalues), J_t by its eigenvalues.
    rng : numpy.random.Generator
        Source of the pool (:meth:`Parameterization.random_starts`).
    n_random : int
        Random starts kept.
    spread : float
        Candidates lie within this factor of the generic start.
    pool_size : int, optional
        Candidates screened (default 16·n_random for J_f, 3·n_random for J_t).
    include_hand : bool
        Also return the hand start (always kept; its rank by score among the others).
    prefer_stable : bool
        Take candidates satisfying the stability rule first (their stability checked by
        eigenvalues only for as many as needed).

    Returns
    -------
    list of (label, z, score)
        Candidates within :data:`DISTINCT_FACTOR` in every value of one already taken are
        skipped.  With ``include_hand`` the list is sorted by score, else in pick order
        (stable first when ``prefer_stable``).
    """
    pool_size = max(pool_size if pool_size is not None else
                    (16 if criterion == "Jf" else 3) * n_random, n_random)
    lo, hi = target.bounds
    pool = np.empty((0, target.size))
    if n_random > 0:
        pool = np.clip(np.array(target.random_starts(rng, pool_size, spread)), lo, hi)
    hand_label, hand_params = hand_start(target)
    cands = pool if not include_hand else np.vstack(
        [np.clip(target.z_from(hand_params), lo, hi)[None, :], pool])
    first = 1 if include_hand else 0
    stable_of: dict[int, bool] = {}
    if criterion == "Jf":
        score, cands = jf_scores(target, design, cands)
    else:
        score = np.empty(len(cands))
        for i, z in enumerate(cands):
            res = evaluate_point(target, z, design, "Jt")
            score[i], stable_of[i] = res.J, res.stable
    order = [i for i in range(first)] + [int(i) + first
                                         for i in np.argsort(score[first:], kind="stable")]
    if criterion == "Jf":            # an infinite J_f is a response that is not finite
        order = [i for i in order if math.isfinite(score[i])]
    chosen: list[int] = []
    fallback: list[int] = []
    for i in order:
        if len(chosen) == n_random + first:
            break
        if i >= first and any(np.all(np.abs(cands[i] - cands[j]) < math.log(DISTINCT_FACTOR))
                              for j in chosen + fallback):
            continue
        if prefer_stable and i >= first:
            if i not in stable_of:
                num, den = target.admittance(cands[i])
                stable_of[i] = stability(design, num, den).stable
            (chosen if stable_of[i] else fallback).append(i)
        else:
            chosen.append(i)
    picked = (chosen + fallback)[:n_random + first]
    if include_hand:
        picked.sort(key=lambda i: (score[i], i))
    out = []
    for rank, i in enumerate(picked):
        label = (hand_label if i < first else
                 f"random {rank} (best of {len(pool)} screened)")
        out.append((label, cands[i], float(score[i])))
    return out
