"""Fixed network structures (SC-2, SC-3, SC-4) by block-affine convex steps.

The admittance of each network is *multi-affine* in a set of natural parameters θ (D
monic, ω in rad/s):

=====  =====================  ==============================  ======================
name   θ                      N(s), D(s)                      blocks (affine in each)
=====  =====================  ==============================  ======================
SC-2   (k, g = 1/c, u = 1/b)  k s;   s² + k g s + k u          {k}, {g, u}
SC-3   (c, k, u = 1/b)        c s² + k s;   s² + c u s + k u   {c, k}, {u}
SC-4   (c1, p, q, r)          c1 (s² + p s + q);               {p, q, r}, {c1, r}
       p = c2/b, q = k/b,     s² + (p + r) s + q
       r = c1/b
=====  =====================  ==============================  ======================

With the other parameters fixed, (N, D) is an affine function of a block, so the step of
:mod:`synth.design.convex.iterative` (linearised J_f rows, second-order cones for |D|,
stability rows) over the block is convex, and N and D move *together* — unlike a Y-step
(D fixed) or a 1/Y-step (N fixed), which for these bilinear families leave only a sliver
of the family free and stall.  θ ≥ 10⁻⁶ θ_k keeps every element finite and positive, so
passivity is structural (the exact PR test still checks every accepted iterate), and the
trust region is relative per parameter, |θ_j − θ_k,j| ≤ ρ θ_k,j.  The blocks are cycled;
acceptance, line search and stopping are those of :func:`run_convex`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from synth.design.convex.families import DesignFamily
from synth.design.convex.iterative import (
    ConvexRun, ConvexSettings, Problem, StepModel, StepRecord, _admissible, _scale, _worst,
    linearize, solve_step,
)
from synth.errors import InfeasibleError, ParameterError

__all__ = ["Structure", "STRUCTURES", "run_structured"]

Polys = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Structure:
    """A network written as multi-affine (N(θ), D(θ)); see the module table."""

    name: str
    names: tuple[str, ...]
    blocks: tuple[tuple[int, ...], ...]
    polys: Polys
    to_elements: Callable[[np.ndarray], dict[str, float]]
    from_elements: Callable[[dict[str, float]], np.ndarray]


def _sc2(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    k, g, u = t
    return np.array([0.0, k, 0.0]), np.array([1.0, k * g, k * u])


def _sc3(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c, k, u = t
    return np.array([c, k, 0.0]), np.array([1.0, c * u, k * u])


def _sc4(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c1, p, q, r = t
    return c1 * np.array([1.0, p, q]), np.array([1.0, p + r, q])


STRUCTURES = {
    "SC-2": Structure("SC-2", ("k", "g", "u"), ((0,), (1, 2)), _sc2,
                      lambda t: {"k": t[0], "c": 1 / t[1], "b": 1 / t[2]},
                      lambda v: np.array([v["k"], 1 / v["c"], 1 / v["b"]])),
    "SC-3": Structure("SC-3", ("c", "k", "u"), ((0, 1), (2,)), _sc3,
                      lambda t: {"b": 1 / t[2], "k": t[1], "c": t[0]},
                      lambda v: np.array([v["c"], v["k"], 1 / v["b"]])),
    "SC-4": Structure("SC-4", ("c1", "p", "q", "r"), ((1, 2, 3), (0, 3)), _sc4,
                      lambda t: {"c1": t[0], "c2": t[1] * t[0] / t[3], "k": t[2] * t[0] / t[3],
                                 "b": t[0] / t[3]},
                      lambda v: np.array([v["c1"], v["c2"] / v["b"], v["k"] / v["b"],
                                          v["c1"] / v["b"]])),
}


def _scaled(structure: Structure, theta: np.ndarray, omega_s: float
            ) -> tuple[np.ndarray, np.ndarray]:
    num, den = structure.polys(theta)
    return _scale(num, omega_s), _scale(den, omega_s)


def affine_maps(structure: Structure, theta: np.ndarray, block: tuple[int, ...],
                omega_s: float) -> tuple[np.ndarray, ...]:
    """(Tn, tn, Td, td): scaled (n, d) = (Tn θ_b + tn, Td θ_b + td) for the block θ_b.

    Exact for a multi-affine structure: columns are divided differences with step θ_j
    (rounding error only), the offset is the value at θ_b = 0.
    """
    n0, d0 = _scaled(structure, theta, omega_s)
    Tn, Td = np.zeros((n0.size, len(block))), np.zeros((d0.size, len(block)))
    for col, j in enumerate(block):
        h = max(abs(theta[j]), 1e-12)
        step = theta.copy()
        step[j] += h
        n1, d1 = _scaled(structure, step, omega_s)
        Tn[:, col], Td[:, col] = (n1 - n0) / h, (d1 - d0) / h
    zero = theta.copy()
    zero[list(block)] = 0.0
    tn, td = _scaled(structure, zero, omega_s)
    return Tn, tn, Td, td


def run_structured(prob: Problem, family: DesignFamily, start: tuple[np.ndarray, np.ndarray],
                   settings: ConvexSettings) -> ConvexRun:
    """Block-affine convex steps over a fixed structure from ``start`` = (num, den) on
    the plant samples ``prob``."""
    structure = STRUCTURES.get(family.name)
    if structure is None:
        raise ParameterError(f"no block-affine structure for {family.name!r}")
    t_start = time.perf_counter()
    num, den = np.asarray(start[0], float), np.asarray(start[1], float)
    if not family.contains(num, den, rtol=1e-7):
        raise InfeasibleError(f"the start is not a member of the {family.name} family")
    values = family.element_values(num, den)
    theta = structure.from_elements(values)
    if not np.all(np.isfinite(theta) & (theta > 0)):
        raise InfeasibleError(f"the start is not a {family.name} network with positive "
                              f"finite elements: {values}")
    n, d = _scaled(structure, theta, prob.omega_s)
    ok, why = _admissible(prob, n, d)
    if not ok:
        raise InfeasibleError(f"the start is not admissible: {why}")
    lin = linearize(prob, n, d)
    run = ConvexRun(num=np.empty(0), den=np.empty(0), J=lin.J, J_start=lin.J)
    models = [StepModel("block", family, settings, prob.hurwitz_V, len(b)) for b in structure.blocks]
    active = [np.zeros(0, dtype=int) for _ in models]
    active_s = [np.zeros(0, dtype=int) for _ in models]
    radius, history = settings.trust_radius, [lin.J]
    reason = f"max_steps={settings.max_steps} reached"
    for step in range(settings.max_steps):
        i = step % len(models)
        block, model = structure.blocks[i], models[i]
        Tn, tn, Td, td = affine_maps(structure, theta, block, prob.omega_s)
        tb = theta[list(block)]
        for key, value in zip(("Tn", "tn", "Td", "td", "th0"), (Tn, tn, Td, td, tb)):
            model.B[key].value = value
        model.rth.value = radius * tb
        model.thmin.value = 1e-6 * tb
        act = np.union1d(active[i], _worst(lin.ratios.ravel(), settings.initial_active))
        stab_now = (lin.u_stab * prob.stab.psi(n, d)[2]).real.ravel()
        act_s = np.union1d(active_s[i], _worst(-stab_now, settings.initial_active // 2))
        sol, solve_s, rounds, active[i], active_s[i] = solve_step(
            model, prob, lin, family, act, act_s, radius, settings)
        new_theta = None if sol is None else model.theta.value
        accepted, alpha = _line_search(prob, structure, theta, block, new_theta, lin.J,
                                       settings)
        if accepted is None:
            alpha, radius = 0.0, max(radius / 4, settings.min_trust_radius)
        else:
            theta = accepted
            n, d = _scaled(structure, theta, prob.omega_s)
            lin = linearize(prob, n, d)
            radius = (min(2 * radius, settings.max_trust_radius) if alpha == 1.0
                      else max(radius * alpha, settings.min_trust_radius))
        run.steps.append(StepRecord(f"block{i}", lin.J, solve_s, rounds, int(active[i].size),
                                    int(active_s[i].size), alpha, radius))
        history.append(lin.J)
        p = settings.patience
        if len(history) > p and history[-p - 1] - lin.J <= settings.rel_tol * history[-p - 1]:
            reason = f"J_f improved by less than rel_tol={settings.rel_tol} over {p} steps"
            break
        if time.perf_counter() - t_start > settings.time_limit:
            reason = f"time_limit={settings.time_limit} s reached"
            break
    run.num, run.den = structure.polys(theta)
    run.J, run.time_s, run.stop_reason = lin.J, time.perf_counter() - t_start, reason
    run.params = {k: float(v) for k, v in structure.to_elements(theta).items()}
    return run


def _line_search(prob: Problem, structure: Structure, theta: np.ndarray,
                 block: tuple[int, ...], new_block: np.ndarray | None, J: float,
                 settings: ConvexSettings) -> tuple[np.ndarray | None, float]:
    """First θ_k + α(θ* − θ_k) on the block (α = 1, ½, …) that is stable and no worse."""
    if new_block is None:
        return None, 0.0
    idx = list(block)
    alpha = 1.0
    for _ in range(settings.max_halvings + 1):
        cand = theta.copy()
        cand[idx] = theta[idx] + alpha * (np.asarray(new_block) - theta[idx])
        if np.all(cand > 0):
            n, d = _scaled(structure, cand, prob.omega_s)
            if float(prob.ratios(n, d).max()) <= J * (1 + 1e-12) and \
                    _admissible(prob, n, d)[0]:
                return cand, alpha
        alpha /= 2
    return None, 0.0
