"""The ``gsxr1000`` parameter set: built from the facts, the sl2001 template and estimates.

:func:`build_layout` produces the complete parameter file (``synth/data/gsxr1000_params.json``)
in the layout of ``sl2001.json`` plus a top-level ``"provenance"`` dict mapping every field
path to ``{"status": "known"|"estimated"|"calibrated", "source", "reason", "bounds"}``.
The geometry, the masses and inertias and the estimated values are described in
docs/design_notes.md ("The gsxr1000 parameter set").
"""

from __future__ import annotations

import copy
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from synth.errors import ParameterError
from synth.plant.params import from_layout, layout_tyres

PARAMETER_FILE = "gsxr1000_params.json"
FACTS_SOURCE = "gsxr1000.json"
TEMPLATE_SOURCE = "sl2001.json"

STATUSES = ("known", "estimated", "calibrated")


def data_file(name: str) -> Path:
    """Path of a packaged file ``synth/data/<name>``."""
    return Path(str(resources.files("synth") / "data" / name))


def read_json(name: str) -> dict[str, Any]:
    with open(data_file(name)) as fh:
        return json.load(fh)


# --------------------------------------------------------------------------- geometry

def fork_offset(front_radius: float, trail: float, caster_rad: float) -> float:
    """Perpendicular distance (m) of the front wheel centre ahead of the steering axis
    that gives mechanical ``trail`` (m) at wheel ``front_radius`` (m), caster in rad."""
    return front_radius * math.sin(caster_rad) - trail * math.cos(caster_rad)


def steering_axis_ground_x(point: tuple[float, float], caster_rad: float) -> float:
    """x (m) where the steering axis through ``point`` = (x, z) meets the ground z = 0."""
    x, z = point
    return x - z * math.tan(caster_rad)


def to_axis_coordinates(point: tuple[float, float], ground_x: float,
                        caster_rad: float) -> tuple[float, float]:
    """(s, n): distance up the steering axis from its ground point and forward normal
    offset (m) of ``point`` = (x, z)."""
    dx, dz = point[0] - ground_x, point[1]
    s = -dx * math.sin(caster_rad) - dz * math.cos(caster_rad)
    n = dx * math.cos(caster_rad) - dz * math.sin(caster_rad)
    return s, n


def from_axis_coordinates(s: float, n: float, ground_x: float,
                          caster_rad: float) -> tuple[float, float]:
    """Inverse of :func:`to_axis_coordinates`: (x, z) in m."""
    x = ground_x - s * math.sin(caster_rad) + n * math.cos(caster_rad)
    z = -s * math.cos(caster_rad) - n * math.sin(caster_rad)
    return x, z


def lean_stiffness(mass: float, inertia_xx: float, joint: tuple[float, float],
                   centre: tuple[float, float], frequency_hz: float) -> float:
    """Lean restraint stiffness (N·m/rad) giving ``frequency_hz`` to a body of ``mass``
    (kg) and roll inertia ``inertia_xx`` (kg·m², about its CoM) pivoting about the
    x axis through ``joint`` (CoM at ``centre``; points (x, z) in m)."""
    arm = centre[1] - joint[1]
    inertia_joint = inertia_xx + mass * arm * arm
    return inertia_joint * (2.0 * math.pi * frequency_hz) ** 2


def lean_inertia_about_joint(layout: dict[str, Any]) -> float:
    """Upper-body roll inertia (kg·m²) about the lean joint p9 of a layout dict."""
    pts = layout["points_m"]
    arm = pts["p10_centre_of_mass_rider_upper_body"][1] - pts["p9_rider_upper_body_joint_on_main_frame"][1]
    m = layout["masses_kg"]["rider_upper_body_Mubr"]
    return layout["inertias_kgm2"]["rider_upper_body"]["Ixx"] + m * arm * arm


# --------------------------------------------------------------------------- field paths

def get_path(layout: dict[str, Any], path: str) -> float:
    """Value at a provenance path; ``.x``/``.z`` index a point's coordinates."""
    node, key = _parent(layout, path)
    if isinstance(node, list):
        return float(node[key])
    return node[key]


