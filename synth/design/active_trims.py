"""Constraint generation over trims: the one active-set strategy of the optimisers.

The epigraph problem is solved on a few *active* trims (:class:`ActiveTrims`), the point
checked on every trim (:func:`check_grid`), the worst violators added and the problem
solved again (:func:`solve_on_active_trims`).  At a minimax optimum over the 560 trims
only a handful bind, so the sets stay small.  A result is never taken from this loop
alone: the optimisers re-evaluate their final point with
:func:`synth.design.epigraph.verify`.  See ``docs/design_notes.md``, "The optimisation core".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from synth.design.closed_loop import SteeringLoop, closed_loop_eigenvalues
from synth.design.epigraph import OPTIMISER_SLACK, EpigraphProblem, solve_slsqp
from synth.design.parameterization import Parameterization
from synth.design.problem import DesignProblem
from synth.design.stability_rule import confirm_slow_violations, model_margins

__all__ = ["ActiveTrims", "GridCheck", "ActiveSolve", "check_grid", "solve_on_active_trims",
           "JF_BAND", "JF_INITIAL", "STAB_INITIAL", "ADD_PER_ROUND", "MAX_ROUNDS",
           "JF_VIOLATION_RTOL"]

#: A fresh J_f set holds the trims with J_m within JF_BAND of the largest at the start,
#: and at least JF_INITIAL trims (largest first).
JF_BAND = 0.2
JF_INITIAL = 24
#: A fresh stability set holds the STAB_INITIAL least stable trims at the relaxed
#: optimum and STAB_INITIAL // 2 at the start.
STAB_INITIAL = 8
#: At most this many violators of each kind join per round, worst first.
ADD_PER_ROUND = 8
#: Solve/check rounds per call.
MAX_ROUNDS = 10
#: A trim violates the J_f epigraph when J_m > t (1 + this): SLSQP's feasibility tolerance.
JF_VIOLATION_RTOL = 1e-9


@dataclass
class ActiveTrims:
    """The trims whose constraints the SLSQP sees: ``jf`` (t ≥ J_m) and ``stability``
    (the rule's margin ≥ 0).  Model indices of the problem's grid."""

    jf: set[int] = field(default_factory=set)
    stability: set[int] = field(default_factory=set)
    _loops: dict = field(default_factory=dict, repr=False)

    @classmethod
    def seeded(cls, problem: EpigraphProblem, z_start: np.ndarray,
               z_relaxed: np.ndarray | None = None) -> "ActiveTrims":
        """Fresh sets for one solve from ``z_start`` (see :data:`JF_BAND`,
        :data:`STAB_INITIAL`); stability trims only if the problem enforces stability."""
        out = cls()
        out.seed(problem, z_start, z_relaxed)
        return out

    def seed(self, problem: EpigraphProblem, z_start: np.ndarray,
             z_relaxed: np.ndarray | None = None) -> None:
        """Add the trims a solve from ``z_start`` starts with: the J_f band at the start
        (:data:`JF_BAND`, at least :data:`JF_INITIAL`) and, if the problem enforces
        stability, the :data:`STAB_INITIAL` least stable trims at ``z_relaxed`` and half
        as many at the start."""
        if problem.criterion == "Jf":
            Jm = problem.jf_all(z_start)
            order = np.argsort(-Jm, kind="stable")
            band = int(np.count_nonzero(Jm >= (1.0 - JF_BAND) * Jm.max()))
            self.jf |= set(order[:max(JF_INITIAL, band)].tolist())
        if problem.enforce_stability:
            relaxed = z_start if z_relaxed is None else z_relaxed
            self.stability |= set(_least_stable(problem, relaxed, STAB_INITIAL))
            self.stability |= set(_least_stable(problem, z_start, STAB_INITIAL // 2))

    def loop_of(self, design: DesignProblem, index: tuple[int, ...]) -> SteeringLoop:
        """The steering loop of the models at ``index`` (kept for the life of the sets)."""
        loop = self._loops.get(index)
        if loop is None:
            if len(self._loops) > 16:
                self._loops.clear()
            loop = self._loops[index] = design.loop.subset(list(index))
        return loop


def _least_stable(problem: EpigraphProblem, z: np.ndarray, count: int) -> list[int]:
    """The ``count`` models with the smallest stability margin at ``z`` (every model)."""
    previous = problem.active
    problem.set_active(None)
    try:
        return np.argsort(problem.stability_margins(z), kind="stable")[:count].tolist()
    finally:
        problem.set_active(previous)


@dataclass
class GridCheck:
    """A point judged on every trim: J_m per trim (None without frequency responses)
    and the stability rule's margin per trim (1/s, ≥ 0 where the rule holds; +inf for
    trims not computed — only when an active trim already fails, see :func:`check_grid`)."""

    Jm: np.ndarray | None
    margin: np.ndarray
    complete: bool

    @property
    def J(self) -> float:
        return float(self.Jm.max()) if self.Jm is not None else float("nan")

    @property
    def stable(self) -> bool:
        return bool(np.all(self.margin >= 0))


def check_grid(target: Parameterization, design: DesignProblem, z: np.ndarray, *,
               stability: bool = True, trims: ActiveTrims | None = None) -> GridCheck:
    """J_m on every (trim, frequency) pair and the stability rule's margin of every trim.

    Eigenvalues come from the fast closed-loop path; a clause (b) failure is confirmed by
    LAPACK's balanced solver before it stands
    (:func:`~synth.design.stability_rule.confirm_slow_violations`).  With ``trims``, the
    active stability trims are computed first; if one of them fails, the others are not
    computed (the verdict is "unstable" either way)."""
    Jm = None
    if design.fr is not None:
        t = design.jf_tables
        Y = target.response(np.asarray(z, float)[None, :], design.fr.omega)[0]
        Jm = (t.W / np.abs(1.0 + Y[None, :] * t.H)).max(axis=1)
    margin = np.full(len(design), np.inf)
    if not stability:
        return GridCheck(Jm, margin, complete=False)
    num, den = target.admittance(z)
    bounds, rule = design.slow_bound, design.rule
    if trims is not None and trims.stability:
        index = tuple(sorted(trims.stability))
        loop = trims.loop_of(design, index)
        idx = np.array(index, dtype=np.intp)
        ev = confirm_slow_violations(loop, num, den, closed_loop_eigenvalues(loop, num, den),
                                     bounds[idx], rule)
        margin[idx] = model_margins(ev, bounds[idx], rule)[0]
        if np.any(margin[idx] < 0):
            return GridCheck(Jm, margin, complete=False)
    ev = closed_loop_eigenvalues(design, num, den)
    ev = confirm_slow_violations(design, num, den, ev, bounds, rule)
    return GridCheck(Jm, model_margins(ev, bounds, rule)[0], complete=True)


@dataclass
class ActiveSolve:
    """The outcome of :func:`solve_on_active_trims`.

    ``status``: "converged" (no trim outside the sets violates; stable too when
    stability was checked), "unstable" (J_f converged, or the stability constraints
    could not be met, and some trim fails the rule), "stopped: …" (the caller's
    ``stop`` hook), "budget" or "round limit".  ``relaxed_J``: max J_m over the active
    J_f trims at ``z``; ``check``: ``z`` on the whole grid (None when stopped by the hook
    before it was made)."""

    z: np.ndarray
    success: bool
    message: str
    iterations: int
    rounds: int
    status: str
    relaxed_J: float
    check: GridCheck | None

    @property
    def note(self) -> str:
        return f"{self.status}, {self.rounds} round(s)"


def solve_on_active_trims(problem: EpigraphProblem, v0: np.ndarray, max_iter: int,
                          trims: ActiveTrims, *, check_stability: bool | None = None,
                          stop_when_unstable: bool = False, near_rtol: float = 0.0,
                          max_rounds: int = MAX_ROUNDS,
                          stop: Callable[[int, np.ndarray, float], str | None] | None = None
                          ) -> ActiveSolve:
    """SLSQP on the active trims, every trim checked after each run, violators added.

    Parameters
    ----------
    problem : EpigraphProblem
        A J_f problem; ``problem.enforce_stability`` says whether the stability
        constraints of ``trims.stability`` are imposed.  Its active sets are restored to
        "every model" on return.
    v0 : ndarray
        Start (z, τ), t = t0·τ.
    max_iter : int
        SLSQP iterations for all rounds together (at least 10 per round).
    trims : ActiveTrims
        The active sets; updated in place (a caller may share them between starts).
    check_stability : bool, optional
        Judge every round's point by the rule on every trim (default: when enforced).
    stop_when_unstable : bool
        Without enforced stability: return "unstable" as soon as a checked point fails
        the rule (its unstable trims join ``trims.stability``).
    near_rtol : float
        Trims within this relative distance of the worst J_m also join (they are about
        to bind; adding them early saves rounds).
    max_rounds : int
        Solve/check rounds.
    stop : callable, optional
        ``stop(round, z, relaxed_J)`` → a reason to end now, or None.

    Returns
    -------
    ActiveSolve
        The last point, its whole-grid check and how the loop ended.

    The next round warm-starts from the end point if it improved J_f on the whole grid
    (and, with stability enforced, satisfies the rule), else from ``v0`` again: an end
    point found without some trims can lie far inside their bad region (p(k,s(c,b)) on
    the shipped plant, always warm: 41.3 instead of 24.9).
    """
    enforce = problem.enforce_stability
    check_stability = enforce if check_stability is None else check_stability
    v, nit, sol, status = np.array(v0, float), 0, None, "round limit"
    J_start = float(problem.jf_all(v0[:-1]).max())
    lo, hi = problem.target.bounds
    z, relaxed_J, check, rounds = np.array(v0[:-1], float), float("nan"), None, 0
    try:
        for rounds in range(1, max_rounds + 1):
            problem.set_jf_active(sorted(trims.jf))
            problem.set_active(sorted(trims.stability) if enforce else None)
            sol = solve_slsqp(problem, v, max(10, max_iter - nit))
            nit += int(sol.nit)
            z = np.clip(sol.x[:-1], lo, hi)
            jf_idx = np.fromiter(sorted(trims.jf), dtype=np.intp)
            Jm = problem.jf_all(z)
            relaxed_J = float(Jm[jf_idx].max())
            reason = stop(rounds, z, relaxed_J) if stop is not None else None
            if reason is not None:
                status = f"stopped: {reason}"
                break
            check = check_grid(problem.target, problem.problem, z, stability=check_stability,
                               trims=trims if check_stability else None)
            new_jf = [int(i) for i in np.argsort(-Jm, kind="stable")
                      if Jm[i] > relaxed_J * (1 + JF_VIOLATION_RTOL) and int(i) not in trims.jf]
            near = set()
            if near_rtol > 0 and new_jf:
                near = set(np.flatnonzero(Jm >= (1 - near_rtol) * Jm.max()).tolist())
            unstable = bool(np.any(check.margin < 0))
            # trims within the optimisers' slack of the rule join too (about to bind)
            new_stab = [int(i) for i in np.argsort(check.margin, kind="stable")
                        if check.margin[i] < OPTIMISER_SLACK and int(i) not in trims.stability]
            trims.jf |= set(new_jf[:ADD_PER_ROUND]) | near
            if check_stability:
                trims.stability |= set(new_stab[:ADD_PER_ROUND])
            if unstable and stop_when_unstable and not enforce:
                status = "unstable"
                break
            if not new_jf and not (enforce and new_stab):
                status = "converged" if not unstable else "unstable"
                break
            if nit >= max_iter:
                status = "budget"
                break
            stable_end = not enforce or not unstable
            v = (np.append(z, Jm.max() / problem.t0) if Jm.max() < J_start and stable_end
                 else np.array(v0, float))
    finally:
        problem.set_jf_active(None)
        problem.set_active(None)
    return ActiveSolve(z=z, success=bool(sol.success) if sol is not None else False,
                       message=str(sol.message) if sol is not None else "no run",
                       iterations=nit, rounds=rounds, status=status, relaxed_J=relaxed_J,
                       check=check)


def describe_sets(trims: ActiveTrims, enforce: bool) -> str:
    """"n J_f trims, m stability trims" for result messages."""
    return f"{len(trims.jf)} J_f trims" + (f", {len(trims.stability)} stability trims"
                                           if enforce else "")
