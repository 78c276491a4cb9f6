"""The plant-v3 candidate fit of issue 18: the damper results, A and C, with the weave
edge at the envelope's end (``docs/calibration.md``, "The v3 candidate").

The A-and-C trial (``gsxr1000_ac_trial_params.json``) met A and C but its straight-running
weave lost rule (a) at the lowest damper near 63–69 m/s, not at 75 m/s.  Quick probes
(straight running, 55–75 m/s) found values that flatten that curve without moving its
level much: the main frame's product of inertia Ixz, the front unsprung mass, the rider
upper body's height, the drag area, the twist stiffness and the wheels' spin inertias.
This module adds them to the fitted set (:data:`V3_FIT_PARAMETERS`) and fits
:func:`v3_residuals`: the A-and-C objective of :mod:`synth.calibration.damper_fit` on its
subset plus straight running at :data:`STRAIGHT_SPEEDS`, with the machine's total mass
kept (:func:`keep_total_mass`: mass given to the front unsprung body is taken from the
main frame, whose total is a known value).

v3b (``docs/calibration.md``, "v3b"): the candidate with :data:`V3B_CHANGES`, found by the
probes :func:`jf_shape` and :func:`probe`, checked by :func:`full_targets` and
:func:`jf_dense_check`, written by :func:`write_v3b`; :func:`v3b_residuals` is the
(stalled) fit of the (45 deg, 9 m/s) variant's trade-off.
"""

from __future__ import annotations

import copy
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from synth.calibration import damper as D
from synth.calibration import damper_fit as F
from synth.calibration import trends as TR
from synth.calibration import parameter_set as ps
from synth.calibration.artefact import build_points
from synth.calibration.calibrate import DAMPER_FIT_PARAMETERS
from synth.calibration.damper import STUDY, DamperLoop, jf_optimum
from synth.calibration.linear_models import PlantEvaluator
from synth.calibration.measure import measure
from synth.errors import ParameterError, SynthError
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, FrequencyResponseSet, design_frequencies

#: The machine's total mass with the 72 kg rider (kg): 205 kg ready to ride + 72 kg.
TOTAL_MASS_KG = 277.0
#: Straight-running speeds (m/s) added to the subset: the weave edge's competitors.
STRAIGHT_SPEEDS = (55.0, 57.0, 59.0, 61.0, 63.0, 65.0, 67.0, 69.0, 71.0, 73.0)
EXTRA_V3 = F.EXTRA_AC + (((0.0,), STRAIGHT_SPEEDS),)
#: The values fitted for v3: v2's 13 and the levers of the probes.
V3_FIT_PARAMETERS = DAMPER_FIT_PARAMETERS + (
    "inertias_kgm2.main_frame.Ixz",
    "masses_kg.front_suspension_body_Mff_sus",
    "points_m.p10_centre_of_mass_rider_upper_body.z",
    "aerodynamics.drag_area_CDA_m2",
    "compliances.rider_upper_body_lean_restraint_frequency_Hz",
)
#: Weights: the A-and-C objective's, the upper edge on the study's trims ×4.
WEIGHTS_V3 = np.array([1.0, 1.0, 2.5, 4.0, 2.0, 3.0, 1.5, 1.0, 1.0, 1.0])
#: Bounds and reasons added to the provenance of values the earlier fits did not free.
NEW_BOUNDS = {
    "points_m.p10_centre_of_mass_rider_upper_body.z": (
        [-1.20, -1.05], "tucked to sitting-up sports posture: the 44.6 kg torso, head and arms' "
        "CoM 0.15-0.30 m above the 0.90 m hip (0.81 m seat, rider 1.75 m)"),
    "inertias_kgm2.main_frame.Ixz": (
        [0.0, 4.0], "frame, engine, fuel and lower rider: the mass ahead of the CoM sits low "
        "(engine, exhaust) and the mass behind high (seat, rider's thighs), Ixz >= 0 and below "
        "a tenth of Iyy"),
    "masses_kg.front_suspension_body_Mff_sus": (
        [5.0, 11.0], "USD inner tubes, axle, radial calipers, front mudguard: unsprung front "
        "mass besides the wheel, 5-11 kg; taken from the main frame (total known)"),
    "aerodynamics.drag_area_CDA_m2": (
        [0.25, 0.40], "supersport, tucked to sitting-up rider: C_D A 0.25-0.40 m^2"),
    "compliances.rider_upper_body_lean_restraint_frequency_Hz": (
        [3.0, 12.0], "the 11.7 Hz is a secondary quote (issue 18, decision 3); a relaxed to "
        "braced rider's hip, 3-12 Hz"),
}


