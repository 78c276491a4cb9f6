"""Linear models and frequency responses: the only interface between plant and design.

The plant (:mod:`synth.plant`) produces a :class:`ModelGrid`; the design code
(:mod:`synth.design`) consumes it and its :class:`FrequencyResponseSet`.  Neither side
imports the other.

Conventions (``docs/problem.md``, "Feedback structure and sign convention"):

* input 0 of every model is the compensator torque T on the steering assembly (N·m,
  positive in the positive-steer sense); inputs 1 and 2 are the vertical road
  displacements under the front and the rear wheel (m);
* output 0 is the steer angle δ (rad);
* ``G = δ/T`` (rad/(N·m)), ``P_front = δ/d_front`` and ``P_rear = δ/d_rear`` (rad/m);
* the road-forcing transfer with wheelbase filtering is
  ``P11(jω) = P_front(jω) + exp(-jωℓ/V) P_rear(jω)``.

Example::

    grid = ModelGrid.stack(models)            # n_models linear models of one state size
    fr = FrequencyResponseSet.from_grid(grid, design_frequencies())
    fr.G.shape                                # (n_models, 100)
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from synth.errors import ParameterError

#: Input order of every plant model.
INPUTS = ("steer_torque", "road_front", "road_rear")

#: The study's design frequencies: 100 points log-spaced on [10^1.3, 10^1.85] rad/s.
DESIGN_LOG10_RANGE = (1.3, 1.85)
DESIGN_FREQUENCY_COUNT = 100

#: Study's roll-angle (deg) and speed (m/s) grid Ω: 16 × 35 = 560 models.
PAPER_ROLLS_DEG = tuple(float(r) for r in range(0, 46, 3))
PAPER_SPEEDS = tuple(float(v) for v in range(7, 76, 2))


def design_frequencies() -> np.ndarray:
    """The 100 design frequencies of J_f (rad/s), log-spaced on [10^1.3, 10^1.85]."""
    return np.logspace(*DESIGN_LOG10_RANGE, DESIGN_FREQUENCY_COUNT)


@dataclass(frozen=True)
class LinearModel:
    """One linearisation ``dx/dt = A x + B u, y = C x + D u`` about a trim.

    ``inputs`` follows :data:`INPUTS`; ``outputs[0]`` is the steer angle.
    ``roll_deg`` (deg) and ``speed`` (m/s) identify the trim; ``wheelbase`` (m) is the
    trim's wheelbase, used for the rear-wheel road delay ℓ/V.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    roll_deg: float
    speed: float
    wheelbase: float
    states: tuple[str, ...] = ()
    inputs: tuple[str, ...] = INPUTS
    outputs: tuple[str, ...] = ("steer",)

    def __post_init__(self) -> None:
        n = self.A.shape[0]
        if self.A.shape != (n, n):
            raise ParameterError(f"A must be square, got shape {self.A.shape}")
        if self.B.shape[0] != n or self.C.shape[1] != n:
            raise ParameterError("B rows and C columns must match the state size of A")
        if self.D.shape != (self.C.shape[0], self.B.shape[1]):
            raise ParameterError(f"D must have shape {(self.C.shape[0], self.B.shape[1])}")
        if tuple(self.inputs[: len(INPUTS)]) != INPUTS:
            raise ParameterError(f"inputs must start with {INPUTS}, got {self.inputs}")
        if not self.outputs or self.outputs[0] != "steer":
            raise ParameterError("output 0 must be the steer angle ('steer')")


