"""The convex method's start classes: notch-like starts that stabilise plant v3, and the
best screened run of each class continued (not only the best screened runs)."""

from __future__ import annotations

import numpy as np
import pytest

from synth.design.convex import optimize as convex_optimize
from synth.design.convex.families import NOTCH_SHAPES, pr_family
from synth.design.convex.iterative import ConvexRun, ConvexSettings
from synth.design.epigraph import OPTIMISER_SLACK


def _fake_run(J_screen: float, J_final: float):
    def run(settings: ConvexSettings) -> ConvexRun:
        screening = settings.max_steps == settings.screen_steps
        return ConvexRun(num=np.array([J_final]), den=np.array([1.0]),
                         J=J_screen if screening else J_final, J_start=100.0,
                         stop_reason="max_steps=4 reached" if screening else "converged")
    return run


def test_the_best_run_of_each_named_class_is_continued(monkeypatch):
    """Screened J_f 38.3, 38.6 and 51.5 (the notch): with keep = 1 only the first would be
    continued; the notch class's run is continued too and wins at 37.3 (plant v3's
    pattern, see best_of_runs)."""
    outcomes = {0: _fake_run(38.3, 38.26), 1: _fake_run(38.6, 38.5), 2: _fake_run(51.5, 37.3)}
    starts = [(np.array([float(k)]), np.array([1.0])) for k in outcomes]
    continued = []

    def run_convex(prob, family, start, settings):
        k = int(start[0][0]) if start[0][0] in outcomes else None
        if k is None:                                  # a continuation: from its screen end
            k = next(i for i, o in outcomes.items() if o(settings).num[0] == start[0][0])
            continued.append(k)
        return outcomes[k](settings)

    def verified(family, design, run, log, elapsed):
        return run
    monkeypatch.setattr(convex_optimize, "run_convex", run_convex)
    monkeypatch.setattr(convex_optimize, "verified_result", verified)
    family, settings = pr_family(2), ConvexSettings()
    best = convex_optimize.best_of_runs(family, None, starts, settings, None, 0.0,
                                        classes=["", "", "notch"])
    assert sorted(continued) == [0, 2] and best.J == 37.3
    continued.clear()
    best = convex_optimize.best_of_runs(family, None, starts, settings, None, 0.0)
    assert continued == [0] and best.J == 38.26            # without classes: as before


def test_notch_starts_include_stabilising_ones_on_the_shipped_plant():
    """On plant v3 none of the first shape's four members stabilises (the 3 rad/s weave
    goes unstable); the second shape's do at 0.5 and 0.7 ω_s."""
    from synth.design.convex.iterative import problem_for
    from synth.design.convex.optimize import damper_scan
    from synth.design.convex.starts import StabilityScreen
    from synth.design.plant_source import PlantNotAvailableError, load_plant
    from synth.design.problem import DesignProblem
    try:
        grid, fr = load_plant(None)
    except PlantNotAvailableError:
        pytest.skip("shipped plant absent")
    design = DesignProblem(grid, fr)
    family = pr_family(2)
    prob = problem_for(design, family)
    members = family.spread_members(damper_scan(design).c, prob.omega_s)
    assert len(members) == 4 * len(NOTCH_SHAPES)
    screen = StabilityScreen(design)
    stable = [screen.stable(n, d) for n, d in members]
    assert not any(stable[:4])
    assert stable[4] and stable[5]


#: SQP's SC-5 on the shipped plant v3 with its default starts (hand + nine network
#: optima; `python -m benchmarks --quick --only convex`, J_sqp): the cold convex bar.
SQP_SC5_V3 = 37.269134


@pytest.mark.slow
def test_cold_convex_sc5_is_not_worse_than_sqp_on_the_shipped_plant():
    """Cold starts, no SQP: 38.26 (the damper-like basin) before the notch shape and the
    class continuation; 37.29 with them (the run stalled at a mode on clause (a)'s
    line); 37.2688 with the mode rows (which keep SQP's 1e-5 slack), below SQP's 37.2691."""
    from synth.design.convex import optimize_convex
    grid, fr = _shipped()
    result = optimize_convex("SC-5", grid, fr, sqp=None)
    assert result.J <= SQP_SC5_V3


def _shipped():
    from synth.design.plant_source import PlantNotAvailableError, load_plant
    try:
        return load_plant(None)
    except PlantNotAvailableError:
        pytest.skip("shipped plant absent")


#: Where the cold notch run used to stall (scaled to d₂ = 1): J_f 37.2874, a mode at
#: λ ≈ −0.00100 + 3.75j at (18°, 7 m/s), on clause (a)'s line.
STALL_NUM = np.array([11.40482578, 90.33698659, 8762.0082078])
STALL_DEN = np.array([1.0, 11.86377276, 940.46295037])


def test_mode_rows_hold_the_mode_on_the_line_and_predict_its_motion():
    """The stall point has a row for its (18°, 7 m/s) mode at 3.75 rad/s, and the row's
    first-order Re λ matches the eigenvalues of the perturbed closed loop (an independent
    computation: dhseqr on the new design) to second order."""
    from synth.design.closed_loop import closed_loop_eigenvalues
    from synth.design.convex.iterative import (
        _scale, _unscale, linearize, mode_rows, problem_for)
    from synth.design.problem import DesignProblem
    grid, fr = _shipped()
    design = DesignProblem(grid, fr)
    family = pr_family(2)
    prob = problem_for(design, family)
    n, d = _scale(STALL_NUM, prob.omega_s), _scale(STALL_DEN, prob.omega_s)
    lead = np.abs(d).max()
    lin = linearize(prob, n / lead, d / lead)
    settings = ConvexSettings()
    rows = mode_rows(prob, lin, settings)
    assert 1 <= rows.count <= 24
    ev0 = closed_loop_eigenvalues(design, STALL_NUM, STALL_DEN)
    i, lam = int(rows.trims[0]), rows.modes[0]       # row 0: the mode nearest the line
    assert (grid.roll_deg[i], grid.speed[i]) == (18.0, 7.0)
    assert lam.imag == pytest.approx(3.75, abs=0.01) and -1e-5 < lam.real + 1e-3 <= 0
    assert np.min(np.abs(ev0[i] - lam)) < 1e-9       # the same design, rescaled
    rng = np.random.default_rng(0)
    for _ in range(3):
        step = 1e-4 * rng.standard_normal(6) * np.r_[lin.n, lin.d]
        n1, d1 = lin.n + step[:3], lin.d + step[3:]
        # row − ε = κ·(Re(ψ(λ_k; x)/ψ') − (Re λ_k + σ + slack)) and δλ = −ψ(λ_k; x)/ψ'
        row = rows.bn[0] @ n1 + rows.bd[0] @ d1 + rows.cs[0] - settings.stability_margin
        predicted = -row / rows.kappa[0] - (lam.real + 1e-3 + OPTIMISER_SLACK)
        ev1 = closed_loop_eigenvalues(design, _unscale(n1, prob.omega_s),
                                      _unscale(d1, prob.omega_s))[i]
        moved = ev1[np.argmin(np.abs(ev1 - lam))].real - lam.real
        assert predicted == pytest.approx(moved, rel=0.02, abs=1e-8)
