"""Starts of the convex J_f design: boundary coverage, any stabilising start, SQP warm starts.

Plants: the small synthetic test plant (conftest ``grid``/``fr``) and two variants built
here — one where no pure damper stabilises the grid but a series damper–inerter does
(verified by eigenvalues on a fine damper scan), one with an unstable mode that no
compensator reaches (uncoupled from the steer).
"""

from __future__ import annotations

import numpy as np
import pytest

from synth.design.problem import DesignProblem
from synth.design.closed_loop import closed_loop_eigenvalues
from synth.design.convex import ConvexSettings, damper_scan, optimize_convex
from synth.design.convex.starts import (
    SMALL_NETWORKS, Start, as_admittance, embed, mcmillan_degree, network_starts,
    pick_starts, random_pr_starts,
)
from synth.design.criteria import evaluate_admittance, stability
from synth.errors import InfeasibleError, ParameterError
from synth.lti import FrequencyResponseSet
from synth.networks import parse
from synth.plant.synthetic import SyntheticParameters, synthetic_grid
from synth.pr import is_positive_real

FAST = ConvexSettings(max_steps=25, time_limit=30.0)
OMEGA_S = float(np.sqrt(10 ** 1.3 * 10 ** 1.85))
#: Strong tyre-lag gain (wobble needs a large damper) and a weave frame damping that falls
#: faster with speed (weave tolerates only a small one): the safe damper band closes.
NO_DAMPER = {"lag_gain_ref": 3.5, "frame_damping_slope": 2.6}
#: A series damper–inerter s(c, b) that stabilises that plant: high-pass, so it damps
#: wobble (≈ 50 rad/s) fully and weave (10 … 28 rad/s) less.
INERTER_NETWORK = ("s(c,b)", {"c": 20.0, "b": 20.0 / 7.4})


@pytest.fixture(scope="module")
def no_damper_plant():
    grid = synthetic_grid(params=SyntheticParameters().with_changes(**NO_DAMPER))
    return grid, FrequencyResponseSet.from_grid(grid)


def _verified(result, grid, fr):
    num, den = np.asarray(result.numerator), np.asarray(result.denominator)
    ev = evaluate_admittance(num, den, None, grid, fr, "Jf")
    assert ev.J == pytest.approx(result.J, rel=1e-6)
    lam = closed_loop_eigenvalues(grid, num, den)
    assert np.all(lam.real[np.abs(lam.imag) > 1.0] < 0)
    assert is_positive_real(num, den).positive_real


def test_the_no_damper_plant_is_what_it_claims(no_damper_plant):
    """Independent of the scan inside the method: 200 dampers over six decades, all
    unstable by eigenvalues; the inerter network is stable."""
    grid, fr = no_damper_plant
    assert not any(stability(grid, [c], [1.0]).stable for c in np.geomspace(0.01, 1e4, 200))
    assert not damper_scan(grid, fr).stable
    num, den = as_admittance(INERTER_NETWORK)
    assert stability(grid, num, den).stable


def test_caller_network_start_is_accepted_without_a_stabilising_damper(no_damper_plant):
    """Before the fix the method raised "no pure damper … stabilises" whatever was given."""
    grid, fr = no_damper_plant
    num, den = as_admittance(INERTER_NETWORK)
    J_start = evaluate_admittance(num, den, None, grid, fr, "Jf").J
    res = optimize_convex("SC-5", grid, fr, starts=[INERTER_NETWORK], restarts=0,
                          settings=FAST, sqp=None)
    _verified(res, grid, fr)
    assert res.starts[0]["J_start"] == pytest.approx(J_start, rel=1e-9)
    assert res.J <= J_start * (1 + 1e-12)


@pytest.mark.parametrize("order", [None, 3])
def test_screening_finds_a_stabilising_start_without_a_damper(no_damper_plant, order):
    grid, fr = no_damper_plant
    network = "SC-5" if order is None else None
    res = optimize_convex(network, grid, fr, order=order, restarts=0, settings=FAST, sqp=None)
    _verified(res, grid, fr)


