"""SQP optimisation: optimality checks against brute force, determinism, bad input."""

import numpy as np
import pytest

from synth.design.criteria import evaluate_network, jf_from_response, jt
from synth.design.parameterization import BiquadraticParameterization, design_target
from synth.design.epigraph import EpigraphProblem
from synth.design.sqp import optimize_network
from synth.errors import InfeasibleError, ParameterError
from synth.networks import parse
from synth.design.problem import DesignProblem


def test_sc1_jt_matches_scan(grid, fr):
    res = optimize_network("SC-1", grid, fr, "Jt", n_random=1)
    cs = np.linspace(3, 20, 400)
    scan = [jt(grid, np.array([c]), np.array([1.0])).J for c in cs]
    best = int(np.argmin(scan))
    assert res.J <= scan[best] * (1 + 1e-6)          # SQP at least as good as a fine scan
    assert abs(res.params["c"] - cs[best]) < 2 * (cs[1] - cs[0])
    assert res.stable and len(res.starts) == 2


def test_sc1_jf_matches_scan(grid, fr):
    res = optimize_network("SC-1", grid, fr, "Jf", n_random=0)
    cs = np.linspace(3, 20, 800)
    scan = jf_from_response(cs[:, None] * np.ones(fr.omega.size), fr).J
    assert res.J <= scan.min() * (1 + 1e-6)
    assert res.J == pytest.approx(scan.min(), rel=1e-3)


def test_result_is_independently_verified(grid, fr):
    res = optimize_network("SC-3", grid, fr, "Jf", n_random=1, seed=3)
    check = evaluate_network(parse("s(b,p(k,c))"), res.params, grid, fr, "Jf")
    assert check.stable and check.J == pytest.approx(res.J, rel=1e-12)
    d = res.to_dict()
    assert set(d) >= {"network", "params", "J", "worst", "starts"}
    assert d["network"] == "SC-3" and set(d["worst"]) == {"roll_deg", "speed", "omega"}
    assert all({"label", "J", "stable", "message"} <= set(s) for s in d["starts"])


def test_networks_beat_damper_and_sc5_best(grid, fr):
    jt_val = {n: optimize_network(n, grid, fr, "Jt", n_random=1).J
              for n in ("SC-1", "SC-3", "SC-5")}
    assert jt_val["SC-3"] < jt_val["SC-1"]
    assert jt_val["SC-5"] <= jt_val["SC-3"] * (1 + 1e-6)


def test_sc5_result_is_positive_real(grid, fr):
    res = optimize_network("SC-5", grid, fr, "Jf", n_random=1)
    target = BiquadraticParameterization()
    z = target.z_from(res.params)
    assert target.constraints(z)[0] >= -1e-9
    assert target.biquadratic(z).pr_margin() >= -1e-9 * max(res.params.values()) ** 2


def test_deterministic_for_fixed_seed(grid, fr):
    a = optimize_network("SC-3", grid, fr, "Jt", n_random=1, seed=7).to_dict()
    b = optimize_network("SC-3", grid, fr, "Jt", n_random=1, seed=7).to_dict()
    for key in ("params", "J"):
        assert a[key] == b[key]
    assert [s["start"] for s in a["starts"]] == [s["start"] for s in b["starts"]]


def test_eigenvalue_gradients_match_finite_differences(grid, fr):
    target = design_target("SC-4")
    problem = EpigraphProblem(target, DesignProblem(grid, fr), "Jt")
    z = target.z_from({"c1": 10.0, "c2": 3.3, "k": 416.0, "b": 0.667})
    analytic = problem.jt_jac(z, 30.0)[:, :-1]
    base = problem.jt_margins(z, 30.0)
    for j in range(4):
        zj = z.copy()
        zj[j] += 1e-5
        fd = (problem.jt_margins(zj, 30.0) - base) / 1e-5
        np.testing.assert_allclose(analytic[:, j], fd, rtol=1e-3, atol=1e-6)
    s_an = problem.stability_jac(z)
    s0 = problem.stability_margins(z)
    zj = z.copy()
    zj[2] += 1e-5
    np.testing.assert_allclose(s_an[:, 2], (problem.stability_margins(zj) - s0) / 1e-5,
                               rtol=1e-3, atol=1e-6)


def test_mode_vectors_are_eigenvectors(padded_grid):
    """Inverse-iteration eigenvectors of the picked modes against the residual and the
    full eigendecomposition's eigenvalue derivative route (independent of the shift)."""
    from synth.design.closed_loop import closed_loop_hessenberg, hessenberg_eigenvalues
    from synth.design.epigraph import mode_vectors
    num, den = parse("s(c1,p(c2,k,b))").admittance({"c1": 10.0, "c2": 3.3, "k": 416.0,
                                                     "b": 0.667})
    M = closed_loop_hessenberg(padded_grid, num, den)
    ev = hessenberg_eigenvalues(M)
    arg = np.argmax(np.where(np.abs(ev.imag) > 1, ev.real, -np.inf), axis=1)
    lam = ev[np.arange(len(ev)), arg]
    v, w = mode_vectors(M, lam)
    scale = np.abs(M).max(axis=(1, 2))
    right = np.linalg.norm(np.einsum("mij,mj->mi", M, v) - lam[:, None] * v, axis=1)
    left = np.linalg.norm(np.einsum("mji,mj->mi", np.conj(M), w)
                          - np.conj(lam)[:, None] * w, axis=1)
    assert np.all(right < 1e-10 * scale) and np.all(left < 1e-10 * scale)


def test_network_without_damper_is_infeasible(grid, fr):
    with pytest.raises(InfeasibleError, match="no damper"):
        optimize_network("k", grid, fr, "Jt", n_random=1, max_iter=30)


def test_bad_starts_and_criteria(grid, fr):
    with pytest.raises(ParameterError, match="positive"):
        optimize_network("SC-1", grid, fr, "Jt", starts=[{"c": -1.0}])
    with pytest.raises(ParameterError):
        optimize_network("SC-1", grid, fr, "Jt", starts=[{"c": float("nan")}])
    with pytest.raises(ParameterError, match="exactly"):
        optimize_network("SC-1", grid, fr, "Jt", starts=[{"k": 1.0}])
    with pytest.raises(ParameterError, match="constraint"):
        optimize_network("SC-1", grid, fr, "stability")
    with pytest.raises(ParameterError, match="unsupported"):
        optimize_network("SC-1", grid, fr, "H2")


def test_infeasible_start_is_reported_and_recovered(grid, fr):
    # c = 1 leaves wobble unstable at speed: an infeasible start SQP must leave
    res = optimize_network("SC-1", grid, fr, "Jt", starts=[{"c": 1.0}], n_random=0)
    assert res.starts[0].start_stable is False and res.starts[0].start_J is None
    assert res.stable


def test_damper_optimum_balances_wobble_and_weave(grid, fr):
    # at the J_f-optimal damper the wobble and the weave ends are both active (a tie)
    d = optimize_network("SC-1", grid, fr, "Jf", n_random=0).to_dict()
    omegas = [d["worst"]["omega"]] + [t["omega"] for t in d.get("worst_ties", [])]
    assert min(omegas) < 35 < max(omegas)


def test_infeasible_without_raising_reports_the_mode(grid, fr):
    res = optimize_network("k", grid, fr, "Jt", n_random=0, max_iter=20, raise_if_infeasible=False)
    d = res.to_dict()
    assert d["stable"] is False and d["unstable_mode"]["worst_real_part"] >= 0
    assert set(d["unstable_mode"]["trim"]) == {"roll_deg", "speed"}
