"""The search's J_f optimiser: multi-start SQP with constraint generation over the trims.

:func:`optimize_active_set` screens starts by the batched J_f, solves each on a small set
of active trims shared by the starts of one network (pass 1: J_f alone; pass 2: the
stability stage, :func:`synth.design.multistart.run_start`), prunes starts that cannot
win, and takes parent starts from the runner.  The steps and why they are sound are in
``docs/design_notes.md``, "The search's J_f optimiser".  Whatever the heuristics do, the
design returned is re-evaluated exactly (:func:`synth.design.criteria.evaluate_admittance`
on all 560 × 100 pairs and 560 closed loops) and that verdict is what is stored.  J_t
searches use :func:`synth.search.methods.optimize_sqp`.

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

from synth.design.active_trims import ActiveTrims, GridCheck, check_grid, solve_on_active_trims
from synth.design.criteria import evaluate_admittance
from synth.design.epigraph import Z_BOUNDS, EpigraphProblem
from synth.design.multistart import jf_scores, run_start, screen_starts
from synth.design.parameterization import MATCH_FREQUENCY, Parameterization, design_target
from synth.design.problem import DesignProblem, as_problem, fr_rows
from synth.design.stability_rule import StabilityRule
from synth.lti import FrequencyResponseSet, ModelGrid
from synth.networks import Network
from synth.search.compiled import fast_target
from synth.search import methods

#: Random candidates screened by J_f per random start kept (as the full SQP does).
POOL_PER_START = 16
#: Trims that start a family's active set: the worst of the best start by J_f.
INITIAL_ACTIVE = 8
#: Trims within this relative distance of the worst J_m join the set with the violators
#: (they are about to become active; adding them early saves rounds).
NEAR_RTOL = 0.02
#: Relaxed-solve / full-check rounds per start.
MAX_ROUNDS = 6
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
class _Family:
    """State shared by the starts of one family: the plant, the epigraph problem and the
    active trims (shared by every start, so later starts usually need one check)."""

    target: Parameterization
    problem: DesignProblem
    max_iter: int
    trims: ActiveTrims = field(default_factory=ActiveTrims)
    full_checks: int = 0
    #: J_f-only relaxed optima already followed (a start reaching one again is a repeat)
    seen: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.epigraph = EpigraphProblem(self.target, self.problem, "Jf")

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

    @property
    def active(self) -> set[int]:
        """Every trim with a constraint in the relaxed problems."""
        return self.trims.jf | self.trims.stability

    def jf_per_trim(self, z: np.ndarray) -> np.ndarray:
        """max over frequencies of W/|1 + jωYG| for every trim (all 560 × 100 pairs)."""
        return self.epigraph.jf_all(z)

    def check(self, z: np.ndarray) -> GridCheck:
        """J_f on every pair and the rule on every trim (the active stability trims first:
        if one fails, the others are not computed)."""
        out = check_grid(self.target, self.problem, z, trims=self.trims)
        self.full_checks += out.complete
        return out


def fr_subset(fr: FrequencyResponseSet, index) -> FrequencyResponseSet:
    """The responses of the trims at ``index`` (same frequencies and version)."""
    return fr_rows(fr, np.asarray(index))


def screened_starts(target: Parameterization, problem: DesignProblem,
                    rng: np.random.Generator, n_starts: int, spread: float = 10.0
                    ) -> list[tuple[str, np.ndarray, float]]:
    """(label, z, J_f) of the hand start and the ``n_starts`` best distinct random
    candidates of a pool of ``POOL_PER_START·n_starts``, best J_f first (no eigenvalues):
    :func:`synth.design.multistart.screen_starts`."""
    return screen_starts(target, problem, "Jf", rng, n_starts, spread=spread,
                         pool_size=POOL_PER_START * n_starts, include_hand=True,
                         prefer_stable=False)


def _solve_start(fam: _Family, label: str, z0: np.ndarray, best_J: float | None,
                 constrained: bool = False, fresh_trims: bool = False) -> dict[str, Any]:
    """One start (see the module docstring).

    Pass 1 (``constrained`` False): J_f alone by constraint generation over the family's
    trims, each round's point judged by the rule on every trim; an unstable optimum is
    "deferred".  The stability stage: :func:`synth.design.multistart.run_start` with the
    family's trims (``fresh_trims``: its own, as SQP runs a start).  A relaxed optimum no
    better than ``best_J`` ends the start: more constraints can only raise it."""
    epi = fam.epigraph
    if constrained:
        epi.incumbent = best_J
        out = run_start(epi, label, z0, fam.max_iter, trims=None if fresh_trims else fam.trims)
        z = fam.target.z_from(out.params)
        if not out.stable or out.J is None:
            return {"status": "unstable on the active trims", "rounds": out.rounds, "z": z}
        return {"status": "converged", "rounds": out.rounds, "z": z, "J": float(out.J),
                "relaxed_J": float(out.J)}
    epi.enforce_stability = False
    epi.t0 = max(float(epi.jf_all(z0).max()), 1e-9)

    def stop(rounds: int, z: np.ndarray, relaxed_J: float) -> str | None:
        if rounds == 1:
            if fam.repeats(z):
                return "repeat (an earlier start's optimum)"
            fam.seen.append(z)
        if best_J is not None and relaxed_J >= best_J * (1 - PRUNE_RTOL):
            return "pruned (relaxed J no better than the best)"
        return None

    res = solve_on_active_trims(epi, np.append(z0, 1.0), fam.max_iter, fam.trims,
                                check_stability=True, stop_when_unstable=True,
                                near_rtol=NEAR_RTOL, max_rounds=MAX_ROUNDS, stop=stop)
    if res.check is not None:
        fam.full_checks += res.check.complete
    out = {"rounds": res.rounds, "z": res.z, "relaxed_J": res.relaxed_J}
    if res.status.startswith("stopped: "):
        return out | {"status": res.status[len("stopped: "):]}
    if res.status == "unstable":
        return out | {"status": "deferred"}
    stable = res.check is not None and res.check.complete and res.check.stable
    if res.status == "converged" and stable:
        return out | {"status": "converged", "J": res.check.J}
    return out | {"status": "round limit" + (" (stable)" if stable else ""),
                  "J": res.check.J if stable else None}


def parent_starts(target: Parameterization, problem: "DesignProblem | FrequencyResponseSet",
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


def _scores(target: Parameterization, problem: DesignProblem, cands: np.ndarray) -> np.ndarray:
    """J_f of each candidate on all pairs (inf where Y is not finite)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        Y = target.response(cands, problem.fr.omega)
    score = np.full(len(cands), np.inf)
    ok = np.all(np.isfinite(Y), axis=1)
    if ok.any():
        score[ok] = jf_scores(target, problem, cands[ok])[0]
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
        return methods.optimize_sqp(subject, grid, fr, criterion=criterion, seed=seed,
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
    fam.trims.jf = set(np.argsort(-fam.jf_per_trim(first), kind="stable")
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

    def run(label: str, z0: np.ndarray, score: float, constrained: bool,
            fresh_trims: bool = False) -> dict[str, Any]:
        nonlocal best
        t0 = time.perf_counter()
        out = _solve_start(fam, label, z0, None if best is None else best[0], constrained,
                           fresh_trims)
        # only these statuses carry a whole-grid verdict made at out["z"] itself
        ok = out["status"] in ("converged", "round limit (stable)")
        if ok and (best is None or out["J"] < best[0]):
            best = (out["J"], out["z"])
        records.append({"label": label + (" (stability stage)" if constrained else ""),
                        "start": target.params(z0), "start_J_f": score,
                        "status": out["status"], "rounds": out["rounds"],
                        "relaxed_J": out.get("relaxed_J"),
                        "J": out["J"] if ok else None, "stable": bool(ok),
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
    # the study's hand start (SC-1 … SC-4's structures) as SQP runs it, from itself, on
    # the family's trims and on its own, whatever the passes made of it: a study
    # structure's result is then never worse than SQP's from the same start.  On plant v3
    # s(k,c,b)'s hand start was pruned in pass 1 (its relaxed J above the parents'
    # 106.8) and SQP's 39.67 from it was never seen; SC-4's did best on the shared
    # trims (48.55, SQP 54.59)
    done = {r["label"] for r in records}
    for label, z0, score in starts:
        if label.startswith("hand"):
            if f"{label} from its start (stability stage)" not in done:
                run(label + " from its start", z0, score, True)
            run(label + " from its start, own trims", z0, score, True, fresh_trims=True)
    return _result(fam, exact, best, records, time.perf_counter() - t_begin)


#: Most designs re-evaluated exactly when the best one fails its exact verdict.
EXACT_CANDIDATES = 5


def _exactly_verified(fam: _Family, exact: Parameterization, z_best: np.ndarray,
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


def _result(fam: _Family, exact: Parameterization, best: tuple[float, np.ndarray] | None,
            records: list[dict], elapsed: float) -> dict[str, Any]:
    """The search outcome of the best design, its J and stability re-evaluated exactly."""
    detail = {"active_trims": len(fam.active), "full_checks": fam.full_checks + 1}
    if best is None:
        z = fam.target.z_from(records[0]["params"]) if records else None
        d = {"J": None, "stable": False, "starts": records, "elapsed_s": elapsed,
             "params": fam.target.params(z) if z is not None else {}, "worst": {}}
        return methods.outcome_from_result(d | detail, method="sqp-active-set")
    verified, rejected = _exactly_verified(fam, exact, best[1], records)
    if rejected:
        detail["exact_rejected"] = rejected
    if verified is None:
        d = {"J": None, "stable": False, "starts": records, "elapsed_s": elapsed,
             "params": fam.target.params(best[1]), "worst": {}}
        return methods.outcome_from_result(d | detail, method="sqp-active-set")
    z, num, den, ev = verified
    d = {"network": fam.target.label, "criterion": "Jf", "params": fam.target.params(z),
         "J": float(ev.J), "worst": dict(ev.worst), "stable": True, "starts": records,
         "elapsed_s": elapsed, "admittance": {"num": num.tolist(), "den": den.tolist()}}
    return methods.outcome_from_result(d | detail, method="sqp-active-set")
