"""The design commands: JSON shapes, and clear errors (exit 2, no traceback) on bad input."""

import json

import pytest

from synth.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_evaluate_json(capsys):
    code, out, _ = run(capsys, "evaluate", "SC-1", "--params", "c=6.944", "--criterion", "Jf",
                       "--plant", "synthetic:small", "--json")
    data = json.loads(out)
    assert code == 0 and data["stable"] is True and data["J"] > 0
    assert set(data["worst"]) == {"roll_deg", "speed", "omega"}


def test_optimize_json(capsys):
    code, out, _ = run(capsys, "optimize", "SC-1", "--criterion", "Jt", "--method", "sqp",
                       "--plant", "synthetic:small", "--random", "1", "--json")
    data = json.loads(out)
    assert code == 0 and data["network"] == "SC-1" and set(data["params"]) == {"c"}
    assert len(data["starts"]) == 2 and set(data["worst"]) == {"roll_deg", "speed", "omega"}


def test_robustness_json(capsys):
    code, out, _ = run(capsys, "robustness", "SC-1", "--params", "c=7", "--plant",
                       "synthetic:small", "--json")
    r = json.loads(out)["ranges"]["c"]
    assert code == 0 and r["min"] < 7 < r["max"]
    assert set(r["at_min"]) >= {"trim", "omega"}


@pytest.mark.parametrize("argv,fragment", [
    (["evaluate", "SC-1", "--params", "c=-1", "--plant", "synthetic:small"], "positive"),
    (["evaluate", "SC-1", "--params", "c=nan", "--plant", "synthetic:small"], "finite"),
    (["evaluate", "SC-1", "--params", "c=7", "--criterion", "H2"], "unsupported criterion"),
    (["evaluate", "SC-1", "--params", "c=7", "--plant", "/nonexistent.npz"], "neither"),
    (["optimize", "k", "--criterion", "Jt", "--plant", "synthetic:small", "--random", "0",
      "--max-iter", "20"], "no damper"),
    (["optimize", "SC-1", "--criterion", "stability", "--plant", "synthetic:small"], "constraint"),
    (["robustness", "SC-1", "--params", "c=1", "--plant", "synthetic:small"], "not stable"),
    (["robustness", "SC-1", "--params", "c=7", "--sensitivity", "--plant", "synthetic:small"],
     "--trim"),
])
def test_bad_input_is_a_message(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code == 2 and fragment in err and "Traceback" not in err


def test_plant_file_round_trip(tmp_path, capsys):
    from synth.plant.synthetic import synthetic_grid
    path = tmp_path / "plant.npz"
    synthetic_grid((0, 45), (10, 70)).save(path)
    code, out, _ = run(capsys, "evaluate", "SC-1", "--params", "c=7", "--plant", str(path),
                       "--json")
    assert code == 0 and json.loads(out)["stable"] in (True, False)


def test_default_plant_message(capsys, monkeypatch, tmp_path):
    from synth.design import plant_source
    monkeypatch.setattr(plant_source, "DEFAULT_PLANT", tmp_path / "absent.npz")
    code, _, err = run(capsys, "evaluate", "SC-1", "--params", "c=7")
    assert code == 2 and "not shipped yet" in err and "--plant synthetic" in err


def test_plant_parameter_sensitivity_synthetic(capsys):
    code, out, _ = run(capsys, "robustness", "SC-1", "--params", "c=7", "--no-ranges",
                       "--trim", "45,10", "--plant", "synthetic:small",
                       "--plant-parameters", "lag_gain_roll,steer_stiffness", "--json")
    sens = json.loads(out)["plant_sensitivity"]["sensitivities"]
    assert code == 0 and sens["lag_gain_roll"]["delta_zeta"] < 0


@pytest.mark.slow
def test_plant_parameter_sensitivity_engine_matches_shipped_grid():
    """The engine's rebuilt trim is the shipped plant's model (same eigenvalues)."""
    import numpy as np
    from synth.design.plant_source import PlantNotAvailableError, load_plant
    try:
        grid, _ = load_plant(None)
    except PlantNotAvailableError:
        pytest.skip("shipped plant not present")
    from synth.cli.robustness import _plant_builder
    build, _ = _plant_builder(None, (30.0, 41.0), ["twist_stiffness"])
    fresh = build({})
    i = int(np.flatnonzero((grid.roll_deg == 30) & (grid.speed == 41))[0])
    a = np.sort_complex(np.linalg.eigvals(grid.A[i]))
    b = np.sort_complex(np.linalg.eigvals(fresh.A[0]))
    assert np.allclose(a, b, rtol=1e-6, atol=1e-6)


def test_sc5_must_be_positive_real(capsys):
    code, _, err = run(capsys, "evaluate", "SC-5", "--params",
                       "k=10,omega1=10,omega2=40,zeta1=0.1,zeta2=0.1", "--plant", "synthetic:small")
    assert code == 2 and "positive-real" in err


def test_summary_units_of_sc5_natural_parameters():
    """SC-5's gain k scales an admittance: N·m·s/rad, not a spring's N·m/rad (was mislabelled)."""
    from synth.cli.optimize import summary_text

    text = summary_text({"network": "SC-5", "criterion": "Jf", "J": 1.0, "stable": True,
                         "params": {"k": 3.0, "omega1": 20.0, "zeta1": 0.3}, "worst": {},
                         "starts": [], "elapsed_s": 0.0})
    assert "k        = 3 N·m·s/rad" in text and "omega1   = 20 rad/s" in text
    spring = summary_text({"network": "s(k,c)", "criterion": "Jf", "J": 1.0, "stable": True,
                           "params": {"k": 3.0}, "worst": {}, "starts": [], "elapsed_s": 0.0})
    assert "k        = 3 N·m/rad" in spring