def test_no_stabilising_start_fails_loudly_naming_what_was_tried():
    """A frame mode with negative damping and no coupling to the steer: nothing in the
    loop can move it, so every start is unstable."""
    params = SyntheticParameters().with_changes(frame_damping_ref=-5.0, frame_damping_slope=0.0,
                                                frame_damping_roll=0.0, steer_from_frame=0.0,
                                                frame_from_steer_rate=0.0)
    grid = synthetic_grid(rolls_deg=(0, 30), speeds=(20, 60), params=params)
    fr = FrequencyResponseSet.from_grid(grid)
    with pytest.raises(InfeasibleError) as info:
        optimize_convex(None, grid, fr, order=1, restarts=0, settings=FAST, sqp=None)
    msg = str(info.value)
    assert "no stabilising start" in msg and "damper scan" in msg and "none stabilises" in msg
    assert "candidates" in msg and "checked by eigenvalues" in msg


def test_network_starts_cover_the_boundary_of_the_pr_set():
    starts = network_starts(2, 8.0, OMEGA_S)
    assert {s.group for s in starts} == set(SMALL_NETWORKS)
    for s in starts:
        assert s.num.size == 3 and s.den.size == 3
        assert is_positive_real(s.num, s.den).positive_real
    # pole at the origin (d0 = 0), zero at the origin (a0 = 0), pole at infinity (d2 = 0)
    assert any(s.den[-1] == 0 and s.den[0] > 0 for s in starts)        # p(k, s(c, b))
    assert any(s.num[-1] == 0 for s in starts)
    assert any(s.den[0] == 0 and s.num[0] > 0 for s in starts)
    assert all(mcmillan_degree(s.num, s.den) <= 1 for s in network_starts(1, 8.0, OMEGA_S))
    # the values are the network's own admittance (rebuilt through the network algebra)
    p = [s for s in starts if s.group == "p(k,s(c,b))"][0]
    w = 1j * np.geomspace(1, 300, 7)
    num, den = parse("p(k,s(c,b))").admittance({"k": 8.0 * 0.05 * OMEGA_S, "c": 8.0,
                                                "b": 8.0 / (0.05 * OMEGA_S)})
    assert np.allclose(np.polyval(p.num, w) / np.polyval(p.den, w),
                       np.polyval(num, w) / np.polyval(den, w), rtol=1e-12)


@pytest.mark.parametrize("degree", [1, 2, 4, 6])
def test_random_pr_starts_are_pr_seeded_and_of_the_degree(degree):
    a = random_pr_starts(degree, 8.0, OMEGA_S, 12, seed=5)
    b = random_pr_starts(degree, 8.0, OMEGA_S, 12, seed=5)
    assert all(np.array_equal(x.num, y.num) and np.array_equal(x.den, y.den) for x, y in zip(a, b))
    for s in a:
        assert s.num.size == degree + 1 and mcmillan_degree(s.num, s.den) <= degree
        assert np.all(s.num >= 0) and np.all(s.den >= 0)
        assert is_positive_real(s.num, s.den).positive_real
    assert len({tuple(np.round(np.r_[s.num, s.den], 9)) for s in a}) == len(a)   # not copies


@pytest.mark.parametrize("padded", [False, True])
def test_embed_keeps_the_admittance(padded):
    num, den = parse("p(k,s(c,b))").admittance({"k": 300.0, "c": 15.0, "b": 0.5})
    n, d = embed(num, den, 4, OMEGA_S, padded)
    assert n.size == 5 and d.size == 5
    w = 1j * np.geomspace(1, 300, 9)
    assert np.allclose(np.polyval(n, w) / np.polyval(d, w),
                       np.polyval(num, w) / np.polyval(den, w), rtol=1e-12)
    assert (d[0] != 0) == padded
    with pytest.raises(ParameterError, match="does not fit"):
        embed(n, d if padded else np.polymul(d, [1.0, 1.0]), 1, OMEGA_S, padded)


