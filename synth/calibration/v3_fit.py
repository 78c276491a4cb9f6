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
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from synth.calibration import damper_fit as F
from synth.calibration import parameter_set as ps
from synth.calibration.artefact import build_points
from synth.calibration.calibrate import DAMPER_FIT_PARAMETERS
from synth.calibration.damper import STUDY, DamperLoop, jf_optimum
from synth.calibration.linear_models import PlantEvaluator
from synth.errors import SynthError
from synth.lti import FrequencyResponseSet, design_frequencies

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
    d = 1.0 + 1j * fr.omega[None, :] * c * fr.G
    per = np.maximum(np.abs(fr.P11 / d), 16.0 / np.abs(d)).max(axis=1)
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
