"""The design problem of a family: variants × trims as one :class:`DesignProblem`.

A union of variants is a bigger stacked grid.  The stability rule's slow-mode bound is
per model (each model's own nominal-damper reference ρ_nom), so the
:class:`~synth.design.problem.DesignProblem` on the stacked grid judges every variant by
its own machine, and J_t, J_f and the rule over variants × trims are the ordinary
criteria on it.  SQP, the convex method and the search take ``family.problem`` wherever
they take a plant.  :class:`FamilyProblem` adds the map model index → (variant, trim)
and the per-variant report (:meth:`FamilyProblem.report`).

Example::

    >>> fam = family_problem(load_family(), workers=2)       # 9 × 560 = 5040 models
    >>> res = optimize_network("SC-2", fam.problem, None, "Jf")
    >>> fam.report(res.params, "SC-2", "Jf")["worst_variant"]
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from synth.design.cache import frequency_responses
from synth.design.problem import DesignProblem
from synth.errors import ParameterError
from synth.family.grids import GridBuild, build_grids, stack_grids, stack_responses
from synth.family.spec import MachineFamily, Machine, design_variants, load_family
from synth.lti import PAPER_ROLLS_DEG, PAPER_SPEEDS
from synth.design.criteria import evaluate_admittance
from synth.design.parameterization import design_target

__all__ = ["FamilyProblem", "variant_summary", "family_problem", "problem_from_grids", "load_plant_family",
           "save_union"]


@dataclass
class FamilyProblem:
    """A :class:`DesignProblem` over the stacked grids of ``machines`` and the map back.

    ``variant[i]``, ``trim[i]``: machine index and trim index (within that machine's grid)
    of model ``i``; ``builds``: each machine's grid build record (seconds, cached)."""

    problem: DesignProblem
    machines: list[Machine]
    variant: np.ndarray
    trim: np.ndarray
    family: MachineFamily | None = None
    builds: list[GridBuild] = field(default_factory=list)
    build_seconds: float = 0.0

    def __len__(self) -> int:
        return len(self.problem)

    def where(self, model_index: int) -> dict[str, Any]:
        """Machine name, trim index, roll (deg) and speed (m/s) of a union model."""
        i = int(model_index)
        g = self.problem.grid
        return {"variant": self.machines[int(self.variant[i])].name,
                "variant_index": int(self.variant[i]), "trim_index": int(self.trim[i]),
                "roll_deg": float(g.roll_deg[i]), "speed": float(g.speed[i])}

    def variant_problem(self, k: int) -> DesignProblem:
        """The problem on machine ``k``'s models only (its own slow-mode bounds)."""
        return self.problem.subset(np.flatnonzero(self.variant == k))

    def report(self, values: Mapping[str, float] | np.ndarray, network: Any,
               criterion: str = "Jf") -> dict[str, Any]:
        """``criterion`` and the rule's verdict of a network design on the union and on
        each machine (see :meth:`report_admittance`)."""
        num, den = admittance_of(network, values)
        return self.report_admittance(num, den, criterion)

    def report_admittance(self, num, den, criterion: str = "Jf") -> dict[str, Any]:
        """``criterion`` and the rule's verdict of Y = num/den on the union and on each
        machine; ``worst_variant`` names the machine where J is largest (the union's
        value) and ``inadmissible`` lists machines where the rule fails."""

        num, den = np.asarray(num, float), np.asarray(den, float)
        union = evaluate_admittance(num, den, None, self.problem, criterion=criterion)
        rows = []
        for k, m in enumerate(self.machines):
            res = evaluate_admittance(num, den, None, self.variant_problem(k), criterion=criterion)
            rows.append({"variant": m.name, "kind": m.kind, "J": res.J, "stable": bool(res.stable),
                         "worst": dict(res.worst),
                         "margin": None if res.stability is None else float(res.stability.margin)})
        worst = max(rows, key=lambda r: (-np.inf if r["J"] is None or not np.isfinite(r["J"])
                                         else r["J"]))
        where = self.where(union.detail["model_index"]) if "model_index" in union.detail else None
        return {"criterion": criterion, "J": union.J, "stable": bool(union.stable),
                "models": len(self), "variants": rows, "worst_variant": worst["variant"],
                "worst": where, "inadmissible": [r["variant"] for r in rows if not r["stable"]]}


def admittance_of(network: Any, values: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """(num, den) of a design: SC-1…SC-5 (SC-5 by its natural parameters), a network
    string or a Network, with its values (the design's own parameterisation)."""

    target = design_target(network)
    return target.admittance(target.z_from(dict(values)))


def save_union(family: FamilyProblem, path) -> dict[str, Any]:
    """Write the union grid as a ModelGrid ``.npz`` (plus ``variant``, ``trim`` and
    ``machines`` keys: the index map) and its responses as ``<stem>.fr.npz``, so that any
    ``--plant PATH`` (the search, ``synth bound``) designs over the family's variants."""

    path = Path(path)
    g = family.problem.grid
    meta = json.dumps({"version": g.version, "states": list(g.states), "outputs": list(g.outputs)})
    with open(path, "wb") as fh:
        np.savez_compressed(fh, A=g.A, B=g.B, C=g.C, D=g.D, roll_deg=g.roll_deg, speed=g.speed,
                            wheelbase=g.wheelbase, meta=np.array(meta), variant=family.variant,
                            trim=family.trim,
                            machines=np.array(json.dumps([m.as_dict() for m in family.machines])))
    fr_path = path.with_name(path.stem + ".fr.npz")
    family.problem.fr.save(fr_path)
    return {"path": str(path), "responses": str(fr_path), "models": len(g),
            "machines": [m.name for m in family.machines], "version": g.version}


def problem_from_grids(grids, machines: Sequence[Machine], gamma: float = 16.0,
                       road: str = "wheelbase", responses=None, family: MachineFamily | None = None,
                       builds: Sequence[GridBuild] = ()) -> FamilyProblem:
    """A :class:`FamilyProblem` from one grid per machine (``responses``: their
    frequency responses, default from the design's disk cache)."""
    if len(grids) != len(machines):
        raise ParameterError(f"{len(grids)} grids for {len(machines)} machines")
    responses = [frequency_responses(g) for g in grids] if responses is None else list(responses)
    union = stack_grids(grids)
    fr = stack_responses(responses, union.version)
    variant = np.concatenate([np.full(len(g), k, dtype=np.intp) for k, g in enumerate(grids)])
    trim = np.concatenate([np.arange(len(g), dtype=np.intp) for g in grids])
    return FamilyProblem(DesignProblem(union, fr, gamma, road), list(machines), variant, trim,
                         family, list(builds))


def family_problem(family: MachineFamily | str | None = None, machines: Sequence[Machine] | None = None,
                   workers: int = 1, rolls: Sequence[float] = PAPER_ROLLS_DEG,
                   speeds: Sequence[float] = PAPER_SPEEDS, gamma: float = 16.0,
                   road: str = "wheelbase") -> FamilyProblem:
    """The family's design problem: ``machines`` (default its 9 design variants) × the
    trims, grids built (or read from the cache) on ``workers`` local processes."""
    family = load_family(family) if family is None or isinstance(family, str) else family
    machines = design_variants(family) if machines is None else list(machines)
    start = time.perf_counter()
    builds = build_grids(family, machines, rolls, speeds, workers=workers)
    out = problem_from_grids([b.grid for b in builds], machines, gamma, road, family=family,
                             builds=builds)
    out.build_seconds = time.perf_counter() - start
    return out


def load_plant_family(path: str | None, workers: int = 2) -> FamilyProblem:
    """``--plant-family FILE``: the family problem of a family file (``default``: the
    shipped GSX-R1000 family)."""
    return family_problem(None if path in (None, "", "default") else path, workers=workers)


def variant_summary(report: dict[str, Any]) -> dict[str, Any]:
    """The short form of a :meth:`FamilyProblem.report`: the worst variant, the
    inadmissible ones and J per variant (what the search and bound commands attach to
    each design)."""
    return {"worst_variant": report["worst_variant"], "inadmissible": report["inadmissible"],
            "variants": [{"variant": r["variant"], "J": r["J"], "stable": r["stable"]}
                         for r in report["variants"]]}
