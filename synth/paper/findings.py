"""The study's headline findings checked on our numbers, as sentences with their evidence.

Each check returns a :class:`Finding`: the study's statement, whether it holds on our
model (True, False, or None when it cannot be decided, e.g. because no stabilising design
was found), and the evidence as a sentence built from the computed numbers.  Nothing
here is prewritten: the verdict and every number come from ``results``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from synth.paper.tables import fmt

FOUR = ("SC-1", "SC-2", "SC-3", "SC-4")
#: "slightly worse": within this relative margin of SC-5.
SLIGHTLY = 0.10
#: "several-fold": at least this ratio of worst-case damping ratios.
SEVERAL_FOLD = 2.0
#: "almost undamped": a worst-case damping ratio below this.
ALMOST_UNDAMPED = 0.05
#: The study's road-forcing cut (dB).
ROAD_CUT_DB = 10.0


@dataclass(frozen=True)
class Finding:
    key: str
    statement: str
    holds: bool | None
    evidence: str

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def _J(results: dict, name: str, criterion: str) -> float | None:
    e = results.get("optimised", {}).get("networks", {}).get(name, {}).get(criterion, {})
    return e.get("J") if e.get("stable") else None


def _entry(results: dict, name: str, criterion: str) -> dict:
    return results.get("optimised", {}).get("networks", {}).get(name, {}).get(criterion, {})


def _listing(results: dict, criterion: str, names=FOUR + ("SC-5",)) -> str:
    return ", ".join(f"{n} {fmt(_J(results, n, criterion))}" for n in names)


def every_network_beats_damper(results: dict) -> Finding:
    statement = "Every network beats the damper (SC-2, SC-3, SC-4 and SC-5 below SC-1 on J_t and J_f)."
    verdicts, missing = [], []
    for c in ("Jt", "Jf"):
        base = _J(results, "SC-1", c)
        for n in ("SC-2", "SC-3", "SC-4", "SC-5"):
            J = _J(results, n, c)
            if J is None or base is None:     # no stabilising optimum found: undecided
                missing.append(f"{n} {c}")
            else:
                verdicts.append(J < base)
    holds = None if missing and all(verdicts) else all(verdicts) if verdicts else None
    ev = (f"J_t: {_listing(results, 'Jt')}; J_f: {_listing(results, 'Jf')} "
          "(— : no stabilising optimum found)")
    if missing:
        ev += "; undecided for " + ", ".join(missing)
    return Finding("networks_beat_damper", statement, holds, ev + ".")


def sc2_best_of_four(results: dict) -> Finding:
    statement = ("SC-2 is the best of the four networks on both criteria and only slightly "
                 f"worse than SC-5 (here: within {fmt(100 * SLIGHTLY)} %).")
    parts, holds = [], True
    for c in ("Jt", "Jf"):
        Js = {n: _J(results, n, c) for n in FOUR + ("SC-5",)}
        if Js["SC-2"] is None:
            return Finding("sc2_best", statement, None,
                           f"No stabilising SC-2 optimum on {c.replace('J', 'J_')}: "
                           f"{_listing(results, c)}.")
        others = [J for n, J in Js.items() if n in FOUR and n != "SC-2" and J is not None]
        best = all(Js["SC-2"] <= J for J in others)
        holds &= best
        if Js["SC-5"] is not None:
            gap = (Js["SC-2"] - Js["SC-5"]) / Js["SC-5"]
            holds &= gap <= SLIGHTLY
            parts.append(f"{c.replace('J', 'J_')}: SC-2 {fmt(Js['SC-2'])} is {'the' if best else 'not the'} best of "
                         f"the four and {fmt(100 * gap, 3)} % above SC-5 {fmt(Js['SC-5'])}")
        else:
            parts.append(f"{c.replace('J', 'J_')}: SC-2 {fmt(Js['SC-2'])} is {'the' if best else 'not the'} best of "
                         "the four; no stabilising SC-5")
    return Finding("sc2_best", statement, bool(holds), "; ".join(parts) + ".")


def damper_leaves_wobble_undamped(results: dict) -> Finding:
    statement = ("The optimised damper leaves wobble almost undamped at low speed and high roll, "
                 "and the networks raise the worst-case damping ratio several-fold "
                 f"(here: ζ < {fmt(ALMOST_UNDAMPED)} and a ratio ≥ {fmt(SEVERAL_FOLD)}; "
                 "low speed = the lowest third of the grid's speed range, high roll = the "
                 "highest third of its roll range).")
    d = _entry(results, "SC-1", "Jt")
    if not d.get("stable"):
        return Finding("damper_wobble", statement, None,
                       "No stabilising J_t-optimal damper was found, so this cannot be checked.")
    w = d["worst"]
    plant = results.get("plant_info", {})
    high_roll = w["roll_deg"] >= plant.get("roll_min", 0) + 2 / 3 * (plant.get("roll_max", 45) - plant.get("roll_min", 0))
    low_speed = w["speed"] <= plant.get("speed_min", 7) + 1 / 3 * (plant.get("speed_max", 75) - plant.get("speed_min", 7))
    undamped = d["mode"] == "wobble" and high_roll and low_speed and d["worst_zeta"] < ALMOST_UNDAMPED
    ratios = {n: _entry(results, n, "Jt")["worst_zeta"] / d["worst_zeta"]
              for n in ("SC-2", "SC-3", "SC-4", "SC-5") if _entry(results, n, "Jt").get("stable")}
    several = bool(ratios) and all(r >= SEVERAL_FOLD for r in ratios.values())
    ev = (f"J_t-optimal damper: worst damping ratio {fmt(d['worst_zeta'], 3)} ({d['mode']}, "
          f"{fmt(w['omega'])} rad/s) at roll {fmt(w['roll_deg'])} deg, {fmt(w['speed'])} m/s; "
          "networks' worst damping ratio / damper's: "
          + (", ".join(f"{n} {fmt(r, 3)}" for n, r in ratios.items()) or "none stabilising"))
    return Finding("damper_wobble", statement, bool(undamped and several), ev + ".")


def sc2_margins_and_road(results: dict) -> Finding:
    statement = ("The J_f optimum of SC-2 improves the gain and phase margins over the J_f-optimal "
                 f"damper and cuts the peak wobble road-forcing gain by more than {fmt(ROAD_CUT_DB)} dB.")
    a, b = _entry(results, "SC-1", "Jf"), _entry(results, "SC-2", "Jf")
    if not (a.get("stable") and b.get("stable")):
        return Finding("sc2_margins_road", statement, None,
                       "SC-1 or SC-2 has no stabilising J_f optimum, so this cannot be checked.")
    ma, mb = a["margins"], b["margins"]
    cut = a["wobble_road_peak"]["gain_db"] - b["wobble_road_peak"]["gain_db"]

    def better(key):
        return None if ma[key] is None or mb[key] is None else mb[key] > ma[key]

    gm, pm = better("min_gain_margin_db"), better("min_phase_margin_deg")
    holds = bool(gm) and bool(pm) and cut > ROAD_CUT_DB
    ev = (f"worst |gain margin| {fmt(ma['min_gain_margin_db'], 3)} dB (damper) vs "
          f"{fmt(mb['min_gain_margin_db'], 3)} dB (SC-2); smallest phase margin "
          f"{fmt(ma['min_phase_margin_deg'], 3)}° vs {fmt(mb['min_phase_margin_deg'], 3)}°; "
          f"closest approach to −1 {fmt(ma['min_distance'], 3)} vs {fmt(mb['min_distance'], 3)}; "
          f"peak wobble-band road forcing {fmt(a['wobble_road_peak']['gain_db'], 3)} vs "
          f"{fmt(b['wobble_road_peak']['gain_db'], 3)} dB re 1 rad/m, a cut of {fmt(cut, 3)} dB")
    return Finding("sc2_margins_road", statement, holds, ev + ".")


def wobble_limits_jf(results: dict) -> Finding:
    statement = "The wobble mode limits J_f for every network."
    entries = {n: _entry(results, n, "Jf") for n in FOUR + ("SC-5",)
               if _entry(results, n, "Jf").get("stable")}
    if not entries:
        return Finding("wobble_limits_jf", statement, None, "No stabilising J_f optimum was found.")
    # every mode limiting the optimum counts: at a minimax optimum several trims tie
    modes = {n: e.get("modes") or [e.get("mode")] for n, e in entries.items()}
    ev = ", ".join(f"{n}: {e.get('mode')} ({fmt(e['worst']['omega'])} rad/s)"
                   + (f", tied with {', '.join(m for m in modes[n] if m != e.get('mode'))}"
                      if len(modes[n]) > 1 else "")
                   for n, e in entries.items())
    return Finding("wobble_limits_jf", statement, all("wobble" in m for m in modes.values()),
                   "the modes limiting each J_f optimum (ties within 1e-4 included): " + ev + ".")


CHECKS: tuple[Callable[[dict], Finding], ...] = (
    every_network_beats_damper, sc2_best_of_four, damper_leaves_wobble_undamped,
    sc2_margins_and_road, wobble_limits_jf)


def findings(results: dict) -> list[Finding]:
    """Every check on ``results`` (the report's results dict)."""
    return [check(results) for check in CHECKS]


def verdict_word(holds: bool | None) -> str:
    return {True: "holds", False: "does not hold", None: "undecided"}[holds]
