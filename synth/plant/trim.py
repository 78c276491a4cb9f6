"""Steady-turning trims: solve, continue in roll and speed, mirror.

A trim at target speed ``V`` (m/s, forward speed ``u_x`` of the main-frame reference
point) and roll angle ``φ`` is a steady turn: every acceleration in the heading frame
vanishes.  Unknowns: every free coordinate but roll (height, pitch, rider lean, twist,
steer, fork and swingarm travel), lateral velocity ``u_y``, yaw rate, both wheel spins,
the relaxed slip angles, and two trim torques — the rider's steering torque and the rear
drive torque (which carries aerodynamic drag and rolling resistance through the rear
tyre's longitudinal slip).  The rider's upper body takes the lean its restraint gives
(no rider lean torque).

Solver: Newton's method with a complex-step Jacobian (one batched model call per
iteration), row equilibration and a backtracking line search; continuation in roll
(with a secant predictor and step halving) from the upright trim, which is itself
continued in speed.  Turns to the left (φ < 0) are the exact mirror images of turns to
the right.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from synth.errors import TrimError
from synth.plant.model import INPUT_NAMES, Motorcycle

#: States that change sign under the left/right mirror.
LATERAL_STATES = ("u_y", "yaw_rate", "roll", "roll_rate", "lean", "lean_rate", "twist",
                  "twist_rate", "steer", "steer_rate", "alpha_front", "alpha_rear", "gamma_front",
                  "gamma_rear")
#: Inputs that change sign under the mirror.
LATERAL_INPUTS = ("steer_torque", "trim_steer_torque")


@dataclass
class Trim:
    """One steady turn: state ``x`` and inputs ``w`` (see :data:`INPUT_NAMES`).

    Parameters
    ----------
    roll_deg : float
        Roll angle (deg).
    speed : float
        Forward speed (m/s).
    x : ndarray
        The state at the trim (SI units, see ``state_names``).
    w : ndarray
        The inputs at the trim (steering torque N·m, …).
    state_names : tuple of str
        Names of the entries of ``x``.
    residual : float
        Largest residual of the trim equations at ``x`` (SI units).
    iterations : int
        Newton iterations taken.
    details : dict
        Solver details (continuation path, scales).
    """

    roll_deg: float
    speed: float
    x: np.ndarray
    w: np.ndarray
    state_names: tuple[str, ...]
    residual: float
    iterations: int = 0
    details: dict = field(default_factory=dict)

    def value(self, name: str) -> float:
        """A state or input by name."""
        if name in self.state_names:
            return float(self.x[self.state_names.index(name)])
        return float(self.w[INPUT_NAMES.index(name)])

    def summary(self) -> dict:
        """JSON-friendly steady quantities (SI units, angles in deg where named so)."""
        out = {"roll_deg": self.roll_deg, "speed": self.speed, "residual": self.residual,
               "iterations": self.iterations}
        for name, value in zip(self.state_names, self.x):
            out[name] = float(value)
        out["steer_deg"] = float(np.degrees(self.value("steer")))
        out["trim_steer_torque"] = float(self.w[3])
        out["drive_torque"] = float(self.w[4])
        out.update(self.details)
        return out


class TrimSolver:
    """Trim solver of one :class:`Motorcycle`.

    Parameters
    ----------
    model : Motorcycle
        The machine's model.
    tol : float
        Step tolerance of the Newton iteration (scaled units).
    residual_tol : float
        Residual a trim must reach (scaled units); a trim that does not converge raises
        a clear error.
    max_iter : int
        Newton iterations per continuation step.
    """

    def __init__(self, model: Motorcycle, tol: float = 1e-10, residual_tol: float = 1e-9,
                 max_iter: int = 15):
        self.model = model
        self.tol = tol
        self.residual_tol = residual_tol
        self.max_iter = max_iter
        names = model.state_names
        self._fixed = {"roll", "u_x"} | {n for n in model.speeds
                                          if n not in ("u_y", "yaw_rate", "front_spin", "rear_spin")}
        self._unknown_states = [i for i, n in enumerate(names) if n not in self._fixed]
        self._equations = list(range(model.n_q, model.n_x))        # speed and force rates
        p = model.params
        scales = []
        for i in self._unknown_states:
            n = names[i]
            scales.append({"z": 0.01, "fork": 0.01, "u_y": 0.1, "yaw_rate": 0.1,
                           "front_spin": 10.0, "rear_spin": 10.0,
                           "alpha_front": 0.01, "alpha_rear": 0.01, "gamma_front": 0.01,
                           "gamma_rear": 0.01}.get(n, 0.01))
        self._scale = np.array(scales + [1.0, 10.0])
        self._radius = (p.front.radius, p.rear.radius)

    # ------------------------------------------------------------------ packing
    def _pack(self, x, w):
        return np.concatenate([x[self._unknown_states], w[3:5]])

    def _unpack(self, y, roll, speed):
        m = self.model
        batch = y.shape[1:]
        x = np.zeros((m.n_x,) + batch, dtype=y.dtype)
        x[self._unknown_states] = y[:-2]
        x[m.index("roll")] = roll
        x[m.index("u_x")] = speed
        w = np.zeros((len(INPUT_NAMES),) + batch, dtype=y.dtype)
        w[3:5] = y[-2:]
        return x, w

    def residual(self, y, roll, speed):
        """Steady-turn residual (accelerations and force rates) for unknowns ``y``."""
        x, w = self._unpack(y, roll, speed)
        return self.model.rhs(x, w)[self._equations]

    def _residual_and_jacobian(self, y, roll, speed):
        n = y.size
        h = 1e-30
        Y = np.repeat(y[:, None], n + 1, axis=1).astype(complex)
        Y[np.arange(n), np.arange(n)] += 1j * h * self._scale
        F = self.residual(Y, roll, speed)
        return F[:, n].real, (F[:, :n].imag / h) / self._scale[None, :]

    # ------------------------------------------------------------------ Newton
    def newton(self, y0, roll, speed):
        """Solve from the guess ``y0``; returns (y, scaled residual norm, iterations).

        One batched model call per iteration (residual and Jacobian together); a step
        that does not reduce the row-scaled residual is halved and re-tried.
        """
        y = np.array(y0, dtype=float)
        F, Jac = self._residual_and_jacobian(y, roll, speed)
        if not (np.all(np.isfinite(F)) and np.all(np.isfinite(Jac))):
            raise TrimError("non-finite residual at the initial guess")
        for iteration in range(1, self.max_iter + 1):
            row = 1.0 / np.maximum(np.max(np.abs(Jac * self._scale), axis=1), 1e-300)
            Js = Jac * self._scale[None, :] * row[:, None]
            try:
                dz = np.linalg.solve(Js, -F * row)
            except np.linalg.LinAlgError:
                raise TrimError("singular Jacobian") from None
            if not np.all(np.isfinite(dz)):
                raise TrimError("singular Jacobian")
            merit = np.linalg.norm(F * row)
            step = 1.0
            while True:
                trial = y + step * dz * self._scale
                Ft, Jt = self._residual_and_jacobian(trial, roll, speed)
                ok = np.all(np.isfinite(Ft)) and np.all(np.isfinite(Jt))
                if ok and np.linalg.norm(Ft * row) <= (1 - 1e-4 * step) * merit + 1e-13:
                    break
                step *= 0.5
                if step < 1e-3:
                    raise TrimError(f"line search failed (scaled residual {merit:.2e})")
            y, F, Jac = trial, Ft, Jt
            # converged when the step, or the (row-scaled) residual after it, is negligible
            new_merit = float(np.linalg.norm(F * row))
            if np.max(np.abs(step * dz)) < self.tol or new_merit < self.residual_tol:
                return y, new_merit, iteration
        raise TrimError(f"no convergence in {self.max_iter} iterations")

    # ------------------------------------------------------------------ guesses
    def upright_guess(self, speed: float) -> np.ndarray:
        m = self.model
        x = np.zeros(m.n_x)
        w = np.zeros(len(INPUT_NAMES))
        P = m.params
        weight = P.gravity * sum(P.masses.values())
        x[m.index("z")] = weight / (P.front.radial_stiffness + P.rear.radial_stiffness)
        x[m.index("front_spin")] = -speed / self._radius[0]
        x[m.index("rear_spin")] = -speed / self._radius[1]
        return self._pack(x, w)

    def _roll_guess(self, y, roll_from, roll_to, speed):
        """Adjust yaw rate and steer of ``y`` for a new roll angle (kinematic estimate)."""
        y = y.copy()
        names = [self.model.state_names[i] for i in self._unknown_states]
        if speed > 0 and abs(np.tan(roll_from)) < 1e-9:
            g = self.model.params.gravity
            omega = g * np.tan(roll_to) / speed
            wheelbase = self.model.params.points["p6"][0] - self.model.params.points["p7"][0]
            y[names.index("yaw_rate")] = omega
            y[names.index("steer")] = wheelbase * omega / speed / np.cos(self.model.params.steer_axis_angle)
        return y

    # ------------------------------------------------------------------ public
    def solve(self, roll_deg: float, speed: float, guess: np.ndarray | None = None) -> Trim:
        """The trim at ``roll_deg`` (deg) and ``speed`` (m/s) from a guess of the unknowns."""
        if roll_deg < 0:
            return mirror(self.model, self.solve(-roll_deg, speed, guess))
        roll = np.radians(roll_deg)
        if guess is None:
            path = self.roll_path(speed, [roll_deg])
            return path[-1]
        y, res, it = self.newton(guess, roll, speed)
        return self._finish(y, roll_deg, speed, res, it)

    def _finish(self, y, roll_deg, speed, res, iterations) -> Trim:
        x, w = self._unpack(y[:, None], np.radians(roll_deg), speed)
        x, w = x[:, 0], w[:, 0]
        ev = self.model.evaluate(x[:, None], w)
        details = {}
        for label, data in ev.tyre.items():
            fz = float(np.real(data["Fz"][0]))
            if fz <= 0:
                raise TrimError(f"no steady turn at roll {roll_deg:g} deg, speed {speed:g} m/s: "
                                f"the {label} wheel lifts off (load {fz:.1f} N)")
            V_x = float(data["V_x"][0])
            details[f"Fz_{label}"] = fz
            details[f"Fx_{label}"] = float(data["Fx"][0])
            details[f"Fy_{label}"] = float(data["Fy"][0])
            details[f"Mz_{label}"] = float(data["Mz"][0])
            details[f"camber_{label}_deg"] = float(np.degrees(data["gamma"][0]))
            if V_x != 0:
                details[f"slip_angle_{label}_deg"] = float(np.degrees(np.arctan(-data["v_sy"][0] / V_x)))
                details[f"long_slip_{label}"] = float(-data["v_sx"][0] / V_x)
            details[f"contact_{label}"] = [float(c) for c in data["contact"][0]]
            details[f"wheel_centre_{label}"] = [float(c) for c in (data["contact"][0] - data["r"][0])]
        return Trim(roll_deg=float(roll_deg), speed=float(speed), x=x, w=w,
                    state_names=self.model.state_names, residual=res, iterations=iterations,
                    details=details)

    def upright(self, speed: float, guess: np.ndarray | None = None) -> Trim:
        """Straight running at ``speed``."""
        y0 = self.upright_guess(speed) if guess is None else guess
        try:
            y, res, it = self.newton(y0, 0.0, speed)
        except TrimError as exc:
            raise TrimError(f"no straight-running trim at speed {speed:g} m/s: {exc}") from None
        return self._finish(y, 0.0, speed, res, it)

    def roll_path(self, speed: float, rolls_deg: Sequence[float], start: Trim | None = None,
                  min_step_deg: float = 0.1, max_step_deg: float = 15.0) -> list[Trim]:
        """Trims at increasing ``rolls_deg`` (≥ 0) by continuation from the upright trim."""
        upright = start if start is not None else self.upright(speed)
        trims = []
        history = [(0.0, self._pack(upright.x, upright.w))]
        current = 0.0
        for target in rolls_deg:
            if target < 0:
                raise TrimError("roll_path needs non-negative roll angles; mirror for left turns")
            if target == 0.0:
                trims.append(upright)
                continue
            step = min(target - current, max_step_deg)
            while current < target - 1e-12:
                nxt = min(current + step, target)
                guess = self._predict(history, nxt, speed)
                try:
                    y, res, it = self.newton(guess, np.radians(nxt), speed)
                except TrimError as exc:
                    step /= 2
                    if step < min_step_deg:
                        raise TrimError(
                            f"no steady turn at roll {target:g} deg, speed {speed:g} m/s: "
                            f"continuation in roll stalled at {current:g} deg ({exc}); the turn "
                            "is probably beyond the tyres' grip at this speed") from None
                    continue
                history.append((nxt, y))
                current = nxt
                step = min(step * 2, max_step_deg)
            trims.append(self._finish(history[-1][1], target, speed, res, it))
        return trims

    def _predict(self, history, roll_deg, speed):
        if len(history) == 1:
            r0, y0 = history[0]
            return self._roll_guess(y0, np.radians(r0), np.radians(roll_deg), speed)
        (ra, ya), (rb, yb) = history[-2], history[-1]
        return yb + (yb - ya) * (roll_deg - rb) / (rb - ra)

    def grid(self, rolls_deg: Sequence[float], speeds: Sequence[float]) -> list[list[Trim]]:
        """Trims at every (speed, roll), speed-major; upright trims continued in speed."""
        out = []
        previous: tuple[np.ndarray, float] | None = None     # (packed upright trim, its speed)
        for V in speeds:
            guess = None
            if previous is not None:
                guess, prev_speed = previous[0].copy(), previous[1]
                names = [self.model.state_names[i] for i in self._unknown_states]
                guess[names.index("front_spin")] *= V / prev_speed
                guess[names.index("rear_spin")] *= V / prev_speed
            up = self.upright(V, guess)
            previous = (self._pack(up.x, up.w), V)
            positive = sorted(r for r in rolls_deg if r >= 0)
            path = dict(zip(positive, self.roll_path(V, positive, start=up)))
            out.append([path[r] if r >= 0 else mirror(self.model, path[-r]) for r in rolls_deg])
        return out


def mirror(model: Motorcycle, trim: Trim) -> Trim:
    """The left/right mirror image of a trim (lateral states and torques change sign).

    Parameters
    ----------
    model : Motorcycle
        The machine's model (for the state names).
    trim : Trim
        The trim to mirror.

    Returns
    -------
    Trim
    """
    flip = np.array([-1.0 if n in LATERAL_STATES else 1.0 for n in model.state_names])
    wflip = np.array([-1.0 if n in LATERAL_INPUTS else 1.0 for n in INPUT_NAMES])
    details = {}
    for key, value in trim.details.items():
        if key.startswith(("camber", "slip_angle", "Mz", "Fy")):
            details[key] = -value
        elif key.startswith(("contact", "wheel_centre")):
            details[key] = [value[0], -value[1], value[2]]
        else:
            details[key] = value
    return Trim(roll_deg=-trim.roll_deg, speed=trim.speed, x=trim.x * flip, w=trim.w * wflip,
                state_names=trim.state_names, residual=trim.residual, iterations=trim.iterations,
                details=details)


def mirror_matrix(model: Motorcycle) -> np.ndarray:
    """Diagonal ±1 state transformation of the mirror."""
    return np.diag([-1.0 if n in LATERAL_STATES else 1.0 for n in model.state_names])
