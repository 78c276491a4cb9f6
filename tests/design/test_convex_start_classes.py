"""The convex method's start classes: notch-like starts that stabilise plant v3, and the
best screened run of each class continued (not only the best screened runs)."""

from __future__ import annotations

import numpy as np
import pytest

from synth.design.convex import optimize as convex_optimize
from synth.design.convex.families import NOTCH_SHAPES, pr_family
from synth.design.convex.iterative import ConvexRun, ConvexSettings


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


@pytest.mark.slow
def test_cold_convex_sc5_reaches_the_notch_basin_on_the_shipped_plant():
    """Cold starts, no SQP: 38.26 (the damper-like basin) before the notch shape and the
    class continuation; 37.29 after, 0.07 % above SQP's 37.27 from the study's SC-4
    notch (the convex run then stalls at a mode on clause (a)'s line; see
    docs/design_notes.md, "Starts of the convex method")."""
    from synth.design.convex import optimize_convex
    from synth.design.plant_source import PlantNotAvailableError, load_plant
    try:
        grid, fr = load_plant(None)
    except PlantNotAvailableError:
        pytest.skip("shipped plant absent")
    result = optimize_convex("SC-5", grid, fr, sqp=None)
    assert result.J < 37.30