def set_path(layout: dict[str, Any], path: str, value: Any) -> None:
    """Set the value at a provenance path (in place)."""
    node, key = _parent(layout, path)
    node[key] = value


def _parent(layout: dict[str, Any], path: str):
    parts = path.split(".")
    node: Any = layout
    for i, part in enumerate(parts[:-1]):
        if not isinstance(node, dict) or part not in node:
            raise ParameterError(f"parameter '{'.'.join(parts[: i + 1])}': missing")
        node = node[part]
    last = parts[-1]
    if isinstance(node, list):
        if last not in ("x", "z"):
            raise ParameterError(f"parameter '{path}': a point coordinate must end in .x or .z")
        return node, 0 if last == "x" else 1
    if not isinstance(node, dict) or last not in node:
        raise ParameterError(f"parameter '{path}': missing")
    return node, last


def value_paths(layout: dict[str, Any]) -> list[str]:
    """Every numeric leaf of a layout (points split into .x and .z), excluding the
    provenance and free-text fields."""
    skip = {"provenance", "name", "what_this_is", "frame", "point_coordinates_are", "note",
            "calibration"}
    out: list[str] = []

    def walk(node: Any, prefix: str) -> None:
        if isinstance(node, dict):
            for k, v in node.items():
                if k in skip:
                    continue
                walk(v, f"{prefix}.{k}" if prefix else k)
        elif isinstance(node, list) and len(node) == 2 and prefix.startswith("points_m."):
            out.extend([prefix + ".x", prefix + ".z"])
        elif isinstance(node, list):
            out.append(prefix)
        elif isinstance(node, (int, float)) and not isinstance(node, bool):
            out.append(prefix)

    walk(layout, "")
    return out


# --------------------------------------------------------------------------- the builder

@dataclass(frozen=True)
class Entry:
    """One value of the parameter set and its provenance."""

    path: str
    value: Any
    status: str
    source: str
    reason: str
    bounds: tuple[float, float] | None = None

    def provenance(self) -> dict[str, Any]:
        out: dict[str, Any] = {"status": self.status, "source": self.source, "reason": self.reason}
        if self.bounds is not None:
            out["bounds"] = [float(self.bounds[0]), float(self.bounds[1])]
        return out


_FACTS = "gsxr1000.json"
_THESIS = "gsxr1000.json (Evangelou 2004 thesis sec. 9.1, as quoted)"
_EST = "estimate (this file)"
_TEMPLATE = "sl2001.json template"