@dataclass(frozen=True)
class ModelGrid:
    """Linear models of one state size stacked over a set of trims.

    Arrays have a leading model axis: ``A[i]`` is model *i*'s state matrix.
    ``roll_deg[i]`` (deg), ``speed[i]`` (m/s), ``wheelbase[i]`` (m).
    ``version`` is a key identifying the plant (model + parameters) that produced it.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    roll_deg: np.ndarray
    speed: np.ndarray
    wheelbase: np.ndarray
    version: str = "unversioned"
    states: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ("steer",)

    @classmethod
    def stack(cls, models: Sequence[LinearModel], version: str = "unversioned") -> "ModelGrid":
        """Stack models of equal state size (raises :class:`ParameterError` otherwise)."""
        if not models:
            raise ParameterError("cannot stack an empty list of models")
        sizes = {m.A.shape[0] for m in models}
        if len(sizes) != 1:
            raise ParameterError(f"models have different state sizes {sorted(sizes)}")
        return cls(
            A=np.stack([m.A for m in models]),
            B=np.stack([m.B for m in models]),
            C=np.stack([m.C for m in models]),
            D=np.stack([m.D for m in models]),
            roll_deg=np.array([m.roll_deg for m in models], dtype=float),
            speed=np.array([m.speed for m in models], dtype=float),
            wheelbase=np.array([m.wheelbase for m in models], dtype=float),
            version=version,
            states=models[0].states,
            outputs=models[0].outputs,
        )

    def __len__(self) -> int:
        return self.A.shape[0]

    @property
    def state_count(self) -> int:
        return self.A.shape[1]

    def model(self, i: int) -> LinearModel:
        """The *i*-th model as a :class:`LinearModel`."""
        return LinearModel(
            A=self.A[i], B=self.B[i], C=self.C[i], D=self.D[i],
            roll_deg=float(self.roll_deg[i]), speed=float(self.speed[i]),
            wheelbase=float(self.wheelbase[i]), states=self.states, outputs=self.outputs,
        )

    def subset(self, index: np.ndarray | Sequence[int]) -> "ModelGrid":
        """The models at ``index`` (a view-free copy)."""
        idx = np.asarray(index)
        return ModelGrid(
            A=self.A[idx], B=self.B[idx], C=self.C[idx], D=self.D[idx],
            roll_deg=self.roll_deg[idx], speed=self.speed[idx], wheelbase=self.wheelbase[idx],
            version=self.version, states=self.states, outputs=self.outputs,
        )

    def eigenvalues(self) -> np.ndarray:
        """Open-loop eigenvalues, shape (n_models, n_states), batched."""
        return np.linalg.eigvals(self.A)

    def frequency_response(self, omega: np.ndarray, output: int = 0) -> np.ndarray:
        """C (jωI − A)⁻¹ B + D for every model and frequency.

        Returns a complex array of shape (n_models, n_freq, n_inputs) for ``output``.
        Computed through one eigendecomposition per model when A is diagonalisable
        (well conditioned eigenvectors), else by batched linear solves.
        """
        omega = np.asarray(omega, dtype=float)
        return self.response_at(1j * omega, output)

    def response_at(self, s: np.ndarray, output: int = 0) -> np.ndarray:
        """C (sI − A)⁻¹ B + D at complex points ``s`` (1/s): shape (n_pts,), the same for
        every model, or (n_models, n_pts), one row per model.

        Returns a complex array of shape (n_models, n_pts, n_inputs) for ``output``.
        """
        s = np.asarray(s, dtype=complex)
        n_models, n, _ = self.A.shape
        if s.ndim == 1:
            s = np.broadcast_to(s, (n_models, s.size))
        if s.ndim != 2 or s.shape[0] != n_models:
            raise ParameterError(f"points of shape {s.shape}: give (n_pts,) or "
                                 f"({n_models}, n_pts)")
        c = self.C[:, output, :]                      # (m, n)
        d = self.D[:, output, :]                      # (m, p)
        out = np.empty((n_models, s.shape[1], self.B.shape[2]), dtype=complex)
        eye = np.eye(n)
        for i in range(n_models):
            lam, V = np.linalg.eig(self.A[i])
            if np.linalg.cond(V) < 1e8:
                cv = c[i] @ V                           # (n,)
                vb = np.linalg.solve(V, self.B[i])      # (n, p)
                resolvent = 1.0 / (s[i][:, None] - lam[None, :])   # (f, n)
                out[i] = (resolvent * cv[None, :]) @ vb + d[i][None, :]
            else:
                M = s[i][:, None, None] * eye[None] - self.A[i][None]
                x = np.linalg.solve(M, np.broadcast_to(self.B[i], (s.shape[1],) + self.B[i].shape))
                out[i] = np.einsum("n,fnp->fp", c[i], x) + d[i][None, :]
        return out

    def save(self, path: str | Path) -> None:
        """Save as a compressed ``.npz`` (schema: the dataclass fields)."""
        np.savez_compressed(
            path, A=self.A, B=self.B, C=self.C, D=self.D, roll_deg=self.roll_deg,
            speed=self.speed, wheelbase=self.wheelbase,
            meta=np.array(json.dumps({"version": self.version, "states": list(self.states),
                                      "outputs": list(self.outputs)})),
        )

    @classmethod
    def load(cls, path: str | Path) -> "ModelGrid":
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            return cls(
                A=z["A"], B=z["B"], C=z["C"], D=z["D"], roll_deg=z["roll_deg"],
                speed=z["speed"], wheelbase=z["wheelbase"], version=meta["version"],
                states=tuple(meta["states"]), outputs=tuple(meta["outputs"]),
            )


@dataclass(frozen=True)
class FrequencyResponseSet:
    """G, P_front and P_rear of every model of a grid at a set of frequencies.

    Shapes ``(n_models, n_freq)``; ``omega`` in rad/s; ``G`` in rad/(N·m);
    ``P_front``/``P_rear`` in rad/m.  ``P11`` applies wheelbase filtering, ``P11_front``
    is the front-only option.
    """

    omega: np.ndarray
    G: np.ndarray
    P_front: np.ndarray
    P_rear: np.ndarray
    roll_deg: np.ndarray
    speed: np.ndarray
    wheelbase: np.ndarray
    version: str = "unversioned"
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_grid(cls, grid: ModelGrid, omega: np.ndarray | None = None) -> "FrequencyResponseSet":
        omega = design_frequencies() if omega is None else np.asarray(omega, dtype=float)
        H = grid.frequency_response(omega, output=0)
        return cls(
            omega=omega, G=H[..., 0], P_front=H[..., 1], P_rear=H[..., 2],
            roll_deg=grid.roll_deg, speed=grid.speed, wheelbase=grid.wheelbase,
            version=grid.version,
        )

    @property
    def P11(self) -> np.ndarray:
        """Road forcing to steer with the rear input delayed by wheelbase/speed."""
        if "P11" not in self._cache:
            delay = self.wheelbase[:, None] / self.speed[:, None]
            self._cache["P11"] = self.P_front + np.exp(-1j * self.omega[None, :] * delay) * self.P_rear
        return self._cache["P11"]

    @property
    def P11_front(self) -> np.ndarray:
        """Road forcing under the front wheel only."""
        return self.P_front

    def __len__(self) -> int:
        return self.G.shape[0]

    def save(self, path: str | Path) -> None:
        np.savez_compressed(
            path, omega=self.omega, G=self.G, P_front=self.P_front, P_rear=self.P_rear,
            roll_deg=self.roll_deg, speed=self.speed, wheelbase=self.wheelbase,
            version=np.array(self.version),
        )

    @classmethod
    def load(cls, path: str | Path) -> "FrequencyResponseSet":
        with np.load(path, allow_pickle=False) as z:
            return cls(
                omega=z["omega"], G=z["G"], P_front=z["P_front"], P_rear=z["P_rear"],
                roll_deg=z["roll_deg"], speed=z["speed"], wheelbase=z["wheelbase"],
                version=str(z["version"]),
            )


def version_key(*parts: object) -> str:
    """A short stable hash of JSON-serialisable parts (cache keys)."""
    blob = json.dumps(parts, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]
