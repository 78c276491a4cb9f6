"""The optimisation core shared by SQP and the search's J_f optimiser: the epigraph problem.

:class:`EpigraphProblem` (objective, constraints and Jacobians of one parameterisation,
criterion and plant, optionally on active trims only), :func:`solve_slsqp` (one SLSQP
run) and :func:`verify` (the independent verdict at a point: the criteria module on every
model, the stability rule included).  Eigenvalue gradients are first-order perturbation
theory for the one mode per trim each constraint picks (:func:`mode_vectors`).  See
``docs/design_notes.md``, "The optimisation core".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.optimize import minimize

from synth.design.closed_loop import closed_loop_hessenberg, hessenberg_eigenvalues
from synth.design.criteria import JT_THRESHOLD, CriterionResult, evaluate_admittance
from synth.design.parameterization import Parameterization
from synth.design.problem import DesignProblem
from synth.design.stability_rule import DEFAULT_RULE, model_margins

__all__ = ["EpigraphProblem", "solve_slsqp", "verify", "evaluate_point", "mode_vectors",
           "OPTIMISER_SLACK", "FD_STEP", "Z_BOUNDS", "STABILITY_MARGIN"]

#: The rule's σ (1/s), by its old name: oscillatory modes need Re λ ≤ −σ.
STABILITY_MARGIN = DEFAULT_RULE.sigma
#: What the optimisers ask beyond the rule (1/s): every stability margin ≥ this, so that
#: a point SLSQP ends on, within its feasibility tolerance, passes the rule's exact check.
OPTIMISER_SLACK = 1e-5
FD_STEP = 1e-6
#: Bounds on z = log(parameter) of networks: within [1e-6, 1e7] in SI units (each
#: parameterisation carries its own ``bounds``; SC-5's variables lie in [0, SC5_U_MAX]).
Z_BOUNDS = (math.log(1e-6), math.log(1e7))

@dataclass(frozen=True)
class _SubTables:
    """The rows of the J_f tables (jω G and W) of the active models."""

    H: np.ndarray
    W: np.ndarray


class EpigraphProblem:
    """Objective, constraints and their Jacobians for one (target, criterion, plant).

    Eigenvalues come from the Hessenberg closed-loop form (dhseqr only, see
    :mod:`synth.design.closed_loop`).  Eigenvalue gradients are first-order perturbation
    theory, dλ/dz_j = wᴴ (∂M/∂z_j) v / (wᴴ v), for the one mode per model each constraint
    picks: right and left eigenvectors v, w of that mode by two steps of inverse iteration
    (batched complex solves), ∂M/∂z_j a forward difference of the O(n²) assembly.  No full
    eigendecomposition is needed.
    """

    def __init__(self, target: Parameterization, problem: DesignProblem, criterion: str):
        self.target, self.problem, self.criterion = target, problem, criterion
        self.grid, self.fr = problem.grid, problem.fr
        self.gamma, self.road, self.rule = problem.gamma, problem.road, problem.rule
        #: clause (b) bound of every model of the grid (1/s)
        self.slow_bound = problem.slow_bound
        self.n = target.size
        self.t0 = 1.0
        self.enforce_stability = True
        self._eig: dict[bytes, np.ndarray] = {}
        self._grad: dict[tuple[bytes, bytes], np.ndarray] = {}
        self.evaluations = 0
        #: best verified J of earlier starts (J_f early stopping, see :func:`_run_start`)
        self.incumbent: float | None = None
        #: model indices the eigenvalue constraints are built on (None: every model)
        self.active: np.ndarray | None = None
        #: model indices the J_f epigraph constraints are built on (None: every model)
        self.jf_active: np.ndarray | None = None
        if criterion == "Jf":
            self.tables = self._jf_full = problem.jf_tables

    def set_jf_active(self, models: Sequence[int] | None) -> None:
        """Restrict the J_f epigraph constraints t ≥ J_m to ``models`` (None: all)."""
        full = self._jf_full
        if models is None:
            self.jf_active, self.tables = None, full
            return
        idx = np.array(sorted(set(int(i) for i in models)), dtype=np.intp)
        self.jf_active = idx
        self.tables = _SubTables(H=full.H[idx], W=full.W[idx])

    def jf_all(self, z: np.ndarray) -> np.ndarray:
        """J_m(z) on every model (n_models,), whatever the active set."""
        t = self._jf_full
        Y = self.target.response(np.asarray(z, float)[None, :], self.fr.omega)[0]
        return (t.W / np.abs(1.0 + Y[None, :] * t.H)).max(axis=1)

    def set_active(self, models: Sequence[int] | None) -> None:
        """Restrict the eigenvalue (stability, J_t) constraints to ``models`` (None: all)."""
        self.active = None if models is None else np.array(sorted(set(int(i) for i in models)),
                                                           dtype=np.intp)
        self._eig.clear()
        self._grad.clear()

    def matrices(self, z: np.ndarray) -> np.ndarray:
        num, den = self.target.admittance(z)
        return closed_loop_hessenberg(self.problem, num, den, self.active)

    # -- eigenvalues (cached per z) and the z-gradients of picked modes
    def eig(self, z: np.ndarray) -> np.ndarray:
        key = np.asarray(z, float).tobytes()
        ev = self._eig.get(key)
        if ev is None:
            ev = hessenberg_eigenvalues(self.matrices(z))
            self.evaluations += 1
            if len(self._eig) > 64:
                self._eig.clear()
            self._eig[key] = ev
        return ev

    def mode_grad(self, z: np.ndarray, arg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eigenvalues (m, N) and dλ/dz (n_z, m) of the modes ev[model, arg[model]]."""
        z = np.asarray(z, float)
        key = (z.tobytes(), np.asarray(arg, np.int64).tobytes())
        ev = self.eig(z)
        hit = self._grad.get(key)
        if hit is not None:
            return ev, hit
        M = self.matrices(z)
        lam = ev[np.arange(ev.shape[0]), arg]
        v, w = mode_vectors(M, lam)
        wc = np.conj(w)
        denom = np.einsum("mi,mi->m", wc, v)
        d = np.empty((self.n, ev.shape[0]), dtype=complex)
        for j in range(self.n):
            zj = z.copy()
            zj[j] += FD_STEP
            dM = (self.matrices(zj) - M) / FD_STEP
            d[j] = np.einsum("mi,mij,mj->m", wc, dM, v) / denom
        d[~np.isfinite(d)] = 0.0                  # defective mode: no first-order gradient
        if len(self._grad) > 32:
            self._grad.clear()
        self._grad[key] = d
        return ev, d

    # -- stability: per model the rule's smallest margin (bound − Re λ), both clauses
    def _stability_pick(self, ev: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        bound = self.slow_bound if self.active is None else self.slow_bound[self.active]
        return model_margins(ev, bound, self.rule)

    def stability_margins(self, z: np.ndarray) -> np.ndarray:
        """Per model the rule's margin less :data:`OPTIMISER_SLACK` (≥ 0: feasible)."""
        margin, _ = self._stability_pick(self.eig(z))
        return np.minimum(margin, 1e3) - OPTIMISER_SLACK   # far from binding: inactive

    def stability_jac(self, z: np.ndarray) -> np.ndarray:
        margin, arg = self._stability_pick(self.eig(z))
        _, d = self.mode_grad(z, arg)
        J = -d.real.T                                     # (m, n_z)
        J[~np.isfinite(margin) | (margin > 1e3)] = 0.0
        return J

    # -- J_t: per model min over modes (Im λ > 4) of t ζ − √(1 − ζ²)  (≥ 0 ⇔ tan φ ≤ t)
    @staticmethod
    def _jt_values(ev: np.ndarray, t: float) -> np.ndarray:
        sel = ev.imag > JT_THRESHOLD
        absl = np.where(sel, np.abs(ev), 1.0)
        g = t * (-ev.real / absl) - np.abs(ev.imag) / absl
        return np.where(sel, g, np.inf)

    def jt_margins(self, z: np.ndarray, t: float) -> np.ndarray:
        return np.minimum(self._jt_values(self.eig(z), t).min(axis=1), 1e3)

    def jt_jac(self, z: np.ndarray, t: float) -> np.ndarray:
        ev = self.eig(z)
        g = self._jt_values(ev, t)
        arg = g.argmin(axis=1)
        rows = np.arange(ev.shape[0])
        _, dl = self.mode_grad(z, arg)                    # (n_z, m)
        lam = ev[rows, arg]
        lam = np.where(lam == 0, 1.0, lam)                # models without such modes: inactive
        x, y, r3 = lam.real, lam.imag, np.abs(lam) ** 3
        dg_dx = (-t * y * y + y * x) / r3
        dg_dy = (t * x * y - x * x) / r3
        Jz = (dg_dx[None, :] * dl.real + dg_dy[None, :] * dl.imag).T
        dt = (-x / np.abs(lam)) * self.t0
        inactive = ~np.isfinite(g.min(axis=1)) | (g.min(axis=1) >= 1e3)
        Jz[inactive] = 0.0
        dt[inactive] = 0.0
        return np.column_stack([Jz, dt])

    # -- J_f per model with gradient
    def jf_models(self, z: np.ndarray, with_grad: bool) -> tuple[np.ndarray, np.ndarray | None]:
        om = self.fr.omega
        if with_grad:
            steps = np.vstack([z, z + FD_STEP * np.eye(self.n), z - FD_STEP * np.eye(self.n)])
            Ys = self.target.response(steps, om)
            Y, dY = Ys[0], (Ys[1:1 + self.n] - Ys[1 + self.n:]) / (2 * FD_STEP)
        else:
            Y, dY = self.target.response(z[None, :], om)[0], None
        t = self.tables
        R = 1.0 + Y[None, :] * t.H
        absR = np.abs(R)
        F = t.W / absR                                     # (models, freq)
        f = F.argmax(axis=1)
        rows = np.arange(F.shape[0])
        Jm = F[rows, f]
        if not with_grad:
            return Jm, None
        Rm, Hm = R[rows, f], t.H[rows, f]
        # dJ/dz = −W/|R|³ · Re(conj(R) · H · dY/dz)
        grad = -(t.W[rows, f] / absR[rows, f] ** 3)[:, None] * np.real(
            np.conj(Rm)[:, None] * Hm[:, None] * dY[:, f].T)
        return Jm, grad

    # -- SLSQP callbacks on v = (z, τ), t = t0·τ
    def constraint_fun(self, v: np.ndarray) -> np.ndarray:
        z, t = v[:-1], v[-1] * self.t0
        parts = []
        if self.criterion == "Jt":
            parts += [self.stability_margins(z), self.jt_margins(z, t)]
        else:
            if self.enforce_stability:
                parts.append(self.stability_margins(z))
            parts.append((t - self.jf_models(z, False)[0]) / self.t0)
        parts.append(self.target.constraints(z))
        return np.concatenate(parts)

    def constraint_jac(self, v: np.ndarray) -> np.ndarray:
        z, t = v[:-1], v[-1] * self.t0
        n = self.n
        blocks = []
        if self.criterion == "Jt" or self.enforce_stability:
            Js = self.stability_jac(z)
            blocks.append(np.column_stack([Js, np.zeros(Js.shape[0])]))
        if self.criterion == "Jt":
            blocks.append(self.jt_jac(z, t))
        else:
            _, grad = self.jf_models(z, True)
            blocks.append(np.column_stack([-grad / self.t0, np.ones(grad.shape[0])]))
        base_p = self.target.constraints(z)
        if base_p.size:
            cols = []
            for j in range(n):
                zj = z.copy()
                zj[j] += FD_STEP
                cols.append((self.target.constraints(zj) - base_p) / FD_STEP)
            blocks.append(np.column_stack(cols + [np.zeros(base_p.size)]))
        return np.vstack(blocks)

    def equality_constraints(self) -> list[dict]:
        """SLSQP equality constraints of the target (SC-5's scale), forward-difference Jacobian."""
        target, n = self.target, self.n
        if target.equalities(np.zeros(n) + 0.5).size == 0:
            return []

        def jac(v: np.ndarray) -> np.ndarray:
            z = v[:-1]
            base = target.equalities(z)
            cols = [(target.equalities(z + FD_STEP * np.eye(n)[j]) - base) / FD_STEP
                    for j in range(n)]
            return np.column_stack(cols + [np.zeros(base.size)])

        return [{"type": "eq", "fun": lambda v: target.equalities(v[:-1]), "jac": jac}]


def mode_vectors(M: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Right and left eigenvectors (m, N) of M (m, N, N) for the eigenvalues ``lam`` (m,).

    Two steps of inverse iteration with the shift moved off λ by 1e-10·max(1, |λ|), so the
    solve is not exactly singular; the error of the direction is then ~(shift/gap)², far
    below the forward-difference error of ∂M/∂z.  Each vector has unit 2-norm."""
    m, N, _ = M.shape
    shift = lam + 1e-10 * np.maximum(np.abs(lam), 1.0)
    S = M.astype(complex) - shift[:, None, None] * np.eye(N)
    SH = np.conj(np.swapaxes(S, 1, 2))
    out = []
    for mat in (S, SH):
        x = np.full((m, N, 1), 1.0 / math.sqrt(N), dtype=complex)
        for _ in range(2):
            x = np.linalg.solve(mat, x)
            x /= np.linalg.norm(x, axis=1, keepdims=True)
        out.append(x[:, :, 0])
    return out[0], out[1]


def evaluate_point(target: Parameterization, z: np.ndarray, problem: DesignProblem,
                   criterion: str) -> CriterionResult:
    """The criteria module's evaluation of ``target`` at ``z`` (every model, the rule)."""
    num, den = target.admittance(z)
    fr = problem.fr
    Y = target.response(z[None, :], fr.omega)[0] if fr is not None else None
    return evaluate_admittance(num, den, Y, problem, criterion=criterion)


def solve_slsqp(problem: "EpigraphProblem", v0: np.ndarray, max_iter: int):
    """One SLSQP run on ``problem`` from v0 = (z, τ), at most ``max_iter`` iterations."""
    bounds = [problem.target.bounds] * problem.n + [(1e-6, None)]
    return minimize(lambda v: v[-1], v0, jac=lambda v: np.eye(v.size)[-1], method="SLSQP",
                    bounds=bounds,
                    constraints=[{"type": "ineq", "fun": problem.constraint_fun,
                                  "jac": problem.constraint_jac}] + problem.equality_constraints(),
                    options={"maxiter": max_iter, "ftol": 1e-7})


def verify(problem: "EpigraphProblem", z: np.ndarray) -> tuple[CriterionResult, bool]:
    """Independent evaluation at z on every model, and feasibility (stable, finite, PR)."""
    target = problem.target
    final = evaluate_point(target, z, problem.problem, problem.criterion)
    pr_ok = target.constraints(z).size == 0 or bool(np.all(target.constraints(z) >= -1e-9))
    return final, bool(final.stable and math.isfinite(final.J) and pr_ok)
