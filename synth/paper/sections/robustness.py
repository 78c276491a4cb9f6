"""Section "Robustness": one-parameter stable ranges (Table 5), damping sensitivities to the
networks' parameters (Figs 24 and 29 analogues) and to the machine's own front-end parameters
(Fig 30 analogue) of the optimised networks."""

from __future__ import annotations

import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from synth.calibration.parameter_set import parameters_of  # noqa: E402
from synth.design.robustness import (  # noqa: E402
    damping_sensitivities, plant_parameter_sensitivities, stable_ranges,
)
from synth.errors import SynthError  # noqa: E402
from synth.paper.context import PaperContext, json_safe  # noqa: E402
from synth.paper.tables import Table, fmt  # noqa: E402
from synth.plant.params import RealisabilityWarning  # noqa: E402
from synth.plant.perturb import read, trim_builder  # noqa: E402
from synth.plant.synthetic import SyntheticParameters, synthetic_grid  # noqa: E402

#: Stable ranges are searched up to this factor either side of the design value.
LIMIT_FACTOR = 1e4
#: Relative parameter change of the damping sensitivities (the study's 0.01 %).
REL_CHANGE = 1e-4

TITLE = "Robustness (Table 5, Figs 24, 29 and 30)"

#: Front-end parameters of the shipped machine whose effect on the wobble damping Fig 30
#: shows (dotted paths of synth.plant.perturb), with a readable label each.
FRONT_END = {
    "steer_axis_angle": "caster angle",
    "twist_stiffness": "frame twist stiffness",
    "twist_damping": "frame twist damping",
    "points.p2.z": "twist-axis joint z (down)",
    "masses.steer": "steer-body mass",
    "inertias.steer.zz": "steer-body Izz",
    "points.p3.x": "steer-body CoM x (forward)",
    "points.p3.z": "steer-body CoM z (down)",
    "masses.fork": "fork (unsprung) mass",
    "front_spring": "fork spring",
    "front_damper": "fork damper",
    "front.radial_stiffness": "front tyre radial stiffness",
    "front.crown_radius": "front tyre crown radius",
    "front.spin_inertia": "front wheel spin inertia",
}
#: The synthetic test plant's own parameters (used when the paper runs on it).
SYNTHETIC_FRONT_END = {"steer_inertia": "steer inertia", "steer_stiffness": "steer stiffness",
                       "steer_damping": "steer damping", "lag_gain_roll": "tyre lag gain",
                       "relaxation_length": "relaxation length"}


def _criteria(ctx: PaperContext) -> tuple[str, ...]:
    return ("Jf", "Jt") if ctx.settings.mode == "full" else ("Jf",)


def _stable_optima(ctx: PaperContext, criterion: str) -> dict[str, dict]:
    nets = ctx.results.get("optimised", {}).get("networks", {})
    return {name: e[criterion]["params"] for name, e in nets.items()
            if name != "SC-5" and e.get(criterion, {}).get("stable")}


def run(ctx: PaperContext) -> str:
    rows, parts = [], []
    numbers = {"ranges": {}, "sensitivities": {}, "limit_factor": LIMIT_FACTOR,
               "rel_change": REL_CHANGE, "rel_change_percent": 100 * REL_CHANGE}
    for criterion in _criteria(ctx):
        for name, params in _stable_optima(ctx, criterion).items():
            res = stable_ranges(name, params, ctx.grid, limit_factor=LIMIT_FACTOR,
                                rtol=ctx.settings.range_rtol)["ranges"]
            numbers["ranges"][f"{name} {criterion}"] = res
            for p, r in res.items():
                lo, hi = r.get("at_min") or {}, r.get("at_max") or {}
                rows.append([f"{name} ({criterion.replace('J', 'J_')} optimum)", p, params[p],
                             r["min"], _trim(lo), r["max"], _trim(hi)])
    if rows:
        parts.append(ctx.table(Table(
            "table5_stable_ranges", "Table 5: one-parameter stable ranges over the whole grid",
            ["design", "parameter", "design value", "min", "unstable below at", "max",
             "unstable above at"], rows,
            note="Each parameter is moved alone; — means stable up to the search limit (a "
                 f"factor {fmt(LIMIT_FACTOR)}). 'at': roll (deg) / speed (m/s) / frequency (rad/s) of the mode "
                 "that crosses."), "robustness"))
    else:
        parts.append("No optimised network stabilised every model, so there are no stable "
                     "ranges to report.\n")
    parts += _sensitivities(ctx, numbers)
    ctx.results["robustness"] = json_safe(numbers)
    return "\n".join(parts)


def _trim(end: dict) -> str:
    t = end.get("trim") or {}
    if not t:
        return "—"
    return f"{fmt(t.get('roll_deg'))} / {fmt(t.get('speed'))} / {fmt(end.get('omega'))}"


