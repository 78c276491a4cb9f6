"""Plant views of the shipped gsxr1000 plant (PNG, matplotlib, ``synth plant plot KIND``).

* ``root-locus-straight`` — eigenvalues, straight running, no damper, 5–85 m/s (Fig 5);
* ``root-locus-roll`` — roll 0/15/30/45 deg with the nominal damper, 7–75 m/s (Fig 6);
* ``damper`` / ``spring`` / ``inerter`` — element effects on straight running (Figs 8–10);
* ``nyquist`` — sG(jω), straight running at 15/35/55/75 m/s with A, B, C marked (Fig 7);
* ``road-forcing`` — closed-loop |P11| (nominal damper, wheelbase filtered) at chosen
  trims (Figs 27–28 style).

Wobble, weave and the rider upper-body mode are picked as in
:mod:`synth.calibration.targets` and drawn with their own markers; other modes are grey.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from synth.calibration import parameter_set as ps  # noqa: E402
from synth.calibration import targets as T  # noqa: E402
from synth.calibration.linear_models import PlantEvaluator  # noqa: E402
from synth.calibration.measure import NOMINAL_DAMPER, nyquist_values  # noqa: E402
from synth.calibration.trends import closed_road_gain, roll_tracks

STRAIGHT_SPEEDS = tuple(float(v) for v in np.arange(5.0, 85.1, 2.5))
ROLL_SPEEDS = tuple(float(v) for v in range(7, 76, 4))
PICKS = (("wobble", T.wobble, "o", "tab:red"), ("weave", T.weave, "s", "tab:blue"),
         ("upper body", T.upper_body, "^", "tab:green"))


def _axes_locus(ax, title: str) -> None:
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("real part  Re λ  (1/s)")
    ax.set_ylabel("imaginary part  Im λ  (rad/s)")
    ax.set_xlim(-25, 8)
    ax.set_ylim(0, 85)
    ax.set_title(title)
    ax.grid(alpha=0.3)


def _locus(ax, sweep, matrices, speeds, cmap="viridis", label_modes=True, marker_size=18) -> None:
    """Scatter all eigenvalues coloured by speed; picked modes get their own markers."""
    norm = matplotlib.colors.Normalize(min(speeds), max(speeds))
    cm = plt.get_cmap(cmap)
    for lin, A, v in zip(sweep, matrices, speeds):
        modes = lin.namer(A)
        lam = np.array([m.eigenvalue for m in modes])
        ax.scatter(lam.real, np.abs(lam.imag), s=4, color="0.75", zorder=1)
        for name, chooser, marker, _ in PICKS:
            m = chooser(modes)
            if m is None:
                continue
            if name == "upper body":      # hollow and larger: it can be the weave pick too
                ax.scatter(m.eigenvalue.real, abs(m.eigenvalue.imag), s=3.5 * marker_size, marker=marker,
                           facecolor="none", edgecolor=cm(norm(v)), linewidth=1.2, zorder=4)
            else:
                ax.scatter(m.eigenvalue.real, abs(m.eigenvalue.imag), s=marker_size, marker=marker,
                           color=cm(norm(v)), edgecolor="k", linewidth=0.3, zorder=3)
    if label_modes:
        for name, _, marker, _ in PICKS:
            if name == "upper body":
                ax.scatter([], [], marker=marker, s=3.5 * marker_size, facecolor="none", edgecolor="0.3",
                           label="upper body (lowest lateral oscillation 1–8 rad/s)")
            else:
                ax.scatter([], [], marker=marker, color="0.5", edgecolor="k", label=name)
        ax.scatter([], [], s=4, color="0.75", label="other modes")
        ax.legend(loc="upper left", fontsize=8)
    sm = matplotlib.cm.ScalarMappable(norm=norm, cmap=cm)
    plt.colorbar(sm, ax=ax, label="speed (m/s)")


def root_locus_straight(ev: PlantEvaluator, out: Path) -> Path:
    sweep = ev.straight(STRAIGHT_SPEEDS)
    fig, ax = plt.subplots(figsize=(7, 6))
    _locus(ax, sweep, [s.model.A for s in sweep], STRAIGHT_SPEEDS)
    _axes_locus(ax, "Straight running, no steering damper, 5–85 m/s")
    return _save(fig, out / "root_locus_straight.png")


def root_locus_roll(ev: PlantEvaluator, out: Path) -> Path:

    panels = (0.0, 15.0, 30.0, 45.0)
    turning = ev.turning(tuple(float(r) for r in range(0, 46, 5)), ROLL_SPEEDS)
    tracks = roll_tracks(turning, NOMINAL_DAMPER)
    fig, axes = plt.subplots(2, 2, figsize=(11, 9), sharex=True, sharey=True)
    norm = matplotlib.colors.Normalize(min(ROLL_SPEEDS), max(ROLL_SPEEDS))
    cm = plt.get_cmap("viridis")
    for ax, roll in zip(axes.flat, panels):
        for v in ROLL_SPEEDS:
            lin = turning[(roll, v)]
            if isinstance(lin, Exception):
                continue
            lam = np.linalg.eigvals(T.closed_loop_matrix(lin.model, damper=NOMINAL_DAMPER))
            ax.scatter(lam.real, np.abs(lam.imag), s=4, color="0.75", zorder=1)
            for name, marker in (("wobble", "o"), ("weave", "s")):
                m = tracks[(roll, v)][name]
                if m is not None:
                    ax.scatter(m.eigenvalue.real, abs(m.eigenvalue.imag), s=18, marker=marker,
                               color=cm(norm(v)), edgecolor="k", linewidth=0.3, zorder=3)
        if roll == panels[0]:
            for name, marker in (("wobble", "o"), ("weave", "s")):
                ax.scatter([], [], marker=marker, color="0.5", edgecolor="k", label=name)
            ax.scatter([], [], s=4, color="0.75", label="other modes")
            ax.legend(loc="upper left", fontsize=8)
        plt.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cm), ax=ax, label="speed (m/s)")
        _axes_locus(ax, f"roll {roll:g} deg, damper {NOMINAL_DAMPER} N·m·s/rad")
    fig.suptitle("Root loci with speed as the parameter (7–75 m/s); wobble and weave followed in roll from upright")
    return _save(fig, out / "root_locus_roll.png")


def element_locus(ev: PlantEvaluator, out: Path, element: str) -> Path:
    values = {"damper": (0.0, 3.5, NOMINAL_DAMPER, 14.0), "spring": (0.0, 100.0, 200.0, 400.0),
              "inerter": (0.0, 0.1, 0.15, 0.2)}[element]
    unit = {"damper": "N·m·s/rad", "spring": "N·m/rad", "inerter": "kg·m²"}[element]
    sweep = ev.straight(STRAIGHT_SPEEDS)
    fig, ax = plt.subplots(figsize=(8, 6.5))
    colours = plt.get_cmap("plasma")(np.linspace(0.0, 0.85, len(values)))
    for value, colour in zip(values, colours):
        for name, chooser, marker, _ in PICKS[:2]:
            lam = []
            for s in sweep:
                m = chooser(s.namer(T.closed_loop_matrix(s.model, **{element: value})))
                lam.append(m.eigenvalue if m is not None else np.nan)
            lam = np.array(lam, dtype=complex)
            jumps = np.nonzero(np.abs(np.diff(lam)) > 8.0)[0]
            lam = np.insert(lam, jumps + 1, np.nan)          # do not join different branches
            ax.plot(lam.real, np.abs(lam.imag), marker=marker, ms=3, color=colour, lw=1,
                    label=f"{name}, {element} {value:g} {unit}")
    _axes_locus(ax, f"Straight running 5–85 m/s: effect of a steering {element}")
    ax.legend(fontsize=7, ncol=2, loc="lower left")
    ax.annotate("5–85 m/s in 2.5 m/s steps; curves broken where the pick changes branch",
                xy=(0.99, 0.99), xycoords="axes fraction", ha="right", va="top", fontsize=8)
    return _save(fig, out / f"root_locus_{element}.png")


def nyquist(ev: PlantEvaluator, out: Path) -> Path:
    fig, axes = plt.subplots(2, 2, figsize=(11, 10))
    omega = np.logspace(0.7, 2.2, 4000)
    for ax, lin in zip(axes.flat, ev.straight((15.0, 35.0, 55.0, 75.0))):
        H = T.loop_response(lin.model, omega)
        ax.plot(H.real, H.imag, color="k", lw=1)
        nv = nyquist_values(lin)
        vals = nv["values"]
        for key, label, colour in (("A", "A", "tab:red"), ("C", "C", "tab:blue")):
            if np.isfinite(vals[f"{key}_value"]):
                ax.plot(vals[f"{key}_value"], 0.0, "o", color=colour)
                ax.annotate(f"{label} ({vals[f'{key}_frequency']:.1f} rad/s)", (vals[f"{key}_value"], 0.0),
                            textcoords="offset points", xytext=(-20, -16) if key == "C" else (5, 8),
                            color=colour, fontsize=9)
        if np.isfinite(vals["B_cusp_frequency"]):
            b = T.loop_response(lin.model, vals["B_cusp_frequency"])
            ax.plot(b.real, b.imag, "D", color="tab:green")
            ax.annotate(f"B ({vals['B_cusp_frequency']:.1f} rad/s)", (b.real, b.imag), textcoords="offset points",
                        xytext=(6, 8), color="tab:green", fontsize=9)
        ax.plot(-1.0 / NOMINAL_DAMPER, 0.0, "x", color="m", ms=9, mew=2)
        ax.annotate(f"−1/c, c = {NOMINAL_DAMPER}", (-1.0 / NOMINAL_DAMPER, 0.0), textcoords="offset points",
                    xytext=(-35, 24), color="m", fontsize=9)      # above A's label (they collided)
        ax.axhline(0, color="0.6", lw=0.6)
        ax.axvline(0, color="0.6", lw=0.6)
        near = np.abs(H[(omega > 10.0) & (omega < 100.0)])
        marked = [abs(vals[f"{k}_value"]) for k in ("A", "C") if np.isfinite(vals[f"{k}_value"])]
        # every marked crossing inside the axes (A lay outside the 95th-percentile frame)
        scale = 1.1 * max(float(np.percentile(near, 95)), 1.5 / NOMINAL_DAMPER, 1.15 * max(marked, default=0.0))
        ax.set_xlim(-scale, scale)
        ax.set_ylim(-scale, scale)
        ax.set_aspect("equal")
        ax.set_xlabel("Re sG(jω)  (rad/(N·m·s))")
        ax.set_ylabel("Im sG(jω)  (rad/(N·m·s))")
        ax.set_title(f"straight running, {lin.model.speed:g} m/s (ω 5–160 rad/s)")
        ax.grid(alpha=0.3)
    fig.suptitle("Nyquist plots of sG(jω), no damper in the plant")
    return _save(fig, out / "nyquist.png")


def road_forcing(ev: PlantEvaluator, out: Path, rolls: Sequence[float] = (15.0, 30.0, 45.0),
                 speeds: Sequence[float] = (10.0, 30.0, 50.0, 70.0)) -> Path:

    turning = ev.turning((0.0,) + tuple(rolls), speeds)
    tracks = roll_tracks(turning, NOMINAL_DAMPER)
    omega = np.logspace(0.3, 2.1, 600)
    fig, axes = plt.subplots(1, len(rolls), figsize=(5 * len(rolls), 4.5), sharey=True)
    for ax, roll in zip(np.atleast_1d(axes), rolls):
        for v in speeds:
            lin = turning[(roll, v)]
            if isinstance(lin, Exception):
                continue
            line, = ax.semilogx(omega, 20 * np.log10(closed_road_gain(lin.model, omega)), label=f"{v:g} m/s")
            for name, marker in (("weave", "s"), ("wobble", "o")):
                mode = tracks[(roll, v)][name]
                if mode is not None:        # the mode's damped frequency on its own curve
                    f = np.array([abs(mode.eigenvalue.imag)])
                    ax.plot(f, 20 * np.log10(closed_road_gain(lin.model, f)), marker, color=line.get_color(),
                            mec="k", ms=6)
        ax.set_xlabel("frequency ω (rad/s)")
        ax.set_title(f"roll {roll:g} deg")
        ax.grid(alpha=0.3, which="both")
        ax.axvspan(10 ** 1.3, 10 ** 1.85, color="0.9", zorder=0)
    np.atleast_1d(axes)[0].set_ylabel("|P11| steer per road displacement (dB re 1 rad/m)")
    first = np.atleast_1d(axes)[0]
    first.plot([], [], "s", color="0.6", mec="k", label="weave (damped frequency)")
    first.plot([], [], "o", color="0.6", mec="k", label="wobble (damped frequency)")
    first.legend(fontsize=8)
    fig.suptitle(f"Road forcing to steer angle, front + delayed rear, damper {NOMINAL_DAMPER} N·m·s/rad "
                 "(shaded: design band)")
    return _save(fig, out / "road_forcing.png")


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def make_plots(kind: str, out: Path) -> list[Path]:
    """Draw ``kind`` (or ``all``) for the shipped parameter set into ``out``."""
    ev = PlantEvaluator(ps.parameters_of())
    makers = {
        "root-locus-straight": lambda: root_locus_straight(ev, out),
        "root-locus-roll": lambda: root_locus_roll(ev, out),
        "damper": lambda: element_locus(ev, out, "damper"),
        "spring": lambda: element_locus(ev, out, "spring"),
        "inerter": lambda: element_locus(ev, out, "inerter"),
        "nyquist": lambda: nyquist(ev, out),
        "road-forcing": lambda: road_forcing(ev, out),
    }
    kinds = list(makers) if kind == "all" else [kind]
    return [makers[k]() for k in kinds]
