"""The stability rule (synth.design.stability_rule): clauses, loopholes, agreement across methods.

The rule's verdicts are checked against an independent computation: closed loops built
by python-control (``feedback`` of the steer-rate plant with Y), eigenvalues by LAPACK's
general solver, and the two clauses applied by a plain loop written here.
"""

from __future__ import annotations

import json
from pathlib import Path

import control
import numpy as np
import pytest

from synth.design.convex.families import pr_family
from synth.design.convex.iterative import _admissible, _scale, problem_for
from synth.design.criteria import evaluate_admittance, stability
from synth.design.parameterization import design_target
from synth.design.plant_source import load_plant
from synth.design.epigraph import OPTIMISER_SLACK, EpigraphProblem
from synth.design.stability_rule import (
    DEFAULT_RULE, StabilityRule, judge, mode_margins, nominal_reference, slow_bounds,
)
from synth.errors import ParameterError
from synth.networks import parse
from synth.design.problem import DesignProblem

DATA = Path(__file__).resolve().parents[1] / "data" / "loophole_designs.json"


#: The plant the loophole designs were computed on: v1, the shipped plant until issue 18
#: (kept in the package by name for comparison).
V1_PLANT = Path(__file__).resolve().parents[2] / "synth" / "data" / "plant_gsxr1000_v1.npz"


@pytest.fixture(scope="module")
def shipped():
    return load_plant(str(V1_PLANT))


def _designs() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    out = {}
    for name, d in json.loads(DATA.read_text())["designs"].items():
        if "network" in d:
            out[name] = parse(d["network"]).admittance(d["params"])
        else:
            out[name] = (np.asarray(d["num"], float), np.asarray(d["den"], float))
    return out


def _independent_eigenvalues(grid, num, den) -> list[np.ndarray]:
    """Closed-loop eigenvalues per model by python-control (T = −Y(s)·δ̇, δ̇ = CA x)."""
    out = []
    for i in range(len(grid)):
        m = grid.model(i)
        rate = control.ss(m.A, m.B[:, :1], m.C[:1, :] @ m.A, m.C[:1, :] @ m.B[:, :1])
        loop = control.feedback(rate, control.ss(control.tf(num, den)))
        out.append(np.linalg.eigvals(loop.A))
    return out


def _independent_verdict(eigs: list[np.ndarray], eigs_nominal: list[np.ndarray],
                         rule: StabilityRule) -> tuple[bool, str | None]:
    """The rule, by a plain loop: (admissible, clause of the worst violation)."""
    worst, clause = 0.0, None
    for ev, nominal in zip(eigs, eigs_nominal):
        slow_nominal = [lam.real for lam in nominal if abs(lam.imag) <= rule.cutoff]
        bound_b = max(0.0, max(slow_nominal, default=-np.inf)) + rule.tau
        for lam in ev:
            if abs(lam.imag) > rule.cutoff:
                excess, which = lam.real + rule.sigma, "a"
            else:
                excess, which = lam.real - bound_b, "b"
            if excess > worst:
                worst, clause = excess, which
    return clause is None, clause


# ------------------------------------------------------------------ clause logic
class _Grid:
    """The smallest object judge() needs: trim labels of n models."""

    def __init__(self, n: int):
        self.roll_deg = np.arange(n, dtype=float)
        self.speed = np.full(n, 10.0)

    def __len__(self) -> int:
        return self.roll_deg.size


@pytest.mark.parametrize("imag, real, admissible, clause", [
    (0.99999, 0.2, False, "b"),        # parked just under the line, above the (b) bound
    (0.99999, 0.04, True, "b"),        # under the line, within max(0, ρ_nom) + τ = 0.05
    (1.00001, -0.0005, False, "a"),    # just above the line: needs Re ≤ −σ = −0.001
    (1.00001, -0.002, True, "a"),
    (0.0, 0.06, False, "b"),           # a fast divergence
    (50.0, -0.0009, False, "a"),
])
def test_clauses_on_either_side_of_the_cutoff(imag, real, admissible, clause):
    ev = np.array([[complex(real, imag), complex(real, -imag), -5.0 + 30j, -5.0 - 30j]])
    verdict = judge(ev, _Grid(1), slow_bound=np.array([0.05]))
    assert verdict.admissible is admissible
    assert verdict.clause == clause
    assert verdict.margin == pytest.approx(verdict.bound - real, abs=1e-12)


def test_slow_bound_follows_the_nominal_machine():
    rule = StabilityRule(tau=0.05)
    ev = np.array([[0.3 + 0.5j, 0.3 - 0.5j], [-0.2 + 0j, -1 + 10j]])
    # model 0: ρ_nom would be 0.3 → bound 0.35 admits Re 0.34; model 1: bound 0.05
    assert judge(ev, _Grid(2), slow_bound=np.array([0.35, 0.05]), rule=rule).admissible
    assert not judge(ev, _Grid(2), slow_bound=np.array([0.25, 0.05]), rule=rule).admissible


def test_margins_are_per_mode_and_ignore_padding():
    ev = np.array([[-1 + 2j, 0.01 + 0j, complex(np.nan, np.nan)]])
    m = mode_margins(ev, np.array([0.05]))
    np.testing.assert_allclose(m[0, :2], [-1e-3 + 1.0, 0.04])
    assert m[0, 2] == np.inf


@pytest.mark.parametrize("field, value", [("sigma", -1.0), ("tau", float("nan")),
                                          ("nominal_damper", 0.0), ("cutoff", float("inf"))])
def test_bad_rule_settings_are_refused(field, value):
    with pytest.raises(ParameterError, match=field):
        StabilityRule(**{field: value})


