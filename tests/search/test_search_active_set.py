"""The search's J_f optimiser (constraint generation over trims) against independent checks.

Independent method: a dense scan of the damper value, each point evaluated exactly on the
whole grid (J_f over every trim and frequency, stability by eigenvalues).
"""

from __future__ import annotations

import numpy as np
import pytest

from synth.design.criteria import evaluate_network
from synth.lti import FrequencyResponseSet
from synth.networks import parse
from synth.plant.synthetic import synthetic_grid
from synth.search import active_set
from synth.search.active_set import fr_subset, optimize_active_set


@pytest.fixture(scope="module")
def plant():
    grid = synthetic_grid()
    return grid, FrequencyResponseSet.from_grid(grid)


@pytest.fixture(scope="module")
def damper_scan(plant):
    """(c, J) of the best stable damper on a dense log grid (the independent answer)."""
    grid, fr = plant
    net = parse("c")
    best = (None, np.inf)
    for c in np.geomspace(0.05, 500.0, 1500):
        res = evaluate_network(net, {"c": c}, grid, fr, "Jf")
        if res.stable and res.J < best[1]:
            best = (c, res.J)
    return best


def test_the_damper_optimum_matches_a_dense_scan(plant, damper_scan):
    grid, fr = plant
    out = optimize_active_set(parse("c"), grid, fr, criterion="Jf", seed=3, n_starts=2,
                              max_iter=100)
    assert out["stable"] and out["method"] == "sqp-active-set"
    c_scan, J_scan = damper_scan
    # never worse than the scan (SQP refines between its points); the scan's step is
    # 0.6 % in c, so it cannot be more than ~1 % above the optimum
    assert out["J"] <= J_scan * (1 + 1e-9)
    assert out["J"] >= J_scan * (1 - 1e-2)


def test_the_stored_value_is_the_exact_whole_grid_evaluation(plant):
    grid, fr = plant
    net = parse("s(k,c,b)")
    out = optimize_active_set(net, grid, fr, criterion="Jf", seed=1, n_starts=2, max_iter=60)
    exact = evaluate_network(net, out["params"], grid, fr, "Jf")
    assert out["stable"] and exact.stable
    assert out["J"] == exact.J and out["worst"] == exact.worst


def test_trims_left_out_of_the_active_set_are_brought_in(plant, monkeypatch):
    """Start from one trim only and no 'near' trims: that trim's own optimum is beaten
    elsewhere on the grid, so only the full checks can lead to the whole grid's optimum.
    Independent check: the design package's SQP on every trim, started there, cannot
    improve it."""
    from synth.design.sqp import optimize_network

    grid, fr = plant
    monkeypatch.setattr(active_set, "INITIAL_ACTIVE", 1)
    monkeypatch.setattr(active_set, "NEAR_RTOL", 0.0)
    net = parse("s(k,c,b)")
    out = optimize_active_set(net, grid, fr, criterion="Jf", seed=3, n_starts=0, max_iter=100)
    assert out["stable"] and out["active_trims"] > 1
    assert max(s["rounds"] for s in out["starts"]) > 1
    full = optimize_network(net, grid, fr, "Jf", starts=[out["params"]], n_random=0,
                            max_iter=100)
    assert full.J >= out["J"] * (1 - 1e-4)


