"""The shipped gsxr1000 parameter file: layout, provenance, facts, loader."""

import copy
import math

import numpy as np
import pytest

from synth.calibration import parameter_set as ps
from synth.errors import ParameterError


@pytest.fixture(scope="module")
def layout():
    return ps.load_layout()


def test_every_value_has_provenance_and_lies_in_its_bounds(layout):
    ps.check_provenance(layout)
    counts = ps.status_counts(layout)
    assert counts["known"] >= 15 and counts["estimated"] + counts["calibrated"] >= 30


def test_missing_provenance_is_named():
    bad = ps.load_layout()
    del bad["provenance"]["masses_kg.front_wheel_Mfw"]
    with pytest.raises(ParameterError, match="masses_kg.front_wheel_Mfw"):
        ps.check_provenance(bad)


def test_out_of_bounds_value_is_named():
    bad = ps.load_layout()
    bad["compliances"]["frame_twist_stiffness_Nm_per_rad"] = 1.0
    with pytest.raises(ParameterError, match="frame_twist_stiffness"):
        ps.check_provenance(bad)


def test_geometry_reproduces_the_published_wheelbase_caster_and_trail(layout):
    facts = ps.read_json("gsxr1000.json")["manufacturer_geometry"]
    pts = layout["points_m"]
    caster = layout["steering_axis_inclination_from_vertical_rad"]
    assert math.degrees(caster) == pytest.approx(facts["caster_angle_deg"])
    wheelbase = pts["p6_front_wheel_attachment"][0] - pts["p7_rear_wheel_centre"][0]
    assert wheelbase == pytest.approx(facts["wheelbase_m"])
    # the steering axis through p2, p3 and p4 meets the ground one trail ahead of the contact
    ground = ps.steering_axis_ground_x(tuple(pts["p2_twist_axis_joint_with_main_frame"]), caster)
    assert ground - pts["p6_front_wheel_attachment"][0] == pytest.approx(facts["mechanical_trail_m"], abs=1e-12)
    # the fork offset (wheel centre normal to the axis) is the closed form R sin(eps) - t cos(eps)
    _, n6 = ps.to_axis_coordinates(tuple(pts["p6_front_wheel_attachment"]), ground, caster)
    assert n6 == pytest.approx(0.30 * math.sin(caster) - 0.096 * math.cos(caster), abs=1e-12)
    assert 0.02 < n6 < 0.045


def test_axis_coordinates_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(20):
        p = tuple(rng.uniform(-1, 1, 2))
        s, n = ps.to_axis_coordinates(p, 1.5, 0.4)
        assert ps.from_axis_coordinates(s, n, 1.5, 0.4) == pytest.approx(p, abs=1e-12)


def test_known_values_from_the_facts(layout):
    facts = ps.read_json("gsxr1000.json")
    rider = facts["measured_values_of_the_study_machine"]["rider"]
    m = layout["masses_kg"]
    assert m["rider_upper_body_Mubr"] == pytest.approx(72.0 * 0.62)
    bike = (m["main_frame_Mmain"] - 72.0 * 0.38 + m["front_steer_body_Mff_str"]
            + m["front_suspension_body_Mff_sus"] + m["front_wheel_Mfw"] + m["rear_wheel_Mrw"])
    assert bike == pytest.approx(205.0)
    # upper-body restraint: the layout's (estimated) restraint frequency with the roll
    # inertia about the joint; its starting estimate is the facts' secondary quote 11.7 Hz
    k = layout["compliances"]["rider_upper_body_lean_stiffness_Nm_per_rad"]
    f = math.sqrt(k / ps.lean_inertia_about_joint(layout)) / (2 * math.pi)
    assert f == pytest.approx(layout["compliances"]["rider_upper_body_lean_restraint_frequency_Hz"])
    info = layout["provenance"]["compliances.rider_upper_body_lean_restraint_frequency_Hz"]
    assert info["status"] != "known"
    assert info.get("starting_estimate", 11.7) == pytest.approx(rider["upper_body_lean_restraint_natural_frequency_Hz"])
    # rear unit rates divided by the linkage ratio squared
    unit = facts["measured_values_of_the_study_machine"]["rear_suspension_unit"]
    ratio = layout["suspension"]["linkage_ratio"]
    assert layout["suspension"]["rear_spring_N_per_m"] * ratio ** 2 == pytest.approx(
        unit["spring_N_per_m"] + unit["damper_gas_spring_N_per_m"])
    assert layout["compliances"]["steering_damper_Nms_per_rad"] == 6.944
    assert layout["wheels_and_tyres"]["front_tyre_crown_radius_m"] == 0.06


def test_static_loads_balance_the_weight(layout):
    front, rear = ps.static_loads(layout)
    total = sum(layout["masses_kg"].values()) * 9.81
    assert front + rear == pytest.approx(total)
    assert 0.45 < front / total < 0.56


def test_loads_through_the_plant_from_layout(layout):
    params = ps.parameters_of(layout)
    assert params.name == "gsxr1000"
    assert params.steer_axis_angle == pytest.approx(math.radians(23.8))
    assert params.front.radius == 0.30 and params.rear.crown_radius == 0.09
    assert params.steering_damper == 6.944 and not params.include_steering_damper
    # relaxation lengths 0.1-0.3 m at the static loads (the documented reading)
    sus = layout["suspension"]
    for wheel, load in ((params.front, sus["static_front_wheel_load_N"]),
                        (params.rear, sus["static_rear_wheel_load_N"])):
        assert 0.1 < wheel.tyre.relaxation_length(load) < 0.3


def test_relaxation_scale_scales_the_relaxation_length(layout):
    scaled = copy.deepcopy(layout)
    scaled["tyres_motorcycle_magic_formula"]["relaxation_scale"]["front"] *= 1.5
    f0 = ps.parameters_of(layout).front.tyre.relaxation_length(1200.0)
    f1 = ps.parameters_of(scaled).front.tyre.relaxation_length(1200.0)
    assert f1 == pytest.approx(f0 * 1.5)


def test_shipped_file_is_the_builder_output_up_to_calibrated_values(layout):
    built = ps.build_layout()
    for path, info in layout["provenance"].items():
        if path == "masses_kg.main_frame_Mmain":
            # known through the machine's total: plant v3 fits the front unsprung mass and
            # takes it from the main frame (synth.calibration.v3_fit.keep_total_mass)
            assert sum(layout["masses_kg"].values()) == pytest.approx(sum(built["masses_kg"].values()))
            continue
        if info["status"] != "calibrated" and path not in ps.DERIVED_PATHS:
            assert ps.get_path(layout, path) == pytest.approx(ps.get_path(built, path)), path
        if info["status"] == "calibrated":
            assert ps.get_path(built, path) == pytest.approx(info["starting_estimate"]), path


def test_derived_values_are_consistent(layout):
    again = copy.deepcopy(layout)
    ps.update_derived(again)
    for path in ps.DERIVED_PATHS:
        assert ps.get_path(again, path) == pytest.approx(ps.get_path(layout, path), rel=1e-12), path
