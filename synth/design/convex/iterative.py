"""Iterative convex minimisation of J_f over a family of PR admittances Y = N/D.

Each step solves a second-order-cone program on an inner approximation of the J_f
constraints around the current iterate, with PR, stability and a trust region, so the
iterates stay feasible and J_f never increases; accepted iterates are checked by the exact
PR test and by closed-loop eigenvalues.

How it works: ``docs/design_notes.md``, "The convex method: one step and one run".
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import cvxpy as cp
import numpy as np

from synth.design.closed_loop import closed_loop_eigenvalues
from synth.design.convex.families import DesignFamily
from synth.design.convex.sos import even_part_matrix, nonnegative_polynomial_constraints
from synth.design.convex.starts import StabilityScreen
from synth.design.criteria import stability, stability_with_eigenvalues
from synth.design.epigraph import OPTIMISER_SLACK
from synth.design.problem import DesignProblem, as_problem
from synth.design.stability_rule import DEFAULT_RULE, StabilityRule
from synth.errors import InfeasibleError, ParameterError
from synth.pr import is_positive_real

__all__ = ["ConvexSettings", "StepRecord", "ConvexRun", "run_convex", "problem_for",
           "screen_starts"]

#: Value of an unused (padding) row's constant: every real row's value is O(1).
_PAD = 1.0e6
STEP_SCHEMES = ("joint", "alternate")
PR_BALANCES = ("admittance", "unit")


@dataclass(frozen=True)
class ConvexSettings:
    """Tuning of the iterative method (the defaults produce every reported result).

    The choice of ``stability_band`` is explained in ``docs/design_notes.md``, "The convex
    method: one step and one run".

    Attributes
    ----------
    steps : str
        ``"joint"`` (default) or ``"alternate"`` (Y and 1/Y steps in turn).
    max_steps : int
        Most steps of one run.
    rel_tol : float
        A run stops when J_f improved by less than this fraction over ``patience`` steps.
    patience : int
        Steps over which ``rel_tol`` is judged.
    time_limit : float
        Wall time after which a run stops (s).
    stability_margin : float
        ε of the stability rows Re(ψ/ψ_k) ≥ ε and Re(D/D_k) ≥ ε (dimensionless; a guard
        against grazing the axis, not a robustness margin).
    stability_band : (float, float, int)
        (ω_min, ω_max, count) of the log-spaced stability grid on the imaginary axis
        (rad/s), wide around every oscillatory mode of a motorcycle; it starts at 0.7 rad/s,
        below the rule's 1 rad/s split.
    slow_band : (float, float, int)
        (ω_min, ω_max, count) of the points on clause (b)'s shifted lines s = β_m + jω
        (rad/s; ω = 0 is added).
    trust_radius : float
        Initial trust radius ρ, ‖Δx‖_∞/‖x_k‖_∞ (dimensionless).
    max_trust_radius : float
        Largest trust radius (dimensionless).
    min_trust_radius : float
        Smallest trust radius (dimensionless).
    capacity : int
        Performance rows the compiled convex problem holds (constraint generation adds up
        to this many).
    stability_capacity : int
        Stability rows it holds.
    initial_active : int
        Performance rows active at each step's start (the worst; half as many stability
        rows).
    add_per_round : int
        Most violated performance rows added per constraint-generation round (half as many
        stability rows).
    max_rounds : int
        Most constraint-generation rounds per step.
    feasibility_tol : float
        Violation of a linearised row (row values are O(1)) tolerated after constraint
        generation, about the solver's accuracy; the true J_f is re-evaluated before
        acceptance anyway.
    max_halvings : int
        Most halvings of the step fraction α in the line search.
    tau_max : float
        Upper bound of the step's improvement variable τ (dimensionless).
    screen_steps : int
        Multi-start (:func:`synth.design.convex.optimize_convex`): every start runs this
        many steps first.
    keep : int
        Multi-start: the best this many starts continue to convergence.
    pr_balance : str
        λ of the joint step's PR inner approximation: ``"admittance"`` (|Y_k| over the
        band, default) or ``"unit"`` (λ = 1).
    """

    steps: str = "joint"
    max_steps: int = 80
    rel_tol: float = 1e-6
    patience: int = 3
    time_limit: float = 120.0
    stability_margin: float = 0.02
    stability_band: tuple[float, float, int] = (0.7, 300.0, 300)
    slow_band: tuple[float, float, int] = (0.01, 300.0, 240)
    trust_radius: float = 0.5
    max_trust_radius: float = 4.0
    min_trust_radius: float = 1e-5
    capacity: int = 192
    stability_capacity: int = 96
    initial_active: int = 32
    add_per_round: int = 32
    max_rounds: int = 30
    feasibility_tol: float = 1e-6
    max_halvings: int = 4
    tau_max: float = 1.0
    screen_steps: int = 4
    keep: int = 1
    pr_balance: str = "admittance"

    def __post_init__(self) -> None:
        if self.steps not in STEP_SCHEMES:
            raise ParameterError(f"steps must be one of {STEP_SCHEMES}, got {self.steps!r}")
        if self.pr_balance not in PR_BALANCES:
            raise ParameterError(f"pr_balance must be one of {PR_BALANCES}, "
                                 f"got {self.pr_balance!r}")


@dataclass(frozen=True)
class StepRecord:
    """One step of the convex method.

    Attributes
    ----------
    kind : str
        ``"joint"``, ``"Y"`` or ``"1/Y"``.
    J : float
        J_f after the step (dimensionless).
    solve_s : float
        Solver time (s), summed over the constraint-generation rounds.
    rounds : int
        Constraint-generation rounds of the step.
    active : int
        Active performance rows at the end.
    active_stability : int
        Active stability rows at the end.
    alpha : float
        The accepted step fraction (0: rejected).
    trust_radius : float
        The trust radius after the step (dimensionless).
    """

    kind: str
    J: float
    solve_s: float
    rounds: int
    active: int
    active_stability: int
    alpha: float
    trust_radius: float

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class ConvexRun:
    """Outcome of one run from one start (physical coefficients, highest power first)."""

    num: np.ndarray
    den: np.ndarray
    J: float
    J_start: float
    steps: list[StepRecord] = field(default_factory=list)
    time_s: float = 0.0
    stop_reason: str = ""
    params: dict | None = None      # element values (fixed structures only)


# ---------------------------------------------------------------------------- plant samples
@dataclass(frozen=True)
class Samples:
    """One set of (model, point) pairs: ``H[i, f]`` = s_f G_i(s_f) (rad/(N·m·s)),
    ``weight[i, f]`` (W, or 1), ``V[f]`` = powers (s_f/ω_s)^(m−1) … 1 — or ``V[i, f]``
    when the points differ per model (the shifted lines of clause (b)).  ``omega``: Im s_f."""

    H: np.ndarray
    weight: np.ndarray
    V: np.ndarray
    omega: np.ndarray

    def psi(self, n: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(D(s_f), N(s_f), ψ[i, f]) at scaled coefficients (n, d)."""
        Dv, Nv = self.V @ d, self.V @ n
        if self.V.ndim == 3:
            return Dv, Nv, Dv + self.H * Nv
        return Dv, Nv, Dv[None, :] + self.H * Nv[None, :]

    def powers(self, i: np.ndarray, f: np.ndarray) -> np.ndarray:
        """Rows of V of the pairs (i, f)."""
        return self.V[i, f] if self.V.ndim == 3 else self.V[f]


