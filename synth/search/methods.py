"""Optimiser adapters: the design package's optimisers behind the search's task contract.

Each adapter has the signature a :class:`~synth.search.tasks.TaskConfig` optimiser needs::

    fn(network, grid, fr, *, criterion, seed, n_starts, max_iter) -> dict
        # {"J": float, "params": {name: value}, "stable": bool, "worst": dict, ...}

and is referred to by import path (so worker processes import it themselves).
:data:`METHODS` maps the CLI's ``--method`` names to those paths.
"""

from __future__ import annotations

import math
from typing import Any

from synth.design.sqp import optimize_network
from synth.errors import SynthError
from synth.lti import FrequencyResponseSet, ModelGrid
from synth.networks import Network

#: ``--method`` name → optimiser import path.  "sqp": the search's J_f optimiser,
#: multi-start SQP by constraint generation over the trims
#: (:mod:`synth.search.active_set`; J_t goes to "sqp-full"); "sqp-full": the design
#: package's multi-start SQP on every trim at every step (the reference implementation).
METHODS = {
    "sqp": "synth.search.active_set:optimize_active_set",
    "sqp-full": "synth.search.methods:optimize_sqp",
}

#: Reference design targets the search optimises alongside the families.
REFERENCE_TARGETS = ("SC-1", "SC-2", "SC-3", "SC-4", "SC-5")

#: Optimisers of the references that are not networks (used with the default methods).
SC5_OPTIMIZER = "synth.search.methods:optimize_sc5"
ORDER_OPTIMIZER = "synth.search.methods:optimize_order"


def order_target(n: int) -> str:
    """Design-target name of "every PR admittance of McMillan degree ≤ n"."""
    return f"order:{n}"


def method_path(method: str) -> str:
    """Import path of ``method`` (raises :class:`SynthError` for an unknown name)."""
    try:
        return METHODS[method]
    except KeyError:
        raise SynthError(f"unknown method {method!r}; known: {sorted(METHODS)}") from None


def optimize_sqp(subject: Network | str, grid: ModelGrid, fr: FrequencyResponseSet, *,
                 criterion: str, seed: int, n_starts: int, max_iter: int,
                 problem: Any = None) -> dict[str, Any]:
    """Multi-start SQP of the element values under the stability constraint
    (:func:`synth.design.sqp.optimize_network`: the hand start, then ``n_starts`` random
    starts from ``seed``).

    ``subject`` is a network, or a design-target name such as ``"SC-5"`` (the PR
    biquadratic, parameterised naturally).  No stable start is reported as
    ``stable=False`` rather than raised, so the search records it and moves on.
    ``problem``: the worker's DesignProblem of the plant, if held (else built).
    """
    plant = problem if problem is not None else grid
    result = optimize_network(subject, plant, fr, criterion=criterion, n_random=n_starts,
                              seed=seed, max_iter=max_iter, raise_if_infeasible=False)
    return outcome_from_result(result.to_dict(), method="sqp")


def outcome_from_result(d: dict[str, Any], method: str) -> dict[str, Any]:
    """A design result dictionary in the search contract, timings moved to ``timing``.

    Wall-clock times are the only non-deterministic part of a result; keeping them under
    ``detail["timing"]`` lets results be compared bit for bit across engines.
    """
    missing = {"J", "params", "stable"} - set(d)
    if missing:
        raise SynthError(f"the design optimiser's result lacks {sorted(missing)}")
    starts = [dict(s) for s in d.get("starts", [])]
    timing = {"elapsed_s": d.get("elapsed_s"),
              "starts_elapsed_s": [s.pop("elapsed_s", None) for s in starts]}
    out = {k: v for k, v in d.items() if k not in ("starts", "elapsed_s")}
    out.update(method=method, starts=starts, timing=timing,
               J=float("inf") if d["J"] is None else d["J"])
    return out


