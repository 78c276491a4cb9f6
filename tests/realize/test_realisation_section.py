"""The paper's realisation section reduces a near-degenerate optimum and re-evaluates it."""

import numpy as np
import pytest

from synth.design import evaluate_admittance
from synth.design.plant_source import load_plant
from synth.paper.context import PaperContext
from synth.paper.sections import realisation
from synth.paper.settings import settings_for

# The degree-3 J_f optimum with its pole at -1.07e-8 rad/s (see test_reduce).
NUM = np.array([12.396537167758343, 555.3621572111791, 12634.687775716873, 343138.2598335366])
DEN = np.array([1.0, 26.510028315476543, 826.0471360944941, 8.865283987175432e-06])
SC3 = (np.array([5.744, 194.1472, 0.0]), np.array([1.0, 33.8, 1142.44]))


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    grid, fr = load_plant("synthetic:small")
    ctx = PaperContext(grid=grid, fr=fr, plant={}, settings=settings_for("tiny", jobs=1),
                       out=tmp_path_factory.mktemp("realisation"),
                       designs={"SC-2 Jf": SC3, "PR degree 3": (NUM, DEN)})
    text = realisation.run(ctx)
    return ctx, text


def test_degree3_row_is_reduced_and_buildable(section):
    ctx, text = section
    row = ctx.results["realisation"]["PR degree 3"]
    assert row["target_realised"] == "reduced"
    assert row["element_count"] == 8                 # 10 unreduced (3.9e10 damper, 1e17 b)
    assert max(e["value"] for e in row["elements"]) < 1e3
    assert row["error_vs_original"]["band"] <= realisation.REDUCE_TOL
    assert "reduced before realisation" in text


def test_jf_of_original_and_reduced_are_reported_and_recomputable(section):
    ctx, _ = section
    row = ctx.results["realisation"]["PR degree 3"]
    effect = row["plant_effect"]
    again = evaluate_admittance(np.array(row["target"]["num"]), np.array(row["target"]["den"]),
                                None, ctx.grid, ctx.fr, "Jf")
    assert effect["realised"]["Jf"] == pytest.approx(again.J, rel=1e-12)
    assert effect["realised"]["stable"] == again.stable
    orig = evaluate_admittance(NUM, DEN, None, ctx.grid, ctx.fr, "Jf")
    assert effect["original"]["Jf"] == pytest.approx(orig.J, rel=1e-12)
    assert effect["Jf_relative_change"] <= 1e-5


def test_an_exact_target_says_so(section):
    ctx, _ = section
    row = ctx.results["realisation"]["SC-2 Jf"]
    assert row["target_realised"] == "exact" and row["reduction"] is None
    assert row["plant_effect"]["Jf_relative_change"] == 0.0


def test_table_has_the_reduction_columns(section):
    ctx, _ = section
    table = (ctx.tables_dir / "realisations.csv").read_text().splitlines()
    assert table[0].endswith("target,error vs original,J_f original,J_f realised,J_f change")
