"""The nonlinear motorcycle model: Kane's equations assembled numerically.

The states, inputs and the tyre relaxation are described in docs/design_notes.md
("The motorcycle model's states and inputs").  Every operation is complex-analytic, so
:func:`Motorcycle.rhs` can be differentiated by the complex step; all functions take a
batch as the last axis.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from synth.errors import ParameterError
from synth.plant.kinematics import BODIES, COORDINATE_SPEED, COORDINATES, PER_BODY, SPEEDS, generated_module
from synth.plant.params import MotorcycleParameters

#: Input names of :meth:`Motorcycle.rhs` (the first three are the linear model inputs).
INPUT_NAMES = ("steer_torque", "road_front", "road_rear", "trim_steer_torque", "drive_torque")

_DOWN = np.array([0.0, 0.0, 1.0])

_LOCK_SPEEDS = {"lean": "lean_rate", "twist": "twist_rate", "fork": "fork_rate", "swingarm": "swingarm_rate"}


def _cross(a, b):
    """Cross product of (..., 3) arrays (works for complex)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _skew(r):
    z = np.zeros_like(r[..., 0])
    return np.stack([np.stack([z, -r[..., 2], r[..., 1]], -1),
                     np.stack([r[..., 2], z, -r[..., 0]], -1),
                     np.stack([-r[..., 1], r[..., 0], z], -1)], -2)


@dataclass
class Evaluation:
    """Everything :meth:`Motorcycle.evaluate` computes for one batch (batch axis first)."""

    xdot: np.ndarray             # (n_x, B)
    mass_matrix: np.ndarray      # (B, n_u, n_u) free speeds
    speeds: np.ndarray           # (B, 13) all speeds
    applied_power: np.ndarray    # (B,) power of all non-gravity forces, W
    power_terms: np.ndarray      # (B, 13) power of the non-gravity forces per speed, W
    body_positions: np.ndarray   # (B, n_bodies, 3) centres of mass in H, m
    body_velocities: np.ndarray  # (B, n_bodies, 3) their velocities, m/s
    energy: np.ndarray           # (B,) kinetic + gravitational potential energy, J
    tyre: dict                   # per wheel: Fz, Fx, Fy, Mz, V_x, alpha, alpha_relaxed, gamma, contact, …


