"""The search's J_f optimiser: multi-start SQP with constraint generation over the trims.

Why: the full problem has 560 J_f constraints (one per trim) and 560 stability
constraints, and every stability evaluation is an eigenvalue solve of all 560 closed
loops (≈ 60 ms; its gradient several times that).  At an optimum only a handful of trims
are active (the worst-case trims of the study: low speed, high roll), so each start is
solved on a small *active set* of trims and checked on the whole grid:

1. **Starts** — the hand start and a pool of ``POOL_PER_START × n_starts`` random starts
   (:meth:`Parameterisation.random_starts`) are scored by the batched J_f on all 56,000
   (trim, frequency) pairs (no eigenvalues); the ``n_starts`` best distinct ones (no two
   within a factor 1.5 in every value) and the hand start are kept, best score first.
2. **Relaxed solve** — :func:`synth.design.sqp.optimize_network` (J_f first without, then
   if needed with the stability constraints) on the sub-grid of active trims only.
3. **Full check** — J_f on all 56,000 pairs and the closed-loop eigenvalues of all 560
   trims.  If no trim outside the set exceeds the relaxed J (relative 1e-9) and every
   trim is stable, the relaxed optimum is feasible for the full problem with the same
   J, hence a local optimum of it (its feasible set is a subset of the relaxation's).
   Otherwise the violating trims (and those within ``NEAR_RTOL`` of the worst) join the
   set and step 2 restarts from the relaxed optimum; at most ``MAX_ROUNDS`` rounds.
   Every start is first taken this way with J_f alone; the starts whose J_f optimum is
   unstable somewhere are then resumed (second pass, best start score first, at most
   ``MAX_CONSTRAINED`` of them) with the stability constraints on the active trims, which
   by then include the unstable trims found: from that J_f optimum, and while no stable
   design is known, if none is found from there, from the start point (J_f alone can run
   to the bounds); while none is known, at most ``MAX_FAILURES`` starts may fail.
4. **Pruning** (heuristics, they only save time): a start whose relaxed optimum is no
   better (to ``PRUNE_RTOL``) than the best fully verified design so far is abandoned
   before its full check (a relaxation's value never exceeds the full problem's at the
   same point); so is one whose first J_f-only optimum repeats an earlier start's
   (within ``SAME_POINT_FACTOR``).  The active
   set is shared by the starts of one family, so later starts usually need one check.

5. **Parent starts** (``warm_starts``, handed over by the runner: the stored optima of
   the families this one contains with one element at its limit, see
   :mod:`synth.search.parents`) — each parent's design at the limit itself (the removed
   element at its bound) is checked on the whole grid first, in J_f order, and the first
   stable one becomes the best so far: the family never ends worse than that parent
   (its J_f on all pairs is the parent's up to the bound's approximation).  Each parent
   also gives the removed element at the ``WARM_KEEP`` best of ``WARM_DECADES`` (by J_f
   screening); that start goes straight into the stability stage (it is next to a
   stable design; J_f alone runs from there to |Y| → ∞) and takes pass 1 like any
   other (its stability stage is not repeated in the second pass); only the
   ``WARM_STAGED`` best scored of these go straight into the stability stage, the others
   take pass 1 only.  With parent starts the second pass resumes at most
   ``WARM_CONSTRAINED`` deferred starts (the stability stage is where the time goes).
   When every parent was searched without a stable design, one failed stability-stage
   start ends the family (``UNSTABLE_LINEAGE_FAILURES``), without the retry from its
   start point.
6. **Compiled admittance** — the optimiser works on :func:`synth.search.compiled.fast_target`
   (the network's polynomials as monomial sums; ``Network.admittance`` was 46 % of the
   CPU time of the stability stage); the stored verdict uses ``Network.admittance``.

The result is honest whatever the heuristics do: the design returned is re-evaluated with
:func:`synth.design.criteria.evaluate_admittance` (J_f exactly over all 560 × 100 pairs,
stability by the eigenvalues of all 560 closed loops) and that verdict is what is stored.

J_t searches use :func:`synth.search.methods.optimize_sqp` unchanged (no frequency grid
to screen on).

Example::

    out = optimize_active_set(parse("s(k,c,b)"), grid, fr, criterion="Jf", seed=0,
                              n_starts=4, max_iter=100)
    out["J"], out["params"], out["stable"], out["starts"][0]["rounds"]
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from synth.design.closed_loop import closed_loop_eigenvalues
from synth.design.criteria import (
    evaluate_admittance, jf_from_response,
)
from synth.design.parameterisation import (
    MATCH_FREQUENCY, Parameterisation, design_target, hand_start,
)
# the optimisation core shared with synth.design.sqp (the J_f epigraph problem, SLSQP)
from synth.design.epigraph import Z_BOUNDS, EpigraphProblem, solve_slsqp
from synth.design.sqp import optimize_network
from synth.design.problem import DesignProblem, as_problem, fr_rows
from synth.design.stability_rule import StabilityRule, confirm_slow_violations, model_margins
from synth.errors import SynthError
from synth.lti import FrequencyResponseSet, ModelGrid
from synth.networks import Network
from synth.search.compiled import fast_target

#: Random candidates screened by J_f per random start kept (as the full SQP does).
POOL_PER_START = 16
#: Trims that start a family's active set: the worst of the best start by J_f.
INITIAL_ACTIVE = 8
#: Trims within this relative distance of the worst J_m join the set with the violators
#: (they are about to become active; adding them early saves rounds).
NEAR_RTOL = 0.02
#: At most this many J_f violators and this many unstable trims are added per round.
ADD_PER_ROUND = 8
#: Relaxed-solve / full-check rounds per start.
MAX_ROUNDS = 6
#: A trim outside the set "violates" J_f when it exceeds the relaxed J by more than this.
J_RTOL = 1e-9
#: A start is abandoned once its relaxed J is within this relative distance of the best
#: verified J (it could improve on it by less than that; criteria.TIE_RTOL likewise
#: treats trims this close as tied).
PRUNE_RTOL = 1e-4
#: Starts taken through the stability stage (second pass), best scored first: the stage
#: costs eigenvalue gradients at every SLSQP step.  Budgets of 2–3 lost the best optimum
#: of p(c,s(k,b)) on the shipped plant (J 38.1 or 41.0 against 29.7), so all of a
#: default search's starts (8 + the hand start) fit in it.
MAX_CONSTRAINED = 16
#: While no design is stable, the stability stage gives up after this many starts that
#: found no stable point (on the shipped plant the lossless p(k,b) and s(k,b) cost 7–11 s
#: of CPU each trying all nine).
MAX_FAILURES = 3
#: Relaxed J_f-only optima this close (factor, every value) to one already followed are
#: the same optimum: the start is abandoned as a repeat.
SAME_POINT_FACTOR = 1.01
#: Largest shift (in log value; element i of n moves by i/n of it, so every ratio of two
#: values changes) of a candidate whose admittance has a pole exactly on a design frequency.
RESONANCE_NUDGE = 0.01
#: Two starts closer than this factor in every value are the same start.
DISTINCT_FACTOR = 1.5
#: Stability-stage budget (second pass) when the family has parent starts.  With 2, the
#: second start improved no family of a 30-family sample of 4–6 elements on the shipped
#: plant and cost a fifth of the CPU time at 6 elements (measured, seed 4).
WARM_CONSTRAINED = 1
#: Parent starts moved off the limit that go straight into the stability stage, best J_f
#: score first; the others take pass 1 like a random start (and may be deferred to the
#: second pass).  In the same sample every improvement a parent start made over the
#: parent's own design came from the two best scored; all of them (3–6 per family) cost
#: 40 % of the CPU time at 6 elements.
WARM_STAGED = 2
#: MAX_FAILURES when every parent family was searched and none has a stable design
#: (on the shipped plant the spring–inerter families: 40 of the 384 of ≤ 5 elements,
#: 4–8 s of CPU each under the general budget, never stable).  Such a family's attempt:
#: pass 1 from every start (each J_f optimum checked by the eigenvalues of all 560
#: trims) and the stability stage from the best scored deferred start, not repeated from
#: its start point (that retry was half of p(b1,s(k1,b2),s(k2,b3))'s 3.1 s of CPU).
UNSTABLE_LINEAGE_FAILURES = 1
#: Values screened for a parent start's removed element: its admittance at
#: MATCH_FREQUENCY is the network's there times 10^d for these d (towards the element's
#: limit, the last ones being nearly the parent itself) — besides the limit itself.
WARM_DECADES = (1.0, 0.0, -1.0, -2.0, -3.0)
#: Screened values kept per parent start, besides the limit.
WARM_KEEP = 1


@dataclass
class _Check:
    """The full-grid verdict at one point: per-trim J_f, per-trim stability-rule margin
    (1/s, ≥ 0 where the rule holds; +inf for trims not computed)."""

    J: float
    Jm: np.ndarray
    margin: np.ndarray

    @property
    def stable(self) -> bool:
        return bool(np.all(self.margin >= 0))


@dataclass
class _Family:
    """State shared by the starts of one family: plant, active trims, sub-problem cache."""

    target: Parameterisation
    problem: DesignProblem
    max_iter: int
    active: set[int] = field(default_factory=set)
    subsets: dict[tuple[int, ...], DesignProblem] = field(default_factory=dict)
    full_checks: int = 0
    #: J_f-only relaxed optima already followed (a start reaching one again is a repeat)
    seen: list[np.ndarray] = field(default_factory=list)

    def repeats(self, z: np.ndarray) -> bool:
        return any(np.all(np.abs(z - s) < math.log(SAME_POINT_FACTOR)) for s in self.seen)

    @property
    def grid(self) -> ModelGrid:
        return self.problem.grid

    @property
    def fr(self) -> FrequencyResponseSet:
        return self.problem.fr

    @property
    def rule(self) -> StabilityRule:
        return self.problem.rule

    def sub_problem(self) -> DesignProblem:
        """The design problem on the active trims (its slow-mode bounds the full grid's)."""
        idx = tuple(sorted(self.active))
        hit = self.subsets.get(idx)
        if hit is None:
            hit = self.subsets[idx] = self.problem.subset(list(idx))
        return hit

    def jf_per_trim(self, z: np.ndarray) -> np.ndarray:
        """max over frequencies of W/|1 + jωYG| for every trim (all 560 × 100 pairs)."""
        t = self.problem.jf_tables
        Y = self.target.response(z[None, :], self.fr.omega)[0]
        return (t.W / np.abs(1.0 + Y[None, :] * t.H)).max(axis=1)

    def check(self, z: np.ndarray) -> _Check:
        """J_f on every pair and the eigenvalues of every trim, unless the active trims'
        own eigenvalues already show an unstable one (then only those: the verdict is
        "unstable" either way, and those trims are in the set already)."""
        num, den = self.target.admittance(z)
        Jm = self.jf_per_trim(z)
        idx = np.fromiter(sorted(self.active), int)
        bounds = self.problem.slow_bound
        margin = np.full(len(self.grid), np.inf)
        sub = self.sub_problem()
        ev = confirm_slow_violations(sub, num, den, closed_loop_eigenvalues(sub, num, den),
                                     bounds[idx], self.rule)
        margin[idx] = model_margins(ev, bounds[idx], self.rule)[0]
        if not np.any(margin[idx] < 0):
            self.full_checks += 1
            ev = closed_loop_eigenvalues(self.problem, num, den)
            ev = confirm_slow_violations(self.problem, num, den, ev, bounds, self.rule)
            margin = model_margins(ev, bounds, self.rule)[0]
        return _Check(J=float(Jm.max()), Jm=Jm, margin=margin)


def fr_subset(fr: FrequencyResponseSet, index) -> FrequencyResponseSet:
    """The responses of the trims at ``index`` (same frequencies and version)."""
    return fr_rows(fr, np.asarray(index))


def screened_starts(target: Parameterisation, problem: "DesignProblem | FrequencyResponseSet",
                    rng: np.random.Generator, n_starts: int, spread: float = 10.0
                    ) -> list[tuple[str, np.ndarray, float]]:
    """(label, z, J_f) of the hand start and the ``n_starts`` best distinct random
    candidates of a pool of ``POOL_PER_START·n_starts``, best J_f first (no eigenvalues)."""
    label, params = hand_start(target)
    bounds = getattr(target, "bounds", Z_BOUNDS)
    hand = np.clip(target.z_from(params), *bounds)
    pool = np.empty((0, target.size))
    if n_starts > 0:
        pool = np.clip(np.array(target.random_starts(rng, POOL_PER_START * n_starts, spread)),
                       *bounds)
    cands = np.vstack([hand[None, :], pool])
    fr = problem.fr if isinstance(problem, DesignProblem) else problem   # or a response set
    Y = target.response(cands, fr.omega)
    bad = ~np.all(np.isfinite(Y), axis=1)
    if bad.any():
        # a pole of Y exactly on a design frequency (the generic start of p(c,s(k,b))
        # has k/b = 1000, resonating at 10^1.5 rad/s, a design frequency): move it off.
        # (A zero there, as s(b1,p(k,b2))'s, is finite: Y = 0, the open-circuit limit.)
        cands[bad] += RESONANCE_NUDGE * np.arange(1, target.size + 1) / target.size
        Y[bad] = target.response(cands[bad], fr.omega)
        bad = ~np.all(np.isfinite(Y), axis=1)
    score = np.full(len(cands), np.inf)
    if (~bad).any():
        score[~bad] = jf_from_response(Y[~bad], problem).J
    order = [i for i in [0] + [int(i) for i in np.argsort(score[1:], kind="stable") + 1]
             if math.isfinite(score[i])]
    kept: list[int] = []
    for i in order:
        if len(kept) == n_starts + 1:
            break
        if i and any(np.all(np.abs(cands[i] - cands[j]) < math.log(DISTINCT_FACTOR))
                     for j in kept):
            continue
        kept.append(i)
    kept.sort(key=lambda i: (score[i], i))
    return [(label if i == 0 else f"random (best {rank} of {len(pool)} screened)",
             cands[i], float(score[i])) for rank, i in enumerate(kept)]


def _jf_relaxed(fam: _Family, z0: np.ndarray) -> np.ndarray:
    """J_f-only SLSQP on the active trims from ``z0`` (no eigenvalues): the epigraph
    problem of :mod:`synth.design.sqp` with its stability constraints left out."""
    problem = EpigraphProblem(fam.target, fam.sub_problem(), "Jf")
    problem.enforce_stability = False
    problem.t0 = max(float(problem.jf_models(z0, False)[0].max()), 1e-9)
    try:
        sol = solve_slsqp(problem, np.append(z0, 1.0), fam.max_iter)
    except (SynthError, np.linalg.LinAlgError, ValueError):
        return z0
    z = np.clip(sol.x[:-1], *getattr(fam.target, "bounds", Z_BOUNDS))
    # SLSQP may end worse than it began (line-search failure): keep the better point
    better = problem.jf_models(z, False)[0].max() <= problem.jf_models(z0, False)[0].max()
    return z if better else z0


def _constrained_relaxed(fam: _Family, z0: np.ndarray) -> tuple[np.ndarray, bool]:
    """:func:`optimize_network` (J_f with the stability constraints) on the active trims."""
    res = optimize_network(fam.target, fam.sub_problem(), criterion="Jf",
                           starts=[fam.target.params(z0)], n_random=0,
                           max_iter=fam.max_iter, raise_if_infeasible=False)
    return fam.target.z_from(res.params), bool(res.stable and res.J is not None)


def _solve_start(fam: _Family, z0: np.ndarray, best_J: float | None,
                 constrained: bool = False) -> dict[str, Any]:
    """Rounds of relaxed solve + full check from ``z0`` (see the module docstring).

    Each round first solves J_f alone on the active trims; only when that optimum is
    unstable on the whole grid are the stability constraints brought in (on the active
    trims, the unstable ones added).  A relaxed optimum no better than ``best_J`` ends
    the start: more constraints can only raise it."""
    z, last, relaxed_J, first = z0, None, None, not constrained
    for rounds in range(1, MAX_ROUNDS + 1):
        if constrained:
            z, ok = _constrained_relaxed(fam, z)
            if not ok:
                return {"status": "unstable on the active trims", "rounds": rounds, "z": z}
        else:
            z = _jf_relaxed(fam, z)
            if first and rounds == 1:
                if fam.repeats(z):
                    return {"status": "repeat (an earlier start's optimum)", "rounds": rounds,
                            "z": z}
                fam.seen.append(z)
        idx = np.fromiter(sorted(fam.active), int)
        relaxed_J = float(fam.jf_per_trim(z)[idx].max())
        if best_J is not None and relaxed_J >= best_J * (1 - PRUNE_RTOL):
            return {"status": "pruned (relaxed J no better than the best)", "rounds": rounds,
                    "z": z, "relaxed_J": relaxed_J}
        last = fam.check(z)
        over = np.flatnonzero(last.Jm > relaxed_J * (1 + J_RTOL))
        if over.size == 0 and last.stable:
            return {"status": "converged", "rounds": rounds, "z": z, "check": last,
                    "relaxed_J": relaxed_J}
        # trims violating the rule or within σ of it join the active set
        unstable = np.flatnonzero(last.margin < fam.rule.sigma)
        fam.active |= _worst(over, -last.Jm) | _worst(unstable, last.margin)
        fam.active |= set(np.flatnonzero(last.Jm >= (1 - NEAR_RTOL) * last.J).tolist())
        if unstable.size and not constrained:
            if first:                   # the stability stage waits for the second pass
                return {"status": "deferred", "rounds": rounds, "z": z,
                        "relaxed_J": relaxed_J}
            constrained = True
    status = "round limit" + (" (stable)" if last is not None and last.stable else "")
    return {"status": status, "rounds": MAX_ROUNDS, "z": z, "check": last,
            "relaxed_J": relaxed_J}


def _worst(idx: np.ndarray, key: np.ndarray) -> set[int]:
    """The ``ADD_PER_ROUND`` entries of ``idx`` with the smallest ``key``."""
    return set(idx[np.argsort(key[idx], kind="stable")][:ADD_PER_ROUND].tolist())


def parent_starts(target: Parameterisation, problem: "DesignProblem | FrequencyResponseSet",
                  warm: Sequence[tuple[str, Mapping[str, float | str]]]
                  ) -> tuple[list[tuple[str, np.ndarray, float]],
                             list[tuple[str, np.ndarray, float]]]:
    """Starts from parent families' optima (see :mod:`synth.search.parents`).

    ``warm``: (parent key, child values) pairs, the one removed element's value being its
    limit "open" (→ 0) or "short" (→ ∞).  Returns (limits, screened): per parent the
    child at the limit itself (the removed element at its bound: the parent's design, up
    to that bound), and the ``WARM_KEEP`` best by J_f of the removed element at the values
    of ``WARM_DECADES`` (the rest as the parent has it); each (label, z, J_f on all pairs).
    Entries that do not fit the target (other names, not one removed element) are skipped.
    """
    lo, hi = getattr(target, "bounds", Z_BOUNDS)
    network = getattr(target, "network", None)
    limits, screened = [], []
    for key, values in warm:
        removed = [n for n, v in values.items() if isinstance(v, str)]
        if network is None or set(values) != set(target.names) or len(removed) != 1:
            continue
        j, limit = target.names.index(removed[0]), values[removed[0]]
        z = np.array([0.0 if isinstance(values[n], str) else math.log(float(values[n]))
                      for n in target.names])
        z = np.clip(z, lo, hi)
        z[j] = lo if limit == "open" else hi
        # the element's admittance x·ω^p (p = −1, 0, 1 for k, c, b) set to 10^d times
        # the network's at MATCH_FREQUENCY; d < 0 is towards an open element's limit
        w = MATCH_FREQUENCY
        y = abs(target.response(z[None, :], np.array([w]))[0, 0])
        p = {"k": -1.0, "c": 0.0, "b": 1.0}[network.elements[j].kind.value]
        sign = 1.0 if limit == "open" else -1.0
        cands = np.repeat(z[None, :], 1 + len(WARM_DECADES), axis=0)
        cands[1:, j] = np.clip(math.log(y / w ** p)
                               + sign * np.log(10.0) * np.array(WARM_DECADES), lo, hi)
        score = _scores(target, problem, cands)
        label = f"parent {key} ({removed[0]} {limit})"
        if math.isfinite(score[0]):
            limits.append((label + " at its limit", cands[0], float(score[0])))
        for i in [int(i) + 1 for i in np.argsort(score[1:], kind="stable")][:WARM_KEEP]:
            if math.isfinite(score[i]):
                screened.append((f"{label} at 10^{WARM_DECADES[i - 1]:g} of |Y|",
                                 cands[i], float(score[i])))
    return limits, screened


def _scores(target: Parameterisation, problem: "DesignProblem | FrequencyResponseSet",
            cands: np.ndarray
            ) -> np.ndarray:
    """J_f of each candidate on all pairs (inf where Y is not finite)."""
    fr = problem.fr if isinstance(problem, DesignProblem) else problem   # or a response set
    Y = target.response(cands, fr.omega)
    ok = np.all(np.isfinite(Y), axis=1)
    score = np.full(len(cands), np.inf)
    if ok.any():
        score[ok] = jf_from_response(Y[ok], problem).J
    return score


def optimize_active_set(subject: Network | str, grid: ModelGrid, fr: FrequencyResponseSet, *,
                        criterion: str, seed: int, n_starts: int, max_iter: int,
                        warm_starts: Sequence[tuple[str, Mapping[str, float | str]]] = (),
                        problem: DesignProblem | None = None) -> dict[str, Any]:
    """Optimise a network's element values for J_f by constraint generation over trims.

    The task contract of :mod:`synth.search.methods`; ``n_starts`` random starts (plus the
    hand start), ``max_iter`` SLSQP iterations per relaxed solve.  ``warm_starts``:
    parent families' optima mapped onto this network (:func:`parent_starts`); with them
    the stability stage is spent on at most ``WARM_CONSTRAINED`` deferred starts besides
    the parents' own, and the best stable parent design at its limit is the first
    "best" (so the result is never worse than it).  Entries with no values are parents
    without a stable design: when all are, the stability stage gives up after
    ``UNSTABLE_LINEAGE_FAILURES`` failed starts.  Returns the best stable design found,
    re-evaluated
    exactly on the whole grid (``stable=False`` and ``J=inf`` when no start gives a
    design stable at every trim).  ``problem``: the plant's
    :class:`~synth.design.problem.DesignProblem` if the caller holds one (a search
    worker does), else built from ``grid`` and ``fr``.
    """
    problem = problem if problem is not None else as_problem(grid, fr)
    if criterion != "Jf":
        from synth.search.methods import optimize_sqp

        return optimize_sqp(subject, grid, fr, criterion=criterion, seed=seed,
                            n_starts=n_starts, max_iter=max_iter, problem=problem)
    t_begin = time.perf_counter()
    exact = design_target(subject)
    target = fast_target(exact)     # compiled admittance in the loop; exact at the end
    fam = _Family(target, problem, max_iter)
    limits, warm = parent_starts(target, problem, list(warm_starts))
    starts = screened_starts(target, problem, np.random.default_rng(seed), n_starts)
    first = min(limits + warm + starts[:1], key=lambda s: s[2])[1]
    # pass 1 (J_f alone) is cheap: every start takes it, the parents' ones too
    starts = sorted(starts + warm, key=lambda s: s[2])
    fam.active = set(np.argsort(-fam.jf_per_trim(first), kind="stable")
                     [:INITIAL_ACTIVE].tolist())
    best: tuple[float, np.ndarray] | None = None
    records: list[dict[str, Any]] = []
    # the parents' designs themselves (at the limit): the best stable one is the first
    # best; later ones score no better (their score is their exact J_f), so stop there
    for label, z0, score in sorted(limits, key=lambda s: s[2]):
        t0 = time.perf_counter()
        check = fam.check(z0)
        records.append({"label": label, "start": target.params(z0), "start_J_f": score,
                        "status": "stable" if check.stable else "unstable", "rounds": 0,
                        "relaxed_J": None, "J": check.J if check.stable else None,
                        "stable": check.stable, "params": target.params(z0),
                        "elapsed_s": time.perf_counter() - t0})
        if check.stable:
            best = (check.J, z0)
            break

    def run(label: str, z0: np.ndarray, score: float, constrained: bool) -> dict[str, Any]:
        nonlocal best
        t0 = time.perf_counter()
        out = _solve_start(fam, z0, None if best is None else best[0], constrained)
        check = out.get("check")
        # only these statuses carry a full check made at out["z"] itself
        ok = out["status"] in ("converged", "round limit (stable)")
        if ok and (best is None or check.J < best[0]):
            best = (check.J, out["z"])
        records.append({"label": label + (" (stability stage)" if constrained else ""),
                        "start": target.params(z0), "start_J_f": score,
                        "status": out["status"], "rounds": out["rounds"],
                        "relaxed_J": out.get("relaxed_J"),
                        "J": check.J if ok else None, "stable": bool(ok),
                        "params": target.params(out["z"]),
                        "elapsed_s": time.perf_counter() - t0})
        return out

    # the parents' designs moved off the limit: next to a stable design already, so
    # straight into the stability stage (J_f alone runs from there to |Y| → ∞ and
    # leaves the parent's basin: p(k,s(c,b)) lost its optimum 24.89 that way)
    staged = sorted(warm, key=lambda s: s[2])[:WARM_STAGED]
    for label, z0, score in staged:
        run(label, z0, score, True)
    # pass 1: J_f alone (eigenvalues only in the full checks); unstable optima wait
    deferred = []
    parents = {id(z0) for _, z0, _ in staged}
    for label, z0, score in starts:
        out = run(label, z0, score, False)
        if out["status"] == "deferred" and id(z0) not in parents:  # parents' had theirs
            # resumed from the unstable J_f optimum (next to the stability boundary, in
            # the measured families the better place), from the start if that fails
            deferred.append((score, len(deferred), label, out["z"], z0))
    # pass 2: the stability stage for the best-scored starts (the relaxed J_f optimum is
    # a poor guide: J_f alone drifts towards large |Y|), within budget
    deferred.sort(key=lambda d: d[:2])
    failures = 0
    budget = WARM_CONSTRAINED if limits or warm else MAX_CONSTRAINED
    # parents all tried and none stable: a child rarely differs (one element more)
    doomed = bool(warm_starts) and not any(values for _, values in warm_starts)
    max_failures = UNSTABLE_LINEAGE_FAILURES if doomed else MAX_FAILURES
    for score, _, label, z, z0 in deferred[:budget]:
        if best is None and failures >= max_failures:
            break                         # nothing stabilises: a lossless network, typically
        failed = run(label, z, score, True)["status"].startswith("unstable")
        if failed and best is None and not doomed:
            # J_f alone can drift to the bounds (W/|1 + L| → 0 as |Y| → ∞), out of the
            # stability stage's reach: then from the start itself (while nothing is stable)
            failed = run(label + " from its start", z0, score, True)["status"].startswith(
                "unstable")
        failures += failed
    return _result(fam, exact, best, records, time.perf_counter() - t_begin)


#: Most designs re-evaluated exactly when the best one fails its exact verdict.
EXACT_CANDIDATES = 5


def _exactly_verified(fam: _Family, exact: Parameterisation, z_best: np.ndarray,
                      records: list[dict]) -> tuple[tuple | None, list[dict]]:
    """The best design whose exact re-evaluation is stable, and the ones it rejected.

    The exact verdict (the network's own polynomial arithmetic, :func:`stability` on
    every model) decides.  The optimiser's own checks use the compiled polynomial, whose
    last bits can differ: for a design with a closed-loop mode next to a lossless
    compensator resonance (p(c,s(k1,b1),s(k2,p(k3,b2))) in the ≤ 6 run: Re λ −0.0011
    against +0.0012 at 151.6 rad/s) the two verdicts disagree.  Then the next stable
    starts' optima, best J first, are re-evaluated instead of failing the family.
    Returns ``((z, num, den, evaluation) or None, rejected)``.
    """
    stable = sorted((r for r in records if r.get("stable") and r.get("J") is not None),
                    key=lambda r: r["J"])
    candidates = [z_best] + [fam.target.z_from(r["params"]) for r in stable]
    tried: list[np.ndarray] = []
    rejected: list[dict] = []
    for z in candidates[:EXACT_CANDIDATES]:
        if any(np.array_equal(z, t) for t in tried):
            continue
        tried.append(z)
        num, den = exact.admittance(z)          # the network's own polynomial arithmetic
        Y = fam.target.response(z[None, :], fam.fr.omega)[0]
        ev = evaluate_admittance(num, den, Y, fam.problem, criterion="Jf")
        if ev.stable and math.isfinite(ev.J):
            return (z, num, den, ev), rejected
        rejected.append({"params": fam.target.params(z), "J": float(ev.J),
                         "worst_real_part": float(ev.stability.worst_real_part),
                         "clause": ev.stability.clause, "margin": float(ev.stability.margin)})
    return None, rejected


def _result(fam: _Family, exact: Parameterisation, best: tuple[float, np.ndarray] | None,
            records: list[dict], elapsed: float) -> dict[str, Any]:
    """The search outcome of the best design, its J and stability re-evaluated exactly."""
    from synth.search.methods import outcome_from_result

    detail = {"active_trims": len(fam.active), "full_checks": fam.full_checks + 1}
    if best is None:
        z = fam.target.z_from(records[0]["params"]) if records else None
        d = {"J": None, "stable": False, "starts": records, "elapsed_s": elapsed,
             "params": fam.target.params(z) if z is not None else {}, "worst": {}}
        return outcome_from_result(d | detail, method="sqp-active-set")
    verified, rejected = _exactly_verified(fam, exact, best[1], records)
    if rejected:
        detail["exact_rejected"] = rejected
    if verified is None:
        d = {"J": None, "stable": False, "starts": records, "elapsed_s": elapsed,
             "params": fam.target.params(best[1]), "worst": {}}
        return outcome_from_result(d | detail, method="sqp-active-set")
    z, num, den, ev = verified
    d = {"network": fam.target.label, "criterion": "Jf", "params": fam.target.params(z),
         "J": float(ev.J), "worst": dict(ev.worst), "stable": True, "starts": records,
         "elapsed_s": elapsed, "admittance": {"num": num.tolist(), "den": den.tolist()}}
    return outcome_from_result(d | detail, method="sqp-active-set")
