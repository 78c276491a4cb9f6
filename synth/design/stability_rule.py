"""The stability rule: the one test that admits a design, used by every optimiser and report.

At every trim of the grid, for the closed loop with the network fitted:

* **(a)** every eigenvalue with ``|Im λ| > cutoff`` (1 rad/s) has ``Re λ ≤ −σ``
  (σ = 1e-3 1/s);
* **(b)** every eigenvalue with ``|Im λ| ≤ cutoff`` (capsize-like, exempt from (a)) has
  ``Re λ ≤ max(0, ρ_nom) + τ`` (τ = 0.05 1/s), where ρ_nom is the largest real part
  among the ``|Im λ| ≤ cutoff`` eigenvalues of the same trim's closed loop with the
  nominal damper (6.944 N·m·s/rad) fitted.

Clause (b) closes the loopholes of the study's rule (a) alone: an oscillation parked
just under 1 rad/s, and a steering stiffened or locked at low frequency that turns
capsize into a fast divergence.  See ``docs/problem.md``.

Every eigenvalue gets a *margin* ``bound − Re λ`` (bound −σ under (a), the slow bound
under (b)); a design is admissible when every margin is ≥ 0.  The per-trim smallest
margin is the smooth-almost-everywhere constraint the SQP optimisers use, and the
verdict (:class:`StabilityVerdict`) names the binding clause, trim, mode and amount.

Example::

    >>> rule = StabilityRule()
    >>> verdict = judge(eigenvalues, grid, slow_bounds(grid, rule), rule)
    >>> verdict.admissible, verdict.clause, verdict.margin
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from synth.design.closed_loop import closed_loop_eigenvalues, closed_loop_matrices, steering_loop
from synth.errors import ParameterError
from synth.lti import ModelGrid

#: The nominal steering damper of the study (N·m·s/rad): the reference of clause (b).
NOMINAL_DAMPER = 6.944


@dataclass(frozen=True)
class StabilityRule:
    """Settings of the stability rule (see the module docstring).

    Parameters
    ----------
    sigma : float
        Clause (a) margin σ (1/s): oscillatory modes need ``Re λ ≤ −σ``.
    tau : float
        Clause (b) allowance τ (1/s) above ``max(0, ρ_nom)`` for slow modes.
    cutoff : float
        ``|Im λ|`` (rad/s) at or below which a mode is slow (clause (b)).
    nominal_damper : float
        Damper (N·m·s/rad) whose closed loop sets ρ_nom at each trim.
    """

    sigma: float = 1e-3
    tau: float = 0.05
    cutoff: float = 1.0
    nominal_damper: float = NOMINAL_DAMPER

    def __post_init__(self) -> None:
        for name in ("sigma", "tau", "cutoff", "nominal_damper"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or math.isnan(value) or value < 0:
                raise ParameterError(f"stability rule: {name} must be a number ≥ 0, got {value!r}")
        if not math.isfinite(self.sigma) or not math.isfinite(self.cutoff):
            raise ParameterError("stability rule: sigma and cutoff must be finite")
        if not (self.nominal_damper > 0 and math.isfinite(self.nominal_damper)):
            raise ParameterError("stability rule: nominal_damper must be positive and finite")

    def describe(self) -> str:
        """One sentence stating the rule with its settings (for reports)."""
        return (f"(a) every closed-loop eigenvalue with |Im λ| > {self.cutoff:g} rad/s has "
                f"Re λ ≤ −{self.sigma:g} 1/s; (b) every eigenvalue with |Im λ| ≤ "
                f"{self.cutoff:g} rad/s has Re λ ≤ max(0, ρ_nom) + {self.tau:g} 1/s, ρ_nom "
                f"the largest real part of those eigenvalues with the nominal damper "
                f"{self.nominal_damper:g} N·m·s/rad fitted; at every trim of the grid")

    def to_dict(self) -> dict:
        return {"sigma": self.sigma, "tau": self.tau, "cutoff": self.cutoff,
                "nominal_damper": self.nominal_damper}


DEFAULT_RULE = StabilityRule()


@dataclass(frozen=True)
class StabilityVerdict:
    """Verdict of the rule over a grid.

    The binding mode is the one of smallest margin (the worst violation, or the closest
    approach when admissible).

    Attributes
    ----------
    admissible : bool
        True when every margin is ≥ 0 (alias :attr:`stable`).
    clause : str or None
        The binding mode's clause, ``"a"`` or ``"b"``; None if the grid has no eigenvalue.
    margin : float
        Its margin, bound − Re λ (1/s, negative when violated).
    bound : float
        The limit on Re λ that applied to it (1/s).
    eigenvalue : complex
        Its eigenvalue (1/s).
    omega : float
        |Im λ| (rad/s).
    model_index : int
        Index of its model (trim) in the grid.
    roll_deg : float
        Roll angle of that trim (deg).
    speed : float
        Speed of that trim (m/s).
    margin_a, margin_b : float
        Smallest margin of each clause over the grid (1/s; inf if no mode falls under it).
    rule : StabilityRule, optional
        The rule's settings the verdict was judged by (σ, τ, the 1 rad/s split).
    """

    admissible: bool
    clause: str | None
    margin: float
    bound: float
    eigenvalue: complex
    omega: float
    model_index: int
    roll_deg: float
    speed: float
    margin_a: float
    margin_b: float
    rule: StabilityRule = DEFAULT_RULE

    @property
    def stable(self) -> bool:
        """Alias of ``admissible`` (the word the criteria and reports use)."""
        return self.admissible

    @property
    def worst_real_part(self) -> float:
        """Re λ of the binding mode (1/s)."""
        return float(self.eigenvalue.real)

    def describe(self) -> str:
        """One line: the binding clause, where, and by how much."""
        if self.clause is None:
            return "no closed-loop eigenvalue"
        word = "holds" if self.admissible else "violated"
        return (f"clause ({self.clause}) {word}: λ = {self.eigenvalue.real:.4g}"
                f"{self.eigenvalue.imag:+.4g}j at roll {self.roll_deg:g} deg, "
                f"{self.speed:g} m/s; bound Re λ ≤ {self.bound:.4g}, margin {self.margin:.3g} 1/s")

    def to_dict(self) -> dict:
        return {"stable": self.admissible, "admissible": self.admissible,
                "clause": self.clause, "margin": _finite(self.margin),
                "bound": _finite(self.bound),
                "worst_real_part": _finite(self.worst_real_part),
                "trim": {"roll_deg": self.roll_deg, "speed": self.speed},
                "omega": _finite(self.omega),
                "eigenvalue": [_finite(self.eigenvalue.real), _finite(self.eigenvalue.imag)],
                "margin_a": _finite(self.margin_a), "margin_b": _finite(self.margin_b)}


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


# ------------------------------------------------------------------------------ clause (b)
def nominal_slow_real_parts(eigenvalues: np.ndarray, rule: StabilityRule = DEFAULT_RULE
                            ) -> np.ndarray:
    """ρ_nom per model (1/s): the largest Re λ among slow eigenvalues (``|Im λ| ≤ cutoff``)
    of the nominal-damper closed loop ``eigenvalues`` (n_models, n_modes); −inf if none."""
    slow = np.abs(eigenvalues.imag) <= rule.cutoff
    return np.where(slow, eigenvalues.real, -np.inf).max(axis=1)


def slow_bounds_from_reference(rho_nom: np.ndarray, rule: StabilityRule = DEFAULT_RULE
                               ) -> np.ndarray:
    """Clause (b) bound per model: ``max(0, ρ_nom) + τ`` (1/s)."""
    return np.maximum(np.asarray(rho_nom, float), 0.0) + rule.tau


def nominal_reference(plant, rule: StabilityRule = DEFAULT_RULE) -> np.ndarray:
    """ρ_nom of every model of ``plant`` (1/s): a ModelGrid, SteeringLoop or DesignProblem
    (computed each call: a :class:`~synth.design.problem.DesignProblem` keeps its own)."""
    ev = closed_loop_eigenvalues(plant, np.array([rule.nominal_damper]), np.array([1.0]))
    return nominal_slow_real_parts(ev, rule)


def _same_reference(a: StabilityRule, b: StabilityRule) -> bool:
    return (a.tau, a.cutoff, a.nominal_damper) == (b.tau, b.cutoff, b.nominal_damper)


def slow_bounds(plant, rule: StabilityRule = DEFAULT_RULE) -> np.ndarray:
    """Clause (b) bound of every model of ``plant`` (1/s): a design problem's own (kept
    with it) when its rule has the same reference, else computed."""
    own, own_rule = getattr(plant, "slow_bound", None), getattr(plant, "rule", None)
    if own is not None and isinstance(own_rule, StabilityRule) and _same_reference(own_rule, rule):
        return own
    return slow_bounds_from_reference(nominal_reference(plant, rule), rule)


def _grid_of(plant) -> ModelGrid:
    return plant if isinstance(plant, ModelGrid) else getattr(plant, "grid", plant)


# ------------------------------------------------------------------------------ margins
def mode_margins(eigenvalues: np.ndarray, slow_bound: np.ndarray,
                 rule: StabilityRule = DEFAULT_RULE) -> np.ndarray:
    """``bound − Re λ`` for every eigenvalue (n_models, n_modes), 1/s.

    ``slow_bound`` (n_models,): clause (b) bounds of the same models.  Non-finite
    eigenvalues (padding) get +inf."""
    ev = np.asarray(eigenvalues)
    bound = np.where(np.abs(ev.imag) > rule.cutoff, -rule.sigma,
                     np.asarray(slow_bound, float)[:, None])
    with np.errstate(invalid="ignore"):
        out = bound - ev.real
    return np.where(np.isfinite(ev), out, np.inf)


def model_margins(eigenvalues: np.ndarray, slow_bound: np.ndarray,
                  rule: StabilityRule = DEFAULT_RULE) -> tuple[np.ndarray, np.ndarray]:
    """Per model the smallest margin (n_models,) and the index of its mode (n_models,)."""
    m = mode_margins(eigenvalues, slow_bound, rule)
    arg = m.argmin(axis=1)
    return m[np.arange(m.shape[0]), arg], arg


def confirm_slow_violations(plant, num: np.ndarray, den: np.ndarray, eigenvalues: np.ndarray,
                            slow_bound: np.ndarray, rule: StabilityRule = DEFAULT_RULE
                            ) -> np.ndarray:
    """``eigenvalues`` with every model that fails clause (b) recomputed by LAPACK's
    balanced general eigensolver (dgeev on the physical closed-loop matrices).

    The fast Hessenberg path (observer-companion compensator, no balancing) can return a
    spurious slow real eigenvalue for a high-degree compensator with a near pole-zero
    cancellation (measured: a degree-5 PR design padded by a cancelling factor at 31.6
    rad/s, plant v2 at (0°, 25 m/s): +1.227 1/s by dhseqr, −0.0266 by dgeev and by
    python-control).  Clause (a) never saw such modes; clause (b) does, so a verdict
    that (b) fails is confirmed before it stands.  Costs nothing when (b) holds."""
    ev = np.asarray(eigenvalues)
    margins = mode_margins(ev, slow_bound, rule)
    slow = np.abs(ev.imag) <= rule.cutoff
    bad = np.flatnonzero(np.any((margins < 0) & slow, axis=1))
    if bad.size == 0:
        return ev
    again = np.linalg.eigvals(closed_loop_matrices(steering_loop(plant).subset(bad), num, den))
    if again.shape[1] != ev.shape[1]:
        return ev
    out = ev.copy()
    out[bad] = again
    return out


def judge(eigenvalues: np.ndarray, plant, slow_bound: np.ndarray | None = None,
          rule: StabilityRule = DEFAULT_RULE) -> StabilityVerdict:
    """The rule's verdict from closed-loop ``eigenvalues`` (n_models, n_modes) of ``plant``
    (a ModelGrid, SteeringLoop or DesignProblem, for the trim labels).

    ``slow_bound``: clause (b) bounds (n_models,); default :func:`slow_bounds` of ``plant``.
    """
    grid = _grid_of(plant)
    ev = np.asarray(eigenvalues)
    if ev.ndim != 2 or ev.shape[0] != len(grid):
        raise ParameterError(f"eigenvalues of shape {ev.shape} do not match a grid of "
                             f"{len(grid)} models")
    bound_b = slow_bounds(plant, rule) if slow_bound is None else np.asarray(slow_bound, float)
    margins = mode_margins(ev, bound_b, rule)
    osc = np.abs(ev.imag) > rule.cutoff
    margin_a = float(np.min(np.where(osc, margins, np.inf), initial=np.inf))
    margin_b = float(np.min(np.where(osc, np.inf, margins), initial=np.inf))
    if margins.size == 0 or not np.isfinite(margins).any():
        return StabilityVerdict(True, None, math.inf, math.nan, complex("nan"), math.nan, 0,
                                math.nan, math.nan, margin_a, margin_b, rule)
    i, j = np.unravel_index(int(np.argmin(margins)), margins.shape)
    lam = complex(ev[i, j])
    clause = "a" if abs(lam.imag) > rule.cutoff else "b"
    bound = -rule.sigma if clause == "a" else float(bound_b[i])
    margin = float(margins[i, j])
    return StabilityVerdict(
        admissible=bool(margin >= 0.0), clause=clause, margin=margin, bound=bound,
        eigenvalue=lam, omega=abs(lam.imag), model_index=int(i),
        roll_deg=float(grid.roll_deg[i]), speed=float(grid.speed[i]),
        margin_a=margin_a, margin_b=margin_b, rule=rule)


def judge_admittance(plant, num: np.ndarray, den: np.ndarray,
                     rule: StabilityRule = DEFAULT_RULE) -> StabilityVerdict:
    """The rule's verdict for the admittance Y = num/den (highest power first) on ``plant``
    (a ModelGrid, SteeringLoop or DesignProblem)."""
    ev = closed_loop_eigenvalues(plant, num, den)
    bounds = slow_bounds(plant, rule)
    ev = confirm_slow_violations(plant, num, den, ev, bounds, rule)
    return judge(ev, plant, bounds, rule)