def _entries() -> list[Entry]:
    """Every value of the set with its provenance (the single place estimates are made)."""
    facts = read_json(FACTS_SOURCE)
    template = read_json(TEMPLATE_SOURCE)
    geo = facts["manufacturer_geometry"]
    meas = facts["measured_values_of_the_study_machine"]
    tyres = facts["tyres_motorcycle_magic_formula"]
    rider = meas["rider"]

    wheelbase = geo["wheelbase_m"]
    caster = math.radians(geo["caster_angle_deg"])
    trail = geo["mechanical_trail_m"]
    r_front = geo["unloaded_tyre_radius_m_from_size"]["front"]
    r_rear = geo["unloaded_tyre_radius_m_from_size"]["rear"]

    E: list[Entry] = []
    add = lambda *a, **k: E.append(Entry(*a, **k))  # noqa: E731

    # ---- masses (kg). Ready-to-ride 205 kg = main frame + steer + fork + wheels.
    m_front_wheel, m_rear_wheel = 12.0, 16.0
    m_steer, m_fork = 9.0, 7.5
    m_upper = rider["mass_kg"] * rider["upper_body_share"]
    m_lower = rider["mass_kg"] - m_upper
    m_bike_frame = geo["ready_to_ride_mass_kg"] - (m_front_wheel + m_rear_wheel + m_steer + m_fork)
    add("masses_kg.front_steer_body_Mff_str", m_steer, "estimated", _EST,
        "upper fork tubes (USD), triple clamps, bars, controls: about 9 kg", (6.0, 13.0))
    add("masses_kg.front_suspension_body_Mff_sus", m_fork, "estimated", _EST,
        "USD inner tubes, axle, radial calipers: unsprung front mass besides the wheel", (5.0, 11.0))
    add("masses_kg.front_wheel_Mfw", m_front_wheel, "estimated", _EST,
        "cast 3.5x17 wheel ~4.5 kg, 120/70 tyre ~4.5 kg, two 320 mm discs ~3 kg", (9.0, 15.0))
    add("masses_kg.rear_wheel_Mrw", m_rear_wheel, "estimated", _EST,
        "cast 6.0x17 wheel ~5.5 kg, 180/55 tyre ~6.5 kg, disc, sprocket, carrier ~4 kg", (12.0, 20.0))
    add("masses_kg.main_frame_Mmain", m_bike_frame + m_lower, "known", _FACTS,
        f"ready-to-ride 205 kg minus the other bike bodies, plus the rider's lower body "
        f"{m_lower:.2f} kg (72 kg x 0.38); swinging arm lumped in (template has no swingarm inertia)")
    add("masses_kg.rider_upper_body_Mubr", m_upper, "known", _FACTS, "72 kg rider x 0.62 upper-body share")
    add("masses_kg.swinging_arm_Mswg_arm", 0.0, "estimated", _TEMPLATE,
        "as in the template: the ~6 kg aluminium arm is lumped into the main frame")

    # ---- points (m). Rear and front wheel centres at the unloaded radii.
    p6 = (wheelbase, -r_front)
    p7 = (0.0, -r_rear)
    ground_x = wheelbase + trail
    sl_caster = template["steering_axis_inclination_from_vertical_rad"]
    sl_pts = template["points_m"]
    sl_ground = steering_axis_ground_x(tuple(sl_pts["p2_twist_axis_joint_with_main_frame"]), sl_caster)
    head = {}
    for key in ("p2_twist_axis_joint_with_main_frame", "p3_centre_of_mass_front_steer_body",
                "p4_joint_front_suspension_and_steer_bodies"):
        s, n = to_axis_coordinates(tuple(sl_pts[key]), sl_ground, sl_caster)
        head[key] = from_axis_coordinates(s, n, ground_x, caster)
    s6, n6 = to_axis_coordinates(p6, ground_x, caster)
    p5 = from_axis_coordinates(s6 + 0.12, n6, ground_x, caster)

    # main frame CoM: bike frame at (0.75, 0.52 m high), rider lower body at (0.50, 0.80)
    bike_x, bike_h, lower_x, lower_h = 0.75, 0.52, 0.50, 0.80
    m_main = m_bike_frame + m_lower
    p8 = ((m_bike_frame * bike_x + m_lower * lower_x) / m_main,
          -(m_bike_frame * bike_h + m_lower * lower_h) / m_main)
    p9, p10 = (0.46, -0.90), (0.58, -1.13)

    def point(key, xz, status, source, reason, bx=None, bz=None):
        add(f"points_m.{key}.x", float(xz[0]), status, source, reason, bx)
        add(f"points_m.{key}.z", float(xz[1]), status, source, reason, bz)

    point("p1_aerodynamic_centre_of_pressure", (0.72, -0.62), "estimated", _EST,
          "centre of frontal area of the tucked rider and fairing, slightly ahead of the main CoM",
          None, (-0.80, -0.45))
    point("p2_twist_axis_joint_with_main_frame", head["p2_twist_axis_joint_with_main_frame"],
          "estimated", _TEMPLATE,
          "steering head: sl2001 distances along/normal to the steering axis moved onto the GSX-R axis")
    point("p3_centre_of_mass_front_steer_body", head["p3_centre_of_mass_front_steer_body"],
          "estimated", _TEMPLATE, "as p2: sl2001 axis coordinates on the GSX-R steering axis")
    point("p4_joint_front_suspension_and_steer_bodies", head["p4_joint_front_suspension_and_steer_bodies"],
          "estimated", _TEMPLATE, "as p2: sl2001 axis coordinates on the GSX-R steering axis")
    point("p5_centre_of_mass_front_suspension_body", p5, "estimated", _EST,
          "on the fork line 0.12 m above the axle (inner tubes and calipers)")
    point("p6_front_wheel_attachment", p6, "known", _FACTS,
          "front wheel centre: wheelbase 1.405 m at the unloaded radius 0.300 m")
    point("p7_rear_wheel_centre", p7, "known", _FACTS, "rear wheel centre at the unloaded radius 0.315 m")
    point("p8_centre_of_mass_main_frame", p8, "estimated", _EST,
          "bike frame CoM at 0.75 m ahead of the rear axle, 0.52 m high (about 53 % front), "
          "combined with the rider's lower body at (0.50, 0.80 m)", (0.60, 0.80), (-0.68, -0.48))
    point("p9_rider_upper_body_joint_on_main_frame", p9, "estimated", _EST,
          "rider's hip on the 0.81 m seat, 0.46 m ahead of the rear axle")
    point("p10_centre_of_mass_rider_upper_body", p10, "estimated", _EST,
          "sports posture: torso leaning forward, CoM 0.26 m from the hip")
    point("p11_swinging_arm_pivot_on_main_frame", (0.555, -0.37), "estimated", _EST,
          "swinging arm about 0.56 m long, pivot 0.37 m high")
    point("p12_rear_spring_on_swinging_arm", (0.0, -r_rear), "estimated", _EST,
          "equivalent unit at the axle (model motion ratio 1, the linkage is in the rates)")
    point("p13_rear_spring_on_main_frame", (0.0, -0.70), "estimated", _EST,
          "equivalent unit vertical above the axle (motion ratio 1)")
    point("p14_centre_of_mass_swinging_arm", (0.28, -0.34), "estimated", _EST,
          "mid-arm (the arm's mass is lumped into the main frame)")

    # ---- inertias (kg·m², about the CoM, main-frame axes at zero steer)
    def inertia(body, values, reason, bounds):
        for axis, v in values.items():
            add(f"inertias_kgm2.{body}.{axis}", v, "estimated", _EST, reason, bounds.get(axis))

    inertia("front_steer_body", {"Ixx": 0.55, "Iyy": 0.80, "Izz": 0.35, "Ixz": 0.0},
            "sl2001 (13.1 kg) scaled to 9 kg of tubes, clamps and bars",
            {"Ixx": (0.3, 0.9), "Izz": (0.15, 0.7)})
    inertia("main_frame", {"Ixx": 11.0, "Iyy": 24.0, "Izz": 16.0, "Ixz": 2.0},
            "188 kg frame+engine+fuel+lower rider; gyration radii ~0.24 (roll), 0.36 (pitch), "
            "0.29 m (yaw); triangle inequality kept (sl2001's 6.9/34.1/21.1 violates it)",
            {"Ixx": (7.0, 16.0), "Iyy": (18.0, 30.0), "Izz": (11.0, 22.0), "Ixz": (0.0, 4.0)})
    inertia("rider_upper_body", {"Ixx": 1.3, "Iyy": 2.1, "Izz": 1.4, "Ixz": 0.3},
            "sl2001 values (44.5 kg upper body; ours 44.6 kg)", {"Ixx": (0.8, 2.0)})
    add("inertias_kgm2.front_wheel_spin_Iyy", 0.45, "estimated", _EST,
        "12 kg with gyration radius 0.195 m (rim, tyre and discs outboard)", (0.35, 0.60))
    add("inertias_kgm2.rear_wheel_spin_Iyy", 0.65, "estimated", _EST,
        "16 kg with gyration radius 0.20 m", (0.50, 0.85))
    add("inertias_kgm2.front_wheel_diametral_Ixx", 0.225, "estimated", _EST,
        "thin disc: half the spin inertia")
    add("inertias_kgm2.rear_wheel_diametral_Ixx", 0.325, "estimated", _EST,
        "thin disc: half the spin inertia")

    # ---- wheels and tyres
    front_tyre, rear_tyre = tyres["front_120_70_ZR17"], tyres["rear_180_55_ZR17"]
    add("wheels_and_tyres.front_wheel_radius_m", r_front, "known", _FACTS, "unloaded radius of a 120/70 ZR17")
    add("wheels_and_tyres.rear_wheel_radius_m", r_rear, "known", _FACTS, "unloaded radius of a 180/55 ZR17")
    add("wheels_and_tyres.front_tyre_crown_radius_m", front_tyre["crown_radius_m"], "known", _THESIS,
        "MF-MC front tyre crown radius")
    add("wheels_and_tyres.rear_tyre_crown_radius_m", rear_tyre["crown_radius_m"], "known", _THESIS,
        "MF-MC rear tyre crown radius")
    kr = tyres["radial_stiffness_N_per_m_estimate"]
    add("wheels_and_tyres.front_tyre_radial_stiffness_N_per_m", kr["front"], "estimated", _FACTS,
        "the facts file's estimate for the front tyre", (100000.0, 180000.0))
    add("wheels_and_tyres.rear_tyre_radial_stiffness_N_per_m", kr["rear"], "estimated", _FACTS,
        "the facts file's estimate for the rear tyre", (100000.0, 200000.0))
    add("steering_axis_inclination_from_vertical_rad", caster, "known", _FACTS, "caster 23.8 deg")

    # ---- suspension. Static loads follow from the CoM positions (see static_loads()).
    unit = meas["rear_suspension_unit"]
    ratio = 2.2
    add("suspension.front_spring_N_per_m", 19000.0, "estimated", _EST,
        "two legs of ~9.5 N/mm springs (sports fork)", (14000.0, 26000.0))
    add("suspension.front_damper_Ns_per_m", 1200.0, "estimated", _EST,
        "fork damping ratio ~0.3 on the ~110 kg front sprung-mass share", (600.0, 2500.0))
    add("suspension.front_spring_preload_N", 0.0, "estimated", _EST,
        "set so the fork is at its nominal extension at the straight-running static load (computed)")
    add("suspension.rear_spring_N_per_m", (unit["spring_N_per_m"] + unit["damper_gas_spring_N_per_m"]) / ratio ** 2,
        "known", _THESIS,
        "unit spring 55000 + gas spring 3570 N/m divided by the linkage ratio squared (2.2, public estimate)")
    add("suspension.rear_damper_Ns_per_m",
        0.5 * (unit["damping_bump_Ns_per_m"] + unit["damping_rebound_Ns_per_m"]) / ratio ** 2, "known", _THESIS,
        "mean of bump 9600 and rebound 13700 N s/m (linear model) divided by 2.2 squared")
    add("suspension.rear_spring_preload_N", 0.0, "estimated", _EST,
        "set so the swinging arm is at its nominal angle at the straight-running static load (computed)")
    add("suspension.linkage_ratio", ratio, "estimated", "public estimate quoted in gsxr1000.json",
        "wheel travel / unit travel of the rising-rate linkage at the static position", (1.8, 2.6))
    add("suspension.static_front_wheel_load_N", 0.0, "estimated", _EST, "computed from the CoM positions")
    add("suspension.static_rear_wheel_load_N", 0.0, "estimated", _EST, "computed from the CoM positions")

    # ---- compliances
    lean_hz = rider["upper_body_lean_restraint_natural_frequency_Hz"]
    lean_k = lean_stiffness(m_upper, 1.3, p9, p10, lean_hz)
    lean_i = 1.3 + m_upper * (p10[1] - p9[1]) ** 2
    add("compliances.rider_upper_body_lean_restraint_frequency_Hz", lean_hz, "estimated", _THESIS,
        "11.7 Hz is a secondary quote, not the study (spec: the study's low-frequency upper-body "
        "mode wins where they disagree); softer restraints down to ~1.5 Hz are a relaxed rider",
        (1.5, 12.0))
    add("compliances.rider_upper_body_lean_stiffness_Nm_per_rad", lean_k, "estimated", _EST,
        "lean restraint frequency with the upper-body roll inertia about the hip joint (computed)")
    add("compliances.rider_upper_body_lean_damping_Nms_per_rad", 0.25 * 2 * math.sqrt(lean_k * lean_i),
        "estimated", _EST, "damping ratio 0.25 of the lean restraint (sl2001's ratio)",
        (0.05 * 2 * math.sqrt(lean_k * lean_i), 0.6 * 2 * math.sqrt(lean_k * lean_i)))
    add("compliances.frame_twist_stiffness_Nm_per_rad", 34100.0, "estimated", _TEMPLATE,
        "sl2001 frame flexibility at the steering head (a stiff modern twin-spar frame may exceed it)",
        (15000.0, 80000.0))
    add("compliances.frame_twist_damping_Nms_per_rad", 99.7, "estimated", _TEMPLATE,
        "sl2001 value (structural damping)", (30.0, 300.0))
    add("compliances.steering_stiffness_Nm_per_rad", 0.0, "known", "spec", "no steering spring on the machine")
    add("compliances.steering_damper_Nms_per_rad", meas["steering_damper_Nms_per_rad"], "known", _THESIS,
        "nominal steering damper (never inside the plant: the compensator loop closes it)")

    # ---- aerodynamics
    add("aerodynamics.drag_area_CDA_m2", 0.32, "estimated", _EST,
        "supersport with a tucked rider, C_D A 0.30-0.35 m^2", (0.25, 0.40))
    add("aerodynamics.lift_area_CLA_m2", 0.10, "estimated", _EST,
        "small positive lift (sl2001 0.114 m^2)", (0.0, 0.2))
    add("aerodynamics.air_density_kg_per_m3", 1.226, "known", "ISA sea level", "standard air")

    # ---- tyres: MF-MC coefficients come from the facts file; relaxation kept here
    relax = tyres["relaxation"]
    add("tyres_motorcycle_magic_formula.source", FACTS_SOURCE, "known", _THESIS,
        "MF-MC coefficients and nominal loads of the study's tyres")
    add("tyres_motorcycle_magic_formula.relaxation.front", list(relax["front"]), "known", _THESIS,
        "thesis Table 9.5 (c1, c2, c3), read as in the plant: sigma = Kya(Fz, gamma) (c1 + c2 V + c3 V^2), "
        "c1 + c2 V + c3 V^2 the lateral carcass compliance (m/N), V the forward speed (m/s)")
    add("tyres_motorcycle_magic_formula.relaxation.rear", list(relax["rear"]), "known", _THESIS,
        "thesis Table 9.5, same reading (MBSim MagicFormulaSharp carries exactly this rear triple)")
    add("tyres_motorcycle_magic_formula.relaxation_scale.front", 1.0, "estimated", _EST,
        "multiplier on sigma at every speed (the speed law is an inferred reading of the thesis); "
        "at 1 and the static load sigma = 0.18 m at low speed, 0.21 m at 25 m/s, 0.34 m at 75 m/s; "
        "bounds keep the low-speed sigma in 0.1-0.28 m",
        (0.55, 1.55))
    add("tyres_motorcycle_magic_formula.relaxation_scale.rear", 1.0, "estimated", _EST,
        "multiplier on sigma at every speed; at 1 and the static load sigma = 0.19 m at low speed, "
        "0.21 m at 25 m/s, 0.38 m at 75 m/s; bounds keep the low-speed sigma in 0.1-0.28 m",
        (0.55, 1.5))
    return E


