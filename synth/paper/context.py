"""What the sections share: the plant, the settings, the output folder and the results.

Each section reads the plant and earlier sections' results from the
:class:`PaperContext`, stores its own numbers in ``ctx.results[section]`` and writes its
artefacts through :meth:`PaperContext.figure` and :meth:`PaperContext.table`, which put
them in ``figures/`` and ``tables/`` and return the Markdown that shows them.  The whole
``results`` dict is written as ``results.json``: every number of the report is in it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from synth.lti import FrequencyResponseSet, ModelGrid
from synth.design.problem import DesignProblem
from synth.paper.settings import PaperSettings
from synth.paper.tables import Table

Admittance = tuple[np.ndarray, np.ndarray]


@dataclass
class PaperContext:
    """Plant, settings, output folder, results and the designs sections hand on."""

    grid: ModelGrid
    fr: FrequencyResponseSet
    plant: dict
    settings: PaperSettings
    out: Path
    results: dict[str, Any] = field(default_factory=dict)
    designs: dict[str, Admittance] = field(default_factory=dict)
    artefacts: list[str] = field(default_factory=list)

    @cached_property
    def problem(self) -> DesignProblem:
        """The design problem of the plant (its loop and the rule's bounds built once)."""
        return DesignProblem(self.grid, self.fr)

    @property
    def figures_dir(self) -> Path:
        return self.out / "figures"

    @property
    def tables_dir(self) -> Path:
        return self.out / "tables"

    @property
    def networks_dir(self) -> Path:
        return self.out / "networks"

    def relative(self, path: Path | str) -> str:
        """``path`` relative to the report folder (for links and the artefact list)."""
        return Path(path).resolve().relative_to(self.out.resolve()).as_posix()

    def figure(self, fig, name: str, caption: str) -> str:
        """Save ``fig`` as ``figures/<name>.png``; return the Markdown that shows it."""
        import matplotlib.pyplot as plt

        self.figures_dir.mkdir(parents=True, exist_ok=True)
        path = self.figures_dir / f"{name}.png"
        fig.savefig(path, dpi=self.settings.dpi, bbox_inches="tight")
        plt.close(fig)
        return self.image(path, caption)

    def image(self, path: Path | str, caption: str) -> str:
        """Record an image written elsewhere (inside the report folder) and show it."""
        rel = self.relative(path)
        self.artefacts.append(rel)
        return f"![{caption}]({rel})\n\n*{caption}*\n"

    def table(self, table: Table, section: str) -> str:
        """Write ``table`` (Markdown and CSV), keep it in the results, return its Markdown."""
        md, cs = table.write(self.tables_dir)
        self.artefacts += [self.relative(md), self.relative(cs)]
        self.results.setdefault("tables", {})[table.name] = {"section": section,
                                                             **json_safe(table.to_dict())}
        note = f"\n{table.note}\n" if table.note else ""
        return (f"**{table.title}** ([CSV]({self.relative(cs)}))\n\n{table.markdown()}\n"
                f"{note}")

    def record(self, path: Path | str) -> str:
        """Record any other artefact (netlist, drawing) and return its relative path."""
        rel = self.relative(path)
        self.artefacts.append(rel)
        return rel


def json_safe(obj: Any) -> Any:
    """Plain JSON types: numpy → Python, NaN/∞ → None, complex → [re, im], tuples → lists."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, complex | np.complexfloating):
        return [json_safe(obj.real), json_safe(obj.imag)]
    return obj
