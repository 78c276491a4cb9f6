"""Target table, fit residuals and the report/CLI plumbing (no engine needed)."""

import argparse
from dataclasses import dataclass
import math

import numpy as np
import pytest

from synth.calibration import measure as M
from synth.calibration import parameter_set as ps
from synth.calibration.calibrate import _residual_count, bounds_of
from synth.calibration.report import markdown
from synth.cli.plant_calibration import register_cli
from synth.errors import ParameterError


def test_band_and_value_residuals():
    band = M.Target("f", "", "rad/s", 1.0, band=(47.0, 57.0))
    assert band.residual(50.0) == 0.0 and band.residual(59.0) == 2.0 and band.residual(45.5) == -1.5
    value = M.Target("v", "", "m/s", 3.0, value=25.0)
    assert value.residual(31.0) == 2.0 and value.met(27.9) and not value.met(28.1)
    assert value.residual(float("nan")) == 3.0 and not value.met(float("nan"))


def test_a_band_target_is_met_only_inside_its_band():
    # spec decision 4: a value within one tolerance outside the band is NOT met
    band = M.Target("f", "", "rad/s", 1.0, band=(47.0, 57.0))
    assert band.met(47.0) and band.met(57.0) and band.met(50.0)
    assert not band.met(57.5) and not band.met(46.5) and not band.met(float("nan"))
    # stability targets are hard: Re λ < 0 strictly, not within a tolerance of it
    stable = M.TARGET_BY_NAME["nominal_damper_abscissa"]
    assert stable.met(-1e-6) and not stable.met(0.0) and not stable.met(0.05)
    unstable = M.TARGET_BY_NAME["upper_body_real_part_low_speed"]
    assert unstable.met(1e-6) and not unstable.met(0.0) and not unstable.met(-0.05)
    # a categorical 0/1 target is met only when equal
    wobble = M.TARGET_BY_NAME["damper_low_edge_is_wobble"]
    assert wobble.met(1.0) and not wobble.met(0.0)


def test_spec_tolerances_in_the_table():
    t = M.TARGET_BY_NAME
    assert t["A_frequency"].tolerance == pytest.approx(0.03 * 47.6)
    assert t["C_frequency"].tolerance == pytest.approx(0.03 * 28.4)
    assert t["wobble_onset_speed"].value == 25.0 and t["wobble_onset_speed"].tolerance == 3.0
    assert t["damper_position"].tolerance == 0.15


def _measurement(wobble_re, wobble_f=52.0, weave=(10.0, 28.0)):
    v = np.array(M.FIT_SPEEDS)
    wob = wobble_re(v) + 1j * wobble_f
    wea = -1.0 + 1j * np.linspace(*weave, v.size)
    ub = np.full(v.size, np.nan + 1j * np.nan)
    ub[0] = 0.5 + 2.5j
    values = {"A_frequency": 47.6, "C_frequency": 28.4, "B_cusp_frequency": 33.8, "damper_position": 0.0,
              "upper_body_crossing_frequency": 2.5}
    keys = [(r, s) for s in M.FEASIBILITY_SPEEDS for r in M.FEASIBILITY_ROLLS]
    feas = {"keys": keys, "abscissae": np.full(len(keys), -0.5)}
    return M.Measurement(values=values, speeds=v, wobble=wob, weave=wea, upper_body=ub,
                         extra={"feasibility": feas})


def test_fit_residuals_vanish_on_a_machine_that_meets_every_statement():
    r = M.fit_residuals(_measurement(lambda v: (v - 25.0) / 10.0))
    assert r.shape == (_residual_count(M.FIT_SPEEDS),)
    assert np.allclose(r, 0.0)


def test_fit_residuals_penalise_a_stable_high_speed_wobble_and_missing_crossings():
    m = _measurement(lambda v: -1.0 + 0 * v, wobble_f=60.0)
    m.values["A_frequency"] = float("nan")
    r = M.fit_residuals(m)
    assert np.all(np.isfinite(r)) and r.max() > 1.0
    # missing A falls back to the wobble frequency at 75 m/s (60 rad/s)
    assert np.any(np.isclose(r, (60.0 - 47.6) / (0.03 * 47.6)))