def _skeleton() -> dict[str, Any]:
    return {
        "name": "gsxr1000",
        "provenance_summary": (
            "Suzuki GSX-R1000 (2001-2004) with a 72 kg rider in the layout of the Sharp & "
            "Limebeer (2001) model (synth/data/sl2001.json). Known values from "
            "synth/data/gsxr1000.json; the rest estimated (one-line reason each) and the "
            "calibrated ones fitted by synth.calibration to the published characteristics "
            "of the study (spec). See 'provenance'."),
        "frame": "nominal upright configuration; x forward, z down (SAE); origin on the ground "
                 "below the rear wheel centre; all points in the symmetry plane (y = 0); metres",
        "point_coordinates_are": "[x, z]",
        "masses_kg": {}, "inertias_kgm2": {}, "points_m": {}, "wheels_and_tyres": {},
        "suspension": {}, "compliances": {}, "aerodynamics": {},
        "tyres_motorcycle_magic_formula": {"relaxation": {}, "relaxation_scale": {}},
    }


def _insert(layout: dict[str, Any], entry: Entry) -> None:
    parts = entry.path.split(".")
    if parts[0] == "points_m":
        key, coord = parts[1], parts[2]
        pt = layout["points_m"].setdefault(key, [0.0, 0.0])
        pt[0 if coord == "x" else 1] = entry.value
        return
    node = layout
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = entry.value


