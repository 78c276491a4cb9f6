"""The design problem: one plant grid, its frequency responses, γ, the road input and the
stability rule — and everything derived from them that evaluations reuse.

A :class:`DesignProblem` owns the derived data every evaluation reuses: the steering
loop's plant quantities (:class:`~synth.design.closed_loop.SteeringLoop`), the stability
rule's slow-mode bounds (:func:`~synth.design.stability_rule.slow_bounds`), and the J_f
kernel's tables.  Every optimiser holds one; the public
functions of :mod:`synth.design.criteria`, :mod:`synth.design.sqp` and
:mod:`synth.design.convex` accept one wherever they accept a grid.

Example::

    >>> problem = DesignProblem(grid, fr)                 # γ = 16, wheelbase road, the rule
    >>> stability(problem, [6.944], [1.0]).admissible     # criteria functions take it
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from synth.design.closed_loop import SteeringLoop
from synth.design.stability_rule import DEFAULT_RULE, StabilityRule, nominal_reference, \
    slow_bounds_from_reference
from synth.errors import ParameterError
from synth.lti import FrequencyResponseSet, ModelGrid

__all__ = ["DesignProblem", "as_problem", "JfTables", "jf_tables", "fr_rows", "check_compatible",
           "GAMMA", "ROADS"]

#: The study's Nyquist-distance weight γ of J_f.
GAMMA = 16.0
#: Road inputs: displacement under both wheels (rear delayed by wheelbase/V), or front only.
ROADS = ("wheelbase", "front")


@dataclass(frozen=True)
class JfTables:
    """Per (model, frequency) tables of the J_f kernel for one (γ, road).

    ``H`` = jω G (complex), ``W`` = max(|P11|, γ), ``U`` = 1/W², ``Mr`` = 2 Re H/W²,
    ``Mi`` = −2 Im H/W², ``M2`` = |H|²/W², ``road_wins`` = |P11| ≥ γ."""

    H: np.ndarray
    W: np.ndarray
    U: np.ndarray
    Mr: np.ndarray
    Mi: np.ndarray
    M2: np.ndarray
    road_wins: np.ndarray

    def single(self) -> "JfTables":
        """The real tables in float32 (the screening pass of the certified kernel)."""
        return JfTables(H=self.H, W=self.W, U=self.U.astype(np.float32),
                        Mr=self.Mr.astype(np.float32), Mi=self.Mi.astype(np.float32),
                        M2=self.M2.astype(np.float32), road_wins=self.road_wins)

    def rows(self, index) -> "JfTables":
        idx = np.asarray(index, dtype=np.intp)
        return JfTables(**{k: getattr(self, k)[idx] for k in self.__dataclass_fields__})


def check_road_and_gamma(gamma: float, road: str) -> None:
    """Raise :class:`ParameterError` unless γ is positive and finite and ``road`` known."""
    if road not in ROADS:
        raise ParameterError(f"road must be one of {ROADS}, got {road!r}")
    if not (isinstance(gamma, (int, float)) and math.isfinite(gamma) and gamma > 0):
        raise ParameterError(f"gamma must be positive and finite, got {gamma}")


def jf_tables(fr: FrequencyResponseSet, gamma: float = GAMMA, road: str = "wheelbase"
              ) -> JfTables:
    """The J_f kernel's tables of ``fr`` for (γ, road) (computed, not cached: a
    :class:`DesignProblem` keeps its own)."""
    check_road_and_gamma(gamma, road)
    P = fr.P11 if road == "wheelbase" else fr.P11_front
    if not (np.all(np.isfinite(fr.G)) and np.all(np.isfinite(P))):
        raise ParameterError("the frequency-response cache holds non-finite values of G or P11: "
                             "J_f is not supported by this plant cache")
    H = 1j * fr.omega[None, :] * fr.G
    absP = np.abs(P)
    W = np.maximum(absP, gamma)
    inv_w2 = 1.0 / W ** 2
    return JfTables(H=H, W=W, U=inv_w2, Mr=2 * H.real * inv_w2, Mi=-2 * H.imag * inv_w2,
                    M2=(H.real ** 2 + H.imag ** 2) * inv_w2, road_wins=absP >= gamma)


def check_compatible(grid: ModelGrid, fr: FrequencyResponseSet) -> None:
    """Raise ParameterError unless ``fr`` was computed from ``grid`` (same trims, version)."""
    if len(fr) != len(grid) or fr.version != grid.version or not (
            np.array_equal(fr.roll_deg, grid.roll_deg) and np.array_equal(fr.speed, grid.speed)):
        raise ParameterError("the frequency-response cache does not belong to this model grid "
                             f"(versions {fr.version!r} vs {grid.version!r}); rebuild it")


class DesignProblem:
    """A plant grid with its frequency responses, γ, road input and stability rule.

    Parameters
    ----------
    grid : ModelGrid
        The linear models (one per trim of Ω).
    fr : FrequencyResponseSet, optional
        Their responses on the design frequencies (needed for J_f).
    gamma : float
        γ of J_f (dimensionless), default 16.
    road : str
        "wheelbase" (both wheels, rear delayed) or "front".
    rule : StabilityRule
        The stability rule (default σ = 1e-3 1/s, τ = 0.05 1/s).

    Derived data (the steering loop, the rule's slow-mode bounds, the J_f tables) is
    computed on first use and kept with the object; :meth:`subset` slices it.
    """

    def __init__(self, grid: ModelGrid, fr: FrequencyResponseSet | None = None,
                 gamma: float = GAMMA, road: str = "wheelbase",
                 rule: StabilityRule = DEFAULT_RULE, *, loop: SteeringLoop | None = None,
                 slow_bound: np.ndarray | None = None):
        if not isinstance(grid, ModelGrid):
            raise ParameterError(f"a design problem needs a ModelGrid, got {type(grid).__name__}")
        check_road_and_gamma(gamma, road)
        if not isinstance(rule, StabilityRule):
            raise ParameterError(f"rule must be a StabilityRule, got {type(rule).__name__}")
        if fr is not None:
            check_compatible(grid, fr)
        self.grid, self.fr, self.gamma, self.road, self.rule = grid, fr, float(gamma), road, rule
        self.loop = loop if loop is not None else SteeringLoop(grid)
        if slow_bound is not None:
            self.__dict__["slow_bound"] = np.asarray(slow_bound, float)

    def __len__(self) -> int:
        return len(self.grid)

    def __repr__(self) -> str:
        return (f"DesignProblem({len(self.grid)} models, γ = {self.gamma:g}, road "
                f"{self.road!r}, σ = {self.rule.sigma:g}, τ = {self.rule.tau:g})")

    @cached_property
    def slow_bound(self) -> np.ndarray:
        """Clause (b) bound of every model (1/s): max(0, ρ_nom) + τ."""
        bound = slow_bounds_from_reference(nominal_reference(self.loop, self.rule), self.rule)
        bound.setflags(write=False)
        return bound

    @cached_property
    def jf_tables(self) -> JfTables:
        """The J_f kernel's tables (needs ``fr``)."""
        if self.fr is None:
            raise ParameterError("J_f needs the plant's frequency-response cache")
        return jf_tables(self.fr, self.gamma, self.road)

    @cached_property
    def jf_tables_single(self) -> JfTables:
        return self.jf_tables.single()

    def with_settings(self, gamma: float | None = None, road: str | None = None,
                      rule: StabilityRule | None = None) -> "DesignProblem":
        """The same plant with other settings (the steering loop is shared)."""
        gamma = self.gamma if gamma is None else gamma
        road = self.road if road is None else road
        rule = self.rule if rule is None else rule
        if (gamma, road, rule) == (self.gamma, self.road, self.rule):
            return self
        same = (rule.tau, rule.cutoff, rule.nominal_damper) == \
            (self.rule.tau, self.rule.cutoff, self.rule.nominal_damper)
        keep = self.slow_bound if same else None      # the reference does not depend on σ
        return DesignProblem(self.grid, self.fr, gamma, road, rule, loop=self.loop,
                             slow_bound=keep)

    def subset(self, index) -> "DesignProblem":
        """The problem on the models at ``index`` (derived data already computed is sliced,
        so the slow-mode bounds stay the full problem's)."""
        idx = np.asarray(index, dtype=np.intp)
        fr = None if self.fr is None else fr_rows(self.fr, idx)
        loop = self.loop.subset(idx)
        out = DesignProblem(loop.grid, fr, self.gamma, self.road, self.rule, loop=loop,
                            slow_bound=self.slow_bound[idx])
        if "jf_tables" in self.__dict__:
            out.__dict__["jf_tables"] = self.jf_tables.rows(idx)
        return out


def fr_rows(fr: FrequencyResponseSet, idx: np.ndarray) -> FrequencyResponseSet:
    """The responses of the trims at ``idx`` (same frequencies and version)."""
    return FrequencyResponseSet(omega=fr.omega, G=fr.G[idx], P_front=fr.P_front[idx],
                                P_rear=fr.P_rear[idx], roll_deg=fr.roll_deg[idx],
                                speed=fr.speed[idx], wheelbase=fr.wheelbase[idx],
                                version=fr.version)


def as_problem(plant, fr: FrequencyResponseSet | None = None, gamma: float | None = None,
               road: str | None = None, rule: StabilityRule | None = None) -> DesignProblem:
    """``plant`` as a :class:`DesignProblem`: a DesignProblem (with the settings given, if
    any, replaced) or a ModelGrid with its ``fr`` and settings (defaults: γ = 16, the
    wheelbase road, :data:`~synth.design.stability_rule.DEFAULT_RULE`)."""
    if isinstance(plant, DesignProblem):
        if fr is not None and fr is not plant.fr:
            check_compatible(plant.grid, fr)
            plant = DesignProblem(plant.grid, fr, plant.gamma, plant.road, plant.rule,
                                  loop=plant.loop, slow_bound=plant.__dict__.get("slow_bound"))
        return plant.with_settings(gamma, road, rule)
    return DesignProblem(plant, fr, GAMMA if gamma is None else gamma,
                         "wheelbase" if road is None else road,
                         DEFAULT_RULE if rule is None else rule)
