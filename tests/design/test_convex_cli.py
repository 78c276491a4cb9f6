"""``synth bound`` and ``synth optimize --method convex`` on the small synthetic plant."""

from __future__ import annotations

import json

import numpy as np
import pytest

from synth.cli import main
from synth.design.criteria import evaluate_admittance


def _run(capsys, argv):
    code = main(argv)
    out = json.loads(capsys.readouterr().out)
    return code, out


def test_bound_order_1_json(capsys, grid, fr):
    code, out = _run(capsys, ["bound", "--criterion", "Jf", "--order", "1",
                              "--plant", "synthetic:small", "--json"])
    assert code == 0
    assert {"J", "numerator", "denominator", "worst"} <= set(out)
    assert out["upper_bound_only"] is True
    ev = evaluate_admittance(np.array(out["numerator"]), np.array(out["denominator"]), None,
                             grid, fr, "Jf")
    assert ev.stable and ev.J == pytest.approx(out["J"], rel=1e-9)
    assert out["worst"]["roll_deg"] == ev.worst["roll_deg"]


def test_bound_refuses_jt(capsys):
    code, out = _run(capsys, ["bound", "--criterion", "Jt", "--order", "2",
                              "--plant", "synthetic:small", "--json"])
    assert code == 2 and "SQP" in out["message"]


def test_optimize_convex_dispatch_same_json_keys(capsys):
    code, out = _run(capsys, ["optimize", "--order", "1", "--criterion", "Jf", "--method",
                              "convex", "--plant", "synthetic:small", "--json"])
    assert code == 0
    assert {"network", "params", "J", "worst", "starts", "numerator", "denominator"} <= set(out)
    assert out["stable"] is True


def test_bound_prints_the_projects_one_answer_per_degree(capsys, grid, fr):
    """``synth bound --order N`` prints order_best's degree-N design (the search's order-n
    reference and paper/'s order curve compute the same), with its chain of degrees 1 … N
    that never rises and says which chain each degree came from."""
    from synth.design.convex import order_best
    code, out = _run(capsys, ["bound", "--criterion", "Jf", "--order", "2",
                              "--plant", "synthetic:small", "--json"])
    assert code == 0
    assert [p["order"] for p in out["chain"]] == [1, 2]
    Js = [p["J"] for p in out["chain"]]
    assert Js[1] <= Js[0] * (1 + 1e-9) and Js[-1] == out["J"]
    assert {p["chain_variant"] for p in out["chain"]} <= {"direct", "balanced"}
    assert "order_best" in out["how"]
    assert len(out["step_solve_s"]) == len(out["active"]) == out["steps"]
    ev = evaluate_admittance(np.array(out["numerator"]), np.array(out["denominator"]), None,
                             grid, fr, "Jf")
    assert ev.stable and ev.J == pytest.approx(out["J"], rel=1e-9)
    best = order_best(grid, fr, 2)
    assert Js == pytest.approx([p["J"] for p in best.points], rel=1e-9)


def test_order_chain_returns_every_degree_and_order_best_is_never_worse(grid, fr):
    """The public chain API gives degrees 1 … N, never rising; order_best is, per degree,
    no worse than that chain (it is one of its two)."""
    from synth.design.convex import order_best, order_chain
    from synth.errors import ParameterError
    curve = order_chain(grid, fr, 2)
    assert [p["order"] for p in curve.points] == [1, 2]
    assert curve.points[1]["J"] <= curve.points[0]["J"] * (1 + 1e-9)
    best = order_best(grid, fr, 2)
    for a, b in zip(best.points, curve.points):
        assert a["J"] <= b["J"] * (1 + 1e-12)
    for bad in (0, 13, 2.0, True):
        with pytest.raises(ParameterError):
            order_chain(grid, fr, bad)
        with pytest.raises(ParameterError):
            order_best(grid, fr, bad)