def with_bounds(layout: dict[str, Any]) -> dict[str, Any]:
    """A copy of ``layout`` whose provenance carries :data:`NEW_BOUNDS` (status of a known
    value is left alone)."""
    out = copy.deepcopy(layout)
    for path, (bounds, reason) in NEW_BOUNDS.items():
        info = out["provenance"][path]
        info["bounds"] = list(bounds)
        info["bounds_reason"] = reason
    return out


def keep_total_mass(layout: dict[str, Any]) -> dict[str, Any]:
    """``layout`` (in place) with the main frame's mass set so the bodies sum to
    :data:`TOTAL_MASS_KG`, and the derived values redone."""
    m = layout["masses_kg"]
    m["main_frame_Mmain"] += TOTAL_MASS_KG - sum(m.values())
    ps.update_derived(layout)
    return layout


def v3_residuals(layout: dict[str, Any]) -> np.ndarray:
    """The v3 objective (module level, so worker processes can pickle it)."""
    return F.damper_residuals(keep_total_mass(copy.deepcopy(layout)), WEIGHTS_V3, EXTRA_V3)


#: Trims of the J_f terms: the high-roll, low-speed wobble where J_f's worst case lies
#: (study: (45 deg, 9 m/s)) and the weave trims that cap its optimum's c.
JF_ROLLS = (0.0, 15.0, 30.0, 39.0, 42.0, 45.0)
JF_SPEEDS = (7.0, 9.0, 11.0, 13.0, 15.0, 17.0, 19.0, 21.0, 31.0, 41.0, 55.0, 65.0, 71.0, 75.0)


def jf_terms(layout: dict[str, Any], low: float, high: float) -> np.ndarray:
    """Three residuals of J_f on :data:`JF_ROLLS` × :data:`JF_SPEEDS` (84 trims) inside the damper
    band [low, high]: its optimum's c (5 %), log J_f/109.84 (0.1), and how much the worst
    trim above 15 m/s exceeds the worst at ≥ 39 deg and ≤ 15 m/s at that optimum (1 % of J_f; 0 when
    the worst is at ≤ 15 m/s, the study's (45 deg, 9 m/s))."""

    grid = build_points(ps.parameters_of(layout), JF_ROLLS, JF_SPEEDS)[0]
    fr = FrequencyResponseSet.from_grid(grid, design_frequencies())
    opt = jf_optimum(fr, low, high)
    c = opt["c"]
    per = D.jf_per_frequency(fr, c).max(axis=1)
    slow = np.asarray(fr.speed) <= 15.0
    high = np.asarray(fr.roll_deg) >= 39.0
    excess = max(0.0, per[~slow].max() - per[slow & high].max()) / (0.01 * opt["J"])
    st = STUDY["jf"]
    return np.array([(c - st["c"]) / (0.05 * st["c"]), np.log(opt["J"] / st["J"]) / 0.1, excess])


def v3_residuals_jf(layout: dict[str, Any]) -> np.ndarray:
    """:func:`v3_residuals` and :func:`jf_terms` (13 residuals; 10 each when the band is
    lost or a trim fails)."""
    lay = keep_total_mass(copy.deepcopy(layout))
    try:
        res = F.analyse(lay, EXTRA_V3)
        base = F.residuals(res) * WEIGHTS_V3
        if not res["band_low"] < res["band_high"]:
            return np.concatenate([base, np.full(3, 10.0)])
        return np.concatenate([base, jf_terms(lay, res["band_low"], res["band_high"])])
    except (SynthError, ValueError):
        return np.full(F.RESIDUALS + 3, 10.0)


