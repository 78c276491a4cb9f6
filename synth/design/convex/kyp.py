"""Positive-real sets through the positive-real (Kalman–Yakubovich–Popov) lemma.

Fix the polynomial F of degree n (the denominator of an admittance Y = V/F, or the
numerator of Y when the step searches over the impedance 1/Y = V/F), normalised monic:
F(s) = sⁿ + f_{n−1}sⁿ⁻¹ + … + f_0.  Its controllable canonical realisation

    A = companion(F) (last row −f_0 … −f_{n−1}),   B = e_n,   (sI − A)⁻¹B = [1, s, …, sⁿ⁻¹]ᵀ/F(s)

makes every V of degree ≤ n a unique (C, Dd):  V = Dd·F + Σ_{i<n} c_i s^i, so (C, Dd) is a
*linear* function of V's coefficients.  With (A, B) controllable and A without
imaginary-axis eigenvalues (F strictly Hurwitz), the frequency-domain form of the KYP lemma
gives

    Re V(jω)/F(jω) ≥ t  ∀ω   ⇔   ∃ P = Pᵀ:  [[AᵀP + PA, PB − Cᵀ], [BᵀP − C, −2(Dd − t)]] ⪯ 0,

and P ⪰ 0 follows from A Hurwitz (the (1,1) block makes P a Lyapunov certificate).  With
t = 0 this is the PR condition, an LMI in (V, P): for a fixed denominator the PR
numerators form an LMI-representable cone, and symmetrically for a fixed numerator
(impedance step).  The same set as :mod:`synth.design.convex.sos` (the tests check both
against the exact test :func:`synth.pr.is_positive_real`).

Coefficient convention: highest power first.  Conditioning: the companion form is badly
conditioned when F's roots spread over decades; scale the frequency first (the iterative
design works in s/ω_s with ω_s in the design band), then n ≤ 6 is comfortable.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from synth.design.convex.sos import balance
from synth.errors import InfeasibleError, ParameterError

__all__ = ["controllable_realisation", "pr_constraints_kyp", "min_real_part_kyp"]


def controllable_realisation(fixed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, monic F) of the controllable canonical form of 1/F (F highest power first).

    Raises :class:`ParameterError` for a constant or zero-leading F.
    """
    f = np.asarray(fixed, dtype=float)
    if f.size < 2 or f[0] == 0.0:
        raise ParameterError("the fixed polynomial needs degree ≥ 1 and a nonzero leading "
                             f"coefficient, got {f.tolist()}")
    f = f / f[0]
    n = f.size - 1
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = -f[::-1][:-1]                        # −f_0 … −f_{n−1}
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    return A, B, f


def pr_constraints_kyp(fixed: np.ndarray, variable: cp.Expression,
                       margin: cp.Expression | float = 0.0
                       ) -> tuple[list[cp.Constraint], cp.Variable]:
    """KYP constraints ``Re V(jω)/F(jω) ≥ margin`` for all ω.

    The scaling of F is absorbed: V/F = (V/f_n)/(F/f_n).

    Parameters
    ----------
    fixed : numpy.ndarray
        F, highest power first, of degree n = len(variable) − 1 exactly and strictly
        Hurwitz (for the equivalence to hold).
    variable : cvxpy.Expression
        V's n + 1 coefficients, highest power first.
    margin : cvxpy.Expression or float, optional
        The lower bound of Re V/F (0: positive-real).

    Returns
    -------
    (list of cvxpy.Constraint, cvxpy.Variable)
        The LMI constraint and its symmetric matrix P.

    Raises
    ------
    ParameterError
        ``variable`` without n + 1 coefficients.
    """
    A, B, f = controllable_realisation(fixed)
    lead = float(np.asarray(fixed, dtype=float)[0])
    n = A.shape[0]
    if variable.shape != (n + 1,):
        raise ParameterError(f"variable must have {n + 1} coefficients for a degree-{n} F")
    v = variable / lead                             # V/F = v/f with f monic
    Dd = v[0]
    C = (v[1:] - Dd * f[1:])[::-1]                  # c_0 … c_{n−1}
    P = cp.Variable((n, n), symmetric=True)
    top = A.T @ P + P @ A
    off = P @ B - cp.reshape(C, (n, 1), order="C")
    corner = cp.reshape(-2 * (Dd - margin), (1, 1), order="C")
    lmi = cp.bmat([[top, off], [off.T, corner]])
    return [0.5 * (lmi + lmi.T) << 0], P


def min_real_part_kyp(num: np.ndarray, den: np.ndarray) -> float:
    """min over ω of Re N(jω)/D(jω) by the KYP LMI.

    The data are balanced first (:func:`synth.design.convex.sos.balance`).

    Parameters
    ----------
    num : numpy.ndarray
        N, highest power first, deg N ≤ deg D (an admittance in N·m·s/rad).
    den : numpy.ndarray
        D, highest power first, strictly Hurwitz.

    Returns
    -------
    float
        The minimum real part (the units of N/D).

    Raises
    ------
    ParameterError
        deg N > deg D.
    InfeasibleError
        The SDP did not solve to optimality.
    """
    num = np.asarray(num, dtype=float)
    den = np.asarray(den, dtype=float)
    if num.size > den.size:
        raise ParameterError("min_real_part_kyp needs deg N ≤ deg D")
    num = np.concatenate([np.zeros(den.size - num.size), num])
    num, den, gain = balance(num, den)
    t = cp.Variable()
    cons, _ = pr_constraints_kyp(den, cp.Constant(num), margin=t)
    prob = cp.Problem(cp.Maximize(t), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status != cp.OPTIMAL:
        raise InfeasibleError(f"KYP real-part SDP failed: {prob.status}")
    return float(t.value) * gain