def test_a_start_resonating_on_a_design_frequency_is_moved_off_it(plant, monkeypatch):
    """A start of p(c,s(k,b)) with k/b = 1000 has Y's pole at √(k/b) = 10^1.5 rad/s, one of
    the design frequencies: Y is infinite there, and the screened start is nudged off it."""
    from synth.design.parameterization import design_target

    grid, fr = plant
    target = design_target(parse("p(c,s(k,b))"))
    # k/b = 1000 exactly in floating point after exp(log(.)) for some k: find one
    poles = [{"c": 1.0, "k": k, "b": k / 1000.0} for k in (12.0, 13.0, 14.0, 15.0, 16.0)]
    poles = [p for p in poles
             if not np.all(np.isfinite(target.response(target.z_from(p)[None, :], fr.omega)))]
    assert poles, "no start with its pole exactly on 10^1.5 rad/s"
    pole = poles[0]
    z = target.z_from(pole)
    from synth.design import multistart
    from synth.design.problem import DesignProblem

    monkeypatch.setattr(multistart, "hand_start", lambda t: ("generic", pole))
    starts = active_set.screened_starts(target, DesignProblem(grid, fr),
                                        np.random.default_rng(0), 2)
    # (before the nudge jf_from_response raised ParameterError on the infinite response)
    assert len(starts) == 3 and all(np.isfinite(score) for _, _, score in starts)
    generic = [zz for label, zz, _ in starts if label == "generic"]
    assert generic and not np.array_equal(generic[0], z)


def test_a_zero_of_y_on_a_design_frequency_is_the_open_circuit_limit(plant):
    """s(b1,p(k,b2))'s generic start has p(k,b2) resonating at 10^1.5 rad/s: that branch is
    an open circuit there, so Y = 0 exactly (it was NaN from numpy's complex 1/0)."""
    from synth.design.parameterization import design_target

    grid, fr = plant
    target = design_target(parse("s(b1,p(k,b2))"))
    from synth.design.parameterization import hand_start

    z = target.z_from(hand_start(target)[1])
    Y = target.response(z[None, :], fr.omega)[0]
    at = int(np.argmin(np.abs(np.log10(fr.omega) - 1.5)))
    assert np.all(np.isfinite(Y)) and Y[at] == 0.0 and np.all(Y[np.arange(Y.size) != at] != 0.0)


def test_response_subsets_keep_version_frequencies_and_trims(plant):
    grid, fr = plant
    sub = fr_subset(fr, [3, 1])
    assert sub.version == fr.version and np.array_equal(sub.omega, fr.omega)
    assert np.array_equal(sub.G, fr.G[[3, 1]]) and np.array_equal(sub.speed, fr.speed[[3, 1]])
    assert np.array_equal(sub.P11, fr.P11[[3, 1]])


def test_jt_goes_to_the_full_sqp(plant, monkeypatch):
    from synth.search import methods

    seen = []
    monkeypatch.setattr(methods, "optimize_sqp", lambda *a, **k: seen.append(k) or {"J": 1.0})
    optimize_active_set(parse("c"), *plant, criterion="Jt", seed=0, n_starts=1, max_iter=5)
    assert seen and seen[0]["criterion"] == "Jt"


def test_a_best_design_the_exact_verdict_rejects_gives_way_to_the_next(plant, monkeypatch):
    """The optimiser's checks and the exact re-evaluation use polynomials that can differ
    in their last bits; in the real ≤ 6 run one family's optimum had Re λ −0.0011 by the
    one and +0.0012 by the other (151.6 rad/s) and the whole family failed.  Now the next
    stable start's optimum is re-evaluated instead (here the exact verdict is forced to
    reject the first design it sees)."""
    import dataclasses

    grid, fr = plant
    real = active_set.evaluate_admittance
    calls = []

    def first_rejected(num, den, Y, g, f=None, criterion="Jf", **kw):
        ev = real(num, den, Y, g, f, criterion, **kw)
        calls.append(ev.J)
        return dataclasses.replace(ev, stable=False) if len(calls) == 1 else ev

    monkeypatch.setattr(active_set, "evaluate_admittance", first_rejected)
    net = parse("p(c,s(k,b))")                  # its starts end at 31.870 and 32.080
    out = optimize_active_set(net, grid, fr, criterion="Jf", seed=1, n_starts=4, max_iter=60)
    assert out["stable"] and len(calls) >= 2
    rejected = out["exact_rejected"]
    assert len(rejected) == 1 and rejected[0]["J"] == calls[0]
    exact = evaluate_network(net, out["params"], grid, fr, "Jf")
    assert exact.stable and out["J"] == exact.J and out["J"] >= calls[0]
