"""Build the report folder: load the plant, run the plan of sections, write it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from synth.design.plant_source import load_plant
from synth.paper.context import PaperContext
from synth.paper.report import PaperResult, write_report
from synth.paper.settings import settings_for

__all__ = ["build_paper", "describe_plant"]


def describe_plant(spec: str | None, grid) -> dict:
    """Provenance of the plant: kind (shipped, synthetic, file), version and grid extent.

    Parameters
    ----------
    spec : str or None
        The ``--plant`` value.
    grid : ModelGrid
        The loaded grid.

    Returns
    -------
    dict
        Kind, description, version and extent of the grid.
    """
    if spec in (None, ""):
        kind, description = "shipped", ("the shipped calibrated GSX-R1000-class plant "
                                         "(`synth/data/plant_gsxr1000.npz`)")
    elif spec.startswith("synthetic"):
        kind, description = "synthetic", (f"the synthetic test plant (`--plant {spec}`), a "
                                          "fixture, not a motorcycle")
    else:
        kind, description = "file", f"the ModelGrid file `{spec}`"
    rolls, speeds = np.unique(grid.roll_deg), np.unique(grid.speed)
    return {"spec": spec, "kind": kind, "description": description, "version": grid.version,
            "models": len(grid), "states": grid.state_count, "roll_count": int(rolls.size),
            "roll_min": float(rolls.min()), "roll_max": float(rolls.max()),
            "speed_count": int(speeds.size), "speed_min": float(speeds.min()),
            "speed_max": float(speeds.max())}


def build_paper(output: str | Path = "paper", mode: str = "full", plant: str | None = None,
                jobs: int = 2, progress: bool = True, command: str | None = None) -> PaperResult:
    """Regenerate the report folder ``output`` from scratch (see the module docstring).

    Parameters
    ----------
    output : str or Path, optional
        The report folder (emptied first).
    mode : str, optional
        ``"full"``, ``"quick"`` or ``"tiny"`` (the work per section).
    plant : str, optional
        As ``--plant``: None (the shipped plant), ``"synthetic"`` or a path.
    jobs : int, optional
        Worker processes for the search section.
    progress : bool, optional
        Show progress on stderr.
    command : str, optional
        The command line recorded in the report.

    Returns
    -------
    PaperResult
        Where the report went and the time of each section.
    """
    settings = settings_for(mode, jobs=jobs)
    grid, fr = load_plant(plant)
    ctx = PaperContext(grid=grid, fr=fr, plant=describe_plant(plant, grid), settings=settings,
                       out=Path(output))
    if command is None:
        command = "synth paper" + ("" if mode == "full" else f" --{mode}") + (
            f" --plant {plant}" if plant else "") + f" --output {output}"
    return write_report(ctx, command, progress=progress)