def optimize_sc5(subject: str, grid: ModelGrid, fr: FrequencyResponseSet, *, criterion: str,
                 seed: int, n_starts: int, max_iter: int, problem: Any = None
                 ) -> dict[str, Any]:
    """SC-5 (every PR biquadratic): SQP, and for J_f the convex method warm-started from it.

    The convex method starts from the SQP result (besides its own starts) and never
    increases J_f, so for J_f its result is never worse than SQP's; ``candidates``
    records both J values (times under ``timing``) and ``method`` the winner ("sqp" or
    "convex").
    """
    if subject != "SC-5":
        raise SynthError(f"optimize_sc5 optimises SC-5, not {subject!r}")
    plant = problem if problem is not None else grid
    sqp = optimize_sqp("SC-5", grid, fr, criterion=criterion, seed=seed, n_starts=n_starts,
                       max_iter=max_iter, problem=problem)
    candidates: dict[str, Any] = {"sqp": sqp["J"] if sqp["stable"] else None, "convex": None}
    best = sqp
    if criterion == "Jf":
        warm = {**sqp, "elapsed_s": sqp["timing"].get("elapsed_s")}
        try:
            convex = _convex(plant, fr, network="SC-5", sqp=warm)
        except SynthError as exc:                      # no stabilising start, solver failure
            candidates["convex"] = f"failed: {exc}"
        else:
            candidates["convex"] = convex["J"] if convex["stable"] else None
            if convex["stable"] and (not sqp["stable"] or convex["J"] < sqp["J"]):
                best = convex
    return best | {"candidates": candidates}


def optimize_order(subject: str, grid: ModelGrid, fr: FrequencyResponseSet, *, criterion: str,
                   seed: int, n_starts: int, max_iter: int, problem: Any = None
                   ) -> dict[str, Any]:
    """The order-n curve up to ``subject`` "order:N": :func:`synth.design.convex.order_best`
    (the project's one answer per degree, also what ``synth bound --order N`` prints).

    Returns degree N's point in the task contract, the lower degrees' points under
    ``chain`` (``order``, ``J``, ``stable``, ``worst``, ``numerator``, ``denominator``,
    ``chain_variant``; the runner stores each as its own ``order-n`` reference).  The
    wall-clock limit is lifted (the result must not depend on the load); the task's seed,
    starts and iterations are not used (the answer must not depend on them).
    """
    from synth.design.convex import order_best

    order = order_of(subject)
    if criterion != "Jf":
        raise SynthError("the order-n curve is computed for J_f only (convex method)")
    curve = order_best(problem if problem is not None else grid, fr, order)
    points = [_order_point(p) | {"chain_variant": p["chain_variant"]} for p in curve.points]
    top = points[-1]
    timing = {"time_s": curve.time_s,
              "chain_time_s": [p.get("time_s") or 0.0 for p in curve.points]}
    return {"J": top["J"], "params": {}, "stable": top["stable"], "worst": top["worst"],
            "order": order, "method": "convex", "numerator": top["numerator"],
            "denominator": top["denominator"], "chain_variant": top["chain_variant"],
            "chain": points[:-1], "notes": list(curve.notes), "timing": timing}


def order_of(subject: str) -> int:
    """N of a design target "order:N" (a positive integer, else :class:`SynthError`)."""
    head, _, tail = str(subject).partition(":")
    if head != "order" or not tail.isdigit() or int(tail) < 1:
        raise SynthError(f"an order-n target looks like 'order:3', got {subject!r}")
    return int(tail)


def _order_point(p: dict[str, Any]) -> dict[str, Any]:
    """One degree of the chain: verdict and admittance (no wall-clock times)."""
    return {"order": int(p["order"]), "J": float(p["J"]), "stable": bool(p["stable"]),
            "worst": dict(p.get("worst") or {}), "numerator": list(p["numerator"]),
            "denominator": list(p["denominator"])}


def _convex(grid: ModelGrid, fr: FrequencyResponseSet, network: str | None = None,
            order: int | None = None, sqp: Any = None) -> dict[str, Any]:
    """The convex method with its wall-clock limit lifted: it stops on its step count and
    tolerance only, so the result does not depend on how loaded the machine is.  ``sqp``:
    an SQP result to warm-start from (None: the convex method's own starts only)."""
    from synth.design.convex import ConvexSettings, optimize_convex

    settings = ConvexSettings(time_limit=math.inf)
    d = optimize_convex(network, grid, fr, criterion="Jf", order=order,
                        settings=settings, sqp=sqp).to_dict()
    params = d.get("params") or {}
    out = {k: v for k, v in d.items() if k not in ("time_s", "steps", "starts", "params")}
    detail = dict(out.get("detail") or {})          # wall-clock times go under "timing"
    comparison = detail.pop("comparison", None)
    sqp_info = dict(detail.pop("sqp", None) or {})
    sqp_time = sqp_info.pop("time_s", None)
    if sqp_info:
        detail["sqp"] = sqp_info
    out.pop("comparison", None)
    out.update(params=params, method="convex", detail=detail,
               starts=[{k: v for k, v in s.items() if k != "time_s"} for s in d["starts"]],
               timing={"time_s": d.get("time_s"), "sqp_time_s": sqp_time,
                       "comparison": comparison,
                       "starts_time_s": [s.get("time_s") for s in d["starts"]]})
    return out
