"""Section "The machine's steering modes": analogues of the study's Figs 5–10."""

from __future__ import annotations

from synth.paper import plant_figures as F
from synth.paper.context import PaperContext, json_safe
from synth.paper.tables import fmt

TITLE = "The machine's steering modes (Figs 5–10)"

#: The study's published characteristics of its machine, as ``docs/problem.md`` states them
#: (quoted for comparison, never used in a computation).
STUDY = {"wobble_frequency_min": 47.0, "wobble_frequency_max": 57.0, "wobble_onset_speed": 25.0,
         "weave_frequency_low": 10.0, "weave_frequency_high": 28.0,
         "A_frequency": 47.6, "B_frequency": 33.8, "C_frequency": 28.4}


def run(ctx: PaperContext) -> str:
    grid = ctx.grid
    parts, numbers = [], {}
    fig, n5 = F.straight_running_locus(grid)
    numbers["fig5"] = n5
    parts.append(ctx.figure(fig, "fig05_root_locus_straight",
                            "Fig 5 analogue: open-loop eigenvalues, lowest roll angle, no damper, "
                            "speed as the parameter"))
    onset = n5["wobble_onset_speed"]
    parts.append(
        f"Straight running without a damper: wobble frequency {fmt(n5['wobble_frequency_min'])}–"
        f"{fmt(n5['wobble_frequency_max'])} rad/s over {fmt(n5['speed_min'])}–{fmt(n5['speed_max'])} m/s, "
        + (f"unstable above {fmt(onset)} m/s" if onset is not None else "stable at every speed")
        + f"; weave frequency {fmt(n5['weave_frequency_low_speed'])} rad/s at the lowest speed and "
        f"{fmt(n5['weave_frequency_high_speed'])} rad/s at the highest (study: wobble "
        f"{fmt(STUDY['wobble_frequency_min'])}–{fmt(STUDY['wobble_frequency_max'])} rad/s, unstable "
        f"above about {fmt(STUDY['wobble_onset_speed'])} m/s; weave about "
        f"{fmt(STUDY['weave_frequency_low'])} to {fmt(STUDY['weave_frequency_high'])} rad/s).\n")
    fig, n6 = F.rolled_loci(grid)
    numbers["fig6"] = n6
    parts.append(ctx.figure(fig, "fig06_root_loci_roll",
                            "Fig 6 analogue: root loci with speed at four roll angles, nominal damper"))
    rows = " ".join(
        f"roll {r} deg: wobble ζ {fmt(v['wobble_zeta_low_speed'], 3)} at {fmt(v['speed_low'])} m/s, "
        f"{fmt(v['wobble_zeta_high_speed'], 3)} at {fmt(v['speed_high'])} m/s; weave ζ "
        f"{fmt(v['weave_zeta_high_speed'], 3)} at {fmt(v['speed_high'])} m/s."
        for r, v in n6["per_roll"].items())
    parts.append(f"With the nominal damper ({fmt(n6['damper'])} N·m·s/rad): {rows}\n")
    fig, n7 = F.nyquist_plot(grid)
    numbers["fig7"] = n7
    parts.append(ctx.figure(fig, "fig07_nyquist_sG", "Fig 7 analogue: Nyquist plot of sG(jω) "
                                                     "with the points A, B, C"))
    parts.append(_nyquist_text(n7))
    for i, element in enumerate(("damper", "spring", "inerter")):
        fig, n = F.element_effect(grid, element)
        numbers[f"fig{8 + i}"] = n
        parts.append(ctx.figure(fig, f"fig{8 + i:02d}_{element}_effect",
                                f"Fig {8 + i} analogue: effect of a steering {element}"))
        parts.append(_element_text(n))
    numbers["study"] = STUDY
    ctx.results["plant"] = json_safe(numbers)
    return "\n".join(parts)


def _nyquist_text(n: dict) -> str:
    if n["A_value"] is None or n["C_value"] is None:
        return (f"At roll {fmt(n['roll_deg'])} deg and {fmt(n['speed'])} m/s the plot does not "
                "cross the negative real axis in both the wobble and the weave band, so A and C "
                "are not both defined.\n")
    lo, hi = n["damper_range"]
    inside = lo < 1 / -n["nominal_point"] < hi
    return (f"At roll {fmt(n['roll_deg'])} deg and {fmt(n['speed'])} m/s sG(jω) crosses the "
            f"negative real axis at A = {fmt(n['A_value'])} ({fmt(n['A_frequency'])} rad/s, "
            f"wobble) and C = {fmt(n['C_value'])} ({fmt(n['C_frequency'])} rad/s, weave)"
            + (f", with the cusp B at {fmt(n['B_frequency'])} rad/s" if n["B_frequency"] else "")
            + f". A damper c stabilises both modes for {fmt(lo)} < c < {fmt(hi)} N·m·s/rad"
            + _range_check_text(n.get("damper_range_check")) + "; the "
            f"nominal point −1/c = {fmt(n['nominal_point'])} lies "
            + ("between A and C" if inside else "outside A–C")
            + f" (study: A {fmt(STUDY['A_frequency'])}, B {fmt(STUDY['B_frequency'])}, C "
              f"{fmt(STUDY['C_frequency'])} rad/s, −1/c roughly midway).\n")


def _range_check_text(check: dict | None) -> str:
    """The closed-loop check of the Nyquist damper range, in words from its numbers."""
    if check is None:
        return " (not checked: the crossings give no range)"
    pts = check["points"]
    inside = [p for p in pts if p["where"] == "inside"]
    text = (" (closed-loop eigenvalues at this trim: largest Re λ of the oscillatory modes "
            + ", ".join(f"{fmt(p['max_real_part'], 3)} 1/s at c = {fmt(p['c'])}" for p in inside)
            + f" inside; {fmt(pts[0]['max_real_part'], 3)} 1/s ({pts[0]['mode']}, "
            f"{fmt(pts[0]['omega'])} rad/s) at c = {fmt(pts[0]['c'])} below and "
            f"{fmt(pts[-1]['max_real_part'], 3)} 1/s ({pts[-1]['mode']}, {fmt(pts[-1]['omega'])} "
            f"rad/s) at c = {fmt(pts[-1]['c'])} above")
    confirmed = (check["inside_stable"] and check["below_unstable_mode"] == "wobble"
                 and check["above_unstable_mode"] == "weave")
    return text + (": confirmed)" if confirmed else ": NOT confirmed)")


def _element_text(n: dict) -> str:
    def numbers(d: dict) -> str:
        text = (f"wobble {fmt(d['wobble_frequency_min'])}–{fmt(d['wobble_frequency_max'])} "
                f"rad/s, largest real parts wobble {fmt(d['wobble_max_real_part'], 3)}, weave "
                f"{fmt(d['weave_max_real_part'], 3)} 1/s")
        ends = [f"{m} followed down to {fmt(d[f'{m}_lowest_speed'])} m/s only (below, it "
                f"{d[f'{m}_end']})" for m in ("wobble", "weave")
                if d[f"{m}_end"] is not None and d[f"{m}_lowest_speed"] is not None]
        return text + "".join(f", {e}" for e in ends)

    base = n["per_value"]["0"]
    parts = [f"{fmt(v)} {n['unit']}: {numbers(n['per_value'][f'{v:g}'])}" for v in n["values"]]
    return (f"Steering {n['element']}: without it {numbers(base)}; " + "; ".join(parts) + ".\n")
