"""Linearisation about a trim by the complex step (exact to rounding).

``A = ∂f/∂x`` and ``B = ∂f/∂w[0:3]`` are taken at the trim with one batched model call:
each column perturbs one state or input by ``i·h`` (h = 1e-30 times its scale) and reads
the imaginary part, so there is no truncation or cancellation error.  Kept states are
the model's :attr:`~synth.plant.model.Motorcycle.state_names` (the ignorable x, y, yaw
angle and spin angles are not states); the trim torques (rider steering, drive) and the
rider upper-body restraint are held at their trim values: the controllers of the
nonlinear model are not part of the linear models.
"""

from __future__ import annotations

import numpy as np

from synth.lti import INPUTS, LinearModel
from synth.plant.model import INPUT_NAMES, Motorcycle
from synth.plant.trim import Trim

_H = 1e-30


def jacobians(model: Motorcycle, x: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(∂f/∂x, ∂f/∂w) at (x, w) by the complex step: shapes (n_x, n_x), (n_x, 5).

    Parameters
    ----------
    model : Motorcycle
        The machine's model.
    x : ndarray
        State (n_x,).
    w : ndarray
        Inputs (5,).

    Returns
    -------
    (ndarray, ndarray)
        ∂f/∂x (1/s) and ∂f/∂w.
    """
    n, m = model.n_x, len(INPUT_NAMES)
    X = np.repeat(np.asarray(x, float)[:, None], n + m, axis=1).astype(complex)
    Wm = np.repeat(np.asarray(w, float)[:, None], n + m, axis=1).astype(complex)
    X[np.arange(n), np.arange(n)] += 1j * _H
    Wm[np.arange(m), n + np.arange(m)] += 1j * _H
    F = model.rhs(X, Wm).imag / _H
    return F[:, :n], F[:, n:]


def wheelbase(trim: Trim) -> float:
    """Ground-plane distance between the tyre contact points at the trim (m)."""
    front = np.array(trim.details["contact_front"][:2])
    rear = np.array(trim.details["contact_rear"][:2])
    return float(np.linalg.norm(front - rear))


def linearize(model: Motorcycle, trim: Trim) -> LinearModel:
    """The :class:`~synth.lti.LinearModel` about ``trim``.

    Inputs: steering torque (N·m, positive steer), road displacement under the front and
    rear wheel (m, up); outputs: steer (rad), roll (rad), yaw rate (rad/s) and twist (rad)
    when the twist freedom exists.

    Parameters
    ----------
    model : Motorcycle
        The machine's model.
    trim : Trim
        The operating point.

    Returns
    -------
    LinearModel
    """
    A, Bw = jacobians(model, trim.x, trim.w)
    B = Bw[:, : len(INPUTS)]
    C = model.output_matrix()
    D = np.zeros((C.shape[0], B.shape[1]))
    return LinearModel(A=A, B=B, C=C, D=D, roll_deg=trim.roll_deg, speed=trim.speed,
                       wheelbase=wheelbase(trim), states=model.state_names,
                       outputs=model.output_names)
