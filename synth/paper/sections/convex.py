"""Section "Convex design": SC-5 by iterative convex approximation and the order-n curve.

The SQP optima of the "optimised" section (Table 4) are handed to the convex method as its
SQP warm starts (``sqp=``), so every convex result is never worse than its SQP one and
nothing is optimised by SQP a second time: the fixed-structure SC-2 … SC-4 runs are done
here once, shown against SQP, and given to the order-n curve as starts (its own
``network_optima`` would re-run their SQP), as is the convex SC-5.  The order-n curve is a
sequence of verified upper bounds on the best J_f of PR admittances of degree ≤ n
(:mod:`synth.design.convex.bound`).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from synth.design.convex import optimize_convex, order_best  # noqa: E402
from synth.design.convex.starts import mcmillan_degree  # noqa: E402
from synth.design.criteria import evaluate_admittance
from synth.design.parameterization import design_target  # noqa: E402
from synth.errors import SynthError  # noqa: E402
from synth.paper.context import PaperContext, json_safe  # noqa: E402
from synth.paper.tables import Table, fmt  # noqa: E402
from synth.pr import is_positive_real

TITLE = "Convex design: SC-5 and the order-n curve"

#: Fixed-structure networks also optimised by the convex method (starts of the order curve).
FIXED = ("SC-2", "SC-3", "SC-4")
#: The order-n curve "saturates" where a degree step gains at most this fraction of J_f.
SATURATION_TOL = 1e-3


def sqp_result(ctx: PaperContext, name: str) -> dict | None:
    """The "optimised" section's J_f optimum of ``name`` in the form the convex method takes
    as its SQP warm start (J, stability, admittance coefficients, time), or None."""
    e = ctx.results.get("optimised", {}).get("networks", {}).get(name, {}).get("Jf", {})
    if not e.get("stable"):
        return None
    target = design_target(name)
    num, den = target.admittance(target.z_from(e["params"]))
    rows = [r for r in ctx.results["optimised"].get("rows", [])
            if r["network"] == name and r["criterion"] == "Jf"]
    return {"J": e["J"], "stable": True, "params": e["params"],
            "admittance": {"num": list(map(float, num)), "den": list(map(float, den))},
            "elapsed_s": rows[0].get("elapsed_s") if rows else None}


def fixed_structure(ctx: PaperContext, numbers: dict) -> str:
    """SC-2 … SC-4 by the convex method from their Table 4 optima (the convex method's own
    default starts besides); stores the designs as "<name> convex"; returns the table."""
    rows, ratios, degrees = [], {}, {}
    for name in FIXED:
        sqp = sqp_result(ctx, name)
        try:
            res = optimize_convex(name, ctx.problem, ctx.fr, "Jf", sqp=sqp, seed=ctx.settings.seed)
        except SynthError as exc:
            numbers[name] = {"error": str(exc)}
            rows.append([name, None, sqp["J"] if sqp else None, None, None])
            continue
        numbers[name] = {"J": res.J, "worst": res.worst, "params": res.params,
                         "time_s": res.time_s, "sqp_J": sqp["J"] if sqp else None}
        ctx.designs[f"{name} convex"] = (res.numerator, res.denominator)
        degrees[name] = numbers[name]["mcmillan_degree"] = mcmillan_degree(res.numerator,
                                                                            res.denominator)
        gain = None if not sqp else 100 * (sqp["J"] - res.J) / sqp["J"]
        if sqp:
            ratios[name] = numbers[name]["convex_over_sqp"] = res.J / sqp["J"]
        rows.append([name, res.J, sqp["J"] if sqp else None, gain, res.time_s])
    return ctx.table(Table(
        "fixed_convex", "SC-2 … SC-4 by the convex method against SQP (Table 4)",
        ["network", "J_f convex", "J_f SQP", "convex gain (%)", "convex time (s)"], rows,
        note=_fixed_note(ratios, degrees)), "convex")


def _fixed_note(ratios: dict[str, float], degrees: dict[str, int]) -> str:
    """What the fixed-structure table shows, in words backed by its numbers."""
    worse = [n for n, r in ratios.items() if r > 1 + 1e-9]
    text = ("The convex run starts from the SQP optimum (when it stabilises) and from its own "
            "generated starts; a gain shows an SQP optimum that is local. ")
    if ratios:
        text += ("Here it is never worse: J_f convex / J_f SQP is at most "
                 f"{fmt(max(ratios.values()))}. " if not worse else
                 f"Here it is worse than SQP for {', '.join(worse)} (J_f convex / J_f SQP "
                 + ", ".join(f"{fmt(ratios[n])}" for n in worse) + "). ")
    if degrees:
        text += ("These designs (McMillan degree " + ", ".join(
            f"{n} {fmt(d)}" for n, d in degrees.items()) + ") are starts of the order-n curve "
            "at every degree n at least their own.")
    return text


def recheck_curve(ctx: PaperContext, points: list[dict]) -> dict:
    """Each order-n point re-checked here, independently of the convex run's own
    verification: PR by the exact test (:func:`synth.pr.is_positive_real`), stability and
    J_f re-evaluated on the whole grid by :func:`synth.design.criteria.evaluate_admittance`."""

    pr, stable, rel = 0, 0, []
    for p in points:
        num, den = np.asarray(p["numerator"], float), np.asarray(p["denominator"], float)
        pr += bool(is_positive_real(num, den).positive_real)
        ev = evaluate_admittance(num, den, None, ctx.problem, ctx.fr, "Jf")
        stable += bool(ev.stable)
        rel.append(abs(ev.J - p["J"]) / abs(p["J"]))
    return {"points": len(points), "positive_real": pr, "stable": stable,
            "models": len(ctx.grid), "max_relative_J_difference": max(rel, default=None)}


def _curve_note(check: dict) -> str:
    all_ok = check["positive_real"] == check["stable"] == check["points"]
    return ((f"Every point is a verified design: this run re-checked all {fmt(check['points'])}"
             if all_ok else f"Re-checked by this run: of {fmt(check['points'])} points")
            + f" — {fmt(check['positive_real'])} PR by the exact test, {fmt(check['stable'])} "
            f"stable on all {fmt(check['models'])} models, J_f re-evaluated within a relative "
            f"{fmt(check['max_relative_J_difference'], 3)}"
            + ("; hence each is an upper bound on the optimum of its degree" if all_ok else
               "; a point that fails is no upper bound") + ". No lower bound is claimed.")


def run(ctx: PaperContext) -> str:
    numbers: dict = {}
    parts = [fixed_structure(ctx, numbers.setdefault("fixed_structure", {}))]
    sqp_sc5 = sqp_result(ctx, "SC-5")
    try:
        res = optimize_convex("SC-5", ctx.problem, ctx.fr, "Jf", sqp=sqp_sc5,
                              restarts=ctx.settings.convex_restarts)
        numbers["sc5"] = {"J": res.J, "worst": res.worst, "numerator": res.numerator,
                          "denominator": res.denominator, "time_s": res.time_s,
                          "sqp_J": _sqp_row(ctx)[1]}
        ctx.designs["SC-5 convex"] = (res.numerator, res.denominator)
        parts.append(ctx.table(Table(
            "sc5_convex", "SC-5 (PR biquadratic) by the convex method against SQP",
            ["method", "J_f", "roll (deg)", "speed (m/s)", "frequency (rad/s)",
             "numerator (s², s, 1)", "denominator (s², s, 1)", "time (s)"],
            [["convex (warm-started from SQP)" if sqp_sc5 else "convex", res.J,
              res.worst["roll_deg"], res.worst["speed"], res.worst["omega"],
              _poly(res.numerator), _poly(res.denominator), res.time_s],
             _sqp_row(ctx) + [sqp_sc5["elapsed_s"] if sqp_sc5 else None]]), "convex"))
    except SynthError as exc:
        numbers["sc5"] = {"error": str(exc)}
        parts.append(f"The convex method found no admissible SC-5 design: {exc}\n")
    try:
        # the project's one answer per degree: what synth bound --order N and the
        # search's order references print (synth.design.convex.order_best)
        curve = order_best(ctx.problem, ctx.fr, max(ctx.settings.orders))
        points = [{"order": p["order"], "J": p["J"], "worst": p["worst"],
                   "numerator": p["numerator"], "denominator": p["denominator"],
                   "chain_variant": p["chain_variant"]}
                  for p in curve.points if p["order"] in ctx.settings.orders]
        check = recheck_curve(ctx, points)
        gains = [{"order": b["order"], "relative_gain_percent": 100 * (a["J"] - b["J"]) / a["J"]}
                 for a, b in zip(points, points[1:])]
        saturates = next((a["order"] for a, b in zip(points, points[1:])
                          if a["J"] - b["J"] <= SATURATION_TOL * a["J"]), None)
        numbers["order_curve"] = {"points": points, "saturates_at": saturates,
                                  "saturation_tol_percent": 100 * SATURATION_TOL,
                                  "gain_per_degree": gains, "recheck": check,
                                  "notes": curve.notes, "time_s": curve.time_s}
        for p in points:
            ctx.designs[f"PR degree {p['order']}"] = (np.array(p["numerator"]),
                                                      np.array(p["denominator"]))
        parts.append(ctx.table(Table(
            "order_n_curve", "Order-n curve: best J_f found over PR admittances of degree ≤ n",
            ["n", "J_f (upper bound)", "roll (deg)", "speed (m/s)", "frequency (rad/s)",
             "chain"],
            [[p["order"], p["J"], p["worst"]["roll_deg"], p["worst"]["speed"],
              p["worst"]["omega"], p["chain_variant"]] for p in points],
            note=_curve_note(check)),
            "convex"))
        parts.append(ctx.figure(_curve_figure(ctx, points), "order_n_curve",
                                "Order-n curve: J_f against the McMillan degree n, with the SQP "
                                "optima of SC-1 … SC-5"))
        parts.append(_saturation_text(gains, saturates))
        parts.append(_against_sc5(points, numbers.get("sc5", {}), numbers["order_curve"]))
    except SynthError as exc:
        numbers["order_curve"] = {"error": str(exc)}
        parts.append(f"The order-n curve could not be computed: {exc}\n")
    ctx.results["convex"] = json_safe(numbers)
    return "\n".join(parts)


def _against_sc5(points: list[dict], sc5: dict, numbers: dict) -> str:
    """The degree-2 point (order_best, no SQP start) beside the SC-5 row above (SQP-warm);
    the relative difference is stored in ``numbers``."""
    two = next((p for p in points if p["order"] == 2), None)
    if two is None or sc5.get("J") is None:
        return ""
    diff = 100 * (two["J"] - sc5["J"]) / sc5["J"]
    numbers["degree_2_vs_sc5_percent"] = diff
    return (f"The curve's degree-2 point (J_f {fmt(two['J'])}, found without SQP starts: the "
            f"curve is the project's one answer per degree, as `synth bound --order n` prints "
            f"it) lies {fmt(diff, 3)} % from the SC-5 row above (J_f {fmt(sc5['J'])}, "
            "warm-started from SQP).\n")


def _saturation_text(gains: list[dict], sat: int | None) -> str:
    """Whether the curve saturates, with the relative gain (%) of each degree step."""
    listed = "; ".join(f"to n = {fmt(g['order'])}: {fmt(g['relative_gain_percent'], 3)} %"
                       for g in gains)
    where = (f"saturates at n = {fmt(sat)}" if sat is not None else
             "does not saturate within the computed orders")
    return (f"The curve {where} (saturation: a relative gain in J_f of at most "
            f"{fmt(100 * SATURATION_TOL)} % from one degree to the next"
            + (f"; gain per degree {listed}" if gains else "") + ").\n")


def _sqp_row(ctx: PaperContext) -> list:
    """Table 4's SC-5 row (SQP over the natural parameters) in this table's layout."""
    e = ctx.results.get("optimised", {}).get("networks", {}).get("SC-5", {}).get("Jf", {})
    if not e.get("stable"):
        return ["SQP", None, None, None, None, "no stabilising optimum", ""]
    num, den = design_target("SC-5").admittance(design_target("SC-5").z_from(e["params"]))
    lead = next(float(d) for d in den if d != 0)   # same scale as the convex row (monic)
    num, den = np.asarray(num) / lead, np.asarray(den) / lead
    w = e["worst"]
    return ["SQP", e["J"], w["roll_deg"], w["speed"], w["omega"], _poly(num), _poly(den)]


def _poly(coeffs) -> str:
    return ", ".join(fmt(float(c)) for c in coeffs)


def _curve_figure(ctx: PaperContext, points: list[dict]):
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot([p["order"] for p in points], [p["J"] for p in points], "ko-",
            label="PR admittances of degree ≤ n (convex)")
    nets = ctx.results.get("optimised", {}).get("networks", {})
    for i, (name, e) in enumerate(nets.items()):
        J = e.get("Jf", {}).get("J")
        if J is not None:
            ax.axhline(J, color=f"C{i}", ls="--", lw=1, label=f"{name} (SQP) {J:.4g}")
    ax.set_xlabel("McMillan degree n")
    ax.set_ylabel("J_f (dimensionless)")
    ax.set_title("best J_f found against admittance degree", fontsize=10)
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.grid(alpha=0.3)
    # beside the axes: inside, the legend hid the SC-1 line and the curve's first points
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return fig
