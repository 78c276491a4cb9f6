"""The study's design criteria J_t, J_f and the stability constraint (spec, to the letter).

Sign convention: the network produces ``T = −Y(s)·sδ``; loop gain ``L = s Y G``.

* **Stability** (hard): the rule of :mod:`synth.design.stability_rule` at every model of the
  grid — (a) ``Re λ ≤ −σ`` for ``|Im λ| > 1 rad/s``; (b) slow modes no more unstable than
  with the nominal damper, plus τ.
* **J_t** = max over models, max over modes with ``Im λ > 4 rad/s`` of ``tan φ``, φ the
  angle between λ and the negative real axis: ``tan φ = Im λ / (−Re λ)`` (= √(1−ζ²)/ζ).
  A mode with ``Re λ ≥ 0`` has φ ≥ 90°; we define its ``tan φ = +∞`` (J_t = ∞, and the
  JSON shows ``"J": null``), so J_t is monotone in the damping ratio for every mode.
* **J_f** = max over models and design frequencies of
  ``max(|P11/(1 + jωYG)|, γ/|1 + jωYG|)``; both terms share the denominator, so
  ``J_f = max W/|1 + L|`` with ``W = max(|P11|, γ)`` precomputed per (model, frequency).

Every result names its worst case as the study's tables do: roll angle (deg), speed
(m/s) and frequency (rad/s) — the design frequency for J_f, the damped natural
frequency ``Im λ`` of the least-damped mode for J_t, the offending mode's ``|Im λ|``
for stability.

Example::

    >>> grid = synthetic_grid(); fr = FrequencyResponseSet.from_grid(grid)
    >>> evaluate_network(parse("c"), {"c": 7.0}, grid, fr, "Jt").to_dict()
    {'J': 22.4..., 'stable': True, 'worst': {'roll_deg': .., 'speed': .., 'omega': ..}, ...}
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from synth.design.closed_loop import closed_loop_eigenvalues
from synth.design.problem import (
    GAMMA, ROADS, DesignProblem, JfTables, as_problem, check_compatible, jf_tables,
)
from synth.design.stability_rule import (
    DEFAULT_RULE, StabilityRule, StabilityVerdict, confirm_slow_violations, judge,
)
from synth.errors import ParameterError
from synth.lti import FrequencyResponseSet, design_frequencies

__all__ = ["CRITERIA", "GAMMA", "ROADS", "JT_THRESHOLD", "OSCILLATORY_THRESHOLD", "CriterionResult",
           "JfResult", "StabilityResult", "check_compatible", "evaluate_admittance",
           "evaluate_network", "jf_from_response", "jt", "jt_from_eigenvalues",
           "normalize_criterion", "stability", "stability_from_eigenvalues", "tan_phi",
           "tables_for"]

#: Criteria understood by :func:`evaluate_admittance` / :func:`evaluate_network`.
CRITERIA = ("Jt", "Jf", "stability")
#: Modes with |Im λ| above this (rad/s) fall under clause (a) of the stability rule.
OSCILLATORY_THRESHOLD = DEFAULT_RULE.cutoff
#: Modes with Im λ above this (rad/s) enter J_t.
JT_THRESHOLD = 4.0


# ------------------------------------------------------------------------------ results
#: The rule's verdict (:class:`synth.design.stability_rule.StabilityVerdict`), by its old name.
StabilityResult = StabilityVerdict


@dataclass(frozen=True)
class CriterionResult:
    """Value of a criterion with its worst case and the stability verdict.

    Attributes
    ----------
    criterion : str
        ``"Jt"``, ``"Jf"`` or ``"stability"``.
    J : float
        The criterion's value (dimensionless; for ``"stability"`` the rule's smallest
        margin, 1/s); ``inf`` when it is undefined.
    stable : bool
        The stability rule's verdict on every model.
    worst : dict
        Where J is attained: ``{"roll_deg": deg, "speed": m/s, "omega": rad/s}``.
    detail : dict, optional
        The model index and the criterion-specific cause (J_f term, J_t eigenvalue, ties).
    stability : StabilityResult, optional
        The stability rule's full verdict, if evaluated.
    """

    criterion: str
    J: float
    stable: bool
    worst: dict
    detail: dict = field(default_factory=dict)
    stability: StabilityResult | None = None

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"J": _finite_or_none(self.J), "stable": self.stable,
                               "worst": dict(self.worst), "criterion": self.criterion}
        if self.detail.get("ties"):
            out["worst_ties"] = list(self.detail["ties"])
        if self.stability is not None:
            out["stability"] = self.stability.to_dict()      # the rule: clause, margin, where
            if not self.stability.stable:
                out["unstable_mode"] = out["stability"]
        return out


@dataclass(frozen=True)
class JfResult:
    """J_f for one or many admittances.

    Attributes
    ----------
    J : float or numpy.ndarray
        J_f (dimensionless), or one per admittance, shape (n_vec,).
    model_index : int or numpy.ndarray
        Index of the model (trim) where the maximum is attained.
    freq_index : int or numpy.ndarray
        Index of the design frequency where the maximum is attained.
    term : str or numpy.ndarray
        Which term attains it: ``"road"`` (|P11|/|1+L|) or ``"nyquist"`` (γ/|1+L|).
    """

    J: float | np.ndarray
    model_index: int | np.ndarray
    freq_index: int | np.ndarray
    term: str | np.ndarray


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


# ------------------------------------------------------------------------------ J_f
def tables_for(plant, gamma: float | None = None, road: str | None = None) -> JfTables:
    """The J_f tables of ``plant``: a DesignProblem's own (for its γ and road, or others
    given), or those of a FrequencyResponseSet (computed each call)."""
    if isinstance(plant, DesignProblem):
        return plant.with_settings(gamma, road).jf_tables
    if isinstance(plant, FrequencyResponseSet):
        return jf_tables(plant, GAMMA if gamma is None else gamma,
                         "wheelbase" if road is None else road)
    raise ParameterError(f"J_f needs a design problem or a frequency-response set, got "
                         f"{type(plant).__name__}")


#: Vectors per chunk of the batched J_f kernel (keeps the working set in cache).
JF_CHUNK = 8
_EPS32 = float(np.finfo(np.float32).eps)


def jf_from_response(Y: np.ndarray, fr: "FrequencyResponseSet | DesignProblem",
                     gamma: float | None = None, road: str | None = None,
                     precision: str = "auto") -> JfResult:
    """J_f of admittance responses ``Y`` (N·m·s/rad) on the design frequencies.

    ``fr``: a :class:`~synth.design.problem.DesignProblem` (its tables are reused: hold one
    in loops) or a FrequencyResponseSet; ``gamma``, ``road``: default the problem's, or
    16 and "wheelbase".

    ``Y``: complex (n_freq,) or (n_vec, n_freq).  Vectorised over vectors, models and
    frequencies through ``q = |1+YH|²/W² = U + Re Y·Mr + Im Y·Mi + |Y|²·M2`` (real
    arithmetic on cached tables, in chunks of vectors), minimised over (model, frequency).

    ``precision="auto"`` screens in float32 and then *certifies* in float64.  With
    S = U + |Re Y·Mr| + |Im Y·Mi| + |Y|²·M2 ≤ (1 + |L|)²/W², the float32 error of q is at
    most a few ε₃₂·S; near the minimum |1+L| = W√q, so |L| ≤ 1 + W√q and the error is at
    most Δ = 8 ε₃₂ (2/γ + √q)² (absolute, ε₃₂ the float32 epsilon, factor 2 of safety).
    Every (model, frequency) whose screened q is within 3Δ of the screened minimum is
    recomputed exactly as ``W/|1 + YH|`` in complex double precision and the largest is
    returned; a vector with more than 5 % of its points in that set is redone in float64.
    ``precision="double"`` does everything in float64.  Either way the reported J is an
    exact double-precision value at the true maximiser.

    Parameters
    ----------
    Y : numpy.ndarray
        Y(jω) on the design frequencies (one row per design, or one vector).
    fr : FrequencyResponseSet or DesignProblem
        The plant's responses.
    gamma : float, optional
        J_f's Nyquist weight γ (default 16).
    road : str, optional
        ``"wheelbase"`` (both wheels, the rear delayed by wheelbase/speed; the
        default) or ``"front"``.
    precision : str, optional
        ``"auto"``, or the kernel's floating-point precision.

    Returns
    -------
    JfResult
        J_f per design and where it is attained.
    """
    if precision not in ("auto", "double"):
        raise ParameterError(f"precision must be 'auto' or 'double', got {precision!r}")
    Y = np.asarray(Y)
    single = Y.ndim == 1
    Y2d = np.atleast_2d(Y)
    problem = fr.with_settings(gamma, road) if isinstance(fr, DesignProblem) else None
    t = problem.jf_tables if problem is not None else tables_for(fr, gamma, road)
    single_t = problem.jf_tables_single if problem is not None else None
    if Y2d.shape[-1] != t.H.shape[1]:
        raise ParameterError(f"Y has {Y2d.shape[-1]} frequencies, the cache has {t.H.shape[1]}")
    if not np.all(np.isfinite(Y2d)):
        raise ParameterError("admittance response has non-finite values")
    gamma = float(problem.gamma if problem is not None else (GAMMA if gamma is None else gamma))
    n_vec = Y2d.shape[0]
    J = np.empty(n_vec)
    best = np.empty(n_vec, dtype=np.int64)
    for lo in range(0, n_vec, JF_CHUNK):
        block = Y2d[lo:lo + JF_CHUNK]
        if precision == "auto":
            if single_t is None:
                single_t = t.single()
            J[lo:lo + JF_CHUNK], best[lo:lo + JF_CHUNK] = _jf_block_certified(
                block, t, single_t, gamma)
        else:
            J[lo:lo + JF_CHUNK], best[lo:lo + JF_CHUNK] = _jf_block_double(block, t)
    mi, fi = np.unravel_index(best, t.W.shape)
    term = np.where(t.road_wins[mi, fi], "road", "nyquist")
    if single:
        return JfResult(float(J[0]), int(mi[0]), int(fi[0]), str(term[0]))
    return JfResult(J, mi, fi, term)


def _q_block(block: np.ndarray, tab: JfTables, dtype: type) -> np.ndarray:
    yr = block.real.astype(dtype)[:, None, :]
    yi = block.imag.astype(dtype)[:, None, :]
    q = yr * tab.Mr
    q += yi * tab.Mi
    q += (yr * yr + yi * yi) * tab.M2
    q += tab.U
    return q.reshape(q.shape[0], -1)


def _exact_J(block: np.ndarray, t: JfTables, rows: np.ndarray, flat: np.ndarray) -> np.ndarray:
    m, f = np.unravel_index(flat, t.W.shape)
    with np.errstate(divide="ignore"):
        return t.W[m, f] / np.abs(1.0 + block[rows, f] * t.H[m, f])


def _jf_block_double(block: np.ndarray, t: JfTables) -> tuple[np.ndarray, np.ndarray]:
    flat = _q_block(block, t, np.float64).argmin(axis=1)
    return _exact_J(block, t, np.arange(block.shape[0]), flat), flat


def _jf_block_certified(block: np.ndarray, t: JfTables, single: JfTables, gamma: float
                        ) -> tuple[np.ndarray, np.ndarray]:
    q = _q_block(block, single, np.float32)
    qmin = np.maximum(q.min(axis=1).astype(np.float64), 0.0)
    # absolute float32 error of q near the minimum (see jf_from_response), applied twice
    delta = 8.0 * _EPS32 * (2.0 / gamma + np.sqrt(qmin)) ** 2
    delta = 8.0 * _EPS32 * (2.0 / gamma + np.sqrt(qmin + delta)) ** 2
    threshold = (qmin + 3.0 * delta) * (1.0 + 4.0 * _EPS32)
    J = np.empty(block.shape[0])
    best = np.empty(block.shape[0], dtype=np.int64)
    hits = np.flatnonzero(q <= threshold.astype(np.float32)[:, None])
    rows, flat = np.divmod(hits, q.shape[1])
    redo = np.bincount(rows, minlength=block.shape[0]) > 0.05 * q.shape[1]
    if redo.any():
        J[redo], best[redo] = _jf_block_double(block[redo], t)
        keep = ~redo[rows]
        rows, flat = rows[keep], flat[keep]
    if rows.size:
        vals = _exact_J(block, t, rows, flat)
        order = np.lexsort((-vals, rows))                  # per row, largest J first
        first = order[np.r_[0, np.flatnonzero(np.diff(rows[order])) + 1]]
        J[rows[first]] = vals[first]
        best[rows[first]] = flat[first]
    return J, best


# ------------------------------------------------------------------------------ eigen criteria
def stability_from_eigenvalues(ev: np.ndarray, plant, rule: StabilityRule | None = None,
                               slow_bound: np.ndarray | None = None) -> StabilityVerdict:
    """The stability rule's verdict from closed-loop eigenvalues ``ev`` (n_models, n_modes)
    of ``plant`` (a ModelGrid or DesignProblem; see :mod:`synth.design.stability_rule`)."""
    rule = rule or getattr(plant, "rule", DEFAULT_RULE)
    return judge(ev, plant, slow_bound, rule)


def tan_phi(ev: np.ndarray) -> np.ndarray:
    """tan φ = Im λ/(−Re λ) for modes with Im λ > 4 rad/s, +∞ if Re λ ≥ 0, −∞ elsewhere."""
    sel = ev.imag > JT_THRESHOLD
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(ev.real < 0, ev.imag / -ev.real, np.inf)
    return np.where(sel, t, -np.inf)


def jt_from_eigenvalues(ev: np.ndarray, plant, stability: StabilityVerdict | None = None,
                        rule: StabilityRule | None = None) -> CriterionResult:
    """J_t from closed-loop eigenvalues ``ev`` (n_models, n_modes) of ``plant`` (a
    ModelGrid or DesignProblem)."""
    stab = stability or stability_from_eigenvalues(ev, plant, rule)
    grid = plant.grid if isinstance(plant, DesignProblem) else plant
    t = tan_phi(ev)
    i, j = np.unravel_index(int(np.argmax(t)), t.shape)
    J = float(t[i, j])
    if J == -np.inf:
        raise ParameterError(f"no closed-loop mode has Im λ > {JT_THRESHOLD} rad/s: J_t undefined")
    lam = complex(ev[i, j])
    zeta = -lam.real / abs(lam)
    per_model = t.max(axis=1)
    ties = [{"roll_deg": float(grid.roll_deg[m]), "speed": float(grid.speed[m]),
             "omega": float(ev[m, int(np.argmax(t[m]))].imag)}
            for m in _ties(per_model, J) if m != i]
    return CriterionResult(
        criterion="Jt", J=J, stable=stab.stable,
        worst={"roll_deg": float(grid.roll_deg[i]), "speed": float(grid.speed[i]),
               "omega": float(lam.imag)},
        detail={"model_index": int(i), "eigenvalue": [lam.real, lam.imag], "zeta": zeta,
                "ties": ties},
        stability=stab)


#: Other trims whose own worst value is within this relative distance of J are listed as
#: ties (at a minimax optimum several trims are active at once).
TIE_RTOL = 1e-4


def _ties(per_model: np.ndarray, J: float) -> list[int]:
    if not math.isfinite(J):
        return []
    return [int(m) for m in np.flatnonzero(per_model >= J * (1 - TIE_RTOL))]


def stability(plant, num: np.ndarray, den: np.ndarray,
              rule: StabilityRule | None = None) -> StabilityVerdict:
    """The stability rule's verdict with admittance num/den in the loop, on ``plant``: a
    DesignProblem (its rule unless ``rule`` is given) or a ModelGrid (built into one).

    Parameters
    ----------
    plant : ModelGrid or DesignProblem
        The plant's linear models.
    num : numpy.ndarray
        Numerator coefficients of Y, highest power first (N·m·s/rad).
    den : numpy.ndarray
        Denominator coefficients, highest power first.
    rule : StabilityRule, optional
        The stability rule (default ``DEFAULT_RULE``, docs/stability_rule.md).

    Returns
    -------
    StabilityVerdict
        Admissible or not, the binding clause, trim, eigenvalue and margin.
    """
    return stability_with_eigenvalues(plant, num, den, rule)[0]


def stability_with_eigenvalues(plant, num: np.ndarray, den: np.ndarray,
                               rule: StabilityRule | None = None
                               ) -> tuple[StabilityVerdict, np.ndarray]:
    """:func:`stability`'s verdict and the closed-loop eigenvalues it judged (n_models,
    n_modes; 1/s and rad/s), for callers that use both (the convex method's mode rows)."""
    problem = as_problem(plant, rule=rule)
    ev = confirm_slow_violations(problem, num, den, closed_loop_eigenvalues(problem, num, den),
                                 problem.slow_bound, problem.rule)
    return judge(ev, problem, problem.slow_bound, problem.rule), ev


def jt(plant, num: np.ndarray, den: np.ndarray,
       rule: StabilityRule | None = None) -> CriterionResult:
    """J_t with admittance num/den in the loop on ``plant`` (a DesignProblem or ModelGrid;
    see the module docstring).

    Parameters
    ----------
    plant : ModelGrid or DesignProblem
        The plant's linear models.
    num : numpy.ndarray
        Numerator coefficients of Y, highest power first (N·m·s/rad).
    den : numpy.ndarray
        Denominator coefficients, highest power first.
    rule : StabilityRule, optional
        The stability rule (default ``DEFAULT_RULE``, docs/stability_rule.md).

    Returns
    -------
    CriterionResult
        J_t (max tan φ over modes with Im λ > 4 rad/s), its worst mode and the verdict.
    """
    problem = as_problem(plant, rule=rule)
    ev = confirm_slow_violations(problem, num, den, closed_loop_eigenvalues(problem, num, den),
                                 problem.slow_bound, problem.rule)
    return jt_from_eigenvalues(ev, problem.grid,
                               judge(ev, problem, problem.slow_bound, problem.rule))


# ------------------------------------------------------------------------------ front door
def evaluate_admittance(num: np.ndarray, den: np.ndarray, Y: np.ndarray | None,
                        grid, fr: FrequencyResponseSet | None = None, criterion: str = "Jf",
                        gamma: float | None = None, road: str | None = None,
                        rule: StabilityRule | None = None) -> CriterionResult:
    """Evaluate ``criterion`` for Y = num/den; ``Y`` = its response on the design
    frequencies (for J_f; computed if None).

    ``grid``: a :class:`~synth.design.problem.DesignProblem` (``fr`` and the settings are
    then its own unless given) or a ModelGrid with its ``fr``.  ``stable`` is the
    stability rule's verdict; for the "stability" criterion J is the rule's smallest
    margin (1/s, ≥ 0 when admissible) and ``detail`` names the binding clause.

    Parameters
    ----------
    num : numpy.ndarray
        Numerator coefficients of Y, highest power first (N·m·s/rad).
    den : numpy.ndarray
        Denominator coefficients, highest power first.
    Y : numpy.ndarray or None
        Y(jω) on the design frequencies, if known (else computed from num/den).
    grid : ModelGrid or DesignProblem
        The plant's linear models, one per trim; a DesignProblem brings its own
        responses, γ, road and rule.
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` on the design frequencies (not needed with a
        DesignProblem).
    criterion : str, optional
        ``"Jt"``, ``"Jf"`` or ``"stability"``.
    gamma : float, optional
        J_f's Nyquist weight γ (default 16).
    road : str, optional
        ``"wheelbase"`` (both wheels, the rear delayed by wheelbase/speed; the
        default) or ``"front"``.
    rule : StabilityRule, optional
        The stability rule (default ``DEFAULT_RULE``, docs/stability_rule.md).

    Returns
    -------
    CriterionResult
        J, the worst case and the stability verdict.
    """
    criterion = normalize_criterion(criterion)
    problem = as_problem(grid, fr, gamma, road, rule)
    fr, gamma, road = problem.fr, problem.gamma, problem.road
    stab = stability(problem, num, den) if criterion != "Jt" else None
    if criterion == "stability":
        return CriterionResult(
            criterion="stability", J=stab.margin, stable=stab.stable,
            worst={"roll_deg": stab.roll_deg, "speed": stab.speed, "omega": stab.omega},
            detail={"model_index": stab.model_index, "clause": stab.clause,
                    "bound": stab.bound, "margin": stab.margin,
                    "eigenvalue": [stab.eigenvalue.real, stab.eigenvalue.imag]},
            stability=stab)
    if criterion == "Jt":
        return jt(problem, num, den)
    if fr is None:
        raise ParameterError("J_f needs a frequency-response cache of the plant")
    if fr.omega.shape != design_frequencies().shape or not np.allclose(
            fr.omega, design_frequencies(), rtol=1e-12):
        raise ParameterError("J_f is defined on the study's 100 design frequencies; this plant "
                             f"cache holds {fr.omega.size} other frequencies (rebuild it with "
                             "synth.design.cache.frequency_responses)")
    if Y is None:
        sj = 1j * fr.omega
        Y = np.polyval(num, sj) / np.polyval(den, sj)
    res = jf_from_response(Y, problem)
    tables = problem.jf_tables
    F = tables.W / np.abs(1.0 + np.asarray(Y)[None, :] * tables.H)
    ties = [{"roll_deg": float(fr.roll_deg[m]), "speed": float(fr.speed[m]),
             "omega": float(fr.omega[int(np.argmax(F[m]))])}
            for m in _ties(F.max(axis=1), float(res.J)) if m != res.model_index]
    return CriterionResult(
        criterion="Jf", J=float(res.J), stable=stab.stable,
        worst={"roll_deg": float(fr.roll_deg[res.model_index]),
               "speed": float(fr.speed[res.model_index]),
               "omega": float(fr.omega[res.freq_index])},
        detail={"model_index": int(res.model_index), "term": str(res.term),
                "gamma": gamma, "road": road, "ties": ties},
        stability=stab)


def evaluate_network(network: Any, values: Mapping[str, float] | np.ndarray,
                     grid, fr: FrequencyResponseSet | None = None, criterion: str = "Jf",
                     gamma: float | None = None, road: str | None = None,
                     rule: StabilityRule | None = None) -> CriterionResult:
    """Evaluate a network (a :class:`synth.networks.Network`) with element values.

    ``values``: {name: value} (k in N·m/rad, c in N·m·s/rad, b in kg·m²) or a vector in
    ``network.element_names`` order.  Values must be positive and finite.

    Parameters
    ----------
    network : str or Network
        SC-1 … SC-4 or a network.
    values : mapping or numpy.ndarray
        Element values by name (or in the network's order).
    grid : ModelGrid or DesignProblem
        The plant's linear models, one per trim; a DesignProblem brings its own
        responses, γ, road and rule.
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` on the design frequencies (not needed with a
        DesignProblem).
    criterion : str, optional
        ``"Jt"``, ``"Jf"`` or ``"stability"``.
    gamma : float, optional
        J_f's Nyquist weight γ (default 16).
    road : str, optional
        ``"wheelbase"`` (both wheels, the rear delayed by wheelbase/speed; the
        default) or ``"front"``.
    rule : StabilityRule, optional
        The stability rule (default ``DEFAULT_RULE``, docs/stability_rule.md).

    Returns
    -------
    CriterionResult
        J, the worst case and the stability verdict.
    """
    problem = as_problem(grid, fr, gamma, road, rule)
    num, den = network.admittance(values)
    Y = None
    if problem.fr is not None:
        Y = network.frequency_response(values if isinstance(values, Mapping)
                                       else np.asarray(values, float), problem.fr.omega)
    return evaluate_admittance(num, den, Y, problem, criterion=criterion)


def normalize_criterion(name: str) -> str:
    """'Jt', 'Jf' or 'stability' (case-insensitive); anything else raises ParameterError."""
    key = {"jt": "Jt", "jf": "Jf", "stability": "stability"}.get(str(name).strip().lower())
    if key is None:
        raise ParameterError(f"unsupported criterion {name!r}; supported: {list(CRITERIA)}")
    return key


#: Former spelling (kept: :mod:`synth.design.sqp` and scripts import it).
normalise_criterion = normalize_criterion