@dataclass(frozen=True)
class Problem:
    """Precomputed plant samples of one design problem (see :func:`problem_for`)."""

    perf: Samples
    stab: Samples
    omega_s: float
    size: int
    screen: Any = None      # StabilityScreen of the grid (eigenvalue pre-check, see below)
    #: powers (jω/ω_s)^(m−1) … 1 on the imaginary-axis stability frequencies (Hurwitz rows)
    hurwitz_V: np.ndarray | None = None
    rule: StabilityRule = DEFAULT_RULE
    #: the DesignProblem the samples were taken from (plant, γ, road, rule)
    design: Any = None

    def ratios(self, n: np.ndarray, d: np.ndarray) -> np.ndarray:
        """The J_f terms W|D|/|ψ| (n_models, n_freq); inf where ψ = 0."""
        Dv, _, psi = self.perf.psi(n, d)
        with np.errstate(divide="ignore"):
            return self.perf.weight * np.abs(Dv)[None, :] / np.abs(psi)


def problem_for(design: DesignProblem, family: DesignFamily,
                settings: "ConvexSettings | None" = None) -> Problem:
    """Samples for runs on one design problem: design pairs of its frequency responses;
    stability pairs of its grid on the imaginary axis and, for clause (b), on each model's
    line Re s = β_m."""
    settings = settings or ConvexSettings()
    design = as_problem(design)
    grid, fr, gamma, road, rule = design.grid, design.fr, design.gamma, design.road, design.rule
    if fr is None:
        raise ParameterError("the convex method needs the plant's frequency-response cache")
    P = fr.P11 if road == "wheelbase" else fr.P11_front
    omega_s = float(np.sqrt(fr.omega.min() * fr.omega.max()))
    m = family.size

    def samples(G: np.ndarray, omega: np.ndarray, weight: np.ndarray) -> Samples:
        z = 1j * omega / omega_s
        return Samples(H=1j * omega[None, :] * G, weight=weight,
                       V=z[:, None] ** np.arange(m - 1, -1, -1)[None, :], omega=omega)

    lo, hi, count = settings.stability_band
    om = np.unique(np.concatenate([np.geomspace(lo, hi, int(count)), fr.omega]))
    Gs = grid.frequency_response(om, output=0)[..., 0]
    axis = samples(Gs, om, np.ones(Gs.shape))
    stab = _with_slow_lines(axis, design, omega_s, m, settings)
    return Problem(perf=samples(fr.G, fr.omega, np.maximum(np.abs(P), gamma)),
                   stab=stab, omega_s=omega_s, size=m, screen=StabilityScreen(design),
                   hurwitz_V=axis.V, rule=rule, design=design)


