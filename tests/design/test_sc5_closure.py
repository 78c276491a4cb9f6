"""SC-5 covers the closure of the PR biquadratic set: boundary points are exact points of
its parameterisation, its default starts include the boundary networks' optima, and a
start's outcome is never worse than its feasible start."""

import re

import numpy as np
import pytest

import synth.design.sqp as sqp
from synth.design.parameterization import SC5_COEFFICIENTS, design_target
from synth.design.robustness import stable_ranges
from synth.design.sqp import SC5_BOUNDARY_NETWORKS, optimize_network
from synth.networks import Biquadratic, HAND_DESIGNS, parse

SC5 = design_target("SC-5")
OMEGA = np.array([0.5, 20.0, 33.8, 47.0, 70.0])


@pytest.mark.parametrize("text,values", [
    ("p(k,s(c,b))", {"k": 50.0, "c": 6.0, "b": 0.1}),       # d0 = 0 (pole at the origin)
    ("s(k,p(c,b))", {"k": 300.0, "c": 6.0, "b": 0.1}),      # a2 = 0
    ("s(k,c,b)", {"k": 236.0, "c": 7.0, "b": 0.2}),         # a2 = a0 = 0
    ("p(b,s(k,c))", {"b": 0.05, "c": 6.0, "k": 300.0}),     # d2 = 0 (improper)
    ("p(k,c,b)", {"k": 100.0, "c": 6.0, "b": 0.05}),        # d2 = d0 = 0
    ("p(c,s(k,b))", {"c": 6.0, "k": 300.0, "b": 0.1}),      # d1 = 0
    ("SC-4", HAND_DESIGNS["SC-4"]),                          # regular
])
def test_boundary_networks_are_exact_points(text, values):
    net = parse(text) if text != "SC-4" else parse("s(c1,p(c2,k,b))")
    num, den = net.admittance(values)
    z = SC5.z_from_coefficients(num, den)
    np.testing.assert_allclose(SC5.response(z[None], OMEGA)[0], net.frequency_response(values, OMEGA),
                               rtol=1e-12)
    zeros = [n for n, v in zip(SC5_COEFFICIENTS, np.concatenate([np.zeros(3 - len(num)), num,
                                                                  np.zeros(3 - len(den)), den]))
             if v == 0]
    params = SC5.params(z)
    assert all(params[n] == 0.0 for n in zeros)          # exactly on the boundary
    assert SC5.constraints(z)[0] >= -1e-12               # every passive network is PR
    np.testing.assert_allclose(SC5.z_from(params), z, rtol=1e-12, atol=1e-15)


def test_pr_margin_sign_matches_the_theorem():
    rng = np.random.default_rng(5)
    coeffs = np.exp(rng.uniform(-3, 3, (400, 6))) * (rng.uniform(size=(400, 6)) > 0.2)
    coeffs[:, 4] += 1e-3                                  # some d_i > 0
    for c in coeffs:
        margin = SC5.constraints(SC5.z_from_coefficients(c[:3], c[3:]))[0]
        exact = Biquadratic(*c).pr_margin()
        if abs(exact) > 1e-9 * (c[1] * c[4] + 1):
            assert np.sign(margin) == np.sign(exact)


def test_natural_parameters_still_accepted():
    z = SC5.z_from({"k": 10.0, "omega1": 25.0, "omega2": 25.0, "zeta1": 0.1, "zeta2": 0.4})
    p = SC5.params(z)
    assert p["d2"] == pytest.approx(1.0) and p["a0"] == pytest.approx(6250.0)
    assert p["zeta2"] == pytest.approx(0.4)


def test_sc5_never_worse_than_the_boundary_networks(grid, fr):
    res = optimize_network("SC-5", grid, fr, "Jf", n_random=0)
    own = {n: optimize_network(n, grid, fr, "Jf", n_random=0, raise_if_infeasible=False)
           for n in SC5_BOUNDARY_NETWORKS}
    best = min(r.J for r in own.values() if r.stable)
    assert res.stable and res.J <= best * (1 + 1e-9)
    labels = [s.label for s in res.starts]
    # J_f: every boundary network is screened, only the best few are optimised as starts
    assert sorted(s["network"] for s in res.screening) == sorted(SC5_BOUNDARY_NETWORKS)
    used = [s["network"] for s in res.screening if s["optimised"]]
    assert 0 < len(used) <= sqp.SCREEN_NETWORKS
    assert sum("optimum as SC-5" in label for label in labels) == sum(own[n].stable for n in used)
    # labels are stored with search results that must repeat bit for bit: no timings in them
    assert not any(re.search(r"\d s\)", label) for label in labels)
    z = SC5.z_from(res.params)
    assert SC5.constraints(z)[0] >= -1e-9
    assert SC5.biquadratic(z).pr_margin() >= -1e-9 * max(res.params.values()) ** 2


def test_a_start_is_kept_when_slsqp_ends_worse(grid, fr, monkeypatch):
    """SLSQP returning a worse (here: destabilising) point must not make the outcome worse
    than the feasible start it began from."""
    class Bad:
        x = np.append(np.log([0.01]), 1.0)                # c = 0.01: wobble unstable
        success, message, nit = True, "forced", 1

    from synth.design import multistart

    monkeypatch.setattr(multistart, "solve_slsqp", lambda problem, v0, max_iter: Bad())
    res = optimize_network("SC-1", grid, fr, "Jt", starts=[{"c": 7.0}], n_random=0)
    out = res.starts[0]
    assert out.stable and out.params["c"] == pytest.approx(7.0) and out.J == out.start_J
    assert "kept the start" in out.message


def test_sc5_stable_range_of_a_coefficient(grid):
    """A damper written as SC-5 (only a0, d0 non-zero: a corner of the closure); scaling a0
    is scaling the damper, so its range must be SC-1's."""
    params = {"a2": 0.0, "a1": 0.0, "a0": 7.0, "d2": 0.0, "d1": 0.0, "d0": 1.0}
    sc5 = stable_ranges("SC-5", params, grid, names=["a0"])["ranges"]["a0"]
    sc1 = stable_ranges("SC-1", {"c": 7.0}, grid)["ranges"]["c"]
    assert sc5["value"] == pytest.approx(7.0)
    for key in ("min", "max"):
        assert (sc5[key] is None) == (sc1[key] is None)
        if sc1[key] is not None:
            assert sc5[key] == pytest.approx(sc1[key], rel=1e-4)
            assert sc5["at_" + key]["trim"] == sc1["at_" + key]["trim"]


def test_table_sc5_row_never_worse_than_sc2_to_sc4(grid, fr):
    from synth.design.tables import format_markdown, study_tables
    rows = study_tables(grid, fr, criteria=("Jf",), networks=("SC-2", "SC-3", "SC-4", "SC-5"),
                        n_random=0)
    J = {r["network"]: r["J"] for r in rows if r["stable"]}
    assert J["SC-5"] <= min(J[n] for n in ("SC-2", "SC-3", "SC-4")) * (1 + 1e-12)
    assert "SC-5" in format_markdown(rows)


def test_optimised_admittance_is_reported_monic(grid, fr):
    res = optimize_network("SC-5", grid, fr, "Jf", n_random=0).to_dict()
    den = res["admittance"]["den"]
    assert den[next(i for i, d in enumerate(den) if d != 0)] == pytest.approx(1.0)
    p = res["params"]
    assert [p[n] for n in ("d2", "d1", "d0")] == pytest.approx(den[-3:], rel=1e-12)
