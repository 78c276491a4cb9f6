"""Where the design commands get their plant: a shipped artefact, a file, or the fixture.

``--plant`` takes

* nothing: the shipped calibrated plant ``synth/data/plant_gsxr1000.npz`` with its
  ``plant_gsxr1000.fr.npz`` responses (:func:`load_default_plant`; if the artefact is
  absent, a clear error suggests the fixture);
* ``synthetic``: the synthetic *test* plant (:mod:`synth.plant.synthetic`) on the study's
  560-trim grid Ω; ``synthetic:small``: its 4 × 4 grid (fast demos);
* a path to a ModelGrid ``.npz`` (``ModelGrid.save``); a FrequencyResponseSet saved next
  to it as ``<stem>.fr.npz`` (``FrequencyResponseSet.save``) is used if present and
  compatible, otherwise the responses are computed once and kept in the disk cache.
"""

from __future__ import annotations

from pathlib import Path

from synth.design.cache import frequency_responses
from synth.design.criteria import check_compatible
from synth.errors import SynthError
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS, FrequencyResponseSet, ModelGrid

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
        from synth.plant.synthetic import synthetic_grid  # the test fixture, by request only
        grid = synthetic_grid() if spec.endswith("small") else synthetic_grid(PAPER_ROLLS_DEG,
                                                                              PAPER_SPEEDS)
        return grid, frequency_responses(grid)
    path = Path(spec)
    if not path.exists():
        raise PlantNotAvailableError(
            f"plant {spec!r} is neither 'synthetic', 'synthetic:small' nor an existing file")
    grid = _load_grid(path)
    return grid, _responses_for(grid, path)


def _responses_for(grid: ModelGrid, path: Path) -> FrequencyResponseSet:
    sibling = path.with_name(path.stem + ".fr.npz")
    if sibling.exists():
        try:
            fr = FrequencyResponseSet.load(sibling)
            check_compatible(grid, fr)
            return fr
        except (SynthError, OSError, KeyError, ValueError):
            pass
    return frequency_responses(grid)