class Motorcycle:
    """The nonlinear model of one parameter set.

    Parameters
    ----------
    params : MotorcycleParameters
        The machine.
    """

    def __init__(self, params: MotorcycleParameters):
        self.params = params
        self._kin = generated_module().kinematics
        self._geometry = params.geometry_vector()
        locked_coords = set(params.locked)
        locked_speeds = {_LOCK_SPEEDS[f] for f in params.locked}
        self.coordinates = tuple(c for c in COORDINATES if c not in locked_coords)
        self.speeds = tuple(s for s in SPEEDS if s not in locked_speeds)
        self._coord_index = np.array([COORDINATES.index(c) for c in self.coordinates])
        self._speed_index = np.array([SPEEDS.index(s) for s in self.speeds])
        self.relaxed = bool(params.front.tyre.relaxed)
        ratios = [float(getattr(w.tyre, "camber_relaxation_ratio", 0.0)) for w in (params.front, params.rear)]
        #: Whether the camber the tyre forces see is relaxed too (a second state per tyre).
        self.camber_relaxed = self.relaxed and any(r > 0.0 for r in ratios)
        if self.camber_relaxed and not all(r > 0.0 for r in ratios):
            raise ParameterError("camber relaxation: set camber_relaxation_ratio > 0 on both tyres or on none "
                                 f"(front {ratios[0]:g}, rear {ratios[1]:g})")
        self.slip_states = (("alpha_front", "alpha_rear") if self.relaxed else ()) + (
            ("gamma_front", "gamma_rear") if self.camber_relaxed else ())
        self.state_names = self.coordinates + self.speeds + self.slip_states
        self.n_q, self.n_u = len(self.coordinates), len(self.speeds)
        self.n_x = len(self.state_names)
        self._masses = np.array([params.masses[b] for b in BODIES])
        self._inertias = np.stack([np.asarray(params.inertias[b], float) for b in BODIES])
        self._rear_length0 = float(self._rear_spring(0.0)[0])

    # ------------------------------------------------------------------ layout helpers
    def index(self, name: str) -> int:
        """Position of a state in the state vector."""
        return self.state_names.index(name)

    def split(self, x):
        """Full coordinate (8, B) and speed (13, B) arrays and relaxed slip states from ``x``."""
        x = np.asarray(x)
        batch = x.shape[1:]
        q = np.zeros((len(COORDINATES),) + batch, dtype=x.dtype)
        u = np.zeros((len(SPEEDS),) + batch, dtype=x.dtype)
        q[self._coord_index] = x[: self.n_q]
        u[self._speed_index] = x[self.n_q: self.n_q + self.n_u]
        slips = x[self.n_q + self.n_u:]
        return q, u, slips

    # ------------------------------------------------------------------ geometry
    def _bodies(self, q, u):
        out = self._kin(q, u, self._geometry)                # (672, B)
        B = q.shape[1]
        out = out.reshape(len(BODIES), PER_BODY, B).transpose(2, 0, 1)   # (B, nb, PER_BODY)
        n = len(SPEEDS)
        p = out[..., 0:3]
        R = out[..., 3:12].reshape(B, len(BODIES), 3, 3)
        J = out[..., 12:12 + 3 * n].reshape(B, len(BODIES), 3, n)
        W = out[..., 12 + 3 * n:12 + 6 * n].reshape(B, len(BODIES), 3, n)
        ab = out[..., 12 + 6 * n:15 + 6 * n]
        alb = out[..., 15 + 6 * n:18 + 6 * n]
        return p, R, J, W, ab, alb

    def _rear_spring(self, chi):
        """Length (m) of the rear unit p12–p13 and dL/dχ as functions of the swingarm angle."""
        p = self.params.points
        (x11, z11), (x12, z12), (x13, z13) = p["p11"], p["p12"], p["p13"]
        dx, dz = x12 - x11, z12 - z11
        c, s = np.cos(chi), np.sin(chi)
        ax, az = x11 + c * dx + s * dz, z11 - s * dx + c * dz        # Ry(χ) in the x–z plane
        ex, ez = x13 - ax, z13 - az
        L = np.sqrt(ex * ex + ez * ez)
        dax, daz = -s * dx + c * dz, -c * dx - s * dz
        dL = -(ex * dax + ez * daz) / L
        return L, dL

    # ------------------------------------------------------------------ dynamics
    def evaluate(self, x, w) -> Evaluation:
        """Evaluate the model for a batch: ``x`` (n_x, B), ``w`` (5, B) inputs."""
        x = np.asarray(x)
        w = np.asarray(w)
        if x.ndim == 1:
            x = x[:, None]
        if w.ndim == 1:
            w = np.broadcast_to(w[:, None], (w.shape[0], x.shape[1]))
        x = x.astype(np.result_type(x, w), copy=False)
        q, u, slip_states = self.split(x)
        p, R, J, W, ab, alb = self._bodies(q, u)
        uT = u.T                                                         # (B, 13)
        I_h = R @ self._inertias[None] @ np.swapaxes(R, -1, -2)          # (B, nb, 3, 3)
        v = (J @ uT[:, None, :, None])[..., 0]                           # (B, nb, 3)
        om = (W @ uT[:, None, :, None])[..., 0]

        Q_inertial = self._inertial_and_gravity_forces(J, W, I_h, om, ab, alb)
        Q_applied = self._joint_forces(q, u, w) + self._aerodynamic_forces(R, J, W, uT)
        Q_tyres, relax_rates, tyre_data = self._tyre_forces(p, R, J, W, uT, u, w, slip_states)
        Q_applied = Q_applied + Q_tyres

        M_full = ((self._masses[None, :, None, None] * np.swapaxes(J, -1, -2)) @ J
                  + np.swapaxes(W, -1, -2) @ (I_h @ W)).sum(axis=1)
        s = self._speed_index
        M_free = M_full[:, s][:, :, s]
        udot = np.linalg.solve(M_free, (Q_inertial + Q_applied)[:, s, None])[..., 0]
        qdot = u[[COORDINATE_SPEED[c] for c in self.coordinates]]        # (n_q, B)
        parts = [qdot, udot.T] + ([np.stack(relax_rates)] if self.relaxed else [])

        kinetic = 0.5 * np.einsum("bn,bnm,bm->b", uT, M_full, uT)
        potential = -self.params.gravity * np.einsum("k,bk->b", self._masses, p[..., 2])
        terms = Q_applied * uT
        return Evaluation(xdot=np.concatenate(parts, axis=0), mass_matrix=M_free, speeds=uT,
                          applied_power=terms.sum(axis=1), power_terms=terms, body_positions=p,
                          body_velocities=v, energy=kinetic + potential, tyre=tyre_data)

    def _inertial_and_gravity_forces(self, J, W, I_h, om, ab, alb):
        """Σ Jᵀ m (g − a_b) + Wᵀ(−I α_b − ω × I ω): generalised forces (B, 13)."""
        g_vec = np.array([0.0, 0.0, self.params.gravity])
        lin = self._masses[None, :, None] * (g_vec[None, None, :] - ab)
        ang = -((I_h @ alb[..., None])[..., 0] + _cross(om, (I_h @ om[..., None])[..., 0]))
        JT, WT = np.swapaxes(J, -1, -2), np.swapaxes(W, -1, -2)
        return ((JT @ lin[..., None]) + (WT @ ang[..., None]))[..., 0].sum(axis=1)

    def _joint_forces(self, q, u, w):
        """Springs, dampers and torques acting along the joint coordinates (B, 13)."""
        P = self.params
        qd, ud = dict(zip(COORDINATES, q)), dict(zip(SPEEDS, u))
        Q = np.zeros((q.shape[1], len(SPEEDS)), dtype=np.result_type(q, u, w))

        def add(speed, value):
            Q[:, SPEEDS.index(speed)] += value

        add("lean_rate", -P.lean_stiffness * qd["lean"] - P.lean_damping * ud["lean_rate"])
        add("twist_rate", -P.twist_stiffness * qd["twist"] - P.twist_damping * ud["twist_rate"])
        steer_damping = P.steering_damper if P.include_steering_damper else 0.0
        add("steer_rate", -P.steering_stiffness * qd["steer"] - steer_damping * ud["steer_rate"]
            + w[0] + w[3])
        add("fork_rate", P.front_preload - P.front_spring * qd["fork"] - P.front_damper * ud["fork_rate"])
        L, dL = self._rear_spring(qd["swingarm"])
        unit_force = (P.rear_preload + P.rear_spring * (self._rear_length0 - L)
                      - P.rear_damper * dL * ud["swingarm_rate"])
        add("swingarm_rate", unit_force * dL)
        add("rear_spin", -w[4])                # drive torque: forward spin is negative
        return Q

    def _aerodynamic_forces(self, R, J, W, uT):
        """Drag (along −v) and lift (up) at the centre of pressure p1 (B, 13)."""
        P = self.params
        if not (P.drag_area or P.lift_area):
            return 0.0
        main = BODIES.index("main")
        offset = np.subtract(*[(P.points[a][0], 0.0, P.points[a][1]) for a in ("p1", "p8")])
        r_cp = np.einsum("bij,j->bi", R[:, main], offset)
        J_cp = J[:, main] - np.einsum("bij,bjn->bin", _skew(r_cp), W[:, main])
        v_cp = np.einsum("bin,bn->bi", J_cp, uT)
        speed2 = np.sum(v_cp * v_cp, axis=-1)
        half_rho = 0.5 * P.air_density
        F = (-half_rho * P.drag_area * np.sqrt(speed2)[:, None] * v_cp
             - half_rho * P.lift_area * speed2[:, None] * _DOWN)
        return np.einsum("bin,bi->bn", J_cp, F)

    def _tyre_forces(self, p, R, J, W, uT, u, w, slip_states):
        """Tyre forces and moments on both wheels, slip relaxation rates and tyre details."""
        P = self.params
        Q = 0.0
        relax_rates, camber_rates, tyre_data = [], [], {}
        spins = {"front": u[SPEEDS.index("front_spin")], "rear": u[SPEEDS.index("rear_spin")]}
        road = {"front": w[1], "rear": w[2]}
        for k, (label, wheel_body, wheel) in enumerate(
                (("front", "front_wheel", P.front), ("rear", "rear_wheel", P.rear))):
            b = BODIES.index(wheel_body)
            relaxed_slip = slip_states[k] if self.relaxed else None
            relaxed_camber = slip_states[2 + k] if self.camber_relaxed else None
            data = self._tyre(wheel, p[:, b], R[:, b], J[:, b], W[:, b], uT, road[label], relaxed_slip,
                              relaxed_camber)
            if self.relaxed:
                sigma = wheel.tyre.relaxation_length(data["Fz"], data["V_x"], data["gamma"])
                relax_rates.append(data["V_x"] / sigma * (data["alpha"] - relaxed_slip))
                if self.camber_relaxed:
                    camber_rates.append(data["V_x"] / (wheel.tyre.camber_relaxation_ratio * sigma)
                                        * (data["gamma"] - relaxed_camber))
            F = (data["Fx"][:, None] * data["x_w"] + data["Fy"][:, None] * data["y_t"]
                 - data["Fz"][:, None] * _DOWN)
            rolling = -P.rolling_resistance * wheel.radius * data["Fz"] * np.sign(np.real(spins[label]))
            M = data["Mz"][:, None] * _DOWN + rolling[:, None] * data["y_w"]
            Q = Q + (np.einsum("bin,bi->bn", J[:, b], F)
                     + np.einsum("bin,bi->bn", W[:, b], _cross(data["r"], F) + M))
            tyre_data[label] = data
        return Q, relax_rates + camber_rates, tyre_data

    def _tyre(self, wheel, centre, R, J, W, uT, road, relaxed_slip=None, relaxed_camber=None):
        """Contact geometry of a toroidal tyre, slips and forces (batch first).

        With ``relaxed_slip`` (α', rad) the forces are the tyre's steady functions of
        (Fz, κ, α', γ) — or (Fz, κ, α', γ') with a relaxed camber ``relaxed_camber`` γ'
        (rad); without, of the instantaneous slip velocities (non-relaxed tyres).  The
        contact geometry always follows the true camber γ.
        """
        y_w = R[:, :, 1]                                     # spin axis in H
        yz = y_w[:, 2]
        cos_g = np.sqrt(1.0 - yz * yz)
        ez = np.array([0.0, 0.0, 1.0])
        e_r = (ez[None, :] - yz[:, None] * y_w) / cos_g[:, None]
        crown = centre + (wheel.radius - wheel.crown_radius) * e_r
        deflection = crown[:, 2] + wheel.crown_radius + road
        Fz = wheel.radial_stiffness * deflection
        contact = np.stack([crown[:, 0], crown[:, 1], -road + 0.0 * crown[:, 2]], axis=-1)
        r = contact - centre
        x_w = np.stack([y_w[:, 1], -y_w[:, 0], 0.0 * yz], axis=-1) / cos_g[:, None]
        y_t = np.stack([y_w[:, 0], y_w[:, 1], 0.0 * yz], axis=-1) / cos_g[:, None]
        v_c = np.einsum("bin,bn->bi", J, uT)
        om = np.einsum("bin,bn->bi", W, uT)
        v_m = v_c + _cross(om, r)
        V_x = np.sum(v_c * x_w, axis=-1)
        v_sx = np.sum(v_m * x_w, axis=-1)
        v_sy = np.sum(v_m * y_t, axis=-1)
        gamma = np.arcsin(yz)
        out = {"Fz": Fz, "V_x": V_x, "v_sx": v_sx, "v_sy": v_sy, "gamma": gamma,
               "x_w": x_w, "y_t": y_t, "y_w": y_w, "r": r, "contact": contact}
        if relaxed_slip is None:
            Fx, Fy, Mz = wheel.tyre.forces_from_velocities(Fz, v_sx, v_sy, V_x, gamma)
        else:
            out["kappa"] = -v_sx / V_x
            out["alpha"] = np.arctan(-v_sy / V_x)
            out["alpha_relaxed"] = relaxed_slip
            force_camber = gamma if relaxed_camber is None else relaxed_camber
            if relaxed_camber is not None:
                out["gamma_relaxed"] = relaxed_camber
            Fx, Fy, Mz = wheel.tyre.forces(Fz, out["kappa"], relaxed_slip, force_camber)
        out.update(Fx=Fx + 0.0 * Fz, Fy=Fy + 0.0 * Fz, Mz=Mz + 0.0 * Fz)
        return out

    def rhs(self, x, w) -> np.ndarray:
        """dx/dt (n_x, B) for states ``x`` (n_x, B) and inputs ``w`` (5, B) or (5,)."""
        return self.evaluate(x, w).xdot

    # ------------------------------------------------------------------ outputs
    @cached_property
    def output_names(self) -> tuple[str, ...]:
        names = ["steer", "roll", "yaw_rate"]
        if "twist" in self.coordinates:
            names.append("twist")
        return tuple(names)

    def output_matrix(self) -> np.ndarray:
        """C (n_y, n_x) selecting :attr:`output_names` from the state."""
        C = np.zeros((len(self.output_names), self.n_x))
        for i, name in enumerate(self.output_names):
            C[i, self.index(name)] = 1.0
        return C
