"""The convex method's orchestration: :func:`optimize_convex` and its starts.

Builds the starts (given, SQP warm start, damper scan, small networks, random PR
functions), screens them, runs the best to convergence with
:mod:`synth.design.convex.iterative` / :mod:`~synth.design.convex.structured`, and
verifies the winner with the criteria module and the exact PR test.
"""


from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any, Sequence

import numpy as np

from synth.design.convex.families import FAMILY_NAMES, DesignFamily, network_family, pr_family
from synth.design.convex.iterative import (
    ConvexRun, ConvexSettings, StepRecord, problem_for, run_convex, screen_starts,
)
from synth.design.convex.starts import (
    SIZES, StabilityScreen, Start, as_admittance, embed, network_starts, pick_starts,
    polish_network_starts, random_pr_starts,
)
from synth.design.convex.structured import run_structured
from synth.design.criteria import (
    evaluate_admittance, jf_from_response, normalize_criterion, stability,
)
from synth.design.parameterization import design_target, hand_start
from synth.design.problem import DesignProblem, as_problem
from synth.design.sqp import optimize_network
from synth.design.stability_rule import StabilityRule
from synth.errors import InfeasibleError, ParameterError
from synth.lti import FrequencyResponseSet, ModelGrid
from synth.networks import HAND_DESIGNS, named_network, parse
from synth.networks.named import NAMED_NETWORKS
from synth.pr import is_positive_real

__all__ = ["ConvexResult", "DamperScan", "optimize_convex", "damper_scan", "best_damper",
           "family_for"]