def _with_slow_lines(axis: Samples, design: DesignProblem, omega_s: float, m: int,
                     settings: "ConvexSettings") -> Samples:
    """The axis samples joined by clause (b)'s: s = β_m + jω on each model's own line,
    β_m = max(0, ρ_nom) + τ (see the module docstring, "Stability")."""
    lo, hi, count = settings.slow_band
    om = np.concatenate([[0.0], np.geomspace(lo, hi, int(count))])
    grid, beta = design.grid, design.slow_bound
    pts = beta[:, None] + 1j * om[None, :]                          # (models, freq)
    H = pts * grid.response_at(pts, output=0)[..., 0]
    V = (pts / omega_s)[..., None] ** np.arange(m - 1, -1, -1)        # (models, freq, m)
    Va = np.broadcast_to(axis.V, (len(grid),) + axis.V.shape)
    return Samples(H=np.concatenate([axis.H, H], axis=1),
                   weight=np.ones((len(grid), axis.H.shape[1] + om.size)),
                   V=np.concatenate([Va, V], axis=1),
                   omega=np.concatenate([axis.omega, om]))


def _scale(p: np.ndarray, omega_s: float) -> np.ndarray:
    """Coefficients of p(ω_s ŝ) (highest power first)."""
    return p * omega_s ** np.arange(p.size - 1, -1, -1)


def _unscale(p: np.ndarray, omega_s: float) -> np.ndarray:
    return p / omega_s ** np.arange(p.size - 1, -1, -1)


