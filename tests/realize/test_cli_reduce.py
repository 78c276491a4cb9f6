"""``synth realize --reduce TOL [--band ...]``: reduced target, both errors, J_f on the plant."""

import json

import numpy as np
import pytest

from synth.cli import main as cli_main
from synth.cli.realize import parse_band
from synth.design import evaluate_admittance
from synth.design.plant_source import load_plant
from synth.errors import ParameterError

NUM = "12.396537167758343,555.3621572111791,12634.687775716873,343138.2598335366"
DEN = "1,26.510028315476543,826.0471360944941,8.865283987175432e-06"


def test_cli_reduce_reports_both_errors_and_the_plant_check(capsys):
    code = cli_main(["realize", "--num", NUM, "--den", DEN, "--method", "bott-duffin-rpfg",
                     "--reduce", "1e-6", "--plant", "synthetic:small", "--json"])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["target_realised"] == "reduced" and doc["element_count"] == 8
    assert doc["verification_error"] <= 1e-8
    assert doc["error_vs_original"]["band"] <= 1e-6
    assert doc["error_vs_original"]["band_rad_s"] == pytest.approx([10 ** 1.3, 10 ** 1.85])
    pc = doc["plant_check"]
    grid, fr = load_plant("synthetic:small")
    num = np.array([float(x) for x in NUM.split(",")])
    den = np.array([float(x) for x in DEN.split(",")])
    assert pc["original"]["Jf"] == pytest.approx(
        evaluate_admittance(num, den, None, grid, fr, "Jf").J, rel=1e-12)
    assert pc["Jf_relative_change"] <= 1e-5
    assert abs(pc["network"]["Jf"] - pc["reduced"]["Jf"]) <= 1e-6 * pc["reduced"]["Jf"]


def test_cli_text_says_exact_when_nothing_reduces(capsys):
    assert cli_main(["realize", "--num", "1,1,1", "--den", "1,1,4", "--method", "bott-duffin",
                     "--reduce", "1e-6", "--band", "auto"]) == 0
    text = capsys.readouterr().out
    assert "target realised: exact" in text and "on the plant" not in text


def test_band_parsing():
    assert parse_band("design") == pytest.approx((10 ** 1.3, 10 ** 1.85))
    assert parse_band("auto") is None
    assert parse_band("0.1,100") == (0.1, 100.0)
    for bad in ("100,0.1", "1", "1,2,3"):
        with pytest.raises(ParameterError, match="--band"):
            parse_band(bad)
