"""Section "The stability rule": the rule, every design of the report judged by it on the
whole grid, and how the headline numbers moved when the rule was hardened.

Two earlier sets of headline numbers are kept in ``synth/data/headline_before_rule.json``
with their provenance: the report at commit 4697a96 (the former rule: |Im λ| > 1 rad/s
modes in the open left half-plane only; plant v1), and a quick run of the hardened rule
on plant v1, so that the rule's effect is shown apart from the plant's recalibration.
A third set is the report at commit 3c3c413 (the hardened rule on plant v2, the shipped
plant before plant v3), so the table also shows what the last recalibration moved.
"""

from __future__ import annotations

import json
from importlib import resources

import numpy as np

from synth.design.criteria import stability
from synth.design.stability_rule import DEFAULT_RULE
from synth.networks import parse
from synth.paper.context import PaperContext, json_safe
from synth.paper.tables import Table, fmt

TITLE = "The stability rule, and every design judged by it"

#: Suffix of the study's hand designs (evaluated as published: they may fail the rule);
#: every other design is one the project proposes (optimised, convex, curve, search).
HAND_SUFFIX = " hand"


def before_numbers() -> dict:
    """The headline numbers under the former rule (see the module docstring)."""
    text = resources.files("synth").joinpath("data/headline_before_rule.json").read_text()
    return json.loads(text)


def designs_to_judge(ctx: PaperContext) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every admittance the report prints: the sections' designs and the search's front."""
    out = {k: (np.asarray(n, float), np.asarray(d, float)) for k, (n, d) in ctx.designs.items()}
    for r in ctx.results.get("search", {}).get("results", []):
        if r.get("params") and r.get("J") is not None:
            out[f"search: {r['network']}"] = parse(r["network"]).admittance(r["params"])
    return out


def headline_numbers(res: dict) -> dict[str, float | None]:
    """The headline numbers of a report's results (``results.json`` as a dict)."""
    now: dict[str, float | None] = {}
    for r in res.get("optimised", {}).get("rows", []):
        now[f"{r['network']} {r['criterion']} (SQP)"] = r["J"] if r["stable"] else None
    now["SC-5 Jf (convex)"] = res.get("convex", {}).get("sc5", {}).get("J")
    for p in res.get("convex", {}).get("order_curve", {}).get("points", []):
        now[f"order-n curve, n = {p['order']}"] = p["J"]
    best = (res.get("search", {}).get("results") or [{}])[0]
    now["search best (≤ 3 elements)"] = best.get("J")
    c = res.get("robustness", {}).get("ranges", {}).get("SC-1 Jf", {}).get("c", {})
    now["SC-1 J_f optimum: stable c range, min"] = c.get("min")
    now["SC-1 J_f optimum: stable c range, max"] = c.get("max")
    return now


def _change(old: float | None, new: float | None) -> float | None:
    return None if (old is None or new is None) else 100 * (new - old) / old


def run(ctx: PaperContext) -> str:
    rule = DEFAULT_RULE
    parts = [f"Every design is judged by one rule, at every one of the {fmt(len(ctx.grid))} "
             f"trims: {rule.describe()}. The settings are σ = {fmt(rule.sigma)} 1/s and "
             f"τ = {fmt(rule.tau)} 1/s; clause (a) is the study's, clause (b) ours (without "
             "it an optimiser parks an oscillation just under 1 rad/s or stiffens the "
             "steering at low frequency, turning capsize into a fast divergence no rider "
             "could hold). SQP, the convex method, the search, the stable ranges and this "
             "report call the same implementation (`synth.design.stability_rule`).\n"]
    rows, verdicts = [], {}
    for name, (num, den) in designs_to_judge(ctx).items():
        v = stability(ctx.problem, num, den, rule)
        proposed = not name.endswith(HAND_SUFFIX)
        verdicts[name] = {**v.to_dict(), "proposed": proposed}
        rows.append([name, "yes" if v.admissible else "NO", v.clause, v.margin, v.roll_deg,
                     v.speed, v.omega, "proposed" if proposed else "study's hand design"])
    failing = [r[0] for r in rows if r[1] == "NO" and r[-1] == "proposed"]
    parts.append(ctx.table(Table(
        "stability_rule_verdicts", "Every design of this report against the stability rule",
        ["design", "admissible", "binding clause", "margin (1/s)", "roll (deg)",
         "speed (m/s)", "|Im λ| (rad/s)", "kind"], rows,
        note="The binding clause is the one of the mode with the smallest margin (bound − "
             "Re λ) over the grid: the worst violation, or the closest approach when the "
             "design is admissible. "
             + ("Every design the project proposes is admissible." if not failing else
                f"NOT admissible among the proposed designs: {', '.join(failing)}.")),
        "admissibility"))
    before = before_numbers()
    now = headline_numbers(ctx.results)
    ruled = before.get("rule_on_v1", {})
    on_v2 = before.get("rule_on_v2", {})
    moved = []
    for key, old in before["numbers"].items():
        mid, new = ruled.get("numbers", {}).get(key), now.get(key)
        v2 = on_v2.get("numbers", {}).get(key)
        moved.append([key, old, mid, _change(old, mid), v2, new, _change(v2, new)])
    parts.append(ctx.table(Table(
        "stability_rule_moves",
        "How the headline numbers moved: the hardened rule, then plants v2 and v3",
        ["quantity", f"former rule, plant v1 ({before['code']})",
         f"hardened rule, plant v1 ({ruled.get('code', '—')})", "change by the rule (%)",
         f"hardened rule, plant v2 ({on_v2.get('code', '—')})", "this run",
         "change from plant v2 (%)"], moved,
        note=f"Former rule: {before['provenance']} Hardened rule on plant v1: "
             f"{ruled.get('provenance', 'not measured')} Plant v2: "
             f"{on_v2.get('provenance', 'not measured')} This run: the hardened rule on this "
             f"run's plant ({ctx.plant.get('description', '')}). The search's best network "
             f"was `{before['search_best_network']}`, then "
             f"`{ruled.get('search_best_network', '—')}`, then "
             f"`{on_v2.get('search_best_network', '—')}`; now "
             f"`{(ctx.results.get('search', {}).get('results') or [{}])[0].get('network')}`."),
        "admissibility"))
    ctx.results["admissibility"] = json_safe({"rule": rule.to_dict(), "verdicts": verdicts,
                                              "earlier_numbers": before,
                                              "proposed_not_admissible": failing,
                                              "moved": {r[0]: {"before": r[1], "rule_on_v1": r[2],
                                                               "rule_change_percent": r[3],
                                                               "rule_on_v2": r[4], "now": r[5],
                                                               "plant_change_percent": r[6]}
                                                        for r in moved}})
    return "\n".join(parts)
