"""Linear models of a parameter set at chosen trims, with mode names (engine adapter).

Thin layer over the plant engine (:mod:`synth.plant`: ``Motorcycle``, ``TrimSolver``,
``linearize``, ``classify``) so the calibration code sees only
:class:`synth.lti.LinearModel` objects and a *namer* per model (a function naming the
modes of any state matrix of that model — used for closed loops too; a damper, spring
or inerter does not change which body moves, so the trim's mass matrix is kept).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from synth.errors import TrimError
from synth.lti import LinearModel
from synth.plant.linear import linearize
from synth.plant.model import Motorcycle
from synth.plant.modes import classify
from synth.plant.trim import TrimSolver


@dataclass
class Linearised:
    """One trim's linear model, its open-loop named modes and its namer."""

    model: LinearModel
    modes: list
    namer: Callable[[np.ndarray], list]
    trim: object = None


class PlantEvaluator:
    """Trims and linear models of one :class:`~synth.plant.params.MotorcycleParameters`."""

    def __init__(self, params):

        self.params = params
        self.motorcycle = Motorcycle(params)
        self.solver = TrimSolver(self.motorcycle)

    def _linearise(self, trim) -> Linearised:

        m = self.motorcycle
        lm = linearize(m, trim)
        mass = m.evaluate(trim.x[:, None], trim.w).mass_matrix[0].real

        def namer(A: np.ndarray) -> list:
            return classify(A, m.state_names, mass, m.speeds, lm.wheelbase)

        return Linearised(lm, namer(lm.A), namer, trim)

    def straight(self, speeds: Sequence[float]) -> list[Linearised]:
        """Straight running at each speed (m/s)."""
        return [self._linearise(self.solver.upright(float(V))) for V in speeds]

    def turning(self, rolls_deg: Sequence[float], speeds: Sequence[float]) -> dict[tuple[float, float], Linearised | TrimError]:
        """Trims at every (roll ≥ 0 deg, speed m/s); unreachable trims map to the error."""
        out: dict[tuple[float, float], Linearised | TrimError] = {}
        rolls = sorted(float(r) for r in rolls_deg)
        for V in speeds:
            try:
                up = self.solver.upright(float(V))
            except TrimError as exc:
                for r in rolls:
                    out[(r, float(V))] = exc
                continue
            positive = [r for r in rolls if r > 0]
            try:
                path = dict(zip(positive, self.solver.roll_path(float(V), positive, start=up)))
            except TrimError:
                path = {}
            for r in rolls:
                if r == 0:
                    out[(r, float(V))] = self._linearise(up)
                    continue
                try:
                    trim = path[r] if r in path else self.solver.roll_path(float(V), [r], start=up)[-1]
                    out[(r, float(V))] = self._linearise(trim)
                except TrimError as exc:
                    out[(r, float(V))] = exc
        return out
