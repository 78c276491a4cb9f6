"""Machine family files: parsing, checks, design variants, samples and the handles."""

import numpy as np
import pytest

from synth.calibration import parameter_set as ps
from synth.family import FamilyError, design_variants, load_family, machine_parameters, \
    parse_family, sample
from synth.family.spec import FACTORIAL_8, Machine, rider_mass_of, trail_of
from synth.lti import ModelGrid

SHIPPED = ps.data_file("plant_gsxr1000.npz")


@pytest.fixture(scope="module")
def family():
    return load_family()


def _one(**entry):
    base = {"path": "compliances.frame_twist_stiffness_Nm_per_rad", "relative": [-0.25, 0.25],
            "reason": "test"}
    base.update(entry)
    return {"parameter_set": "gsxr1000", "parameter": [{k: v for k, v in base.items() if v is not None}]}


def test_the_default_family_covers_the_issue_ranges_each_with_a_reason(family):
    by = {p.path: p for p in family.parameters}
    assert (by["rider.mass_kg"].low, by["rider.mass_kg"].high) == (55.0, 100.0)
    for side in ("front", "rear"):
        for kind in ("cornering", "camber"):
            p = by[f"tyres.{side}.{kind}_stiffness_scale"]
            assert (p.low, p.high) == pytest.approx((0.85, 1.15))
    twist = by["compliances.frame_twist_stiffness_Nm_per_rad"]
    nominal = ps.load_layout()["compliances"]["frame_twist_stiffness_Nm_per_rad"]
    assert (twist.low, twist.nominal, twist.high) == pytest.approx((0.75 * nominal, nominal, 1.25 * nominal))
    assert (by["steering_head.inertia_scale"].low, by["steering_head.inertia_scale"].high) == pytest.approx((0.9, 1.1))
    trail = by["geometry.trail_m"]
    assert trail.nominal == pytest.approx(0.096, abs=1e-9)
    assert (trail.low, trail.high) == pytest.approx((0.091, 0.101))
    assert all(len(p.reason) > 20 for p in family.parameters)


def test_the_nominal_member_is_the_shipped_plant(family):
    from synth.family.grids import grid_version
    params = machine_parameters(family, family.nominal())
    assert grid_version(params) == ModelGrid.load(SHIPPED).version


@pytest.mark.parametrize("entry, message", [
    (dict(path="masses_kg.no_such_body"), "unknown parameter path"),
    (dict(path="tyres.front.stiffness"), "unknown parameter path"),
    (dict(path="suspension.front_spring_preload_N"), "derived from other values"),
    (dict(relative=[0.1, -0.1]), "empty range"),
    (dict(relative=None, range=[50000.0, 50000.0]), "empty range"),
    (dict(relative=None, range=[60000.0, 70000.0]), "outside its range"),
    (dict(relative=[-1.5, 0.2]), "not physical"),
    (dict(path="rider.mass_kg", relative=None, range=[-10.0, 90.0]), "not physical"),
    (dict(path="wheels_and_tyres.front_tyre_crown_radius_m", relative=None, range=[0.05, 0.4]),
     "no physical machine"),
    (dict(distribution="lognormal"), "unknown distribution"),
    (dict(reason=None), "needs a 'reason'"),
    (dict(offset=[-1.0, 1.0]), "exactly one of range, relative, offset"),
])
def test_a_bad_family_entry_gives_a_clear_error(entry, message):
    with pytest.raises(FamilyError, match=message):
        parse_family(_one(**entry))


def test_a_bad_family_file_gives_a_clear_error(tmp_path):
    bad = tmp_path / "f.toml"
    bad.write_text("name = 'x'\n[[parameter]\n")
    with pytest.raises(FamilyError, match="not valid TOML"):
        load_family(bad)
    with pytest.raises(FamilyError, match="does not exist"):
        load_family(tmp_path / "none.toml")
    with pytest.raises(FamilyError, match="at least one"):
        parse_family({"parameter_set": "gsxr1000"})
    with pytest.raises(FamilyError, match="cannot be read"):
        parse_family(dict(_one(), parameter_set="no_such_set"))
    with pytest.raises(FamilyError, match="unknown key"):
        parse_family(dict(_one(), ranges=1))