#: Speeds (m/s) of the straight-running weave-edge probe.
PROBE_SPEEDS = (55.0, 61.0, 65.0, 69.0, 73.0, 75.0)


def straight_weave_curve(layout: dict[str, Any], speeds=PROBE_SPEEDS) -> dict[str, Any]:
    """Straight-running damper probe (≈ 1 s): the upper critical damper (N·m·s/rad) at
    each speed (m/s), its ``slope`` c(last) − min c(others) (≤ 0: the weave edge is at the
    last speed), and A's (damper, frequency) and C's frequency (rad/s) at the last speed."""

    ev = PlantEvaluator(ps.parameters_of(keep_total_mass(copy.deepcopy(layout))))
    keys = [(0.0, float(v)) for v in speeds]
    d = F.critical_dampers(DamperLoop([s.model for s in ev.straight(speeds)], keys))
    c = np.array([d[k][2] for k in keys])
    last = d[keys[-1]]
    return {"c_high": c, "slope": float(c[-1] - c[:-1].min()), "A_damper": last[0],
            "A_omega": last[1], "C_omega": last[3]}


def straight_residuals(layout: dict[str, Any]) -> np.ndarray:
    """Residuals of the straight-running pre-fit: c_high(75) = 9.1992 (2 %), slope ≤ −0.1
    (0.05), A's and C's frequencies 47.6 and 28.36 rad/s (1.5 %), A's damper ≈ 5.6 (soft)."""

    try:
        w = straight_weave_curve(layout)
    except (SynthError, ValueError, np.linalg.LinAlgError):   # an unreachable trim, a failed linearisation
        return np.full(5, 10.0)

    def f(x, default=5.0):
        return x if math.isfinite(x) else default

    return np.array([f((w["c_high"][-1] - 9.1992) / (0.02 * 9.1992)),
                     f(max(0.0, w["slope"] + 0.1) / 0.05),
                     f((w["A_omega"] - 47.6) / (0.015 * 47.6)), f((w["C_omega"] - 28.36) / (0.015 * 28.36)),
                     f(0.5 * (w["A_damper"] - 5.6), 3.0)])


#: Values of the straight-running pre-fit (the probes' levers; fit 1 of docs/calibration.md).
PREFIT_PARAMETERS = (
    "inertias_kgm2.rear_wheel_spin_Iyy", "inertias_kgm2.front_wheel_spin_Iyy",
    "compliances.frame_twist_stiffness_Nm_per_rad", "compliances.frame_twist_damping_Nms_per_rad",
    "inertias_kgm2.main_frame.Ixz", "points_m.p8_centre_of_mass_main_frame.x",
    "compliances.rider_upper_body_lean_restraint_frequency_Hz", "inertias_kgm2.front_steer_body.Izz",
    "tyres_motorcycle_magic_formula.relaxation_scale.rear", "aerodynamics.drag_area_CDA_m2",
    "masses_kg.front_suspension_body_Mff_sus", "points_m.p10_centre_of_mass_rider_upper_body.z",
)




# --------------------------------------------------------------------------------------
# v3b: J_f's worst trim at high roll and <= 15 m/s (docs/calibration.md, "v3b")