def _sensitivities(ctx: PaperContext, numbers: dict) -> list[str]:
    optima = _stable_optima(ctx, "Jf")
    if not optima:
        return []
    grid = ctx.grid
    trims = {"wobble": (float(grid.roll_deg.max()), float(grid.speed.min())),
             "weave": (float(grid.roll_deg.min()), float(grid.speed.max()))}
    parts = []
    for fig_no, (mode, (roll, speed)) in zip((24, 29), trims.items()):
        fig, ax = plt.subplots(figsize=(7.5, 4.5))
        ticks, labels = [], []
        for i, (name, params) in enumerate(optima.items()):
            try:
                res = damping_sensitivities(name, params, grid, roll, speed, mode=mode,
                                            rel_change=REL_CHANGE)
            except SynthError as exc:
                numbers["sensitivities"][f"{name} {mode}"] = {"error": str(exc)}
                continue
            numbers["sensitivities"][f"{name} {mode}"] = res
            names = list(res["sensitivities"])
            x = len(ticks) + i + np.arange(len(names))          # a gap between networks
            ax.bar(x, [res["sensitivities"][n]["delta_zeta"] for n in names], 0.8,
                   color=f"C{i}", label=f"{name} (ζ = {res['mode']['zeta']:.3f})")
            ticks += list(x)
            labels += names
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xticks(ticks, labels)
        ax.set_ylabel(f"Δζ for a {100 * REL_CHANGE:g} % rise (dimensionless)")
        ax.set_xlabel("network parameter (grouped by network)")
        ax.set_title(f"{mode} damping-ratio sensitivity, roll {roll:g} deg, {speed:g} m/s, "
                     "J_f optima", fontsize=10)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=8)
        parts.append(ctx.figure(fig, f"fig{fig_no}_{mode}_sensitivity",
                                f"Fig {fig_no} analogue: {mode} damping-ratio change for a "
                                f"{fmt(100 * REL_CHANGE)} % rise of each network parameter, roll {roll:g} deg, {speed:g} m/s"))
    parts += _plant_sensitivities(ctx, optima, trims["wobble"], numbers)
    return parts


def _quiet(build):
    """``build`` without the realisability warning: the sensitivity steps are derivative
    probes (a 0.01 % rise), not machines, and a thin-disc wheel's spin inertia raised alone
    breaks I₁ + I₂ ≥ I₃ by exactly that much."""
    def quiet_build(values):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RealisabilityWarning)
            return build(values)
    return quiet_build


def _front_end_builder(ctx: PaperContext, roll: float, speed: float):
    """(build, base values, labels) of the plant's front-end parameters at one trim, or None
    for a plant that carries no parameters (a ModelGrid file)."""
    from functools import lru_cache

    if ctx.plant["kind"] == "shipped":
        params = parameters_of()
        labels = FRONT_END
        base = {n: read(params, n) for n in labels}
        raw = _quiet(trim_builder(params, roll, speed))
    elif ctx.plant["kind"] == "synthetic":
        from dataclasses import asdict

        labels = SYNTHETIC_FRONT_END
        base = {n: asdict(SyntheticParameters())[n] for n in labels}
        raw = lambda p: synthetic_grid((roll,), (speed,), SyntheticParameters(**p))  # noqa: E731
    else:
        return None
    # every network sees the same perturbed plants: build each one once
    cached = lru_cache(maxsize=None)(lambda key: raw(dict(key)))
    return (lambda p: cached(tuple(sorted(p.items())))), base, labels


def _plant_sensitivities(ctx: PaperContext, optima: dict, trim: tuple[float, float],
                         numbers: dict) -> list[str]:
    """Fig 30 analogue: Δζ of the wobble for a 0.01 % rise of each front-end parameter."""
    roll, speed = trim
    setup = _front_end_builder(ctx, roll, speed)
    if setup is None:
        return ["The plant is a ModelGrid file without parameters, so Fig 30 (sensitivity to "
                "the machine's own parameters) is not drawn.\n"]
    build, base, labels = setup
    results = {}
    for name, params in optima.items():
        try:
            results[name] = plant_parameter_sensitivities(
                build, base, list(labels), name, params, mode="wobble", rel_change=REL_CHANGE)
        except SynthError as exc:
            numbers["sensitivities"][f"{name} plant"] = {"error": str(exc)}
    numbers["plant_sensitivities"] = {"trim": {"roll_deg": roll, "speed": speed},
                                      "labels": labels, "results": results}
    if not results:
        return []
    fig, ax = plt.subplots(figsize=(7.5, 0.45 * len(labels) + 1.8))
    y = np.arange(len(labels), dtype=float)
    height = 0.8 / len(results)
    for i, (name, res) in enumerate(results.items()):
        values = [res["sensitivities"][n]["delta_zeta"] for n in labels]
        ax.barh(y + (i - (len(results) - 1) / 2) * height, values, height, color=f"C{i}",
                label=f"{name} (ζ = {res['mode']['zeta']:.3f}, ω = {res['mode']['omega']:.1f} rad/s)")
    ax.set_yticks(y, list(labels.values()))
    ax.invert_yaxis()
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel(f"Δζ of the wobble for a {100 * REL_CHANGE:g} % rise (dimensionless)")
    ax.set_title(f"wobble damping-ratio sensitivity to the machine's front end, roll {roll:g} "
                 f"deg, {speed:g} m/s, J_f optima", fontsize=10)
    ax.grid(alpha=0.3, axis="x")
    ax.legend(fontsize=8)
    worst = {name: max(labels, key=lambda n: abs(res["sensitivities"][n]["delta_zeta"]))
             for name, res in results.items()}
    text = ("Largest effect per network: " + "; ".join(
        f"{name}: {labels[n]} (Δζ {fmt(results[name]['sensitivities'][n]['delta_zeta'], 3)})"
        for name, n in worst.items()) + ".\n")
    return [ctx.figure(fig, "fig30_plant_sensitivity",
                       f"Fig 30 analogue: wobble damping-ratio change for a "
                       f"{fmt(100 * REL_CHANGE)} % rise of each front-end parameter of the "
                       f"machine, roll {roll:g} deg, {speed:g} m/s (each perturbed plant "
                       "re-trimmed and re-linearised)"), text]