def test_feasibility_residuals_penalise_an_unstable_point_and_ignore_unreachable_trims():
    m = _measurement(lambda v: (v - 25.0) / 10.0)
    feas = m.extra["feasibility"]
    feas["abscissae"][3] = 0.15
    r = M.feasibility_residuals(m)
    assert len(r) == M.FEASIBILITY_COUNT
    assert r[3] == pytest.approx((0.15 + M.FEASIBILITY_MARGIN) / 0.1) and sum(r) == pytest.approx(r[3])
    del feas["keys"][3]
    feas["abscissae"] = np.delete(feas["abscissae"], 3)
    assert np.allclose(M.feasibility_residuals(m), 0.0)
    m.extra.pop("feasibility")
    assert M.feasibility_residuals(m) == [3.0] * M.FEASIBILITY_COUNT


def _steer_model(inertia, stiffness, negative_damping):
    from synth.lti import LinearModel

    A = np.array([[0.0, 1.0], [-stiffness / inertia, negative_damping / inertia]])
    B = np.array([[0.0, 0.0, 0.0], [1.0 / inertia, 0.0, 0.0]])
    C = np.array([[1.0, 0.0]])
    return LinearModel(A=A, B=B, C=C, D=np.zeros((1, 3)), roll_deg=0.0, speed=10.0, wheelbase=1.4)


def test_damper_band_of_a_single_steer_mode_is_where_damping_beats_the_negative_damping():
    # closed loop I s² + (c − n) s + k: stable for c > n, band [n, scan limit]
    m = _steer_model(0.5, 800.0, 3.0)
    assert M.oscillatory_abscissa(m, 2.0) > 0 > M.oscillatory_abscissa(m, 4.0)
    lo, hi = M.damper_band([m])
    assert lo == pytest.approx(3.0, rel=1e-3) and hi == pytest.approx(max(M.BAND_DAMPERS))
    out = M.feasibility_of_models([m, _steer_model(0.5, 800.0, 8.0)], [(0.0, 7.0), (9.0, 7.0)])
    assert out["values"]["worst_roll_deg"] == 9.0 and out["values"]["nominal_damper_abscissa"] > 0
    assert out["values"]["damper_band_low"] == pytest.approx(8.0, rel=1e-3)


def test_only_bounded_estimates_can_be_fitted():
    layout = ps.load_layout()
    with pytest.raises(ParameterError, match="only estimated"):
        bounds_of(layout, ["masses_kg.rider_upper_body_Mubr"])
    with pytest.raises(ParameterError, match="no physical bounds"):
        bounds_of(layout, ["masses_kg.swinging_arm_Mswg_arm"])


def test_cli_registers_calibrate_and_plot():
    parser = argparse.ArgumentParser()
    register_cli(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["calibrate", "--report", "--no-sensitivities"])
    assert args.report and args.no_sensitivities and callable(args.handler)
    assert parser.parse_args(["plot", "nyquist"]).kind == "nyquist"


def test_markdown_report_lists_misses():
    report = {"parameter_set": "x", "version": "v", "provenance_counts": {"known": 1},
              "targets": [{"name": "A_frequency", "description": "A", "target": "47.6 ± 1.4 rad/s",
                           "model": 40.0, "error": -7.6, "scaled_residual": -5.3, "met": False}],
              "extra_values": {}, "crossings_75": [], "trends": [], "fitted": [],
              "sensitivity": {"paths": ["p"], "targets": ["A_frequency"], "jacobian": [[0.01]], "measurable": [True],
                              "singular_values": [0.01]}}
    text = markdown(report)
    assert "**no**" in text and "`A_frequency`" in text and "Values no measurable target is sensitive to" in text


@dataclass
class _Mode:
    eigenvalue: complex
    name: str


@dataclass
class _Lin:
    modes: list


def test_sweep_values_flag_a_weave_that_is_also_the_upper_body_mode():
    # one slow lateral oscillation named weave: it is both picks at the lowest speed
    merged = [_Lin([_Mode(0.9 + 3.2j, "weave"), _Mode(-3.0 + 47.0j, "wobble")]),
              _Lin([_Mode(-1.0 + 4.0j, "weave"), _Mode(-2.0 + 48.0j, "wobble")])]
    apart = [_Lin([_Mode(0.5 + 2.5j, "rider lean"), _Mode(-2.0 + 10.0j, "weave"), _Mode(-3.0 + 47.0j, "wobble")]),
             _Lin([_Mode(-0.5 + 2.6j, "rider lean"), _Mode(-2.0 + 12.0j, "weave"), _Mode(-2.0 + 48.0j, "wobble")])]
    assert M.sweep_values((5.0, 10.0), merged)["values"]["weave_low_is_upper_body_mode"] == 1.0
    sv = M.sweep_values((5.0, 10.0), apart)
    assert sv["values"]["weave_low_is_upper_body_mode"] == 0.0
    assert sv["values"]["upper_body_crossing_frequency"] == pytest.approx(2.55)