#: Parameter file of the v3 candidate (the starting point of every v3b probe).
V3_FILE = "gsxr1000_v3_candidate_params.json"
#: Parameter file of v3b: the shipped plant v3 (:func:`write_v3b` writes it).
V3B_FILE = ps.PARAMETER_FILE
#: v3b = the v3 candidate with these two values changed (provenance path -> value): the
#: main frame's product of inertia back to its starting estimate (v2's and the A-and-C
#: trial's 2.0 kg·m²), which moves the 45 deg wobble's J_f peak from 17 to 15 m/s but
#: raises the 75 m/s weave's upper critical damper above the low-speed cap at (18 deg,
#: 7 m/s); the rear relaxation scale 1.289 -> 1.37, which brings that damper back below
#: the cap (docs/calibration.md, "v3b").
V3B_CHANGES = {
    "inertias_kgm2.main_frame.Ixz": 2.0,
    "tyres_motorcycle_magic_formula.relaxation_scale.rear": 1.37,
}
#: Why each value of :data:`V3B_CHANGES` moved (the provenance's ``calibration_reason``).
V3B_REASONS = {
    "inertias_kgm2.main_frame.Ixz": (
        "v3b (docs/calibration.md, 'v3b'): 2.0, back to its starting estimate (v3 candidate "
        "1.064): moves the 45 deg wobble's J_f peak from 17 to 15 m/s"),
    "tyres_motorcycle_magic_formula.relaxation_scale.rear": (
        "v3b (docs/calibration.md, 'v3b'): 1.37 (v3 candidate 1.2891): restores the 75 m/s "
        "weave's critical damper below the low-speed cap at (18 deg, 7 m/s) after Ixz 2.0; "
        "sigma 0.26 m at low speed, 0.52 m at 75 m/s"),
}
#: Speeds (m/s) of the quick J_f-shape probe at high roll.
JF_PROBE_SPEEDS = (7.0, 9.0, 11.0, 13.0, 15.0, 17.0, 19.0, 21.0)
#: The v3 candidate's J_f-optimal damper above its highest wobble critical damper at 45 deg
#: (7.679 - 6.138 N·m·s/rad): :func:`jf_shape` also reports J_f there.
JF_OFFSET = 1.54


def v3_layout(changes: dict[str, Any] | None = None, base: str = V3_FILE) -> dict[str, Any]:
    """The v3 candidate's layout (with :data:`NEW_BOUNDS`) with ``changes`` (provenance
    path → value) applied, total mass kept and derived values redone.

    Raises
    ------
    ParameterError
        (from the bounds check) if a changed value leaves its provenance bounds.
    """
    lay = with_bounds(ps.load_layout(ps.data_file(base)))
    for path, value in (changes or {}).items():
        info = lay["provenance"].get(path, {})
        lo, hi = info.get("bounds", (-math.inf, math.inf))
        if not lo <= value <= hi:
            raise ParameterError(f"{path} = {value} is outside its provenance bounds [{lo}, {hi}]")
        ps.set_path(lay, path, value)
    return keep_total_mass(lay)


def jf_per_trim(fr, c: float) -> tuple[np.ndarray, np.ndarray]:
    """J_f of the damper ``c`` (N·m·s/rad) per trim of ``fr`` and the index of the design
    frequency where each trim's maximum lies (the measure of
    :func:`synth.calibration.damper.jf_value`, per trim)."""
    val = D.jf_per_frequency(fr, c)
    return val.max(axis=1), val.argmax(axis=1)


def jf_shape(layout: dict[str, Any], c: float, roll: float = 45.0,
             speeds=JF_PROBE_SPEEDS) -> dict[str, Any]:
    """Quick probe (≈ 10 s on one core) of where J_f peaks at high roll.

    Returns, at damper ``c`` (N·m·s/rad), J_f per trim at ``roll`` (deg) over ``speeds``
    (m/s) (``jf``) and the speed of its peak (``peak_speed``, m/s); the same at the
    highest wobble critical damper plus :data:`JF_OFFSET` (``c_rel``, ``jf_rel``,
    ``peak_speed_rel``); the wobble's lower critical damper per speed (``c_low``,
    N·m·s/rad, rule (a)); and the upper critical dampers at (0°, 65/69/75 m/s) and at the
    low-speed cap (18°, 7 m/s) (``c_high_other``)."""
    params = ps.parameters_of(layout)
    grid = build_points(params, (roll,), speeds)[0]
    fr = FrequencyResponseSet.from_grid(grid, design_frequencies())
    keys = list(zip(map(float, grid.roll_deg), map(float, grid.speed)))
    crit = F.critical_dampers(DamperLoop([grid.model(i) for i in range(len(grid))], keys))
    ev = PlantEvaluator(params)
    other = ev.turning((0.0,), (65.0, 69.0, 75.0))
    other.update(ev.turning((18.0,), (7.0,)))
    okeys = sorted(other)
    ocrit = F.critical_dampers(DamperLoop([other[k].model for k in okeys], okeys))
    c_low = np.array([crit[k][0] for k in keys])
    c_rel = float(c_low.max()) + JF_OFFSET
    per, _ = jf_per_trim(fr, c)
    per_rel, _ = jf_per_trim(fr, c_rel)
    return {"jf": per, "peak_speed": float(fr.speed[int(np.argmax(per))]),
            "c_rel": c_rel, "jf_rel": per_rel,
            "peak_speed_rel": float(fr.speed[int(np.argmax(per_rel))]),
            "c_low": c_low, "c_high_other": {k: float(ocrit[k][2]) for k in okeys}}


