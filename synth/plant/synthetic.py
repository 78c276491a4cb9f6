"""A synthetic test plant: a small linear model family with the structure of the real one.

**This is a test fixture, not the motorcycle**: its numbers behave like the study's
machine qualitatively and must never be quoted as results.  Its states, equations and
modes are described in docs/design_notes.md ("The synthetic test plant").

Example::

    >>> from synth.plant.synthetic import synthetic_grid
    >>> grid = synthetic_grid()                       # 4 rolls × 4 speeds, 6 states
    >>> len(grid), grid.state_count
    (16, 6)
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Sequence

import numpy as np

from synth.errors import ParameterError
from synth.lti import INPUTS, LinearModel, ModelGrid, version_key

BASE_STATES = ("steer", "weave", "steer_rate", "weave_rate", "tyre_lag", "capsize")


@dataclass(frozen=True)
class SyntheticParameters:
    """Parameters of the synthetic plant (SI units; names as in the module docstring)."""

    steer_inertia: float = 0.3          # I_s, kg·m²
    steer_stiffness: float = 750.0      # k_δ, N·m/rad (trail/tyre restoring torque)
    steer_damping: float = 0.8          # c_s, N·m·s/rad (friction, tyre)
    lag_gain_ref: float = 0.8           # κ at 25 m/s upright, N·m·s/rad
    lag_gain_roll: float = 7.0          # extra κ at 45 deg roll and 7 m/s, N·m·s/rad
    relaxation_length: float = 0.1      # σ, m (τ = σ/V)
    frame_inertia: float = 30.0         # I_w, kg·m²
    weave_frequency_low: float = 10.0   # rad/s at 7 m/s
    weave_frequency_high: float = 28.0  # rad/s at 75 m/s
    frame_damping_ref: float = 55.0     # c_w at V = 0, N·m·s/rad
    frame_damping_slope: float = 1.9    # loss of c_w per m/s, N·s/rad
    frame_damping_roll: float = 40.0    # c_w gain at 45 deg roll and 75 m/s, N·m·s/rad
    steer_from_frame: float = 30.0      # e, N·m/rad
    frame_from_steer_rate: float = -30.0  # h, N·s/rad per (m/s)
    road_steer_gain: float = 6000.0     # g_f at 45 deg, N·m/m
    road_frame_gain: float = 20000.0    # w_f, w_r peak (≈15 deg), N·m/m
    capsize_rate: float = 0.5           # λ_c at V = 0, 1/s (λ_c = rate·(1 − V/40))
    wheelbase: float = 1.4              # m

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not math.isfinite(value):
                raise ParameterError(f"synthetic plant parameter {name} must be finite, got {value}")
        for name in ("steer_inertia", "steer_stiffness", "frame_inertia", "relaxation_length",
                     "weave_frequency_low", "weave_frequency_high", "wheelbase"):
            if getattr(self, name) <= 0:
                raise ParameterError(f"synthetic plant parameter {name} must be positive")

    def with_changes(self, **changes: float) -> "SyntheticParameters":
        """A copy with some fields replaced (unknown names raise ParameterError)."""
        unknown = sorted(set(changes) - set(asdict(self)))
        if unknown:
            raise ParameterError(f"unknown synthetic plant parameter(s) {unknown}")
        return replace(self, **changes)


def synthetic_model(roll_deg: float, speed: float, params: SyntheticParameters | None = None,
                    extra_modes: int = 0) -> LinearModel:
    """One synthetic linear model at a trim (roll in deg, speed in m/s)."""
    p = params or SyntheticParameters()
    if not speed > 0:
        raise ParameterError(f"speed must be positive (m/s), got {speed}")
    if extra_modes < 0:
        raise ParameterError("extra_modes must be non-negative")
    r = math.radians(roll_deg)
    roll_shape = math.sin(r) ** 2 / math.sin(math.radians(45.0)) ** 2      # 0 upright, 1 at 45°
    weave_road_shape = math.sin(r) / math.sin(math.radians(15.0)) * math.exp(
        0.5 * (1.0 - (roll_deg / 15.0) ** 2))                              # peaks 1 at 15°

    kappa = (p.lag_gain_ref * (speed / 25.0) ** 1.5
             + p.lag_gain_roll * roll_shape * math.exp(-(speed - 7.0) / 15.0))
    tau = p.relaxation_length / speed
    fraction = (speed - 7.0) / 68.0
    weave_omega = p.weave_frequency_low + (p.weave_frequency_high - p.weave_frequency_low) * fraction
    k_w = p.frame_inertia * weave_omega ** 2
    c_w = (p.frame_damping_ref - p.frame_damping_slope * speed
           + p.frame_damping_roll * roll_shape * speed / 75.0)
    capsize = p.capsize_rate * (1.0 - speed / 40.0)

    n = 6 + 2 * extra_modes
    A = np.zeros((n, n))
    B = np.zeros((n, 3))
    # kinematics
    A[0, 2] = 1.0
    A[1, 3] = 1.0
    # steer:  I_s δ̈ = −k_δ δ − c_s δ̇ + f + e θ + ε_χ χ + T + g_f d_f
    A[2, 0] = -p.steer_stiffness / p.steer_inertia
    A[2, 1] = p.steer_from_frame / p.steer_inertia
    A[2, 2] = -p.steer_damping / p.steer_inertia
    A[2, 4] = 1.0 / p.steer_inertia
    A[2, 5] = 0.5 / p.steer_inertia
    B[2, 0] = 1.0 / p.steer_inertia
    B[2, 1] = p.road_steer_gain * roll_shape / p.steer_inertia
    # frame: I_w θ̈ = −k_w θ − c_w θ̇ + h V δ̇ + w_f d_f + w_r d_r
    A[3, 1] = -k_w / p.frame_inertia
    A[3, 3] = -c_w / p.frame_inertia
    A[3, 2] = p.frame_from_steer_rate * speed / p.frame_inertia
    B[3, 1] = p.road_frame_gain * weave_road_shape / p.frame_inertia
    B[3, 2] = -0.8 * p.road_frame_gain * weave_road_shape / p.frame_inertia
    # tyre lag: τ ḟ = −f + κ δ̇
    A[4, 4] = -1.0 / tau
    A[4, 2] = kappa / tau
    # capsize: χ̇ = λ_c χ + ε θ̇
    A[5, 5] = capsize
    A[5, 3] = 0.05

    states = list(BASE_STATES)
    for i in range(extra_modes):
        q, qd = 6 + 2 * i, 7 + 2 * i
        omega = 3.0 * (150.0 / 3.0) ** (i / max(extra_modes - 1, 1))
        zeta = 0.3 + 0.3 * ((i * 0.618) % 1.0)
        A[q, qd] = 1.0
        A[qd, q] = -omega ** 2
        A[qd, qd] = -2.0 * zeta * omega
        A[qd, 2] = 0.02 * omega              # driven weakly by the steer rate
        A[2, q] = -0.02 * omega ** 2 * 0.05 / p.steer_inertia  # reacts weakly on the steer
        B[qd, 1] = 0.01 * omega ** 2 * math.sin(r)
        states += [f"pad{i}", f"pad{i}_rate"]

    C = np.zeros((1, n))
    C[0, 0] = 1.0
    D = np.zeros((1, 3))
    return LinearModel(A=A, B=B, C=C, D=D, roll_deg=float(roll_deg), speed=float(speed),
                       wheelbase=p.wheelbase, states=tuple(states), inputs=INPUTS)


def synthetic_grid(rolls_deg: Sequence[float] = (0, 15, 30, 45),
                   speeds: Sequence[float] = (10, 30, 50, 70),
                   params: SyntheticParameters | None = None,
                   extra_modes: int = 0) -> ModelGrid:
    """Synthetic models at every (roll, speed) pair, roll-major (roll outer, speed inner).

    ``rolls_deg`` in deg, ``speeds`` in m/s.  The grid's version key hashes the
    parameters, the grid and ``extra_modes``, so frequency-response caches are keyed
    correctly.
    """
    p = params or SyntheticParameters()
    rolls = [float(x) for x in rolls_deg]
    vs = [float(x) for x in speeds]
    if not rolls or not vs:
        raise ParameterError("synthetic_grid needs at least one roll angle and one speed")
    models = [synthetic_model(r, v, p, extra_modes) for r in rolls for v in vs]
    version = "synthetic-" + version_key("synthetic", asdict(p), rolls, vs, extra_modes)
    return ModelGrid.stack(models, version=version)
