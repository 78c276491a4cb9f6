"""The cold convex SC-5 (no SQP start) is never worse than SQP's SC-5, on plants other than
the shipped one.

Plant: the synthetic test plant on every third roll and speed of the study's grid
(6 × 12 = 72 trims), which reproduces the stall seen on the full 560-trim grid: with the
starts chosen by their initial J_f alone, every cold run ended in a local optimum
(J_f 27.456 on the default parameters, 30.036 with a stronger roll-dependent tyre lag)
while SQP's SC-5 reaches 24.618 and 26.962; the notch-like and random PR starts that
reach SQP's basin were generated but never run.  SQP is computed here, on the same plant.
"""

from __future__ import annotations

import numpy as np
import pytest

from synth.design.problem import DesignProblem
from synth.design.convex import ConvexSettings, optimize_convex
from synth.design.convex.families import pr_family
from synth.design.convex.iterative import problem_for, run_convex
from synth.design.convex.starts import as_admittance
from synth.design.criteria import evaluate_admittance
from synth.design.sqp import optimize_network
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, FrequencyResponseSet
from synth.plant.synthetic import SyntheticParameters, synthetic_grid
from synth.pr import is_positive_real

#: Plant variants (changes to SyntheticParameters) on which the old selection stalled.
VARIANTS = {"default": {}, "strong roll lag": {"lag_gain_roll": 9.0}}


def _plant(changes: dict):
    grid = synthetic_grid(PAPER_ROLLS_DEG[::3], PAPER_SPEEDS[::3],
                          params=SyntheticParameters().with_changes(**changes))
    return grid, FrequencyResponseSet.from_grid(grid)


@pytest.fixture(scope="module", params=list(VARIANTS))
def plant_and_sqp(request):
    grid, fr = _plant(VARIANTS[request.param])
    sqp = optimize_network("SC-5", grid, fr, "Jf", n_random=0)
    assert sqp.stable
    return grid, fr, sqp


def test_cold_convex_sc5_is_never_worse_than_sqp(plant_and_sqp):
    grid, fr, sqp = plant_and_sqp
    res = optimize_convex("SC-5", grid, fr, sqp=None)
    # both methods end at the same local optimum here, each to its own accuracy; 1e-9
    # relative is far below the 10 % the stall cost and above the round-off of J_f
    assert res.J <= sqp.J * (1 + 1e-9), (res.J, sqp.J, res.starts)
    ev = evaluate_admittance(res.numerator, res.denominator, None, grid, fr, "Jf")
    assert ev.stable and ev.J == pytest.approx(res.J, rel=1e-9)
    assert is_positive_real(res.numerator, res.denominator).positive_real
    # the run that won is not one of the lowest-J_f starts: the selection matters
    assert len(res.starts) > 3


def test_balanced_pr_approximation_moves_along_the_pr_boundary():
    """From a p(k,s(c,b)) start (a pole at the origin) the run ends at SC-5's optimum,
    which lies on the PR boundary (Re Y(jω*) = 0); with λ = 1 in the joint step's PR
    inner approximation the admittance's size (≈ 8.5 N·m·s/rad against a unit
    denominator) shrinks the admissible steps and the run crawls (measured: 32 steps,
    14 with λ = |Y_k|)."""
    grid, fr = _plant({})
    family = pr_family(2)
    start = as_admittance(("p(k,s(c,b))", {"k": 20.8, "c": 8.53, "b": 3.5}))
    runs = {}
    for balance in ("admittance", "unit"):
        settings = ConvexSettings(pr_balance=balance)
        prob = problem_for(DesignProblem(grid, fr), family, settings=settings)
        runs[balance] = run_convex(prob, family, start, settings=settings)
    sqp = optimize_network("SC-5", grid, fr, "Jf", n_random=0)
    for run in runs.values():
        assert run.J <= sqp.J * (1 + 1e-6)
        assert is_positive_real(run.num, run.den).positive_real
    assert len(runs["admittance"].steps) <= 20 < len(runs["unit"].steps)
    # the optimum is on the PR boundary: the biquadratic theorem holds with equality
    a2, a1, a0 = runs["admittance"].num
    d2, d1, d0 = runs["admittance"].den
    gap = a1 * d1 - (np.sqrt(a0 * d2) - np.sqrt(a2 * d0)) ** 2
    assert abs(gap) <= 1e-3 * a1 * d1


def test_pr_balance_is_checked():
    from synth.errors import ParameterError
    with pytest.raises(ParameterError, match="pr_balance"):
        ConvexSettings(pr_balance="huge")