def jf_ties(fr, c: float, rtol: float = 0.02) -> list[tuple[float, float, float, float]]:
    """Trims whose J_f at damper ``c`` (N·m·s/rad) is within ``rtol`` of the worst, worst
    first: (roll deg, speed m/s, J_f, frequency rad/s of its peak).

    The damper's J_f optimum is a minimax over c of a decreasing branch (the high-roll,
    low-speed wobble) and an increasing one (the 75 m/s weave), so it has two active
    trims of equal J_f; which one :func:`synth.calibration.damper.jf_optimum` names is
    decided by the last digits of its minimiser (cf. J_t's ties,
    :data:`synth.calibration.damper.TIE_RTOL`)."""
    per, arg = jf_per_trim(fr, c)
    order = np.argsort(-per)
    return [(float(fr.roll_deg[i]), float(fr.speed[i]), round(float(per[i]), 3),
             round(float(fr.omega[arg[i]]), 2)) for i in order if per[i] >= per[order[0]] * (1 - rtol)]


def full_targets(layout: dict[str, Any]) -> dict[str, Any]:
    """Every target on the full 560-trim grid Ω (≈ 20 s on one core): the damper
    characteristics (:func:`synth.calibration.damper.target_values`), the straight-running
    targets (:func:`synth.calibration.measure.measure`), and ``jf_ties``
    (:func:`jf_ties` at the J_f optimum)."""
    params = ps.parameters_of(layout)
    grid = build_points(params, PAPER_ROLLS_DEG, PAPER_SPEEDS)[0]
    fr = FrequencyResponseSet.from_grid(grid, design_frequencies())
    ch = D.characteristics(grid, fr)
    out: dict[str, Any] = dict(D.target_values(ch))
    out.update(measure(PlantEvaluator(params), feasibility=False).values)
    if ch["jf"]:
        out["jf_ties"] = jf_ties(fr, ch["jf"]["c"])
    return out


def probe(changes: dict[str, Any] | None = None, full: bool = True, c: float = 7.68,
          log: str | Path | None = None, note: str = "") -> dict[str, Any]:
    """The v3b driver: the v3 candidate with ``changes`` (provenance path → value), measured
    on the full grid (:func:`full_targets`, ``full=True``) or by the quick high-roll probe
    (:func:`jf_shape` at damper ``c``, N·m·s/rad); the record (changes, results, seconds)
    is appended as one JSON line to ``log`` if given."""
    t0 = time.time()
    lay = v3_layout(changes)
    if full:
        res = full_targets(lay)
    else:
        r = jf_shape(lay, c)
        res = {"c": c, **{k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in r.items()
                          if k != "c_high_other"},
               "c_high_other": {str(k): v for k, v in r["c_high_other"].items()}}
    rec = {"changes": dict(changes or {}), "full": full, "results": res,
           "seconds": round(time.time() - t0, 1), "note": note}
    if log is not None:
        with open(log, "a") as fh:
            fh.write(json.dumps(rec, default=float) + "\n")
    return rec