def test_pick_starts_keeps_one_admissible_start_per_group(grid, fr):
    cands = network_starts(2, 8.0, OMEGA_S) + random_pr_starts(2, 8.0, OMEGA_S, 6)
    cands.append(Start(np.array([0.0, 1e-3, 1e-3]), np.array([0.0, 1.0, 1.0]), "bad", "bad"))
    picked, log = pick_starts(DesignProblem(grid, fr), cands, 5)
    assert 1 <= len(picked) <= 5 and log["admissible"] == len(picked)
    assert log["checked"] <= 20 * 5                     # the check budget
    pre = log["eigenvalue_checks"]                      # sentinel pre-check before full
    assert pre["full"] >= len(picked) and pre["pre"] == 0       # 16 trims: no pre-check
    assert len({p.group for p in picked}) == len(picked)
    for p in picked:
        assert stability(grid, p.num, p.den).stable


def test_stability_screen_agrees_with_the_full_eigenvalue_test():
    """The sentinel pre-check only saves time: its verdict is the full test's."""
    from synth.design.convex.starts import StabilityScreen
    grid = synthetic_grid(rolls_deg=(0, 10, 20, 30, 40, 45), speeds=(8, 20, 35, 50, 62, 70, 75))
    screen = StabilityScreen(grid, sentinels=10)
    assert screen.small is not None and len(screen.small) == 10
    designs = [([c], [1.0]) for c in (0.5, 3.0, 8.0, 15.0, 60.0)]
    designs += [as_admittance(INERTER_NETWORK), as_admittance(("p(k,c)", {"k": 50.0, "c": 8.0}))]
    verdicts = [screen.stable(n, d) for n, d in designs]
    assert verdicts == [stability(grid, n, d).stable for n, d in designs]
    assert True in verdicts and False in verdicts                 # both kinds exercised
    assert screen.full < screen.pre == len(designs)


def test_as_admittance_rejects_bad_starts():
    with pytest.raises(ParameterError):
        as_admittance("SC-2")
    with pytest.raises(ParameterError):
        as_admittance(("s(k,c)", 3.0))
    with pytest.raises(ParameterError):
        as_admittance(([1.0, np.nan], [1.0]))


@pytest.mark.parametrize("name, sqp", [("SC-2", "auto"), ("SC-4", "auto"), ("SC-5", "run")])
def test_sqp_warm_start_never_worse_and_reported(grid, fr, name, sqp):
    """SC-2 … SC-4 warm-start from SQP by default ("auto"); SC-5 on request ("run")."""
    from synth.design.sqp import optimize_network
    kwargs = {} if sqp == "auto" else {"sqp": sqp}
    res = optimize_convex(name, grid, fr, restarts=0, settings=FAST, **kwargs)
    ref = optimize_network(name, grid, fr, "Jf", n_random=0)
    comp = res.to_dict()["comparison"]
    assert comp["sqp"]["J"] == pytest.approx(ref.J, rel=1e-9)
    assert comp["sqp"]["time_s"] > 0 and comp["convex"]["time_s"] > 0
    assert comp["convex_not_worse"] is True and res.J <= ref.J * (1 + 1e-9)
    _verified(res, grid, fr)


def test_sc5_auto_does_not_compute_the_expensive_sqp(grid, fr):
    res = optimize_convex("SC-5", grid, fr, restarts=0, settings=FAST)
    assert res.detail["sqp"] is None and "sqp" not in res.to_dict()["comparison"]


def test_given_sqp_result_is_used_and_skipping_it_works(grid, fr):
    from synth.design.sqp import optimize_network
    sqp = optimize_network("SC-5", grid, fr, "Jf", n_random=0)
    res = optimize_convex("SC-5", grid, fr, restarts=0, settings=FAST, sqp=sqp.to_dict())
    assert res.detail["sqp"]["source"] == "given" and res.J <= sqp.J * (1 + 1e-9)
    assert res.starts[0]["J_start"] == pytest.approx(sqp.J, rel=1e-6)
    cold = optimize_convex("SC-5", grid, fr, restarts=0, settings=FAST, sqp=None)
    assert "sqp" not in cold.to_dict()["comparison"]