def static_loads(layout: dict[str, Any], gravity: float = 9.81) -> tuple[float, float]:
    """Front and rear static wheel loads (N) of a layout, upright and at rest."""
    m, pts = layout["masses_kg"], layout["points_m"]
    wb = pts["p6_front_wheel_attachment"][0] - pts["p7_rear_wheel_centre"][0]
    parts = [
        (m["main_frame_Mmain"], pts["p8_centre_of_mass_main_frame"][0]),
        (m["rider_upper_body_Mubr"], pts["p10_centre_of_mass_rider_upper_body"][0]),
        (m["front_steer_body_Mff_str"], pts["p3_centre_of_mass_front_steer_body"][0]),
        (m["front_suspension_body_Mff_sus"], pts["p5_centre_of_mass_front_suspension_body"][0]),
        (m["front_wheel_Mfw"], pts["p6_front_wheel_attachment"][0]),
        (m["rear_wheel_Mrw"], pts["p7_rear_wheel_centre"][0]),
        (m["swinging_arm_Mswg_arm"], pts["p14_centre_of_mass_swinging_arm"][0]),
    ]
    total = sum(mi for mi, _ in parts) * gravity
    front = sum(mi * (x - pts["p7_rear_wheel_centre"][0]) for mi, x in parts) * gravity / wb
    return front, total - front


