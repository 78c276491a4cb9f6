"""Where the design commands get their plant: a shipped artefact, a file, or the fixture.

``--plant`` takes

* nothing: the shipped calibrated plant ``synth/data/plant_gsxr1000.npz`` with its
  ``plant_gsxr1000.fr.npz`` responses (:func:`load_default_plant`; if the artefact is
  absent, a clear error suggests the fixture);
* ``synthetic``: the synthetic *test* plant (:mod:`synth.plant.synthetic`) on the study's
  560-trim grid Ω; ``synthetic:small``: its 4 × 4 grid (fast demos);
* a path to a ModelGrid ``.npz`` (``ModelGrid.save``, or a ``synth plant export`` file,
  whose design-frequency responses are then used); a FrequencyResponseSet saved next
  to it as ``<stem>.fr.npz`` (``FrequencyResponseSet.save``) is used if present and
  compatible, otherwise the responses are computed once and kept in the disk cache;
* a parameter set: a name (``gsxr1000`` = the calibrated machine's parameter file,
  ``gsxr1000_v2``, ``gsxr1000_v1``, ``sl2001``, or any ``synth/data/<name>.json`` of the layout) or a path
  to a parameter JSON file of the sl2001 layout (e.g. an edited copy of
  ``synth/data/gsxr1000_params.json``).  Its 560-trim grid Ω is built by the plant engine
  (:func:`synth.plant.build_grid`, about 18 s on one core, split over the CPUs) and
  cached under the engine's version key (model code + every parameter), so a changed
  parameter is a new plant and an unchanged one is read back.

A machine *family* (``--plant-family FILE``) is read by
:func:`synth.family.problem.load_plant_family`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from synth.design.cache import frequency_responses
from synth.design.criteria import check_compatible
from synth.errors import SynthError
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, FrequencyResponseSet, ModelGrid
# the design commands' plant loader builds machines by request (a parameter set, or the
# synthetic test plant): the one place the design layer reaches the plant engine
from synth.plant import build_grid, grid_version, load_parameters, resolve_parameter_file
from synth.plant.synthetic import synthetic_grid

DEFAULT_PLANT = Path(__file__).resolve().parent.parent / "data" / "plant_gsxr1000.npz"


class PlantNotAvailableError(SynthError, FileNotFoundError):
    """The requested plant artefact does not exist or cannot be read."""


def load_default_plant() -> ModelGrid:
    """The shipped calibrated GSX-R1000 plant grid (PlantNotAvailableError if absent)."""
    if not DEFAULT_PLANT.exists():
        raise PlantNotAvailableError(
            f"the calibrated GSX-R1000 plant is not shipped yet ({DEFAULT_PLANT} is absent); "
            "use --plant synthetic for the synthetic test plant, or --plant PATH.npz for an "
            "exported ModelGrid")
    return _load_grid(DEFAULT_PLANT)


def _load_grid(path: Path) -> ModelGrid:
    try:
        return ModelGrid.load(path)
    except (OSError, KeyError, ValueError) as exc:
        raise PlantNotAvailableError(f"cannot read a ModelGrid from {path}: {exc}") from None


def load_plant(spec: str | None) -> tuple[ModelGrid, FrequencyResponseSet]:
    """(grid, frequency responses) for a ``--plant`` value (see the module docstring)."""
    if spec is None or spec == "":
        grid = load_default_plant()
        return grid, _responses_for(grid, DEFAULT_PLANT)
    if spec in ("synthetic", "synthetic:small"):
        grid = synthetic_grid() if spec.endswith("small") else synthetic_grid(PAPER_ROLLS_DEG,
                                                                              PAPER_SPEEDS)
        return grid, frequency_responses(grid)
    path = Path(spec)
    if path.suffix == ".json" or (not path.exists() and path.suffix == ""):
        return _parameter_plant(spec)
    if not path.exists():
        raise PlantNotAvailableError(
            f"plant {spec!r} is neither 'synthetic', 'synthetic:small', an existing .npz "
            "file, a parameter-set name nor a parameter .json file")
    grid = _load_grid(path)
    return grid, _responses_for(grid, path)


def _parameter_plant(spec: str) -> tuple[ModelGrid, FrequencyResponseSet]:
    """The grid Ω of a parameter-set name or JSON file, built and cached by the engine."""
    try:
        path = resolve_parameter_file(spec)
    except SynthError as exc:
        raise PlantNotAvailableError(
            f"plant {spec!r} is neither 'synthetic', 'synthetic:small', an existing .npz "
            f"file, a parameter-set name nor a parameter .json file ({exc})") from None
    params = load_parameters(str(path))
    # a shipped grid of the same machine (the default, or an earlier version's
    # plant_<name>.npz beside its parameter file) is read, not rebuilt
    named = DEFAULT_PLANT.with_name(f"plant_{path.stem.removesuffix('_params')}.npz")
    for shipped_path in dict.fromkeys((DEFAULT_PLANT, named)):
        if shipped_path.exists():
            shipped = _load_grid(shipped_path)
            if shipped.version == grid_version(params):
                return shipped, _responses_for(shipped, shipped_path)
    grid, _ = build_grid(params, PAPER_ROLLS_DEG, PAPER_SPEEDS)
    return grid, frequency_responses(grid)


def _responses_for(grid: ModelGrid, path: Path) -> FrequencyResponseSet:
    exported = _exported_responses(grid, path)
    if exported is not None:
        return exported
    sibling = path.with_name(path.stem + ".fr.npz")
    if sibling.exists():
        try:
            fr = FrequencyResponseSet.load(sibling)
            check_compatible(grid, fr)
            return fr
        except (SynthError, OSError, KeyError, ValueError):
            pass
    return frequency_responses(grid)


def _exported_responses(grid: ModelGrid, path: Path) -> FrequencyResponseSet | None:
    """The design-frequency responses a ``synth plant export`` file carries, if any."""
    try:
        with np.load(path, allow_pickle=False) as z:
            if "G_design" not in z.files:
                return None
            fr = FrequencyResponseSet(
                omega=z["omega_design"], G=z["G_design"], P_front=z["P_front_design"],
                P_rear=z["P_rear_design"], roll_deg=z["roll_deg"], speed=z["speed"],
                wheelbase=z["wheelbase"], version=str(z["version"]))
        check_compatible(grid, fr)
        return fr
    except (SynthError, OSError, KeyError, ValueError):
        return None