@pytest.fixture(scope="module")
def wide_plant():
    """42 trims: more than the 40 sentinels, so the pre-check is exercised."""
    grid = synthetic_grid(rolls_deg=(0, 10, 20, 30, 40, 45), speeds=(8, 20, 35, 50, 62, 70, 75))
    return grid, FrequencyResponseSet.from_grid(grid)


def test_batched_admittance_matches_the_network_algebra():
    from synth.design.convex.starts import batched_admittance
    rng = np.random.default_rng(3)
    for text in SMALL_NETWORKS + ("s(k,p(c1,s(c2,b)))", "p(s(k,c),s(c2,b))"):
        net = parse(text)
        vals = np.exp(rng.normal(0.0, 2.0, size=(4, len(net.element_names))))
        nums, dens = batched_admittance(net, vals)
        for v, n, d in zip(vals, nums, dens):
            n_ref, d_ref = net.admittance(dict(zip(net.element_names, v)))
            assert n.shape == n_ref.shape and d.shape == d_ref.shape, text
            assert np.allclose(n, n_ref, rtol=1e-12) and np.allclose(d, d_ref, rtol=1e-12)


def test_polished_network_starts_are_stable_and_no_worse_than_their_seed(wide_plant):
    """Each polished start is PR and stable on every trim (eigenvalues, not the sentinels),
    its label's J_f is the criteria module's, and it is no worse than its seed — the
    network's best coarse member (of 12) stable on the sentinels — when that seed is
    stable on the whole grid (the search only accepts improving moves)."""
    from synth.design.convex.starts import StabilityScreen, polish_network_starts
    grid, fr = wide_plant
    c = damper_scan(grid, fr).c
    cands = network_starts(2, c, OMEGA_S, sizes=(0.5, 1.0, 2.0, 4.0))
    polished, log = polish_network_starts(DesignProblem(grid, fr), cands, 3, 2, OMEGA_S,
                                          networks=3)
    assert 1 <= len(polished) <= 3 and log["admissible"] == len(polished)
    assert log["eigenvalue_checks"]["pre"] > 0
    Js = []
    for p in polished:
        ev = evaluate_admittance(p.num, p.den, None, grid, fr, "Jf")
        assert ev.stable and is_positive_real(p.num, p.den).positive_real
        assert f"{ev.J:.5g}" in p.label
        Js.append(ev.J)
        members = [s for s in cands if s.network == p.network]
        coarse = [evaluate_admittance(s.num, s.den, None, grid, fr, "Jf").J for s in members]
        small = StabilityScreen(grid).small
        seed = next(i for i in np.argsort(coarse, kind="stable")[:12]
                    if stability(small, members[i].num, members[i].den).stable)
        if stability(grid, members[seed].num, members[seed].den).stable:
            assert ev.J <= coarse[seed] * (1 + 1e-9)
    assert Js == sorted(Js)                            # best first


def test_a_trim_failing_the_full_check_joins_the_sentinels(wide_plant):
    """After one whole-grid failure on a trim outside the sentinels, the same unstable
    design is rejected by the pre-check alone."""
    from synth.design.convex.families import pr_family
    from synth.design.convex.iterative import _admissible, _scale, problem_for
    from synth.design.convex.starts import StabilityScreen
    grid, fr = wide_plant
    prob = problem_for(DesignProblem(grid, fr), pr_family(0))
    unstable = [c for c in np.geomspace(0.05, 500, 60)
                if not stability(grid, [c], [1.0]).stable]
    picked = None
    for c in unstable:              # a damper unstable only off a 2-trim sentinel set
        screen = StabilityScreen(grid, sentinels=2)
        if stability(screen.small, [c], [1.0]).stable:
            picked = c
            break
    if picked is None:
        pytest.skip("every unstable damper fails on the two sentinels")
    object.__setattr__(prob, "screen", screen)
    n, d = _scale(np.array([picked]), prob.omega_s), _scale(np.array([1.0]), prob.omega_s)
    assert not _admissible(prob, n, d)[0] and screen.full == 1
    assert screen.size == 3
    assert not _admissible(prob, n, d)[0] and screen.full == 1      # pre-check only