#: Values recomputed from others by :func:`update_derived`.
DERIVED_PATHS = (
    "suspension.static_front_wheel_load_N", "suspension.static_rear_wheel_load_N",
    "suspension.front_spring_preload_N", "suspension.rear_spring_preload_N",
    "compliances.rider_upper_body_lean_stiffness_Nm_per_rad",
    "inertias_kgm2.front_wheel_diametral_Ixx", "inertias_kgm2.rear_wheel_diametral_Ixx",
)


def update_derived(layout: dict[str, Any], gravity: float = 9.81) -> None:
    """Recompute the derived values in place: static loads, preloads that centre the
    suspension at the static load, the lean stiffness from the layout's restraint
    frequency (default the facts' 11.7 Hz), and the diametral
    wheel inertias (half the spin inertias)."""
    front, rear = static_loads(layout, gravity)
    m = layout["masses_kg"]
    sus = layout["suspension"]
    caster = layout["steering_axis_inclination_from_vertical_rad"]
    sus["static_front_wheel_load_N"] = front
    sus["static_rear_wheel_load_N"] = rear
    sus["front_spring_preload_N"] = (front - (m["front_suspension_body_Mff_sus"] + m["front_wheel_Mfw"])
                                     * gravity) * math.cos(caster)
    pts = layout["points_m"]
    pivot_x = pts["p11_swinging_arm_pivot_on_main_frame"][0]
    spring_x = pts["p12_rear_spring_on_swinging_arm"][0]
    wheel_x = pts["p7_rear_wheel_centre"][0]
    sus["rear_spring_preload_N"] = ((rear - m["rear_wheel_Mrw"] * gravity) * (pivot_x - wheel_x)
                                    / (pivot_x - spring_x))
    comp = layout["compliances"]
    hz = comp.get("rider_upper_body_lean_restraint_frequency_Hz")
    if hz is None:   # files written before the restraint frequency was an estimated value
        hz = read_json(FACTS_SOURCE)["measured_values_of_the_study_machine"]["rider"][
            "upper_body_lean_restraint_natural_frequency_Hz"]
    inertia_joint = lean_inertia_about_joint(layout)
    comp["rider_upper_body_lean_stiffness_Nm_per_rad"] = inertia_joint * (2 * math.pi * hz) ** 2
    inert = layout["inertias_kgm2"]
    inert["front_wheel_diametral_Ixx"] = 0.5 * inert["front_wheel_spin_Iyy"]
    inert["rear_wheel_diametral_Ixx"] = 0.5 * inert["rear_wheel_spin_Iyy"]


