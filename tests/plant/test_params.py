import dataclasses
import warnings

import numpy as np
import pytest

from synth.errors import ParameterError
from synth.plant import load_parameters
from synth.plant.params import RealisabilityWarning, whipple_parameters


def test_sl2001_loads_with_mfmc_tyres():
    p = load_parameters("sl2001")
    assert p.masses["main"] == pytest.approx(209.6)
    assert type(p.front.tyre).__name__ == "MagicFormulaMC"
    assert p.front.tyre.unloaded_radius == pytest.approx(0.319)
    assert not p.include_steering_damper           # the compensator closes the loop
    assert len(p.version) == 16


def test_version_changes_with_parameters():
    p = load_parameters("sl2001")
    assert p.replace(front_spring=9100.0).version != p.version


@pytest.mark.parametrize("change, field", [
    ({"masses": {"main": -1.0}}, "masses.main"),
    ({"front_spring": -5.0}, "front_spring"),
    ({"steer_axis_angle": 2.0}, "steer_axis_angle"),
])
def test_invalid_values_name_the_field(change, field):
    p = load_parameters("sl2001")
    if "masses" in change:
        change = {"masses": {**p.masses, **change["masses"]}}
    with pytest.raises(ParameterError, match=field.replace(".", r"\.")):
        p.replace(**change)


def test_non_positive_definite_inertia_is_rejected():
    p = load_parameters("sl2001")
    bad = dict(p.inertias)
    bad["steer"] = np.array([[0.8, 0, 2.0], [0, 1.2, 0], [2.0, 0, 0.5]])
    with pytest.raises(ParameterError, match=r"inertias\.steer.*positive definite"):
        p.replace(inertias=bad)


def test_published_sl2001_main_frame_breaks_the_triangle_inequality_with_a_warning():
    """sl2001's main frame (principal moments 6.70 + 21.30 < 34.1 kg·m²) loads, with a
    warning that names the field; it is the published set, so not an error."""
    with pytest.warns(RealisabilityWarning, match=r"inertias\.main.*triangle inequality") as caught:
        p = load_parameters("sl2001")
    assert p.masses["main"] == pytest.approx(209.6)
    assert len(caught) == 1                        # rider, steer and wheels are realisable


def test_realisable_sets_and_planar_bodies_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", RealisabilityWarning)
        load_parameters("gsxr1000_params")
        whipple_parameters()                       # thin-disc wheels: I1 + I2 = I3 exactly
    with pytest.warns(RealisabilityWarning):
        p = load_parameters("sl2001")
    planar = dict(p.inertias)
    planar["main"] = np.diag([6.9, 27.2, 34.1])     # 6.9 + 27.2 = 34.1 to the last bit
    with warnings.catch_warnings():
        warnings.simplefilter("error", RealisabilityWarning)
        p.replace(inertias=planar)


@pytest.mark.parametrize("body, tensor", [
    ("rider", np.diag([0.5, 1.0, 2.1])),           # 0.5 + 1.0 < 2.1
    ("steer", np.array([[1.0, 0, 0.9], [0, 0.2, 0], [0.9, 0, 1.0]])),   # principal 0.1, 0.2, 1.9
])
def test_unrealisable_principal_moments_warn_naming_the_field(body, tensor):
    with pytest.warns(RealisabilityWarning):
        p = load_parameters("sl2001")
    bad = dict(p.inertias)
    bad[body] = tensor
    with pytest.warns(RealisabilityWarning, match=rf"inertias\.{body}") as caught:
        p.replace(inertias=bad)
    assert any(f"inertias.{body}" in str(w.message) for w in caught)


def test_unrealisable_wheel_inertia_warns():
    with pytest.warns(RealisabilityWarning):
        p = load_parameters("sl2001")
    wheel = dataclasses.replace(p.front, diametral_inertia=0.2)      # 0.2 + 0.2 < 0.58 spin
    with pytest.warns(RealisabilityWarning, match=r"front\.spin_inertia"):
        p.replace(front=wheel)


def test_parameter_file_gives_the_shipped_machine():
    """gsxr1000_params.json carries its own (calibrated) tyre relaxation; loading it by
    name must honour it, so `synth plant … --params gsxr1000_params` is the shipped plant
    (before, the study's unscaled relaxation was used: A differed by 9e-4 relative)."""
    from synth.design.plant_source import load_default_plant
    from synth.plant import Plant

    from synth.calibration import parameter_set as ps

    p = load_parameters("gsxr1000_params")
    scale = ps.load_layout()["tyres_motorcycle_magic_formula"]["relaxation_scale"]
    assert p.front.tyre.relaxation_coefficients[0] == pytest.approx(8.633e-06 * scale["front"], rel=1e-12)
    assert p.rear.tyre.relaxation_coefficients[0] == pytest.approx(9.694e-06 * scale["rear"], rel=1e-12)
    assert scale != {"front": 1.0, "rear": 1.0}
    grid = load_default_plant()
    plant = Plant(p)
    assert plant.version == grid.version
    k = int(np.flatnonzero((grid.roll_deg == 30.0) & (grid.speed == 15.0))[0])
    A = plant.linear_model(30.0, 15.0).A
    assert np.abs(A - grid.A[k]).max() <= 1e-9 * np.abs(grid.A[k]).max()


def test_inconsistent_wheel_geometry_is_rejected():
    p = load_parameters("sl2001")
    points = dict(p.points)
    points["p6"] = (1.539, -0.5)          # front wheel centre 0.5 m up, radius 0.319 m
    with pytest.raises(ParameterError, match=r"points\.p6"):
        p.replace(points=points)


def test_unknown_parameter_set_and_incomplete_facts_file(tmp_path):
    with pytest.raises(ParameterError, match="not found"):
        load_parameters("no_such_machine")
    facts = tmp_path / "facts.json"
    facts.write_text('{"name": "facts only"}')
    with pytest.raises(ParameterError, match="not a complete parameter set.*'gsxr1000'"):
        load_parameters(str(facts))


def test_gsxr1000_is_the_shipped_calibrated_machine():
    """Users meet one name for the shipped machine: 'gsxr1000' is the calibrated set
    (gsxr1000_params.json), not the facts file of the same stem."""
    assert load_parameters("gsxr1000").version == load_parameters("gsxr1000_params").version


def test_whipple_layout_matches_benchmark_geometry():
    p = whipple_parameters()
    # steering axis meets the ground at wheelbase + trail
    x2, z2 = p.points["p2"]
    eps = p.steer_axis_angle
    assert x2 - z2 * np.tan(eps) == pytest.approx(1.02 + 0.08)
    assert set(p.locked) == {"lean", "twist", "fork", "swingarm"}
