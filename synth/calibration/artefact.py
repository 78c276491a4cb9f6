"""The shipped default plant: ``synth/data/plant_gsxr1000.npz`` and its companions.

Files (all ``np.savez_compressed``, float64, no pickles):

* ``plant_gsxr1000.npz`` — the :class:`~synth.lti.ModelGrid` over Ω (16 rolls × 35
  speeds, speed-major) in the ``ModelGrid.save`` schema (``A, B, C, D, roll_deg, speed,
  wheelbase, meta``) plus ``trims`` (JSON trim summaries), ``unreachable`` (JSON list of
  [roll, speed] trims that could not be reached — left out of the grid and listed) and
  ``artefact`` (JSON: schema version, parameter-file hash, counts);
* ``plant_gsxr1000.fr.npz`` — its :class:`~synth.lti.FrequencyResponseSet` on the 100
  design frequencies (``FrequencyResponseSet.save`` schema, uncompressed ``np.savez``:
  G, P_front, P_rear; P11 with wheelbase filtering is a property);
* ``plant_gsxr1000_straight.npz`` / ``.fr.npz`` — the same for the straight-running sweep
  5–85 m/s (2.5 m/s steps) used by the plots.

``load_default_plant()`` of :mod:`synth.design.plant_source` reads the first file with
``ModelGrid.load`` and picks up the ``.fr.npz`` sibling.

Versions (:data:`VERSIONS`): the default files hold plant ``v3`` (issue 18: calibrated
on the study's damper-only results and A, C; docs/calibration.md).  The previous plants
ship as their Ω grid only (the responses are recomputed on loading), beside their
parameter files, for comparison: ``plant_gsxr1000_v2.npz`` (``gsxr1000_v2_params.json``,
``load_artefact("gsxr1000_v2")``) and ``plant_gsxr1000_v1.npz``
(``gsxr1000_v1_params.json``, ``load_artefact("gsxr1000_v1")``).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from synth.calibration import parameter_set as ps
from synth.errors import ParameterError, TrimError
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, FrequencyResponseSet, ModelGrid, design_frequencies
from synth.lti import version_key
from synth.plant import MODEL_VERSION, Plant

SCHEMA = "plant_gsxr1000/1"
GRID_FILE = "plant_gsxr1000.npz"
STRAIGHT_FILE = "plant_gsxr1000_straight.npz"
#: Version of the plant the default files hold (written into their metadata).
CURRENT_VERSION = "v3"
#: Plants loadable by name: the default files are the current version; earlier versions
#: stay in the package beside their parameter file for comparison (Ω grid + responses).
VERSIONS = {
    "gsxr1000": (GRID_FILE, ps.PARAMETER_FILE),
    f"gsxr1000_{CURRENT_VERSION}": (GRID_FILE, ps.PARAMETER_FILE),
    "gsxr1000_v2": ("plant_gsxr1000_v2.npz", "gsxr1000_v2_params.json"),   # no .fr.npz
    "gsxr1000_v1": ("plant_gsxr1000_v1.npz", "gsxr1000_v1_params.json"),   # no .fr.npz
}
STRAIGHT_SPEEDS = tuple(float(v) for v in np.arange(5.0, 85.1, 2.5))


def parameter_hash(path: Path | None = None) -> str:
    """SHA-256 (16 hex) of the parameter file the artefact was built from."""
    path = ps.data_file(ps.PARAMETER_FILE) if path is None else path
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def build_points(params, rolls: Sequence[float], speeds: Sequence[float]) -> tuple[ModelGrid, list, list]:
    """Trims and linear models at every (speed, roll), speed-major, by continuation in
    roll from each upright trim.  Unreachable trims are returned (not silently dropped)."""

    plant = Plant(params)
    models, summaries, unreachable = [], [], []
    for V in speeds:
        up = plant.solver.upright(float(V))
        positive = sorted(r for r in rolls if r > 0)
        try:
            path = dict(zip(positive, plant.solver.roll_path(float(V), positive, start=up)))
        except TrimError:
            path = {}
            for r in positive:
                try:
                    path[r] = plant.solver.roll_path(float(V), [r], start=up)[-1]
                except TrimError as exc:
                    unreachable.append({"roll_deg": r, "speed": float(V), "reason": str(exc)})
        for r in rolls:
            trim = up if r == 0 else path.get(r)
            if trim is None:
                continue
            models.append(plant.linear_model(r, float(V), trim=trim))
            summaries.append(trim.summary())
    version = version_key(MODEL_VERSION, params.as_dict())
    return ModelGrid.stack(models, version=version), summaries, unreachable


def save_grid(path: Path, grid: ModelGrid, trims: list, unreachable: list, extra: dict[str, Any]) -> None:
    """Write a grid in the ``ModelGrid.save`` schema plus the artefact's metadata, and
    its ``.fr.npz`` sibling on the design frequencies."""
    meta = json.dumps({"version": grid.version, "states": list(grid.states), "outputs": list(grid.outputs)})
    np.savez_compressed(path, A=grid.A, B=grid.B, C=grid.C, D=grid.D, roll_deg=grid.roll_deg,
                        speed=grid.speed, wheelbase=grid.wheelbase, meta=np.array(meta),
                        trims=np.array(json.dumps(trims)), unreachable=np.array(json.dumps(unreachable)),
                        artefact=np.array(json.dumps(extra)))
    save_responses(path.with_name(path.stem + ".fr.npz"), FrequencyResponseSet.from_grid(grid, design_frequencies()))


def save_responses(path: Path, fr: FrequencyResponseSet) -> None:
    """``FrequencyResponseSet.save`` schema, stored uncompressed: complex responses do not
    compress (measured: 2.6 of 2.7 MB) and inflating them would only slow loading."""
    np.savez(path, omega=fr.omega, G=fr.G, P_front=fr.P_front, P_rear=fr.P_rear, roll_deg=fr.roll_deg,
             speed=fr.speed, wheelbase=fr.wheelbase, version=np.array(fr.version))


def build_artefact(folder: Path | None = None, rolls: Sequence[float] = PAPER_ROLLS_DEG,
                   speeds: Sequence[float] = PAPER_SPEEDS) -> dict[str, Any]:
    """Build Ω and the straight sweep for the shipped parameter file and write them."""
    folder = ps.data_file("") if folder is None else Path(folder)
    params = ps.parameters_of()
    out = {}
    for name, r, v in ((GRID_FILE, rolls, speeds), (STRAIGHT_FILE, (0.0,), STRAIGHT_SPEEDS)):
        grid, trims, unreachable = build_points(params, r, v)
        extra = {"schema": SCHEMA, "plant_version": CURRENT_VERSION,
                 "parameter_file": ps.PARAMETER_FILE, "parameter_hash": parameter_hash(),
                 "rolls_deg": list(map(float, r)), "speeds": list(map(float, v)),
                 "models": len(grid), "requested": len(r) * len(v), "unreachable": len(unreachable)}
        save_grid(folder / name, grid, trims, unreachable, extra)
        out[name] = extra
    return out


def build_named_artefact(name: str, version: str, folder: Path | None = None,
                         rolls: Sequence[float] = PAPER_ROLLS_DEG,
                         speeds: Sequence[float] = PAPER_SPEEDS) -> dict[str, Any]:
    """Build Ω (and its ``.fr.npz`` responses) for the plant ``name`` of :data:`VERSIONS`
    from its own parameter file, as :func:`build_artefact` does for the default (no
    straight sweep; the default files are left alone).  ``version``: the plant version
    written into the metadata (e.g. ``"v3-candidate"``)."""
    if name not in VERSIONS:
        raise ParameterError(f"plant '{name}': not one of {sorted(VERSIONS)}")
    grid_file, parameter_file = VERSIONS[name]
    if grid_file == GRID_FILE:
        raise ParameterError(f"plant '{name}': is the default plant, built by build_artefact")
    folder = ps.data_file("") if folder is None else Path(folder)
    source = ps.data_file(parameter_file)
    params = ps.parameters_of(ps.load_layout(source))
    grid, trims, unreachable = build_points(params, rolls, speeds)
    extra = {"schema": SCHEMA, "plant_version": version, "parameter_file": parameter_file,
             "parameter_hash": parameter_hash(source), "rolls_deg": list(map(float, rolls)),
             "speeds": list(map(float, speeds)), "models": len(grid),
             "requested": len(rolls) * len(speeds), "unreachable": len(unreachable)}
    save_grid(folder / grid_file, grid, trims, unreachable, extra)
    return extra


def load_artefact(name: str = GRID_FILE) -> tuple[ModelGrid, FrequencyResponseSet, dict[str, Any]]:
    """(grid, design-frequency responses, metadata incl. trims and unreachable points).

    ``name``: a file of ``synth/data`` or a plant name of :data:`VERSIONS`
    (``"gsxr1000"`` = the current version, ``"gsxr1000_v2"`` and ``"gsxr1000_v1"`` the
    previous ones)."""
    path = ps.data_file(VERSIONS[name][0] if name in VERSIONS else name)
    grid = ModelGrid.load(path)
    fr_path = path.with_name(path.stem + ".fr.npz")
    # earlier versions ship without their responses (2.7 MB each): recomputed on loading
    fr = (FrequencyResponseSet.load(fr_path) if fr_path.exists()
          else FrequencyResponseSet.from_grid(grid, design_frequencies()))
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["artefact"]))
        meta["trims"] = json.loads(str(z["trims"]))
        meta["unreachable_points"] = json.loads(str(z["unreachable"]))
    meta.setdefault("plant_version", "v1")     # files written before versions were recorded
    return grid, fr, meta