def v3b_layout(measured: dict[str, Any] | None = None) -> dict[str, Any]:
    """The v3b parameter set: the v3 candidate with :data:`V3B_CHANGES`, provenance updated
    (status ``calibrated``, a ``calibration_reason`` each, the v3 candidate's value as
    ``v3_candidate_value``) and, if ``measured`` (:func:`full_targets` of this layout) is
    given, a ``calibration.issue18_v3b`` record of it."""
    v3 = v3_layout()
    lay = v3_layout(V3B_CHANGES)
    for path in V3B_CHANGES:
        info = lay["provenance"][path]
        info["status"] = "calibrated"
        info["source"] = "synth.calibration.v3_fit (v3b: two values changed from the v3 candidate)"
        info["calibration_reason"] = V3B_REASONS[path]
        info["v3_candidate_value"] = ps.get_path(v3, path)
    lay["provenance_summary"] = (
        "Plant v3, the shipped plant (issue 18; docs/calibration.md, 'v3b'): the v3 candidate "
        "(gsxr1000_v3_candidate_params.json) with the main frame's Ixz 2.0 kg m^2 and the rear "
        "relaxation scale 1.37. Meets every 'done when' item of issue 18 on the full grid "
        "(J_f's worst trim (45 deg, 15 m/s), a tie with weave (0 deg, 75 m/s)). Previous "
        "plant: gsxr1000_v2_params.json. Suzuki GSX-R1000 (2001-2004) with a 72 kg rider in "
        "the layout of the Sharp & Limebeer (2001) model (synth/data/sl2001.json). Known values "
        "from synth/data/gsxr1000.json; the rest estimated (one-line reason each) and the "
        "calibrated ones fitted by synth.calibration to the published characteristics of the "
        "study (docs/problem.md). See 'provenance'.")
    rec = {"note": "the v3 candidate with synth.calibration.v3_fit.V3B_CHANGES (one-at-a-time "
                   "probes and a short hand scan, docs/calibration.md 'v3b'); total mass kept",
           "changes": dict(V3B_CHANGES)}
    if measured is not None:
        rec["full_grid"] = measured
    lay["calibration"]["issue18_v3b"] = rec
    return lay


def write_v3b(path: str | Path | None = None) -> dict[str, Any]:
    """Measure v3b on the full grid and write its parameter file (default
    ``synth/data/`` :data:`V3B_FILE`, through :func:`~synth.calibration.parameter_set.write_layout`,
    which checks every value against its provenance bounds); returns the measurement."""
    measured = full_targets(v3b_layout())
    dense = jf_dense_check(v3b_layout())
    measured["jf_dense_check"] = {
        k: {"c": round(v["c"], 4), "J": round(v["J"], 3),
            "worst_high_roll_trims": [t for t in v["per_trim"] if t[0] >= 39.0][:3]}
        for k, v in dense.items()}
    def lead(name):
        (r1, s1, j1), (r2, s2, j2) = measured["jf_dense_check"][name]["worst_high_roll_trims"][:2]
        return f"({r1:g}, {s1:g}) {100 * (j1 / j2 - 1):.1f} % above ({r2:g}, {s2:g})"

    measured["caveats"] = (
        "J_f's optimum is a tie of the high-roll wobble branch and the weave branch (jf_ties): "
        "damper.jf_optimum lists both and the wobble is reported, as the study reports its "
        "optima (damper.as_the_study_reports). On the wobble "
        f"branch, on the 100 design frequencies (the definition): {lead('design')}; on a "
        f"2000-point frequency grid: {lead('dense')} (jf_dense_check)")

    def clean(v):
        if isinstance(v, float):
            return round(v, 4) if math.isfinite(v) else None
        return v

    ps.write_layout(v3b_layout({k: clean(v) for k, v in measured.items()}),
                    ps.data_file(V3B_FILE) if path is None else Path(path))
    return measured


#: Trims of :func:`jf_dense_check`: the high-roll wobble branch and the weave branch of
#: the J_f optimum.
DENSE_ROLLS = (39.0, 42.0, 45.0)
DENSE_SPEEDS = (7.0, 9.0, 11.0, 13.0, 15.0, 17.0, 19.0, 21.0)
DENSE_WEAVE_SPEEDS = (65.0, 69.0, 71.0, 73.0, 75.0)