def build_layout() -> dict[str, Any]:
    """The uncalibrated ``gsxr1000`` parameter file (layout + provenance), as a dict."""
    layout = _skeleton()
    provenance: dict[str, Any] = {}
    for entry in _entries():
        if entry.status not in STATUSES:
            raise ParameterError(f"parameter '{entry.path}': unknown status '{entry.status}'")
        _insert(layout, entry)
        provenance[entry.path] = entry.provenance()
    update_derived(layout)
    layout["provenance"] = provenance
    return layout


def check_provenance(layout: dict[str, Any]) -> None:
    """Every numeric value has a provenance entry with a valid status, and every bounded
    value lies within its bounds; raise :class:`ParameterError` naming the field."""
    prov = layout.get("provenance")
    if not isinstance(prov, dict):
        raise ParameterError("parameter 'provenance': missing")
    for path in value_paths(layout):
        if path not in prov:
            raise ParameterError(f"parameter '{path}': no provenance entry")
    for path, info in prov.items():
        if info.get("status") not in STATUSES:
            raise ParameterError(f"parameter '{path}': status must be one of {STATUSES}")
        if not info.get("reason") or not info.get("source"):
            raise ParameterError(f"parameter '{path}': provenance needs a source and a reason")
        value = get_path(layout, path)
        bounds = info.get("bounds")
        if bounds is not None and not (bounds[0] <= value <= bounds[1]):
            raise ParameterError(f"parameter '{path}': value {value} outside bounds {bounds}")


