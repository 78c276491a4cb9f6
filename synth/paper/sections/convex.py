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

from synth.design.convex import optimize_convex, order_bound  # noqa: E402
from synth.design.parameterisation import design_target  # noqa: E402
from synth.errors import SynthError  # noqa: E402
from synth.paper.context import PaperContext, json_safe  # noqa: E402
from synth.paper.tables import Table, fmt  # noqa: E402

TITLE = "Convex design: SC-5 and the order-n curve"

#: Fixed-structure networks also optimised by the convex method (starts of the order curve).
FIXED = ("SC-2", "SC-3", "SC-4")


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
    rows = []
    for name in FIXED:
        sqp = sqp_result(ctx, name)
        try:
            res = optimize_convex(name, ctx.grid, ctx.fr, "Jf", sqp=sqp, seed=ctx.settings.seed)
        except SynthError as exc:
            numbers[name] = {"error": str(exc)}
            rows.append([name, None, sqp["J"] if sqp else None, None, None])
            continue
        numbers[name] = {"J": res.J, "worst": res.worst, "params": res.params,
                         "time_s": res.time_s, "sqp_J": sqp["J"] if sqp else None}
        ctx.designs[f"{name} convex"] = (res.numerator, res.denominator)
        gain = None if not sqp else 100 * (sqp["J"] - res.J) / sqp["J"]
        rows.append([name, res.J, sqp["J"] if sqp else None, gain, res.time_s])
    return ctx.table(Table(
        "fixed_convex", "SC-2 … SC-4 by the convex method against SQP (Table 4)",
        ["network", "J_f convex", "J_f SQP", "convex gain (%)", "convex time (s)"], rows,
        note="The convex run starts from the SQP optimum (when it stabilises) and from its own "
             "generated starts, so it is never worse; a gain shows an SQP optimum that is "
             "local. These designs start the order-n curve at n = 2."), "convex")


def run(ctx: PaperContext) -> str:
    numbers: dict = {}
    parts = [fixed_structure(ctx, numbers.setdefault("fixed_structure", {}))]
    sqp_sc5 = sqp_result(ctx, "SC-5")
    try:
        res = optimize_convex("SC-5", ctx.grid, ctx.fr, "Jf", sqp=sqp_sc5,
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
        starts = [ctx.designs[k] for k in [f"{n} convex" for n in FIXED] + ["SC-5 convex"]
                  if k in ctx.designs]
        curve = order_bound(ctx.grid, ctx.fr, orders=ctx.settings.orders, sqp=sqp_sc5,
                            restarts=ctx.settings.convex_restarts, starts=starts,
                            network_optima=(), seed=ctx.settings.seed)
        points = [{"order": p["order"], "J": p["J"], "worst": p["worst"],
                   "numerator": p["numerator"], "denominator": p["denominator"]}
                  for p in curve.points]
        numbers["order_curve"] = {"points": points, "saturates_at": curve.saturates_at,
                                  "notes": curve.notes, "time_s": curve.time_s}
        for p in points:
            ctx.designs[f"PR degree {p['order']}"] = (np.array(p["numerator"]),
                                                      np.array(p["denominator"]))
        parts.append(ctx.table(Table(
            "order_n_curve", "Order-n curve: best J_f found over PR admittances of degree ≤ n",
            ["n", "J_f (upper bound)", "roll (deg)", "speed (m/s)", "frequency (rad/s)"],
            [[p["order"], p["J"], p["worst"]["roll_deg"], p["worst"]["speed"],
              p["worst"]["omega"]] for p in points],
            note="Every point is a verified design (PR by the exact test, stable on every model), "
                 "hence an upper bound on the optimum of its degree; no lower bound is claimed."),
            "convex"))
        parts.append(ctx.figure(_curve_figure(ctx, points), "order_n_curve",
                                "Order-n curve: J_f against the McMillan degree n, with the SQP "
                                "optima of SC-1 … SC-5"))
        sat = curve.saturates_at
        parts.append("The curve " + (f"saturates at n = {fmt(sat)}" if sat is not None else
                                     "does not saturate within the computed orders") + ".\n")
    except SynthError as exc:
        numbers["order_curve"] = {"error": str(exc)}
        parts.append(f"The order-n curve could not be computed: {exc}\n")
    ctx.results["convex"] = json_safe(numbers)
    return "\n".join(parts)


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
