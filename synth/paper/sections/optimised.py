"""Section "Optimised networks": Tables 3–4 (SQP, J_t and J_f) and Figs 20–28 analogues.

Besides the tables it computes what the study's findings are about: the worst-case
damping ratio ζ = 1/√(1 + J_t²) of each J_t optimum, which mode limits each J_f optimum
(by the band its worst frequency lies in), the peak road-forcing gain in the wobble band,
and the loop margins of the J_f optima.
"""

from __future__ import annotations

import math

import numpy as np

from synth.design.figures import jt_surface, road_forcing_bode, road_forcing_surface, root_loci
from synth.design.parameterization import SC5_COEFFICIENTS, design_target
from synth.design.robustness import WEAVE_BAND, WOBBLE_BAND, loop_margins
from synth.design.tables import STUDY_NETWORKS, study_tables
from synth.paper.context import PaperContext, json_safe
from synth.paper.plant_figures import nyquist_near_minus_one, zoom_locus
from synth.paper.tables import Table, fmt

TITLE = "Optimised networks (Tables 3–4, Figs 20–28)"


def mode_of(omega: float | None) -> str:
    """'wobble', 'weave' or 'other' by the band a frequency (rad/s) lies in."""
    if omega is None:
        return "other"
    if WOBBLE_BAND[0] <= omega <= WOBBLE_BAND[1]:
        return "wobble"
    if WEAVE_BAND[0] <= omega < WEAVE_BAND[1]:
        return "weave"
    return "other"


def wobble_road_peak(ctx: PaperContext, num, den) -> dict:
    """Largest |P11/(1 + jωYG)| (rad/m, and dB) over models and design frequencies in the
    wobble band, with where it occurs."""
    fr = ctx.fr
    band = (fr.omega >= WOBBLE_BAND[0]) & (fr.omega <= WOBBLE_BAND[1])
    Y = np.polyval(num, 1j * fr.omega) / np.polyval(den, 1j * fr.omega)
    gain = np.abs(fr.P11 / (1 + 1j * fr.omega[None, :] * Y[None, :] * fr.G))[:, band]
    i, j = np.unravel_index(int(np.argmax(gain)), gain.shape)
    peak = float(gain[i, j])
    return {"gain": peak, "gain_db": 20 * math.log10(peak) if peak > 0 else None,
            "roll_deg": float(fr.roll_deg[i]), "speed": float(fr.speed[i]),
            "omega": float(fr.omega[band][j])}


def margins_summary(name: str, params: dict, ctx: PaperContext) -> dict:
    """Worst gain margin (smallest |GM| in dB over the trims: a factor either way that
    destabilises), smallest |phase margin| (deg) and closest approach to −1."""
    rows = loop_margins(name, params, ctx.grid)
    gm = [abs(r["gain_margin_db"]) for r in rows if r["gain_margin_db"] is not None]
    pm = [abs(r["phase_margin_deg"]) for r in rows if r["phase_margin_deg"] is not None]
    return {"min_gain_margin_db": min(gm) if gm else None,
            "min_phase_margin_deg": min(pm) if pm else None,
            "min_distance": min(r["distance"] for r in rows)}


def _rows_table(rows: list[dict], criterion: str) -> Table:
    title = {"Jt": "Table 3: SQP-optimised J_t", "Jf": "Table 4: SQP-optimised J_f"}[criterion]
    out = []
    for r in rows:
        if r["criterion"] != criterion:
            continue
        shown = r["params"]
        if "omega1" in shown:          # SC-5: natural parameters where they exist
            shown = {k: v for k, v in shown.items() if k not in SC5_COEFFICIENTS}
        out.append([r["network"], ", ".join(f"{k} = {fmt(v)}" for k, v in shown.items()),
                    r["J"] if r["stable"] else None, r["roll_deg"], r["speed"], r["omega"],
                    r["stable"], f"{r['stable_starts']}/{r['starts']}"
                    + (" (rescue run)" if r.get("rescued") else "")])
    return Table(f"table{3 if criterion == 'Jt' else 4}_{criterion.lower()}", title,
                 ["network", "parameters (SI)", criterion.replace("J", "J_"), "roll (deg)",
                  "speed (m/s)", "frequency (rad/s)", "stable", "stable starts"], out,
                 note="Worst case: roll, speed and frequency where the maximum is attained "
                      "(for an unstable result: where the unstable mode is). SC-5 parameters "
                      "are k (N·m·s/rad), ω1, ω2 (rad/s), ζ1, ζ2 where they exist; an "
                      "optimum on the boundary of the PR set (a pole or zero at 0 or ∞) is "
                      "given by the coefficients of Y = (a2 s² + a1 s + a0)/(d2 s² + d1 s + d0), "
                      "scaled to d2 = 1 when d2 > 0. Stable starts: admissible starts / "
                      "starts; \"rescue run\": no start of the mode's first run ended "
                      "admissible, and the network was optimised again with the rescue "
                      "starts of the settings.")


