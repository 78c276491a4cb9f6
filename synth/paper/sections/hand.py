"""Section "Hand designs": Table 2 and the analogues of Figs 12–18.

The designs are the study's nominal damper (SC-1), the study's SC-3 lead network and SC-4
notch network (:data:`synth.networks.HAND_DESIGNS`), evaluated on our plant.
"""

from __future__ import annotations

import numpy as np

from synth.design.criteria import evaluate_network
from synth.design.figures import road_forcing_bode, root_loci
from synth.design.parameterization import NOMINAL_DAMPER
from synth.networks import HAND_DESIGNS, named_network, sc3_natural, sc4_natural
from synth.paper.context import PaperContext, json_safe
from synth.paper.plant_figures import nyquist_near_minus_one, zoom_locus
from synth.paper.tables import Table, fmt

TITLE = "Hand designs (Table 2, Figs 12–18)"

NATURAL = {"SC-3": sc3_natural, "SC-4": sc4_natural}


def hand_designs() -> dict[str, dict[str, float]]:
    """Label → (network name, values) of the designs of this section."""
    return {"SC-1": {"c": NOMINAL_DAMPER}, **{k: dict(v) for k, v in HAND_DESIGNS.items()}}


def evaluate(ctx: PaperContext, name: str, values: dict[str, float]) -> dict:
    """J_t, J_f and stability of a named network with ``values`` on the plant."""
    net = named_network(name)
    jt = evaluate_network(net, values, ctx.problem, None, "Jt")
    jf = evaluate_network(net, values, ctx.problem, ctx.fr, "Jf")
    st = jf.stability
    return {"J_t": jt.J, "J_t_worst": jt.worst, "J_f": jf.J, "J_f_worst": jf.worst,
            "J_f_term": jf.detail.get("term"), "stable": st.stable,
            "worst_real_part": st.worst_real_part,
            "unstable_at": {"roll_deg": st.roll_deg, "speed": st.speed, "omega": st.omega}}


def run(ctx: PaperContext) -> str:
    rows, numbers = [], {}
    for name, values in hand_designs().items():
        ev = evaluate(ctx, name, values)
        natural = NATURAL[name](**values) if name in NATURAL else {}
        numbers[name] = {"params": values, "natural": natural, **ev}
        num, den = named_network(name).admittance(values)
        ctx.designs[f"{name} hand"] = (num, den)
        rows.append([name, f"`{named_network(name)}`",
                     ", ".join(f"{k} = {fmt(v)}" for k, v in values.items()),
                     ", ".join(f"{k} = {fmt(v)}" for k, v in natural.items()) or MISSING_TEXT,
                     ev["J_t"] if ev["stable"] else None, ev["J_f"] if ev["stable"] else None,
                     ev["stable"]])
    table2 = Table("table2_hand_designs", "Table 2: hand designs evaluated on our plant",
                   ["design", "network", "parameters (SI)", "natural parameters",
                    "J_t", "J_f", "stable"], rows,
                   note="J values are shown only for designs that stabilise every model "
                        "(— otherwise); parameters k N·m/rad, c N·m·s/rad, b kg·m², ω rad/s.")
    ctx.results["hand"] = json_safe(numbers)
    designs = {k: v for k, v in ctx.designs.items() if k.endswith("hand")}
    parts = [ctx.table(table2, "hand"), _stability_text(numbers)]
    low, high = float(ctx.grid.roll_deg.min()), float(ctx.grid.roll_deg.max())
    vmin, vmax = float(ctx.grid.speed.min()), float(ctx.grid.speed.max())
    parts.append(ctx.figure(zoom_locus(root_loci(ctx.grid, designs, low)[0]), "fig12_hand_root_loci_upright",
                            f"Figs 12–13 analogue: root loci over speed at roll {low:g} deg, "
                            "hand designs"))
    parts.append(ctx.figure(zoom_locus(root_loci(ctx.grid, designs, high)[0]), "fig14_hand_root_loci_rolled",
                            f"Fig 14 analogue: root loci over speed at roll {high:g} deg, "
                            "hand designs"))
    fig, _ = nyquist_near_minus_one(ctx.grid, designs, low, vmax)
    parts.append(ctx.figure(fig, "fig15_hand_nyquist",
                            f"Fig 15 analogue: Nyquist plots of L = jωYG, roll {low:g} deg, "
                            f"{vmax:g} m/s, hand designs"))
    for i, (roll, speed) in enumerate(((high, vmin), (_mid_roll(ctx), vmax))):
        parts.append(ctx.figure(road_forcing_bode(ctx.grid, designs, roll, speed)[0],
                                f"fig{16 + i}_hand_road_forcing",
                                f"Figs 16–18 analogue: road forcing |δ/d| at roll {roll:g} deg, "
                                f"{speed:g} m/s, hand designs"))
    return "\n".join(parts)


MISSING_TEXT = "—"


def _mid_roll(ctx: PaperContext) -> float:
    rolls = np.unique(ctx.grid.roll_deg)
    return float(rolls[np.argmin(np.abs(rolls - 15.0))])


def _stability_text(numbers: dict) -> str:
    lines = []
    for name, n in numbers.items():
        if n["stable"]:
            lines.append(f"{name} stabilises every model: J_t = {fmt(n['J_t'])}, "
                         f"J_f = {fmt(n['J_f'])}.")
        else:
            u = n["unstable_at"]
            lines.append(f"{name} leaves a mode unstable (Re λ = {fmt(n['worst_real_part'], 3)} 1/s "
                         f"at {fmt(u['omega'])} rad/s, roll {fmt(u['roll_deg'])} deg, "
                         f"{fmt(u['speed'])} m/s).")
    return " ".join(lines) + "\n"