def jf_dense_check(layout: dict[str, Any], points: int = 2000) -> dict[str, Any]:
    """An independent check of J_f's worst trim (≈ 15 s): the J_f optimum on the trims of
    :data:`DENSE_ROLLS` × :data:`DENSE_SPEEDS` and (0°, :data:`DENSE_WEAVE_SPEEDS`), once on
    the 100 design frequencies (the definition) and once on ``points`` log-spaced
    frequencies over the same range (the design grid samples a lightly damped wobble's
    resonance peak at ≈ 1.3 % spacing, so its J_f per trim is a lower bound).

    Returns per grid (``design``, ``dense``): the optimum's c (N·m·s/rad) and J_f, and the
    J_f per trim there, worst first (roll deg, speed m/s, J_f)."""
    params = ps.parameters_of(layout)
    g1 = build_points(params, DENSE_ROLLS, DENSE_SPEEDS)[0]
    g2 = build_points(params, (0.0,), DENSE_WEAVE_SPEEDS)[0]
    w = design_frequencies()
    out = {}
    for name, om in (("design", w), ("dense", np.geomspace(w.min(), w.max(), points))):
        frs = [FrequencyResponseSet.from_grid(g, om) for g in (g1, g2)]

        def worst(c):
            return max(float(jf_per_trim(fr, c)[0].max()) for fr in frs)

        c = D._argmin_1d(worst, 6.0, 9.2)
        rows = []
        for fr in frs:
            per = jf_per_trim(fr, c)[0]
            rows += [(float(r), float(s), round(float(j), 2)) for r, s, j in zip(fr.roll_deg, fr.speed, per)]
        rows.sort(key=lambda t: -t[2])
        out[name] = {"c": c, "J": worst(c), "per_trim": rows}
    return out


#: Values of the v3b fit (:func:`v3b_residuals`), from v3b: the steer body's yaw inertia
#: and the front relaxation (which, lowered together, move the 45 deg wobble's J_f peak
#: to low speed), the aerodynamic centre's height and the main frame's yaw inertia (A's
#: frequency and the wobble onset), the rear relaxation (the 75 m/s weave edge) and the
#: twist damping (the band's lower end).
V3B_FIT_PARAMETERS = (
    "inertias_kgm2.front_steer_body.Izz",
    "tyres_motorcycle_magic_formula.relaxation_scale.front",
    "points_m.p1_aerodynamic_centre_of_pressure.z",
    "inertias_kgm2.main_frame.Izz",
    "tyres_motorcycle_magic_formula.relaxation_scale.rear",
    "compliances.frame_twist_damping_Nms_per_rad",
)
#: Names of :func:`v3b_residuals`' entries, in order.
V3B_RESIDUALS = ("band_low", "weave_c75", "cap_margin", "slope", "A_omega", "C_omega",
                 "onset", "wobble_max", "A_value", "jf_margin_design", "jf_margin_dense",
                 "jf_c", "jf_J")


def _jf_margin(per_trim: list[tuple[float, float, float]]) -> float:
    """log of (worst J_f at ≥ 39 deg and ≤ 15 m/s) / (worst at ≥ 39 deg and > 15 m/s)."""
    slow = max(j for r, s, j in per_trim if r >= 39.0 and s <= 15.0)
    fast = max(j for r, s, j in per_trim if r >= 39.0 and s > 15.0)
    return math.log(slow / fast)


def v3b_measures(layout: dict[str, Any]) -> dict[str, float]:
    """The quantities of :func:`v3b_residuals` on a subset (≈ 5 s): the 45 deg wobble's
    highest lower critical damper (the band's lower end, N·m·s/rad), the 75 m/s weave's
    upper critical damper and the low-speed cap at (18 deg, 7 m/s), the weave curve's
    slope, A's and C's frequencies and A's value, the wobble onset and highest frequency,
    the J_f optimum on :func:`jf_dense_check`'s trims and its worst-trim margins
    (:func:`_jf_margin`, > 0: the worst wobble trim is at ≤ 15 m/s) on both frequency grids."""
    lay = keep_total_mass(copy.deepcopy(layout))
    params = ps.parameters_of(lay)
    g = build_points(params, (45.0,), (9.0, 11.0, 13.0, 15.0, 17.0, 19.0))[0]
    keys = list(zip(map(float, g.roll_deg), map(float, g.speed)))
    crit = F.critical_dampers(DamperLoop([g.model(i) for i in range(len(g))], keys))
    ev = PlantEvaluator(params)
    cap_trim = ev.turning((18.0,), (7.0,))[(18.0, 7.0)]
    cap = F.critical_dampers(DamperLoop([cap_trim.model], [(18.0, 7.0)]))[(18.0, 7.0)][2]
    sw = straight_weave_curve(lay)
    m = measure(ev, feasibility=False).values
    d = jf_dense_check(lay)
    return {"band_low": max(v[0] for v in crit.values()), "weave_c75": float(sw["c_high"][-1]),
            "cap": cap, "slope": sw["slope"], "A_omega": sw["A_omega"], "C_omega": sw["C_omega"],
            "onset": m["wobble_onset_speed"], "wobble_max": m["wobble_frequency_max"],
            "A_value": m["A_value"], "jf_c": d["design"]["c"], "jf_J": d["design"]["J"],
            "jf_margin_design": _jf_margin(d["design"]["per_trim"]),
            "jf_margin_dense": _jf_margin(d["dense"]["per_trim"])}