def run(ctx: PaperContext) -> str:
    s = ctx.settings
    rows = study_tables(ctx.problem, ctx.fr, n_random=s.sqp_random_starts, seed=s.seed,
                        max_iter=s.sqp_max_iter, rescue_random=s.sqp_rescue_starts)
    numbers: dict = {"rows": rows, "networks": {}}
    for r in rows:
        key = f"{r['network']} {r['criterion']}"
        entry = numbers["networks"].setdefault(r["network"], {})
        entry[r["criterion"]] = {"J": r["J"] if r["stable"] else None, "stable": r["stable"],
                                 "params": r["params"], "worst": {k: r[k] for k in
                                                                  ("roll_deg", "speed", "omega")},
                                 "mode": mode_of(r["omega"]),
                                 # a minimax optimum is often limited at several trims at
                                 # once (ties within 1e-4): every limiting mode
                                 "modes": sorted({mode_of(r["omega"])} | {
                                     mode_of(t["omega"]) for t in r.get("worst_ties") or []})}
        if r["stable"]:
            target = design_target(r["network"])
            ctx.designs[key] = target.admittance(target.z_from(r["params"]))
            if r["criterion"] == "Jt":
                entry["Jt"]["worst_zeta"] = 1.0 / math.sqrt(1.0 + r["J"] ** 2)
            else:
                entry["Jf"]["wobble_road_peak"] = wobble_road_peak(ctx, *ctx.designs[key])
                entry["Jf"]["margins"] = margins_summary(r["network"], r["params"], ctx)
    ctx.results["optimised"] = json_safe(numbers)
    parts = [ctx.table(_rows_table(rows, "Jt"), "optimised"),
             ctx.table(_rows_table(rows, "Jf"), "optimised"), _summary_text(numbers)]
    parts += _figures(ctx)
    return "\n".join(parts)


def _summary_text(numbers: dict) -> str:
    lines = []
    for name, e in numbers["networks"].items():
        bits = []
        if e.get("Jt", {}).get("stable"):
            w = e["Jt"]["worst"]
            bits.append(f"J_t optimum {fmt(e['Jt']['J'])} (worst damping ratio "
                        f"{fmt(e['Jt']['worst_zeta'], 3)}, {e['Jt']['mode']} at roll "
                        f"{fmt(w['roll_deg'])} deg, {fmt(w['speed'])} m/s)")
        else:
            bits.append("no stabilising J_t optimum found")
        if e.get("Jf", {}).get("stable"):
            p = e["Jf"]["wobble_road_peak"]
            bits.append(f"J_f optimum {fmt(e['Jf']['J'])}, limited by {e['Jf']['mode']} "
                        f"({fmt(e['Jf']['worst']['omega'])} rad/s); peak wobble-band road "
                        f"forcing {fmt(p['gain_db'], 3)} dB re 1 rad/m")
        else:
            bits.append("no stabilising J_f optimum found")
        lines.append(f"- {name}: " + "; ".join(bits) + ".")
    return "\n".join(lines) + "\n"


def _figures(ctx: PaperContext) -> list[str]:
    grid, parts = ctx.grid, []
    jt_designs = {k: v for k, v in ctx.designs.items() if k.endswith(" Jt")}
    jf_designs = {k: v for k, v in ctx.designs.items() if k.endswith(" Jf")}
    reference = {"nominal damper": ctx.designs["SC-1 hand"]} if "SC-1 hand" in ctx.designs else {}
    if not jt_designs and not jf_designs:
        return ["No network stabilised every model, so the figures of the optimised designs "
                "(Figs 20–28) are not drawn.\n"]
    low, high = float(grid.roll_deg.min()), float(grid.roll_deg.max())
    vmin, vmax = float(grid.speed.min()), float(grid.speed.max())
    if jt_designs:
        parts.append(ctx.figure(zoom_locus(root_loci(grid, jt_designs, high)[0]), "fig20_jt_root_loci",
                                f"Fig 20 analogue: root loci over speed at roll {high:g} deg, "
                                "J_t optima"))
        for i, label in enumerate(list(jt_designs)[:2]):
            fig, _ = jt_surface(grid, *jt_designs[label], title=f"max tan φ per trim, {label}")
            parts.append(ctx.figure(fig, f"fig{21 + i}_jt_surface_{_safe(label)}",
                                    f"Figs 21–22 analogue: J_t surface (max tan φ per trim), {label}"))
    if jf_designs:
        fig, _ = nyquist_near_minus_one(grid, reference | jf_designs, low, vmax)
        parts.append(ctx.figure(fig, "fig23_jf_nyquist",
                                f"Fig 23 analogue: Nyquist plots of L = jωYG, roll {low:g} deg, "
                                f"{vmax:g} m/s, J_f optima and the nominal damper"))
        for i, label in enumerate(list(jf_designs)[:2]):
            Y = np.polyval(jf_designs[label][0], 1j * ctx.fr.omega) / np.polyval(
                jf_designs[label][1], 1j * ctx.fr.omega)
            band = f"ω {ctx.fr.omega.min():.0f}–{ctx.fr.omega.max():.0f} rad/s"
            fig, _ = road_forcing_surface(ctx.fr, Y, grid,
                                          title=f"peak road forcing per trim ({band}), {label}")
            parts.append(ctx.figure(fig, f"fig{25 + i}_road_surface_{_safe(label)}",
                                    f"Figs 25–26 analogue: peak road forcing |δ/d| over the design "
                                    f"band per trim, {label}"))
        for i, (roll, speed) in enumerate(((high, vmin), (_nearest(grid, 15.0), vmax))):
            parts.append(ctx.figure(road_forcing_bode(grid, reference | jf_designs, roll, speed)[0],
                                    f"fig{27 + i}_jf_road_forcing",
                                    f"Figs 27–28 analogue: road forcing |δ/d| at roll {roll:g} deg, "
                                    f"{speed:g} m/s, J_f optima and the nominal damper"))
    return parts


def _nearest(grid, roll: float) -> float:
    rolls = np.unique(grid.roll_deg)
    return float(rolls[np.argmin(np.abs(rolls - roll))])


def _safe(label: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in label).strip("_")


__all__ = ["run", "TITLE", "STUDY_NETWORKS", "mode_of"]