@dataclass(frozen=True)
class ConvexResult:
    """Best design found by the convex method.

    Attributes
    ----------
    network : str
        The design family: ``"SC-2"`` … ``"SC-4"``, ``"SC-5"`` (PR degree 2) or
        ``"PR degree n"``.
    numerator : numpy.ndarray
        Physical admittance numerator coefficients, highest power first (Y in N·m·s/rad).
    denominator : numpy.ndarray
        Denominator coefficients, highest power first.
    J : float
        J_f from the criteria module (dimensionless).
    worst : dict
        Where J_f is attained: ``{"roll_deg", "speed", "omega"}`` (deg, m/s, rad/s).
    stable : bool
        The stability rule's verdict from the criteria module.
    params : dict[str, float] or None
        Element values (k N·m/rad, c N·m·s/rad, b kg·m²) for a fixed-structure family,
        else None.
    starts : list[dict]
        Per start: ``{"J_start", "J", "steps", "time_s", "stop"}``.
    steps : list[StepRecord]
        The step log of the best run.
    time_s : float
        Wall time of the whole method (s).
    detail : dict, optional
        Further information (the SQP comparison, the damper scan, …).
    """

    network: str
    numerator: np.ndarray
    denominator: np.ndarray
    J: float
    worst: dict
    stable: bool
    params: dict[str, float] | None
    starts: list[dict]
    steps: list[StepRecord]
    time_s: float
    detail: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Same keys as the SQP path ("network", "params", "J", "worst", "starts",
        "admittance" {"num", "den"}) plus "numerator"/"denominator" (the same
        coefficients, as ``synth bound`` prints them), the method, the step log and
        ``comparison``: {"convex": {"J", "time_s"}, "sqp": {"J", "time_s", ...},
        "convex_not_worse"} when an SQP warm start was computed or given (else only
        "convex")."""
        return {
            "network": self.network, "method": "convex", "criterion": "Jf",
            "params": self.params, "J": self.J, "worst": self.worst, "stable": self.stable,
            "numerator": self.numerator.tolist(), "denominator": self.denominator.tolist(),
            "admittance": {"num": self.numerator.tolist(), "den": self.denominator.tolist()},
            "starts": self.starts, "time_s": self.time_s,
            "steps": [s.to_dict() for s in self.steps], "detail": self.detail,
            "comparison": self.detail.get("comparison"),
        }


def family_for(network: Any = None, order: int | None = None) -> DesignFamily:
    """The searched family: ``order`` → all PR of that degree; "SC-5" → order 2; SC-2…4.

    Parameters
    ----------
    network : str or Network, optional
        SC-2 … SC-5, or a network equal to one of SC-2 … SC-4.
    order : int, optional
        A McMillan degree instead of a network.

    Returns
    -------
    DesignFamily
        The searched family.

    Raises
    ------
    ParameterError
        For both or neither argument, or an unsupported network.
    """
    if order is not None:
        if network not in (None, ""):
            raise ParameterError("give either a network or --order, not both")
        return pr_family(int(order))
    if network is None:
        raise ParameterError("the convex method needs a network (SC-2 … SC-5) or an order")
    name = str(network).strip()
    if name.upper().replace("_", "-") in ("SC-5", "SC5"):
        return pr_family(2)
    try:
        key = network_family(name).name
        return network_family(key)
    except ParameterError:
        pass
    try:                       # a network string equal (up to relabelling) to SC-2 … SC-4
        net = parse(name) if isinstance(network, str) else network
        for key in FAMILY_NAMES:
            if str(parse(NAMED_NETWORKS[key]).canonical()) == str(net.canonical()):
                return network_family(key)
    except Exception:          # parse errors re-raised below with the supported list
        pass
    raise ParameterError(f"the convex method supports SC-2, SC-3, SC-4, SC-5 and --order N; "
                         f"{name!r} is none of them (use --method sqp)")


@dataclass(frozen=True)
class DamperScan:
    """Outcome of the pure-damper scan.

    Attributes
    ----------
    c : float
        The best stabilising damper (N·m·s/rad), or, if none stabilises, the least unstable
        one (a natural size for other starts).
    J : float
        Its J_f (dimensionless; inf if no damper stabilises).
    stable : bool
        Whether a scanned damper satisfies the stability rule.
    tried : int
        Dampers checked.
    c_range : (float, float)
        The scanned range of dampers (N·m·s/rad).
    """

    c: float
    J: float
    stable: bool
    tried: int
    c_range: tuple[float, float]


def damper_scan(grid: "ModelGrid | DesignProblem", fr: FrequencyResponseSet | None = None,
                gamma: float | None = None,
                road: str | None = None, count: int = 61,
                rule: StabilityRule | None = None) -> DamperScan:
    """The best stabilising pure damper on a log scan, refined once (never raises).

    The scan spans 10⁻² … 10² times c₀ = 1/median|jωG| over the design band (a damper of
    the size of the plant's own steer impedance).  J_f of all scanned dampers is computed
    in one batched call; eigenvalues are computed in increasing J_f until the first
    stable damper, which is therefore the best stabilising one on the scan.

    Parameters
    ----------
    grid : ModelGrid or DesignProblem
        The plant's linear models, one per trim; a DesignProblem brings its own
        responses, γ, road and rule.
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` on the design frequencies (not needed with a
        DesignProblem).
    gamma : float, optional
        J_f's Nyquist weight γ (default 16).
    road : str, optional
        ``"wheelbase"`` (both wheels, the rear delayed by wheelbase/speed; the
        default) or ``"front"``.
    count : int, optional
        Dampers on the log scan.
    rule : StabilityRule, optional
        The stability rule (default ``DEFAULT_RULE``, docs/stability_rule.md).

    Returns
    -------
    DamperScan
        The best stabilising damper (N·m·s/rad) and its J_f, or the least unstable one.
    """
    design = as_problem(grid, fr, gamma, road, rule)
    fr = design.fr
    c0 = 1.0 / float(np.median(np.abs(1j * fr.omega[None, :] * fr.G)))
    grid_c = c0 * np.geomspace(1e-2, 1e2, count)
    best: tuple[float, float] | None = None
    least = (np.nan, np.inf)           # (c, −margin) of the least unstable damper
    tried = 0
    screen = StabilityScreen(design)
    for _ in range(2):
        J = np.atleast_1d(jf_from_response(grid_c[:, None] * np.ones(fr.omega.size),
                                           design).J)
        found = None
        for i in np.argsort(J, kind="stable"):
            tried += 1
            st = None
            if screen.small is not None:      # the cheap check on the sentinel trims first
                st = stability(screen.small, [grid_c[i]], [1.0])
            if st is None or st.stable:
                st = stability(design, [grid_c[i]], [1.0])
            if st.stable:
                found = (float(grid_c[i]), float(J[i]))
                break
            if -st.margin < least[1]:
                least = (float(grid_c[i]), float(-st.margin))
            if best is not None and tried > 2 * count:
                break                  # refinement: the coarse optimum stays the answer
        if found is not None and (best is None or found[1] < best[1]):
            best = found
        if best is None:
            break
        step = (grid_c[1] / grid_c[0]) if grid_c.size > 1 else 2.0
        grid_c = best[0] * np.geomspace(1 / step, step, 21)
    span = (float(c0 * 1e-2), float(c0 * 1e2))
    if best is None:
        return DamperScan(least[0], np.inf, False, tried, span)
    return DamperScan(best[0], best[1], True, tried, span)


def best_damper(grid: "ModelGrid | DesignProblem", fr: FrequencyResponseSet | None = None,
                gamma: float | None = None,
                road: str | None = None, count: int = 61,
                rule: StabilityRule | None = None) -> tuple[float, float]:
    """(c, J_f) of the best stabilising pure damper (see :func:`damper_scan`).

    Raises InfeasibleError if no scanned damper stabilises the grid.

    Parameters
    ----------
    grid : ModelGrid or DesignProblem
        The plant's linear models, one per trim; a DesignProblem brings its own
        responses, γ, road and rule.
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` on the design frequencies (not needed with a
        DesignProblem).
    gamma : float, optional
        J_f's Nyquist weight γ (default 16).
    road : str, optional
        ``"wheelbase"`` (both wheels, the rear delayed by wheelbase/speed; the
        default) or ``"front"``.
    count : int, optional
        Dampers on the log scan.
    rule : StabilityRule, optional
        The stability rule (default ``DEFAULT_RULE``, docs/stability_rule.md).

    Returns
    -------
    tuple of float
        (c in N·m·s/rad, J_f).

    Raises
    ------
    InfeasibleError
        If no scanned damper stabilises the grid.
    """
    scan = damper_scan(grid, fr, gamma, road, count, rule)
    if not scan.stable:
        raise InfeasibleError(f"no pure damper on the scan ({scan.tried} values, c in "
                              f"{scan.c_range[0]:.3g} … {scan.c_range[1]:.3g} N·m·s/rad) "
                              "stabilises the grid; pass a stabilising start")
    return scan.c, scan.J


def optimize_convex(network: Any = None, grid: ModelGrid | None = None,
                    fr: FrequencyResponseSet | None = None, criterion: str = "Jf", *,
                    order: int | None = None, starts: Sequence[Any] = (),
                    gamma: float | None = None, road: str | None = None,
                    restarts: int | None = None, settings: ConvexSettings | None = None,
                    sqp: Any = "auto", seed: int = 0,
                    rule: StabilityRule | None = None) -> ConvexResult:
    """Minimise J_f over a family of PR admittances by iterative convex approximation.

    ``network``: "SC-2", "SC-3", "SC-4" (fixed structure), "SC-5" (all PR biquadratics),
    or None with ``order`` = n (all PR admittances of McMillan degree ≤ n).

    Starts (every one must be PR, in the family and stabilising; the others are logged
    and skipped):

    * ``starts``: the caller's, each a (num, den) pair (physical coefficients, highest
      power first) or a (network, values) pair (:func:`~synth.design.convex.starts.
      as_admittance`); always run.
    * ``sqp``: the SQP result to warm-start from — an
      :class:`~synth.design.sqp.OptimizationResult` or its ``to_dict()`` is used as given;
      "auto" (default) computes it where it is cheap, for SC-2 … SC-4, with
      :func:`synth.design.sqp.optimize_network` (its default starts, ``n_random=0``: seconds
      each on the shipped plant); "run" computes it for SC-5 too (SC-5's SQP
      first optimises nine boundary networks, minutes on the shipped plant); None skips
      it.  Always run to convergence.  Its J and time are reported next to the convex
      method's (``detail["sqp"]``, ``comparison``).
    * generated: the best pure damper (if one stabilises) written in the family; for
      fixed structures the study's hand design and spread members (all 18 screened,
      ``restarts`` + 1 kept, default 17); for the PR family the small networks of
      :mod:`synth.design.convex.starts` at spread corners (boundary structures: poles
      and zeros at 0 and ∞) — the best few with their element values optimised first
      (:func:`~synth.design.convex.starts.polish_network_starts`: batched J_f, checked
      by eigenvalues; this is what takes a cold SC-5 run on the shipped plant to the
      SQP optimum's basin, 24.09 instead of 25.69) —, seeded random PR starts
      (``seed``) and, for degree 2, notch-like biquadratics — the polished networks
      first, then screened by :func:`~synth.design.convex.starts.pick_starts`, to
      ``restarts`` + 1 stabilising ones (default 3) —, plus one notch-like and one
      random PR start if none was among them: the starts with the lowest J_f can all
      lie in one basin (on the 560-trim synthetic plant the polished networks and the
      damper all end at J_f 28.13, the notch and random starts at SQP's 25.33).

    Every start runs ``settings.screen_steps`` steps and the ``settings.keep`` best continue
    to convergence (the given and SQP starts always continue); since no run increases
    J_f, the result is never worse than any start that is run, in particular the SQP
    result.  Raises InfeasibleError naming what was tried when no start stabilises.
    Only ``criterion="Jf"`` is convex here.

    Parameters
    ----------
    network : str or Network, optional
        "SC-2", "SC-3", "SC-4" (fixed structure) or "SC-5" (all PR biquadratics);
        None with ``order``.
    grid : ModelGrid or DesignProblem
        The plant's linear models, one per trim; a DesignProblem brings its own
        responses, γ, road and rule.
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` on the design frequencies (not needed with a
        DesignProblem).
    criterion : str, optional
        Only ``"Jf"`` is convex here.
    order : int, optional
        McMillan degree n: all PR admittances of degree ≤ n.
    starts : sequence, optional
        Extra starts, (num, den) or (network, values) pairs; always run.
    gamma : float, optional
        J_f's Nyquist weight γ (default 16).
    road : str, optional
        ``"wheelbase"`` (both wheels, the rear delayed by wheelbase/speed; the
        default) or ``"front"``.
    restarts : int, optional
        Generated starts kept after screening, minus one.
    settings : ConvexSettings, optional
        Step and stopping settings of the convex method.
    sqp : str, OptimizationResult, dict or None, optional
        The SQP warm start: "auto", "run", "hand", a result, or None.
    seed : int, optional
        Seed of the random PR starts.
    rule : StabilityRule, optional
        The stability rule (default ``DEFAULT_RULE``, docs/stability_rule.md).

    Returns
    -------
    ConvexResult
        The best verified design (physical coefficients, highest power first).

    Raises
    ------
    InfeasibleError
        When no start is admissible.
    ParameterError
        For a bad network, order or criterion.
    """
    if grid is None:
        raise ParameterError("optimize_convex needs the model grid and its frequency responses")
    design = as_problem(grid, fr, gamma, road, rule)
    if design.fr is None:
        raise ParameterError("optimize_convex needs the model grid and its frequency responses")
    if normalize_criterion(criterion) != "Jf":
        raise ParameterError("the convex method minimises J_f only; J_t stays with "
                             "--method sqp (see synth.design.convex.bound, 'J_t')")
    family = family_for(network, order)
    settings = settings or ConvexSettings()
    if restarts is None:
        restarts = 17 if family.fixed_structure else 2
    if family.fixed_structure:
        settings = replace(settings, keep=max(settings.keep, 2))
    sqp_info, sqp_starts = sqp_warm_start(family, design, sqp)
    t0 = time.perf_counter()
    prob = problem_for(design, family, settings)
    given = [as_admittance(s) for s in starts] + sqp_starts
    generated, tried, classes = generated_starts(family, design, prob, restarts, seed)
    try:
        result = best_of_runs(family, design, given + generated, settings, prob, t0,
                              always=len(given), classes=[""] * len(given) + classes)
    except InfeasibleError as exc:
        raise InfeasibleError(f"no stabilising start for {family.name} degree "
                              f"{family.degree}: {exc}; tried {len(given)} given/SQP "
                              f"start(s) and {tried}") from None
    return with_sqp_comparison(result, sqp_info)


def sqp_warm_start(family: DesignFamily, design: DesignProblem, sqp: Any
                   ) -> tuple[dict | None, list]:
    """({"J", "time_s", "stable", "source"}, [(num, den)]) of the SQP warm start.

    ``sqp``: "auto" (SC-2 … SC-4: SQP with its default starts), "run" (also SC-5),
    "hand" (SQP from the hand start alone, SC-5 too), a result object or dictionary
    with the admittance coefficients, or None.  An SQP result that is not
    stable is reported but not used as a start.
    """
    if sqp is None or sqp is False:
        return None, []
    if isinstance(sqp, str):
        if sqp not in ("auto", "run", "hand"):
            raise ParameterError(f"sqp must be 'auto', 'run', 'hand', None or an SQP result, "
                                 f"got {sqp!r}")
        if not family.fixed_structure and (family.degree != 2 or sqp == "auto"):
            return None, []            # SC-5's SQP is not cheap; no SQP of a general degree
        name = family.name if family.fixed_structure else "SC-5"
        # "hand": the hand start alone (SC-5's default starts add nine network optima)
        starts = [hand_start(design_target(name))[1]] if sqp == "hand" else None
        t = time.perf_counter()
        res = optimize_network(name, design, criterion="Jf", starts=starts, n_random=0,
                               raise_if_infeasible=False)
        sqp, source = res.to_dict(), (f"computed (synth.design.sqp, "
                                      f"{'hand start only' if starts else 'default starts'}, "
                                      "n_random=0)")
        sqp["elapsed_s"] = time.perf_counter() - t
    else:
        sqp = sqp.to_dict() if hasattr(sqp, "to_dict") else dict(sqp)
        source = "given"
    coeffs = sqp.get("admittance") or sqp.get("coefficients")
    elapsed = sqp.get("elapsed_s", (sqp.get("timing") or {}).get("elapsed_s"))
    info = {"J": sqp.get("J"), "stable": bool(sqp.get("stable")), "time_s": elapsed,
            "source": source, "params": sqp.get("params")}
    if not info["stable"] or not coeffs:
        return info, []
    return info, [(np.asarray(coeffs["num"], float), np.asarray(coeffs["den"], float))]


def with_sqp_comparison(result: "ConvexResult", sqp_info: dict | None) -> "ConvexResult":
    """``result`` with the SQP warm start's J and time next to the convex method's."""
    comparison = {"convex": {"J": result.J, "time_s": result.time_s}}
    if sqp_info is not None:
        comparison["sqp"] = {k: sqp_info[k] for k in ("J", "time_s", "stable", "source")}
        if sqp_info["stable"] and sqp_info["J"] is not None:
            comparison["convex_not_worse"] = bool(result.J <= sqp_info["J"] * (1 + 1e-9))
    return replace(result, detail={**result.detail, "sqp": sqp_info,
                                   "comparison": comparison})


def generated_starts(family: DesignFamily, design: DesignProblem, prob: Any, restarts: int,
                     seed: int, cache: dict | None = None, extra_classes: bool = True
                     ) -> tuple[list[tuple[np.ndarray, np.ndarray]], str, list[str]]:
    """The method's own starts (see :func:`optimize_convex`), a sentence saying what
    was tried (for the error message when none stabilises), and each start's class:
    ``"notch"`` or ``"random"`` for the extra slots below, ``""`` for the others
    (:func:`best_of_runs` continues the best screened run of each named class).

    ``extra_classes``: for the PR family, one more start from each class (notch-like
    biquadratics, random PR functions) not among the ``restarts`` + 1 chosen by start
    J_f (see the comment in the code for why).

    ``cache``: a dictionary shared by calls on the same plant (the order curve's degrees):
    the damper scan and the polished small networks (whose degree is at most 2) are
    computed once and re-embedded in each degree."""
    cache = {} if cache is None else cache
    if "scan" not in cache:
        cache["scan"] = damper_scan(design)
    scan = cache["scan"]
    c = scan.c if np.isfinite(scan.c) else float(np.sqrt(np.prod(scan.c_range)))
    words = (f"the damper scan ({scan.tried} dampers, c in {scan.c_range[0]:.3g} … "
             f"{scan.c_range[1]:.3g} N·m·s/rad: "
             + (f"best c = {scan.c:.4g}, J_f = {scan.J:.4g})" if scan.stable
                else "none stabilises)"))
    damper = damper_starts(family, c, prob.omega_s, 1) if scan.stable else []
    if family.fixed_structure:
        spread = family.spread_members(c, prob.omega_s)
        hand = screen_starts(prob, family, hand_starts(family), 2)
        chosen = hand + screen_starts(prob, family, damper + spread, restarts + 1)
        return chosen, (words + f", the hand design and {len(spread)} spread "
                        f"{family.name} members ({len(chosen)} admissible)"), [""] * len(chosen)
    cands = [Start(n, d, "damper", "best damper") for n, d in damper]
    # without a stabilising damper stabilising starts are rare: spread the size as well,
    # draw more random ones and check every candidate (eigenvalues) until enough are found
    if scan.stable:
        nets = network_starts(family.degree, c, prob.omega_s, sizes=SIZES)
    else:                     # the least unstable damper sets the size; a finer grid
        nets = network_starts(family.degree, c, prob.omega_s,
                              corners=np.geomspace(0.05, 2.0, 9),
                              sizes=np.geomspace(0.5, 2.0, 5))
    # the small networks' own optima first (they reach the basins next to the boundary
    # structures; see polish_network_starts), then diverse screened candidates
    key = ("polished", min(family.degree, 2), restarts)
    if key not in cache:
        cache[key] = polish_network_starts(design, nets, restarts + 1, family.degree,
                                           prob.omega_s, networks=max(3, restarts + 1))
    polished, plog = cache[key]
    polished = [replace(p, num=a, den=b) for p in polished
                for a, b in [embed(p.num, p.den, family.degree, prob.omega_s, False)]]
    notches = [Start(*embed(n, d, family.degree, prob.omega_s, False), f"notch {i}", "notch")
               for i, (n, d) in enumerate(family.spread_members(c, prob.omega_s))]
    randoms = random_pr_starts(family.degree, c, prob.omega_s, 24 if scan.stable else 96,
                               seed)
    cands += nets + notches + randoms
    left = [s for s in cands if s.group not in {p.group for p in polished}]
    picked, log = pick_starts(design, left, restarts + 1 - len(polished),
                              exhaustive=not scan.stable)
    picked = polished + picked
    if scan.stable and not any(p.group == "damper" for p in picked):
        picked = picked[:restarts] + [cands[0]]        # keep the damper: the safe start
    # Every class of start not yet represented — the notch-like biquadratics, the random
    # PR functions — gets one slot of its own besides.  J_f at a start does not predict
    # where a run ends: on the 560-trim synthetic plant the polished networks (start J_f
    # 33.3 … 34.1) and the damper all end in a local optimum at 28.13, while a notch
    # start (J_f 39.9) or a random one (J_f 99) reaches SQP's 25.33; with all slots
    # filled by start J_f those were never run.  The screening steps (best_of_runs) then
    # choose by the convex method's own progress.
    classes = [""] * len(picked)
    for name, group in (("notch", notches), ("random", randoms)) if extra_classes else ():
        if {id(p) for p in picked} & {id(g) for g in group}:
            continue
        one, more = pick_starts(design, group, 1, exhaustive=not scan.stable)
        picked += one
        classes += [name] * len(one)
        for k in ("candidates", "checked", "admissible"):
            log[k] += more[k]
    words += (f", {plog['networks']} small networks' element values optimised "
              f"({plog['admissible']} stabilising), {log['candidates']} network/random PR "
              f"candidates in {log['groups']} groups ({log['checked']} checked by "
              f"eigenvalues, {log['admissible']} admissible)")
    return [(p.num, p.den) for p in picked], words, classes


def hand_starts(family: DesignFamily) -> list[tuple[np.ndarray, np.ndarray]]:
    """The study's published hand design of a fixed-structure family (SC-3 lead network,
    SC-4 notch), as (num, den).  Not added to the PR family by default (they cost two
    screening runs and the SC-5 time budget is 10 s); pass them as ``starts`` instead."""
    if not family.fixed_structure or family.name not in HAND_DESIGNS:
        return []
    return [named_network(family.name).admittance(HAND_DESIGNS[family.name])]


def damper_starts(family: DesignFamily, c: float, omega_s: float, restarts: int
                  ) -> list[tuple[np.ndarray, np.ndarray]]:
    """The damper c written in the family; for the PR family with ``restarts`` + 1
    spreads of the (cancelling) padding roots around ω_s."""
    if family.fixed_structure or family.degree == 0:
        return [family.damper_like(c, omega_s)]
    out = []
    for spread in np.geomspace(2.0, 6.0, restarts + 1):
        roots = omega_s * np.geomspace(1 / spread, spread, family.degree)
        den = np.real(np.poly(-roots))
        out.append((c * den, den))
    return out


def best_of_runs(family: DesignFamily, design: DesignProblem,
                 starts: list[tuple[np.ndarray, np.ndarray]], settings: ConvexSettings,
                 prob: Any, t0: float, always: int = 0,
                 classes: Sequence[str] | None = None) -> ConvexResult:
    """Screen every start for ``settings.screen_steps`` steps, continue the
    ``settings.keep`` best, the first ``always`` (given / SQP starts: the guarantee
    "never worse than a given start" needs them run) and the best of each named class
    in ``classes`` (one name per start, "" for none) to convergence, return the best
    verified run.

    Why the classes: a few screening steps do not predict where a run ends either.  On
    plant v3 the notch start screens at J_f 51.5 after 4 steps, behind the damper-like
    starts' 38.26, and then goes on to SQP's 37.27 in 19 steps; chosen by the screened
    J_f alone it was never continued."""
    def runner(start, how: ConvexSettings) -> ConvexRun:
        if family.fixed_structure:
            return run_structured(prob, family, start, how)
        return run_convex(prob, family, start, how)

    screen = replace(settings, max_steps=settings.screen_steps)
    runs: list[tuple[ConvexRun, int]] = []
    log: list[dict] = []
    for k, (num, den) in enumerate(starts):
        try:
            run = runner((num, den), screen)
        except InfeasibleError as exc:
            log.append({"error": f"start {k}: {exc}"})
            continue
        runs.append((run, len(log)))
        log.append({"J_start": run.J_start, "J_screen": run.J, "J": run.J,
                    "steps": len(run.steps), "time_s": run.time_s, "stop": run.stop_reason})
    if not runs:
        raise InfeasibleError("no start was admissible (PR and stabilising): "
                              + "; ".join(e.get("error", "") for e in log))
    forced = [item for item in runs if item[1] < always]
    runs.sort(key=lambda item: item[0].J)
    chosen = runs[: max(settings.keep, 1)]
    chosen += [item for item in forced if all(item[1] != c[1] for c in chosen)]
    if classes is not None:             # item[1]: the log entry, one per start, in order
        best_of_class: dict[str, tuple[ConvexRun, int]] = {}
        for item in runs:                                   # sorted: the first is the best
            if classes[item[1]]:
                best_of_class.setdefault(classes[item[1]], item)
        chosen += [item for item in best_of_class.values()
                   if all(item[1] != c[1] for c in chosen)]
    finals = []
    for run, i in chosen:
        if run.stop_reason.startswith("max_steps"):       # screening cut it short
            run = _chain(run, runner((run.num, run.den), settings))
        if family.fixed_structure:    # polish the block-affine result by Y / 1/Y steps
            polish = run_convex(prob, family, (run.num, run.den),
                                replace(settings, steps="alternate"))
            polish.params = family.element_values(polish.num, polish.den)
            run = _chain(run, polish)
        log[i].update(J=run.J, steps=len(run.steps), time_s=run.time_s, stop=run.stop_reason)
        finals.append(run)
    # the best run that passes verification; a run whose end the criteria module finds
    # (marginally) unstable is logged and the next one is taken — the chosen result is
    # always the verified one, never the failed one
    failures = []
    for run in sorted(finals, key=lambda r: r.J):
        try:
            result = verified_result(family, design, run, log, time.perf_counter() - t0)
        except InfeasibleError as exc:
            failures.append(f"a run ending at J_f {run.J:.6g} failed verification: {exc}")
            continue
        if failures:
            result = replace(result, detail={**result.detail, "verification_failures": failures})
        return result
    raise InfeasibleError("; ".join(failures))


def _chain(first: ConvexRun, second: ConvexRun) -> ConvexRun:
    """``second`` continued from ``first``'s end: one run with both step logs."""
    second.steps = first.steps + second.steps
    second.J_start, second.time_s = first.J_start, first.time_s + second.time_s
    return second


def verified_result(family: DesignFamily, design: DesignProblem, run: ConvexRun,
                    log: list[dict], elapsed: float) -> ConvexResult:
    """Re-evaluate ``run`` with the criteria module and the exact PR test; fail loudly.

    The internal J_f (the constraint functions of the steps) and the criteria module's
    must agree to 1e-9 relative (the same formula evaluated in a different order); for a
    fixed structure the element values are recovered and the network's admittance is
    evaluated, which must agree to 1e-6 (the family's equality relations hold to the
    solver's tolerance only).
    """
    num, den = run.num, run.den
    params = run.params or (family.element_values(num, den) if family.fixed_structure
                            else None)
    tol = 1e-9
    if params is not None:        # report the network's own admittance of those values
        params = {k: float(v) for k, v in params.items()}
        num, den = named_network(family.name).admittance(params)
        tol = 1e-6                # the family relations hold to the solver's accuracy
    ev = evaluate_admittance(num, den, None, design, criterion="Jf")
    if not ev.stable:
        raise InfeasibleError("internal error: the convex result fails the stability rule "
                              f"({ev.stability.describe()})")
    if not is_positive_real(num, den).positive_real:
        raise InfeasibleError("internal error: the convex result is not positive-real")
    if abs(ev.J - run.J) > tol * ev.J:
        raise InfeasibleError(f"internal error: J_f mismatch {run.J} vs criteria {ev.J}")
    name = family.name if family.fixed_structure else (
        "SC-5" if family.degree == 2 else f"PR degree {family.degree}")
    return ConvexResult(network=name, numerator=num, denominator=den, J=float(ev.J),
                        worst={**ev.worst, "term": ev.detail.get("term")}, stable=ev.stable,
                        params=params, starts=log, steps=run.steps, time_s=elapsed,
                        detail={"order": family.degree, "J_start": run.J_start,
                                "stop": run.stop_reason,
                                "worst_real_part": ev.stability.worst_real_part,
                                "stability": ev.stability.to_dict()})