# ------------------------------------------------------------------ the shipped plant
def test_the_loophole_designs_are_rejected_with_their_clause(shipped):
    grid, _ = shipped
    designs = _designs()
    expected = {"order 1": "a"}          # an oscillation at Re −2.5e-7: inside −σ
    for name, (num, den) in designs.items():
        verdict = stability(grid, num, den)
        assert not verdict.admissible, name
        want = next((c for key, c in expected.items() if name.startswith(key)), "b")
        assert verdict.clause == want, (name, verdict.describe())
    # the fast divergences are what the old rule never saw: > 1 1/s at 7 m/s
    worst = stability(grid, *designs["convex SC-5 (J_f 23.98)"])
    assert worst.eigenvalue.real > 1.0 and worst.speed == 7.0 and abs(worst.omega) <= 1.0


def test_the_nominal_damper_satisfies_its_own_reference(shipped):
    grid, _ = shipped
    verdict = stability(grid, [DEFAULT_RULE.nominal_damper], [1.0])
    assert verdict.admissible
    assert verdict.margin_b == pytest.approx(DEFAULT_RULE.tau, rel=1e-9)


def test_verdicts_match_an_independent_eigenvalue_computation(shipped):
    grid, _ = shipped
    sub = grid.subset(np.arange(0, len(grid), 37))   # 16 trims across the envelope
    nominal = _independent_eigenvalues(sub, [DEFAULT_RULE.nominal_damper], [1.0])
    np.testing.assert_allclose(
        nominal_reference(sub),
        [max((l.real for l in ev if abs(l.imag) <= 1.0), default=-np.inf) for ev in nominal],
        rtol=1e-6, atol=1e-9)
    cases = dict(_designs())
    cases["SC-2 J_f optimum"] = parse("s(k,c,b)").admittance({"k": 958.18, "c": 9.577,
                                                                 "b": 0.43576})
    cases["weak damper"] = (np.array([3.0]), np.array([1.0]))
    cases["strong damper"] = (np.array([20.0]), np.array([1.0]))
    proper = {k: v for k, v in cases.items() if len(np.trim_zeros(v[0], "f")) <= len(v[1])}
    assert len(proper) >= 6
    for name, (num, den) in proper.items():
        ours = stability(sub, num, den)
        theirs = _independent_verdict(_independent_eigenvalues(sub, num, den), nominal,
                                      DEFAULT_RULE)
        assert (ours.admissible, ours.clause if not ours.admissible else None) == theirs, name


def test_sqp_convex_and_criteria_agree_on_admissibility(shipped):
    grid, fr = shipped
    sub = grid.subset(np.arange(0, len(grid), 20))
    family = pr_family(2)
    prob = problem_for(DesignProblem(sub, _subset_fr(fr, np.arange(0, len(grid), 20))), family)
    target = design_target("SC-5")
    designs = list(_designs().items())[:3] + [
        ("SC-2 optimum", parse("s(k,c,b)").admittance({"k": 958.18, "c": 9.577, "b": 0.43576})),
        ("nominal damper", (np.array([0.0, 0.0, 6.944]), np.array([0.0, 0.0, 1.0]))),
    ]
    verdicts = set()
    for name, (num, den) in designs:
        num = np.concatenate([np.zeros(3 - len(num)), num])
        den = np.concatenate([np.zeros(3 - len(den)), den])
        criteria = evaluate_admittance(num, den, None, sub, None, "stability").stable
        z = target.z_from_coefficients(num, den)
        sqp_problem = EpigraphProblem(target, DesignProblem(sub), "Jt")
        sqp = bool(np.all(sqp_problem.stability_margins(z) + OPTIMISER_SLACK >= 0))
        lead = max(np.abs(num).max(), np.abs(den).max())
        n, d = _scale(num / lead, prob.omega_s), _scale(den / lead, prob.omega_s)
        convex = _admissible(prob, n / np.abs(d).max(), d / np.abs(d).max())[0]
        assert criteria == sqp == convex, name
        verdicts.add(criteria)
    assert verdicts == {True, False}


def _subset_fr(fr, idx):
    from synth.search.active_set import fr_subset
    return fr_subset(fr, idx)


def test_slow_bounds_are_at_least_tau(shipped):
    grid, _ = shipped
    assert np.all(slow_bounds(grid) >= DEFAULT_RULE.tau)


def test_a_spurious_slow_eigenvalue_of_the_fast_path_is_confirmed_away():
    """A degree-5 design padded by a cancelling factor (the order chain's degree-6
    continuation start on plant v2): at (0°, 25 m/s) the Hessenberg path reports a real
    eigenvalue at +1.227 1/s, LAPACK's balanced solver and python-control −0.0266.  The
    verdict must follow the accurate eigenvalues (this start was refused and the chain
    'rose' from degree 5 to 6)."""
    from synth.design.closed_loop import closed_loop_hessenberg, hessenberg_eigenvalues

    d = json.loads((DATA.parent / "padded_degree5_design.json").read_text())
    grid, _ = load_plant("gsxr1000_v2")              # the plant it was found on
    i = int(np.flatnonzero((grid.roll_deg == d["trim"][0]) & (grid.speed == d["trim"][1]))[0])
    sub = grid.subset([i])
    num, den = np.array(d["num"]), np.array(d["den"])
    fast = hessenberg_eigenvalues(closed_loop_hessenberg(sub, num, den))[0]
    accurate = _independent_eigenvalues(sub, num, den)[0]
    assert fast.real.max() > 1.0 > 0 > accurate.real.max()        # the fast path's artefact
    assert stability(sub, num, den).margin_b > 0                    # not a clause (b) failure
