"""The plant engine's front door: trims, linear models, modes and grids of one machine.

Example::

    from synth.plant import Plant, paper_grid
    plant = Plant("sl2001")                      # MF-MC tyres of the study
    trim = plant.trim(roll_deg=30, speed=20)     # steady turn
    lm = plant.linear_model(30, 20)              # synth.lti.LinearModel
    grid = paper_grid("sl2001")                  # synth.lti.ModelGrid over Ω (cached)

Grid cache: ``<cache>/plant/<name>-<version>/grid-<key>.npz`` (the ModelGrid) and
``trims-<key>.json`` (trim summaries), ``<cache>`` = ``$SYNTH_CACHE_DIR`` or
``~/.cache/synth``; the version hashes the model code version and every parameter.
"""

from __future__ import annotations

import json
import os
from concurrent.futures import ProcessPoolExecutor
from typing import Sequence

import numpy as np

from synth.errors import ParameterError, TrimError
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, LinearModel, ModelGrid, version_key
from synth.plant.kinematics import KINEMATICS_VERSION, cache_dir, generated_module
from synth.plant.linear import linearize
from synth.plant.model import Motorcycle
from synth.plant.modes import Mode, classify
from synth.plant.params import MotorcycleParameters, load_parameters
from synth.plant.trim import Trim, TrimSolver, mirror

#: Bump when the model equations change (part of every cache key).
MODEL_VERSION = f"plant-2/{KINEMATICS_VERSION}"   # plant-2: relaxed slip angles, SEL 2004 MF-MC


class Plant:
    """Trims, linear models and modes of one parameter set.

    Parameters
    ----------
    params : MotorcycleParameters or str
        The machine, or a parameter-set name for :func:`load_parameters`.
    **load_options
        Options of :func:`load_parameters` (with a name).

    Examples
    --------
    >>> Plant("gsxr1000").linear_model(30.0, 15.0)      # doctest: +SKIP
    """

    def __init__(self, params: MotorcycleParameters | str = "sl2001", **load_options):
        if isinstance(params, str):
            params = load_parameters(params, **load_options)
        self.params = params
        self.model = Motorcycle(params)
        self.solver = TrimSolver(self.model)
        self._upright: dict[float, Trim] = {}

    @property
    def version(self) -> str:
        """Cache key of model code + parameters."""
        return version_key(MODEL_VERSION, self.params.as_dict())

    def trim(self, roll_deg: float, speed: float) -> Trim:
        """Steady turn at ``roll_deg`` (deg, positive = right) and ``speed`` (m/s)."""
        if speed <= 0:
            raise TrimError(f"no steady turn at roll {roll_deg:g} deg, speed {speed:g} m/s: "
                            "speed must be positive")
        if roll_deg < 0:
            return mirror(self.model, self.trim(-roll_deg, speed))
        up = self._upright.get(speed)
        if up is None:
            up = self._upright[speed] = self.solver.upright(speed)
        if roll_deg == 0:
            return up
        return self.solver.roll_path(speed, [roll_deg], start=up)[-1]

    def linear_model(self, roll_deg: float, speed: float, trim: Trim | None = None) -> LinearModel:
        """Linearisation about the trim (see :func:`synth.plant.linear.linearize`)."""
        trim = self.trim(roll_deg, speed) if trim is None else trim
        return linearize(self.model, trim)

    def mass_matrix(self, trim: Trim) -> np.ndarray:
        """Mass matrix (free speeds) at the trim."""
        return self.model.evaluate(trim.x[:, None], trim.w).mass_matrix[0].real

    def modes(self, roll_deg: float, speed: float, A: np.ndarray | None = None,
              trim: Trim | None = None) -> list[Mode]:
        """Named eigenvalues at a trim (of ``A`` if given, e.g. a closed loop whose
        leading states are the plant's)."""
        trim = self.trim(roll_deg, speed) if trim is None else trim
        lm = linearize(self.model, trim) if A is None else None
        A = lm.A if A is None else A
        names = self.model.state_names + tuple(f"compensator_{i}" for i in range(A.shape[0] - self.model.n_x))
        return classify(A, names)

    def trims_and_models(self, rolls_deg: Sequence[float], speeds: Sequence[float]):
        """Trims and linear models at every (speed, roll), speed-major."""
        trims = self.solver.grid(rolls_deg, speeds)
        flat = [t for row in trims for t in row]
        return flat, [linearize(self.model, t) for t in flat]

    def grid(self, rolls_deg: Sequence[float] = PAPER_ROLLS_DEG,
             speeds: Sequence[float] = PAPER_SPEEDS, cache: bool = True,
             workers: int | None = None) -> ModelGrid:
        """:class:`~synth.lti.ModelGrid` over rolls × speeds (speed-major order), cached."""
        return build_grid(self.params, rolls_deg, speeds, cache=cache, workers=workers)[0]


