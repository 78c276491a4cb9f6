"""Positive-real sets through the even part: sum-of-squares (Gram / Hankel) LMIs.

For real polynomials N, D (coefficients highest power first) the real part of
Y = N/D on the imaginary axis is

    Re Y(jω) = q(ω)/|D(jω)|²,      q(ω) = Re[N(jω) · conj D(jω)]
                                      = ½ [N(jω)D(−jω) + N(−jω)D(jω)],

q an even polynomial of degree ≤ 2n in ω (n = max(deg N, deg D)).  If D is strictly
Hurwitz and deg N ≤ deg D, Y is analytic in the closed right half-plane and bounded, so by
the maximum principle Y is positive-real iff q(ω) ≥ 0 for all real ω.  A univariate
polynomial is non-negative on ℝ iff it is a sum of squares (Hilbert), i.e. iff

    q(ω) = z(ω)ᵀ Q z(ω),   z = [1, ω, …, ω^n],   Q ⪰ 0  ((n+1)×(n+1)),

which matches coefficients: q_m = Σ_{i+j=m} Q_ij (a Hankel-structured linear map of Q).
q is **linear in N for fixed D and linear in D for fixed N** (it is symmetric in the two),
so for a fixed denominator the PR numerators form an LMI-representable convex cone, and
for a fixed numerator so do the PR denominators (the impedance Z = D/N: Y PR ⇔ Z PR).

Coefficient convention of q: lowest power of ω first (index m is the ω^m coefficient).
With N(s) = Σ n_k s^k and D(s) = Σ d_l s^l,
    q_m = Σ_{k+l=m} n_k d_l (−1)^{m/2 + l}   (m even),   q_m = 0 (m odd).

The Hurwitz property of the fixed polynomial and the properness deg N ≤ deg D are *not*
LMIs here; the callers keep D Hurwitz (see :mod:`synth.design.convex.iterative`).
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from synth.errors import InfeasibleError, ParameterError

__all__ = [
    "even_part_matrix",
    "even_part_coefficients",
    "nonnegative_polynomial_constraints",
    "pr_constraints_sos",
    "min_real_part_sos",
    "balance",
]


def even_part_matrix(fixed: np.ndarray, n_var: int) -> np.ndarray:
    """Matrix M with q = M @ v, v the lowest-first coefficients of the variable polynomial.

    ``fixed``: coefficients (highest power first) of the fixed polynomial (D for a
    numerator search, N for a denominator search).  ``n_var``: number of coefficients of
    the variable polynomial.  Shape ``(n_var + len(fixed) − 1, n_var)``; rows are the
    ω^m coefficients of q (lowest first), odd rows are zero.
    """
    f = np.asarray(fixed, dtype=float)[::-1]          # lowest first
    rows = n_var + f.size - 1
    M = np.zeros((rows, n_var))
    for k in range(n_var):                            # variable power k
        for l, fl in enumerate(f):                    # fixed power l
            m = k + l
            if m % 2 == 0:
                M[m, k] += fl * (-1.0) ** (m // 2 + l)
    return M


def even_part_coefficients(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """Lowest-first coefficients in ω of q(ω) = Re[N(jω) conj D(jω)] (both highest first)."""
    num = np.asarray(num, dtype=float)
    return even_part_matrix(den, num.size) @ num[::-1]


def nonnegative_polynomial_constraints(q: cp.Expression, half_degree: int
                                       ) -> tuple[list[cp.Constraint], cp.Variable]:
    """Constraints making the even polynomial with lowest-first coefficients ``q`` ≥ 0 on ℝ.

    ``q`` has ``2·half_degree + 1`` entries.  Returns ``(constraints, Q)`` with Q the PSD
    Gram matrix of size ``half_degree + 1``: q_m = Σ_{i+j=m} Q_ij.  Exact (univariate
    non-negative polynomials are sums of squares).
    """
    size = half_degree + 1
    if q.shape != (2 * half_degree + 1,):
        raise ParameterError(f"q must have {2 * half_degree + 1} coefficients, got {q.shape}")
    Q = cp.Variable((size, size), PSD=True)
    # Anti-diagonal sums of Q: a constant 0/1 matrix S with S @ vec(Q) = (Σ_{i+j=m} Q_ij)_m.
    S = np.zeros((2 * half_degree + 1, size * size))
    for i in range(size):
        for j in range(size):
            S[i + j, i * size + j] = 1.0
    return [S @ cp.reshape(Q, (size * size,), order="C") == q], Q


def pr_constraints_sos(fixed: np.ndarray | cp.Parameter, variable: cp.Expression,
                       margin: cp.Expression | None = None
                       ) -> tuple[list[cp.Constraint], cp.Variable]:
    """Constraints ``q(ω) ≥ margin·|F(jω)|²`` for all ω, i.e. Re V(jω)/F(jω) ≥ margin.

    Parameters
    ----------
    fixed : numpy.ndarray or cvxpy.Parameter
        The other polynomial F, highest power first, as an array; or a Parameter holding
        ``even_part_matrix(F, len(variable))`` (shape ``(2n+1, len(variable))``), which
        keeps a problem solved in a loop DPP.
    variable : cvxpy.Expression
        Coefficients (highest power first) of the free polynomial V (the numerator in an
        admittance step, the denominator in an impedance step).
    margin : cvxpy.Expression, optional
        The lower bound of Re V/F (None: 0); needs F as an array.

    Returns
    -------
    (list of cvxpy.Constraint, cvxpy.Variable)
        The constraints and the Gram matrix.

    Raises
    ------
    ParameterError
        A margin with F given as a Parameter.
    """
    n_var = variable.shape[0]
    if isinstance(fixed, cp.Parameter):
        if margin is not None:
            raise ParameterError("a margin needs the fixed polynomial as an array")
        M = fixed
        q = M @ variable[::-1]
    else:
        f = np.asarray(fixed, dtype=float)
        M = even_part_matrix(f, n_var)
        q = M @ variable[::-1]
        if margin is not None:
            f2 = even_part_matrix(f, f.size) @ f[::-1]          # |F(jω)|², lowest first
            pad = np.zeros(M.shape[0])
            pad[: f2.size] = f2
            q = q - margin * pad
    rows = M.shape[0]
    if rows % 2 != 1:
        raise ParameterError("even-part matrix must have an odd number of rows")
    return nonnegative_polynomial_constraints(q, (rows - 1) // 2)


def min_real_part_sos(num: np.ndarray, den: np.ndarray) -> float:
    """min over ω of Re N(jω)/D(jω) by the SOS LMI (a cross-check of the exact test).

    Maximises t subject to q(ω) − t|D(jω)|² being a sum of squares, on balanced data
    (:func:`balance`).  Exact up to the SDP solver's accuracy (Clarabel, relative gap
    ~1e-8).

    Parameters
    ----------
    num : numpy.ndarray
        N, highest power first; deg N ≤ deg D (otherwise Re Y is unbounded or the SDP has
        no maximiser; pad with zeros).
    den : numpy.ndarray
        D, highest power first.

    Returns
    -------
    float
        The minimum real part (the units of N/D, e.g. N·m·s/rad for an admittance).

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
        raise ParameterError("min_real_part_sos needs deg N ≤ deg D (pad num with zeros)")
    num = np.concatenate([np.zeros(den.size - num.size), num])
    num, den, gain = balance(num, den)
    t = cp.Variable()
    cons, _ = pr_constraints_sos(den, cp.Constant(num), margin=t)
    prob = cp.Problem(cp.Maximize(t), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status != cp.OPTIMAL:
        raise InfeasibleError(f"SOS real-part SDP failed: {prob.status}")
    return float(t.value) * gain


def balance(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(num', den', gain) with V/F(s) = gain · num'(s/ω0)/den'(s/ω0), data O(1).

    ω0 = |f_0/f_n|^(1/n) (geometric mean of F's root moduli; 1 if F(0) = 0), then each
    polynomial divided by its largest coefficient.  Re V/F(jω) over all ω is unchanged up
    to the factor ``gain``, so SDPs on balanced data return the same minimum.
    """
    n = den.size - 1
    f0, fn = abs(den[-1]), abs(den[0])
    omega0 = (f0 / fn) ** (1.0 / n) if n > 0 and f0 > 0 and fn > 0 else 1.0
    powers = omega0 ** np.arange(den.size - 1, -1, -1)
    num, den = num * powers, den * powers
    sn, sd = np.abs(num).max() or 1.0, np.abs(den).max()
    return num / sn, den / sd, sn / sd