def physical(n: np.ndarray, d: np.ndarray, omega_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The physical (num, den) of scaled coefficients: unscaled, round-off negatives
    clipped, den monic when its leading coefficient is non-zero.  The one conversion used
    both for the exact check of an iterate and for a run's result, so the result is bit
    for bit the design that was checked: high-degree optima can be so ill-conditioned
    that the rounding of a rescaling moves a mode by 5e-5 1/s (degree 6 on plant v3),
    five times the optimisers' slack."""
    num, den = np.maximum(_unscale(n, omega_s), 0.0), np.maximum(_unscale(d, omega_s), 0.0)
    if den[0] > 0:
        num, den = num / den[0], den / den[0]
    return num, den


# ---------------------------------------------------------------------------- linearisation
@dataclass(frozen=True)
class Linearization:
    """Everything a step needs about the iterate: u = conj(ψ_k)/(row scale), |D_k|, J_k."""

    n: np.ndarray
    d: np.ndarray
    J: float
    u_perf: np.ndarray      # conj(ψ_k)/(|ψ_k| r_k W |D_k|)   (n_models, n_freq)
    absD: np.ndarray        # |D_k(jω_f)|                    (n_freq,)
    u_stab: np.ndarray      # conj(ψ_k)/|ψ_k|²               (n_models, n_stab_freq)
    u_hurwitz: np.ndarray   # conj(D_k)/|D_k|²               (n_stab_freq,)
    ratios: np.ndarray      # W|D_k|/|ψ_k|                   (n_models, n_freq)
    balance: float = 1.0    # geometric mean of |Y_k(jω_f)| over the band (scaled units)


def linearize(prob: Problem, n: np.ndarray, d: np.ndarray) -> Linearization:
    Dv, Nv, psi = prob.perf.psi(n, d)
    ratios = prob.perf.weight * np.abs(Dv)[None, :] / np.abs(psi)
    J = float(ratios.max())
    u_perf = np.conj(psi) / (np.abs(psi) * prob.perf.weight * np.abs(Dv)[None, :] / J)
    _, _, psis = prob.stab.psi(n, d)
    Ds = prob.hurwitz_V @ d
    return Linearization(n, d, J, u_perf, np.abs(Dv), np.conj(psis) / np.abs(psis) ** 2,
                         np.conj(Ds) / np.abs(Ds) ** 2, ratios, _balance(Nv, Dv))


def _balance(Nv: np.ndarray, Dv: np.ndarray) -> float:
    """Geometric mean of |N/D| on the design band; a notch (a zero of N on the band)
    is clipped at 10⁻⁶ of the largest value so that it cannot drive the mean to 0."""
    y = np.abs(Nv) / np.maximum(np.abs(Dv), 1e-300)
    top = float(y.max()) if y.size else 0.0
    if not np.isfinite(top) or top <= 0.0:
        return 1.0
    return float(np.exp(np.mean(np.log(np.maximum(y, 1e-6 * top)))))


def _rows(S: Samples, u: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Linear rows (coefficients of n, of d) of Re(u ψ) at flat pair indices ``idx``."""
    i, f = np.divmod(idx, S.H.shape[1])
    uv = u[i, f][:, None] * S.powers(i, f)
    return (uv * S.H[i, f][:, None]).real, uv.real


# ---------------------------------------------------------------------------- step problems
class StepModel:
    """A DPP cvxpy problem for one step kind ("joint", "Y", "1/Y"); refilled every solve.

    Variables n, d (scaled coefficients), τ, t.  Rows: An n + Ad d ≥ t + τ (performance),
    t ≥ |W d| (cones), Bn n + Bd d ≥ ε (stability), Hd d ≥ ε (Hurwitz; joint only).
    """

    def __init__(self, kind: str, family: DesignFamily, settings: ConvexSettings,
                 stab_powers: np.ndarray, block_size: int = 0):
        m, K, Ks = family.size, settings.capacity, settings.stability_capacity
        self.kind, self.K, self.Ks, self.m = kind, K, Ks, m
        self.pr_balance = settings.pr_balance
        self.Vs = stab_powers                    # powers of jω/ω_s on the stability grid
        n_stab_freq = stab_powers.shape[0]
        n, d = cp.Variable(m, name="n"), cp.Variable(m, name="d")
        tau, t = cp.Variable(name="tau"), cp.Variable(K, name="t")
        self.n, self.d, self.tau = n, d, tau
        P = {name: cp.Parameter(shape, name=name) for name, shape in [
            ("An", (K, m)), ("Ad", (K, m)), ("c", (K,)), ("Wr", (K, m)), ("Wi", (K, m)),
            ("Bn", (Ks, m)), ("Bd", (Ks, m)), ("cs", (Ks,)),
            ("n0", (m,)), ("d0", (m,))]}
        self.P = P
        self.rn = cp.Parameter(m, nonneg=True, name="rn")
        self.rd = cp.Parameter(m, nonneg=True, name="rd")
        eps = settings.stability_margin
        cons = [P["An"] @ n + P["Ad"] @ d + P["c"] >= t + tau,
                cp.SOC(t, cp.vstack([P["Wr"] @ d, P["Wi"] @ d]), axis=0),
                P["Bn"] @ n + P["Bd"] @ d + P["cs"] >= eps,
                n >= 0, d >= 0, tau <= settings.tau_max,
                cp.abs(n - P["n0"]) <= self.rn, cp.abs(d - P["d0"]) <= self.rd]
        if kind == "Y":
            cons += [d == P["d0"]]
        elif kind == "1/Y":
            cons += [n == P["n0"]]
        elif kind == "joint":
            self.Hd = cp.Parameter((n_stab_freq, m), name="Hd")
            cons += [self.Hd @ d >= eps, cp.sum(d) == cp.sum(P["d0"])]
        if kind == "block":
            cons += self._block(block_size, n, d)
        else:
            cons += self._pr(kind, n, d)
            cons += self._family(kind, family, n, d)
        self.problem = cp.Problem(cp.Maximize(tau), cons)
        if not self.problem.is_dpp():
            raise AssertionError("step problem is not DPP")

    def _block(self, p: int, n: cp.Variable, d: cp.Variable) -> list:
        """Block step of a structured family: (n, d) = (Tn θ + tn, Td θ + td), θ ≥ θ_min,
        |θ − θ0| ≤ r_θ (element-wise relative trust region).  Passivity is structural."""
        m = self.m
        self.theta = cp.Variable(p, name="theta")
        self.B = {name: cp.Parameter(shape, name=name) for name, shape in [
            ("Tn", (m, p)), ("tn", (m,)), ("Td", (m, p)), ("td", (m,)), ("th0", (p,))]}
        self.rth = cp.Parameter(p, nonneg=True, name="rth")
        self.thmin = cp.Parameter(p, nonneg=True, name="thmin")
        B = self.B
        return [n == B["Tn"] @ self.theta + B["tn"], d == B["Td"] @ self.theta + B["td"],
                self.theta >= self.thmin, cp.abs(self.theta - B["th0"]) <= self.rth]

    def _pr(self, kind: str, n: cp.Variable, d: cp.Variable) -> list:
        m = self.m
        if kind in ("Y", "1/Y"):
            self.M = cp.Parameter((2 * m - 1, m), name="M")
            var = n if kind == "Y" else d
            return nonnegative_polynomial_constraints(self.M @ var[::-1], m - 1)[0]
        # joint: [[ℓ, Δe, Δo], [Δe, 1, 0], [Δo, 0, 1]] = Zᵀ Q Z with Z = blkdiag(z, 1, 1),
        # z = [1, ω, …, ωⁿ]: minimal Gram basis, exact (Schur + univariate SOS), and the
        # unit entries are exact scalars (a common z for all blocks would let their
        # high-degree coefficients err by the solver tolerance times ω^2n).
        # S = N + λD, Δ = N − λD: λ enters as parameters λ (in Δ) and λ·Ms (in ℓ), so
        # the problem stays DPP (a product of two parameters would not be)
        self.Ms = cp.Parameter((2 * m - 1, m), name="Ms")      # even_part_matrix(S_k)
        self.Msl = cp.Parameter((2 * m - 1, m), name="Msl")    # λ · even_part_matrix(S_k)
        self.lam = cp.Parameter(nonneg=True, name="lam")
        self.sk2 = cp.Parameter(2 * m - 1, name="sk2")         # |S_k(jω)|² coefficients
        delta = (n - self.lam * d)[::-1]                       # lowest first
        Re, Im = _real_imag_maps(m)
        ell = 2 * (self.Ms @ n[::-1] + self.Msl @ d[::-1]) - self.sk2
        Q = cp.Variable((m + 2, m + 2), PSD=True)
        S = _antidiagonal_sums(m)
        return [S @ cp.reshape(Q[:m, :m], (m * m,), order="C") == ell,
                Q[:m, m] == Re[:m] @ delta, Q[:m, m + 1] == Im[:m] @ delta,
                Q[m, m] == 1, Q[m + 1, m + 1] == 1, Q[m, m + 1] == 0]

    def _family(self, kind: str, family: DesignFamily, n: cp.Variable, d: cp.Variable) -> list:
        """Fixed-structure relations, linear in the free block (Y- and 1/Y-steps only)."""
        self.fam: dict[str, cp.Parameter] = {}
        if not family.fixed_structure:
            return []
        if kind == "joint":
            raise ParameterError("fixed-structure families use alternating steps only")
        side, var = ("N", n) if kind == "Y" else ("D", d)
        rows = family.numerator_rows if kind == "Y" else family.denominator_rows
        E, G = rows(np.ones(family.size))
        cons = []
        if E.shape[0]:
            self.fam[side + "E"] = cp.Parameter(E.shape)
            cons.append(self.fam[side + "E"] @ var == 0)
        if G.shape[0]:
            self.fam[side + "G"] = cp.Parameter(G.shape)
            cons.append(self.fam[side + "G"] @ var >= 0)
        return cons

    def solve(self) -> tuple[np.ndarray, np.ndarray, float] | None:
        try:
            with warnings.catch_warnings():      # "inaccurate" is handled: every solution
                warnings.simplefilter("ignore")  # is re-verified before it is accepted
                self.problem.solve(solver=cp.CLARABEL)
        except cp.SolverError:
            return None
        if self.problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or self.n.value is None:
            return None
        return np.array(self.n.value), np.array(self.d.value), float(self.tau.value)


def _antidiagonal_sums(m: int) -> np.ndarray:
    """0/1 matrix S: (S vec(B))_k = Σ_{i+j=k} B_ij for an m×m block (row-major vec)."""
    S = np.zeros((2 * m - 1, m * m))
    for i in range(m):
        for j in range(m):
            S[i + j, i * m + j] = 1.0
    return S


def _real_imag_maps(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Matrices giving the ω-coefficients (lowest first, 2m−1 long) of Re and Im of
    P(jω) = Σ p_k (jω)^k from p's lowest-first coefficients."""
    Re, Im = np.zeros((2 * m - 1, m)), np.zeros((2 * m - 1, m))
    for k in range(m):
        unit = 1j ** k
        Re[k, k], Im[k, k] = unit.real, unit.imag
    return Re, Im


def _fill(param: cp.Parameter, rows: np.ndarray, pad: float = 0.0) -> None:
    out = np.full(param.shape, pad, dtype=float)
    out[: rows.shape[0]] = rows
    param.value = out


# ---------------------------------------------------------------------------- mode rows
#: Most rows for modes next to clause (a)'s line per step (worst first).
MODE_ROWS = 24
#: A mode gets a row when Re λ + σ ≥ −MODE_BAND·|Im λ| (1/s): within 1.5 sample
#: spacings of the line (the axis samples are 2 % apart in ω), where a zero can cross
#: the line between two samples without any sampled row noticing (0.05 gave the same
#: J_f on the shipped plant with twice the rows).
MODE_BAND = 0.03


@dataclass(frozen=True)
class ModeRows:
    """Linearised clause-(a) rows for single modes: ``bn·n + bd·d + cs ≥ ε`` is
    κ·(Re(ψ(λ_k; n, d)/ψ_k'(λ_k)) − (Re λ_k + σ + s)) ≥ 0, i.e. Re λ ≤ −σ − s to first
    order, s = :data:`~synth.design.epigraph.OPTIMISER_SLACK`
    (δλ = −ψ(λ_k)/ψ'(λ_k)); κ > 0 scales each row to O(1) over the iterate."""

    bn: np.ndarray
    bd: np.ndarray
    cs: np.ndarray
    kappa: np.ndarray           # each row's scale κ (s)
    trims: np.ndarray           # the model of each row
    modes: np.ndarray           # λ_k of each row (1/s, rad/s)

    @property
    def count(self) -> int:
        return int(self.cs.size)

    @staticmethod
    def empty(m: int) -> "ModeRows":
        return ModeRows(np.zeros((0, m)), np.zeros((0, m)), np.zeros(0), np.zeros(0),
                        np.zeros(0, dtype=int), np.zeros(0, complex))


def mode_rows(prob: Problem, lin: Linearization, settings: ConvexSettings) -> ModeRows:
    """Rows that hold each oscillatory closed-loop mode of the iterate that lies within
    :data:`MODE_BAND` of clause (a)'s line Re s = −σ on its own side of it.

    Why: the stability rows Re(ψ/ψ_k) ≥ ε are sampled in ω; a mode sitting on the line
    changes the phase of ψ/ψ_k only between two samples, so a step may push it over
    unseen, the exact check rejects every such step and the run stalls with its trust
    radius at the floor (plant v3, cold convex SC-5: J_f 37.287 with λ = −0.00100 + 3.75j
    at roll 18°, where SQP goes on to 37.269).  A row on the mode itself sees it."""
    m = prob.size
    design = prob.design
    if design is None:
        return ModeRows.empty(m)
    sigma = prob.rule.sigma
    num, den = physical(lin.n, lin.d, prob.omega_s)
    ev = prob.screen.recall(num, den) if prob.screen is not None else None
    if ev is None:                       # a start, or a point checked on another grid
        ev = closed_loop_eigenvalues(design, num, den)
    gap = ev.real + sigma
    near = (np.abs(ev.imag) > prob.rule.cutoff) & (ev.imag > 0) & (gap <= 0) & \
        (gap >= -MODE_BAND * np.abs(ev.imag))
    trims, which = np.nonzero(near)
    if trims.size == 0:
        return ModeRows.empty(m)
    order = np.argsort(-gap[trims, which], kind="stable")[:MODE_ROWS]
    trims, lam = trims[order], ev[trims[order], which[order]]
    h = 1e-6 * np.maximum(np.abs(lam), 1.0)
    pts = np.stack([lam, lam + h, lam - h], axis=1)                  # (rows, 3)
    G = design.grid.subset(trims).response_at(pts, output=0)[..., 0]
    H = pts * G
    V = (pts / prob.omega_s)[..., None] ** np.arange(m - 1, -1, -1)   # (rows, 3, m)
    psi = V @ lin.d + H * (V @ lin.n)                                 # ψ_k at the 3 points
    dpsi = (psi[:, 1] - psi[:, 2]) / (2 * h)
    u = 1.0 / dpsi
    bn = (u[:, None] * H[:, 0, None] * V[:, 0]).real
    bd = (u[:, None] * V[:, 0]).real
    # Re λ ≤ −σ − OPTIMISER_SLACK, as SQP asks: a run then ends with a margin an
    # independent eigensolver also sees (without it the ends sat 5e-12 inside the line)
    target = lam.real + sigma + OPTIMISER_SLACK
    scale = np.abs(lin.n).max() * np.abs(bn).max(axis=1) + np.abs(lin.d).max() * \
        np.abs(bd).max(axis=1)
    kappa = 1.0 / np.maximum(scale, 1e-300)
    eps = settings.stability_margin
    return ModeRows(kappa[:, None] * bn, kappa[:, None] * bd, eps - kappa * target, kappa,
                    trims, lam)


# ---------------------------------------------------------------------------- one step
def _violations(prob: Problem, lin: Linearization, n: np.ndarray, d: np.ndarray, tau: float,
                eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Violations (positive: violated) of every performance and stability row at (n, d)."""
    Dv, _, psi = prob.perf.psi(n, d)
    perf = np.abs(Dv)[None, :] / lin.absD[None, :] + tau - (lin.u_perf * psi).real
    _, _, psis = prob.stab.psi(n, d)
    stab = eps - (lin.u_stab * psis).real
    return perf.ravel(), stab.ravel()


def _most_violated(v: np.ndarray, tol: float, active: np.ndarray, count: int) -> np.ndarray:
    cand = np.setdiff1d(np.flatnonzero(v > tol), active)
    if cand.size > count:
        cand = cand[np.argpartition(-v[cand], count - 1)[:count]]
    return cand


def _worst(v: np.ndarray, count: int) -> np.ndarray:
    count = min(count, v.size)
    return np.argpartition(-v, count - 1)[:count]


def solve_step(model: StepModel, prob: Problem, lin: Linearization, family: DesignFamily,
               active: np.ndarray, active_s: np.ndarray, radius: float,
               settings: ConvexSettings, mode_rows: "ModeRows | None" = None
               ) -> tuple[tuple | None, float, int, np.ndarray, np.ndarray]:
    """One step by constraint generation; returns ((n, d, τ) or None, solver seconds,
    rounds, binding performance rows, binding stability rows).  ``mode_rows``: the
    iterate's modes next to clause (a)'s line (:func:`mode_rows`), held in every round."""
    m, P, eps = model.m, model.P, settings.stability_margin
    extra = mode_rows if mode_rows is not None else ModeRows.empty(m)
    P["n0"].value, P["d0"].value = lin.n, lin.d
    scale = radius * max(np.abs(lin.n).max(), np.abs(lin.d).max())
    if model.kind == "block":               # the trust region acts on θ (set by the caller)
        scale = 1e6 * max(np.abs(lin.n).max(), np.abs(lin.d).max())
    model.rn.value = np.full(m, scale)
    model.rd.value = np.full(m, scale)
    _set_pr_parameters(model, lin, family)
    W_all = prob.perf.V / lin.absD[:, None]
    solve_s, sol = 0.0, None
    for rounds in range(1, settings.max_rounds + 1):
        if active.size > model.K or active_s.size + extra.count > model.Ks:
            raise InfeasibleError("constraint generation exceeded the active-set capacity "
                                  f"({active.size}/{model.K} performance, "
                                  f"{active_s.size + extra.count}/{model.Ks} stability rows); "
                                  "raise ConvexSettings.capacity")
        an, ad = _rows(prob.perf, lin.u_perf, active)
        _fill(P["An"], an)
        _fill(P["Ad"], ad)
        _fill(P["c"], np.zeros(active.size), _PAD)
        f = np.mod(active, prob.perf.H.shape[1])
        _fill(P["Wr"], W_all[f].real)
        _fill(P["Wi"], W_all[f].imag)
        bn, bd = _rows(prob.stab, lin.u_stab, active_s)
        _fill(P["Bn"], np.vstack([bn, extra.bn]))
        _fill(P["Bd"], np.vstack([bd, extra.bd]))
        _fill(P["cs"], np.concatenate([np.zeros(active_s.size), extra.cs]), _PAD)
        t0 = time.perf_counter()
        out = model.solve()
        solve_s += time.perf_counter() - t0
        if out is None:
            return None, solve_s, rounds, active, active_s
        sol = out
        perf, stab = _violations(prob, lin, out[0], out[1], out[2], eps)
        tol = settings.feasibility_tol
        new_p = _most_violated(perf, tol, active, settings.add_per_round)
        new_s = _most_violated(stab, tol, active_s, settings.add_per_round // 2)
        if new_p.size == 0 and new_s.size == 0:
            break
        active, active_s = np.union1d(active, new_p), np.union1d(active_s, new_s)
    keep = active[perf[active] > -0.05]
    keep_s = active_s[stab[active_s] > -eps]
    return sol, solve_s, rounds, keep, keep_s


def _set_pr_parameters(model: StepModel, lin: Linearization, family: DesignFamily) -> None:
    m = model.m
    if model.kind == "block":
        return
    if model.kind == "Y":
        model.M.value = even_part_matrix(lin.d, m)
        E, G = family.numerator_rows(lin.d)
        side = "N"
    elif model.kind == "1/Y":
        model.M.value = even_part_matrix(lin.n, m)
        E, G = family.denominator_rows(lin.n)
        side = "D"
    else:
        lam = lin.balance if model.pr_balance == "admittance" else 1.0
        s_k = lin.n + lam * lin.d
        model.Ms.value = even_part_matrix(s_k, m)
        model.Msl.value = lam * model.Ms.value
        model.lam.value = lam
        model.sk2.value = even_part_matrix(s_k, m) @ s_k[::-1]
        model.Hd.value = _hurwitz_rows(model, lin)
        return
    if side + "E" in model.fam:
        model.fam[side + "E"].value = E / max(np.abs(E).max(), 1e-300)
    if side + "G" in model.fam:
        model.fam[side + "G"].value = G / max(np.abs(G).max(), 1e-300)


def _hurwitz_rows(model: StepModel, lin: Linearization) -> np.ndarray:
    """Rows of Re(D(jω)/D_k(jω)) on the stability frequencies."""
    return (lin.u_hurwitz[:, None] * model.Vs).real


# ---------------------------------------------------------------------------- the run
def run_convex(prob: Problem, family: DesignFamily, start: tuple[np.ndarray, np.ndarray],
               settings: ConvexSettings | None = None) -> ConvexRun:
    """Convex steps from ``start`` = (num, den) (physical, highest power first) on the
    plant samples ``prob`` (:func:`problem_for`).

    The start must be PR, in the family and stabilising (else :class:`InfeasibleError`);
    every accepted iterate is PR (exact test), stable (eigenvalues) and no worse in J_f.
    Fixed-structure families always use alternating steps (their relations are bilinear).
    """
    settings = settings or ConvexSettings()
    t_start = time.perf_counter()
    m = family.size
    n = _scale(_pad_to(start[0], m), prob.omega_s)
    d = _scale(_pad_to(start[1], m), prob.omega_s)
    lead = np.abs(d).max()
    n, d = n / lead, d / lead
    if family.fixed_structure and not family.contains(n, d, rtol=1e-7):
        raise InfeasibleError(f"the start is not a member of the {family.name} family")
    ok, why = _admissible(prob, n, d)
    if not ok:
        raise InfeasibleError(f"the start is not admissible: {why}")
    lin = linearize(prob, n, d)
    run = ConvexRun(num=np.empty(0), den=np.empty(0), J=lin.J, J_start=lin.J)
    kinds = ("Y", "1/Y") if (settings.steps == "alternate" or family.fixed_structure) \
        else ("joint",)
    models = {k: StepModel(k, family, settings, prob.hurwitz_V) for k in kinds}
    active = {k: np.zeros(0, dtype=int) for k in kinds}
    active_s = {k: np.zeros(0, dtype=int) for k in kinds}
    radius, history = settings.trust_radius, [lin.J]
    modes: ModeRows | None = None
    reason = f"max_steps={settings.max_steps} reached"
    for step in range(settings.max_steps):
        kind = kinds[step % len(kinds)]
        act = np.union1d(active[kind], _worst(lin.ratios.ravel(), settings.initial_active))
        stab_now = (lin.u_stab * prob.stab.psi(n, d)[2]).real.ravel()
        act_s = np.union1d(active_s[kind], _worst(-stab_now, settings.initial_active // 2))
        if modes is None:
            modes = mode_rows(prob, lin, settings)
        sol, solve_s, rounds, active[kind], active_s[kind] = solve_step(
            models[kind], prob, lin, family, act, act_s, radius, settings, modes)
        accepted, alpha = _line_search(prob, lin, sol, settings)
        if accepted is None:
            alpha = 0.0
            radius = max(radius / 4, settings.min_trust_radius)
        else:
            n, d = accepted
            lead = np.abs(d).max()
            n, d = n / lead, d / lead
            lin = linearize(prob, n, d)
            modes = None
            radius = (min(2 * radius, settings.max_trust_radius) if alpha == 1.0
                      else max(radius * alpha, settings.min_trust_radius))
        run.steps.append(StepRecord(kind, lin.J, solve_s, rounds, int(active[kind].size),
                                    int(active_s[kind].size), alpha, radius))
        history.append(lin.J)
        p = settings.patience
        if len(history) > p and history[-p - 1] - lin.J <= settings.rel_tol * history[-p - 1]:
            reason = f"J_f improved by less than rel_tol={settings.rel_tol} over {p} steps"
            break
        if time.perf_counter() - t_start > settings.time_limit:
            reason = f"time_limit={settings.time_limit} s reached"
            break
    num, den = physical(n, d, prob.omega_s)
    run.num, run.den, run.J = num, den, lin.J
    run.time_s, run.stop_reason = time.perf_counter() - t_start, reason
    return run


def screen_starts(prob: Problem, family: DesignFamily,
                  starts: list[tuple[np.ndarray, np.ndarray]], count: int
                  ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Up to ``count`` admissible starts (PR, in the family, stable), spread evenly over the
    input order (the candidates are ordered by natural frequency; J_f at a start predicts
    the end of a run badly, so diversity beats the lowest initial J_f)."""
    ok = []
    for num, den in starts:
        n = _scale(_pad_to(num, family.size), prob.omega_s)
        d = _scale(_pad_to(den, family.size), prob.omega_s)
        if family.fixed_structure and not family.contains(n, d, rtol=1e-7):
            continue
        if np.isfinite(prob.ratios(n, d).max()) and _admissible(prob, n, d)[0]:
            ok.append((num, den))
    if len(ok) <= count:
        return ok
    picks = np.unique(np.round(np.linspace(0, len(ok) - 1, count)).astype(int))
    return [ok[i] for i in picks]


def _line_search(prob: Problem, lin: Linearization, sol: tuple | None,
                 settings: ConvexSettings) -> tuple[tuple | None, float]:
    """First of x_k + α(x* − x_k), α = 1, ½, … that is PR, stable and no worse in J_f."""
    if sol is None:
        return None, 0.0
    alpha = 1.0
    for _ in range(settings.max_halvings + 1):
        n = lin.n + alpha * (sol[0] - lin.n)
        d = lin.d + alpha * (sol[1] - lin.d)
        # round-off negatives are clipped as _admissible clips them: the accepted point
        # is exactly the one whose PR test and eigenvalues were checked
        n, d = np.maximum(n, 0.0), np.maximum(d, 0.0)
        lead = np.abs(d).max()          # the iterate's normalisation, before the check
        n, d = n / lead, d / lead
        if float(prob.ratios(n, d).max()) <= lin.J * (1 + 1e-12) and \
                _admissible(prob, n, d)[0]:
            return (n, d), alpha
        alpha /= 2
    return None, 0.0


def _admissible(prob: Problem, n: np.ndarray, d: np.ndarray) -> tuple[bool, str]:
    """Non-negative coefficients, PR (exact test) and stable (eigenvalues).

    Eigenvalues are computed first on the sentinel trims of ``prob.screen`` (a fraction
    of the grid; any instability there is final) and then on the whole grid, whose
    verdict alone admits a design; a trim that fails the whole-grid check becomes a
    sentinel, so later unstable trial points are rejected at the small cost.
    """
    if np.any(n < -1e-12 * np.abs(n).max()) or np.any(d < -1e-12 * np.abs(d).max()):
        return False, "negative coefficient"
    num, den = physical(n, d, prob.omega_s)
    pr = is_positive_real(num, den)
    if not pr.positive_real:
        return False, f"not positive-real ({pr.reason})"
    screen = prob.screen                    # built on the problem's own design problem
    st = None
    if screen is not None and screen.small is not None:
        screen.pre += 1
        st = stability(screen.small, num, den)
    if st is None or st.stable:
        st, ev = stability_with_eigenvalues(
            screen.problem if screen is not None else prob.design, num, den, prob.rule)
        if screen is not None:
            screen.full += 1
            screen.remember(num, den, ev)              # the accepted point's: mode rows
            if not st.stable:
                screen.add(st.model_index)
    if not st.stable:
        return False, f"stability rule: {st.describe()}"
    return True, ""


def _pad_to(p: np.ndarray, size: int) -> np.ndarray:
    p = np.trim_zeros(np.asarray(p, dtype=float), "f")
    if p.size > size:
        raise ParameterError(f"start polynomial {p.tolist()} has degree above {size - 1}")
    return np.concatenate([np.zeros(size - p.size), p])