# --------------------------------------------------------------------------- grids

def _grid_worker(args):
    params, rolls, speeds = args
    plant = Plant(params)
    trims, models = plant.trims_and_models(rolls, speeds)
    return [t.summary() for t in trims], models


def _grid_paths(params: MotorcycleParameters, rolls, speeds):
    version = version_key(MODEL_VERSION, params.as_dict())
    key = version_key(list(map(float, rolls)), list(map(float, speeds)))
    folder = cache_dir() / "plant" / f"{params.name}-{version}"
    return version, folder / f"grid-{key}.npz", folder / f"trims-{key}.json"


def build_grid(params: MotorcycleParameters | str, rolls_deg: Sequence[float] = PAPER_ROLLS_DEG,
               speeds: Sequence[float] = PAPER_SPEEDS, cache: bool = True,
               workers: int | None = None, refresh: bool = False) -> tuple[ModelGrid, list[dict]]:
    """Trims and linear models over a grid, in speed-major order.

    Returns the :class:`~synth.lti.ModelGrid` (version = model + parameter key) and the
    trim summaries.  ``workers`` processes split the speeds (default: CPU count, at most 4).
    Reads and writes the disk cache unless ``cache=False``; ``refresh=True`` rebuilds and
    overwrites the cached entry.

    Parameters
    ----------
    params : MotorcycleParameters or str
        The machine, or a parameter-set name.
    rolls_deg : sequence of float
        Roll angles (deg).
    speeds : sequence of float
        Speeds (m/s).
    cache : bool
        Read and write the on-disk cache.
    workers : int, optional
        Processes (default: CPU count, at most 4).
    refresh : bool
        Rebuild and overwrite the cached entry.

    Returns
    -------
    (ModelGrid, list of dict)
        The grid and the trim summaries.
    """
    if isinstance(params, str):
        params = load_parameters(params)
    rolls, speeds = list(map(float, rolls_deg)), list(map(float, speeds))
    if not rolls or not speeds:
        raise ParameterError("grid needs at least one roll angle and one speed")
    version, grid_path, trims_path = _grid_paths(params, rolls, speeds)
    if cache and not refresh and grid_path.exists() and trims_path.exists():
        return ModelGrid.load(grid_path), json.loads(trims_path.read_text())
    generated_module()                      # derive the code once, before any worker starts
    workers = workers or min(os.cpu_count() or 1, 4)
    workers = max(1, min(workers, len(speeds)))
    chunks = [speeds[i::workers] for i in range(workers)]
    chunks = [sorted(c) for c in chunks if c]
    if workers == 1:
        results = [_grid_worker((params, rolls, chunks[0]))]
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(_grid_worker, [(params, rolls, c) for c in chunks]))
    by_point = {}
    for chunk, (summaries, models) in zip(chunks, results):
        for summary, model in zip(summaries, models):
            by_point[(model.speed, model.roll_deg)] = (summary, model)
    ordered = [by_point[(v, r)] for v in speeds for r in rolls]
    grid = ModelGrid.stack([m for _, m in ordered], version=version)
    summaries = [s for s, _ in ordered]
    if cache:
        grid_path.parent.mkdir(parents=True, exist_ok=True)
        tmp = grid_path.with_name(grid_path.stem + f".tmp{os.getpid()}.npz")
        grid.save(tmp)
        os.replace(tmp, grid_path)
        trims_path.write_text(json.dumps(summaries))
    return grid, summaries


def paper_grid(params: MotorcycleParameters | str = "sl2001", cache: bool = True,
               workers: int | None = None) -> ModelGrid:
    """The study's model set Ω (16 rolls × 35 speeds = 560 models), speed-major.

    Parameters
    ----------
    params : MotorcycleParameters or str
        The machine, or a parameter-set name.
    cache : bool
        Read and write the on-disk cache.
    workers : int, optional
        Processes for a cold build.

    Returns
    -------
    ModelGrid
    """
    return build_grid(params, PAPER_ROLLS_DEG, PAPER_SPEEDS, cache=cache, workers=workers)[0]