def v3b_residuals(layout: dict[str, Any]) -> np.ndarray:
    """Residuals (:data:`V3B_RESIDUALS`) of the v3b fit on :func:`v3b_measures`: band's
    lower end 6.1328 (1 %), 75 m/s weave edge 9.12 (1 %) at least 0.1 below the low-speed
    cap (hinge, 0.02) with the weave curve falling to 75 m/s (slope ≤ −0.05, hinge 0.05),
    A and C 47.6 / 28.36 rad/s (1.5 %), onset 25 m/s (1), wobble ≤ 57 rad/s (hinge, 0.5),
    A's value −0.18 (0.02), J_f's worst-trim margins ≥ 0.03 on both frequency grids (hinge,
    0.01), J_f's c 8.0695 (5 %) and J_f 109.84 (10 %); 10 each if a trim fails."""
    try:
        x = v3b_measures(layout)
    except (SynthError, ValueError, np.linalg.LinAlgError):
        return np.full(len(V3B_RESIDUALS), 10.0)

    def f(v, default=5.0):
        return v if math.isfinite(v) else default

    r = [(x["band_low"] - 6.1328) / 0.061, (x["weave_c75"] - 9.12) / 0.091,
         max(0.0, 0.1 - (x["cap"] - x["weave_c75"])) / 0.02, max(0.0, x["slope"] + 0.05) / 0.05,
         (x["A_omega"] - 47.6) / 0.71, (x["C_omega"] - 28.36) / 0.43, (x["onset"] - 25.0) / 1.0,
         max(0.0, x["wobble_max"] - 57.0) / 0.5, (x["A_value"] + 0.18) / 0.02,
         max(0.0, 0.03 - x["jf_margin_design"]) / 0.01, max(0.0, 0.03 - x["jf_margin_dense"]) / 0.01,
         (x["jf_c"] - 8.0695) / 0.40, math.log(x["jf_J"] / 109.84) / 0.1]
    return np.array([f(v) for v in r])


#: The trends plant v3 misses (docs/calibration.md, "What plant v3 misses").
MISSED_TRENDS = ("spring", "inerter", "wobble_roll_low_speed")


def trend_probes(layout: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """The evidence for the missed trends: every calibrated value with bounds moved alone to
    each bound (total mass kept), and which of the qualitative trends
    (:func:`synth.calibration.trends.all_trends`) then hold (≈ 12 s per probe, 41 probes
    for plant v3).  Returns one record per probe: ``probe`` ("path=lo|hi value", or
    "as given"), ``trends`` (name → holds) and ``flips`` (the :data:`MISSED_TRENDS` that
    hold there)."""
    base = ps.load_layout() if layout is None else layout

    def probe(label: str, lay: dict[str, Any]) -> dict[str, Any]:
        held = {t.name: bool(t.holds) for t in TR.all_trends(PlantEvaluator(ps.parameters_of(lay)))}
        return {"probe": label, "trends": held, "flips": [t for t in MISSED_TRENDS if held.get(t)]}

    out = [probe("as given", base)]
    for path, info in base["provenance"].items():
        if info["status"] != "calibrated" or "bounds" not in info:
            continue
        for end, value in zip(("lo", "hi"), info["bounds"]):
            lay = copy.deepcopy(base)
            ps.set_path(lay, path, value)
            out.append(probe(f"{path}={end} {value}", keep_total_mass(lay)))
    return out