def status_counts(layout: dict[str, Any]) -> dict[str, int]:
    """Number of values per provenance status."""
    counts = {s: 0 for s in STATUSES}
    for info in layout["provenance"].values():
        counts[info["status"]] += 1
    return counts


def write_layout(layout: dict[str, Any], path: Path | None = None) -> Path:
    """Write a parameter file (default: the packaged ``gsxr1000_params.json``)."""
    path = data_file(PARAMETER_FILE) if path is None else Path(path)
    check_provenance(layout)
    path.write_text(json.dumps(layout, indent=1) + "\n")
    return path


def load_layout(path: Path | None = None) -> dict[str, Any]:
    """The shipped parameter file as a dict (a deep copy, safe to modify)."""
    path = data_file(PARAMETER_FILE) if path is None else Path(path)
    with open(path) as fh:
        return copy.deepcopy(json.load(fh))


def tyres_of(layout: dict[str, Any]):
    """Front and rear :class:`~synth.plant.tyres.MagicFormulaMC` tyres of a layout: the
    MF-MC coefficients of the facts file, the layout's relaxation coefficients times its
    ``relaxation_scale`` (the plant's own :func:`~synth.plant.params.layout_tyres`, so the
    calibration and ``--params FILE`` build the same machine)."""

    tyres = layout_tyres(layout)
    if tyres is None:
        raise ParameterError(f"layout {layout.get('name', '?')!r} has no "
                                "'tyres_motorcycle_magic_formula' section")
    return tyres


def parameters_of(layout: dict[str, Any] | None = None):
    """:class:`~synth.plant.params.MotorcycleParameters` of a layout dict (default: the
    shipped file), through the plant's ``from_layout``."""

    layout = load_layout() if layout is None else layout
    return from_layout(layout, tyres=tyres_of(layout))