def test_design_variants_are_a_balanced_orthogonal_two_level_design(family):
    variants = design_variants(family)
    assert len(variants) == 9 and variants[0].kind == "nominal"
    columns = np.array(list(FACTORIAL_8.values()))
    assert np.allclose(columns @ columns.T, 8 * np.eye(7))       # orthogonal columns
    level = family.design_level
    for p in family.parameters:
        values = np.array([v.values[p.path] for v in variants[1:]])
        lo, hi = p.nominal + level * (p.low - p.nominal), p.nominal + level * (p.high - p.nominal)
        assert np.sum(np.isclose(values, lo)) == 4 and np.sum(np.isclose(values, hi)) == 4
    # the entries of one group (one tyre's two stiffnesses) move together
    for v in variants:
        assert v.values["tyres.front.cornering_stiffness_scale"] == v.values["tyres.front.camber_stiffness_scale"]


def test_samples_are_reproducible_in_range_and_never_a_design_variant(family):
    a, b = sample(family, 20, seed=7), sample(family, 20, seed=7)
    assert [m.values for m in a] == [m.values for m in b]
    assert [m.values for m in sample(family, 20, seed=8)] != [m.values for m in a]
    design = {tuple(v.values.values()) for v in design_variants(family)}
    for m in a:
        assert tuple(m.values.values()) not in design
        for p in family.parameters:
            assert p.low <= m.values[p.path] <= p.high


def test_truncated_normal_stays_in_range_about_the_nominal():
    fam = parse_family(_one(distribution="normal", sd=2.0))
    xs = np.array([m.values[fam.paths[0]] for m in sample(fam, 300, seed=1)])
    p = fam.parameters[0]
    assert xs.min() >= p.low and xs.max() <= p.high
    assert abs(np.median(xs) - p.nominal) < 0.1 * (p.high - p.low)


def test_the_rider_handle_keeps_the_upper_body_share_and_the_total_mass(family):
    layout0 = family.base_layout()
    share = layout0["masses_kg"]["rider_upper_body_Mubr"] / rider_mass_of(layout0)
    values = {p.path: p.nominal for p in family.parameters}
    light = machine_parameters(family, Machine("light", dict(values, **{"rider.mass_kg": 55.0})))
    nominal = machine_parameters(family, family.nominal())
    assert sum(light.masses.values()) == pytest.approx(sum(nominal.masses.values()) - 17.0)
    assert light.masses["rider"] == pytest.approx(55.0 * share)
    # the upper body keeps its gyration radii; the lean restraint its frequency
    assert light.inertias["rider"][0, 0] / nominal.inertias["rider"][0, 0] == pytest.approx(55.0 / 72.0)
    # static loads follow the weight
    assert light.front_preload < nominal.front_preload


def test_the_tyre_trail_and_head_handles_change_what_they_name(family):
    values = {p.path: p.nominal for p in family.parameters}
    nominal = machine_parameters(family, family.nominal())
    changed = dict(values, **{"tyres.front.cornering_stiffness_scale": 1.15,
                              "tyres.rear.camber_stiffness_scale": 0.85,
                              "steering_head.inertia_scale": 1.1, "geometry.trail_m": 0.101})
    p = machine_parameters(family, Machine("x", changed))
    fz = 1200.0
    assert p.front.tyre.cornering_stiffness(fz) == pytest.approx(1.15 * nominal.front.tyre.cornering_stiffness(fz))
    assert p.front.tyre.camber_stiffness(fz) == pytest.approx(nominal.front.tyre.camber_stiffness(fz))
    assert p.rear.tyre.camber_stiffness(fz) == pytest.approx(0.85 * nominal.rear.tyre.camber_stiffness(fz))
    assert p.rear.tyre.cornering_stiffness(fz) == pytest.approx(nominal.rear.tyre.cornering_stiffness(fz))
    assert np.allclose(p.inertias["steer"], 1.1 * nominal.inertias["steer"])
    # trail: steering axis moved 5 mm forward, wheelbase kept
    assert p.points["p2"][0] - nominal.points["p2"][0] == pytest.approx(0.005)
    assert p.points["p6"] == nominal.points["p6"]
    layout = family.base_layout()
    layout["points_m"]["p2_twist_axis_joint_with_main_frame"][0] += 0.005
    assert trail_of(layout) == pytest.approx(0.101)
