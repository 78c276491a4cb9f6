"""The study's plant figures (Figs 5–10) drawn from any ModelGrid, with their numbers.

Works on the shipped plant and on the synthetic test plant alike: only the grid's linear
models are used.  Wobble and weave are picked at the highest speed as the least-damped mode
whose damped frequency lies in :data:`synth.design.robustness.WOBBLE_BAND` /
:data:`~synth.design.robustness.WEAVE_BAND` (rad/s), where the two are far apart, and
followed down in speed by eigenvalue continuation along the straight line between
neighbouring models' state matrices (:func:`follow_mode`); a track ends where its mode
meets another eigenvalue (a spring turns the low-speed weave into a real pair).  Picking
the least-damped mode in the band at every speed labelled a speed-independent 12.3 rad/s
mode "weave" on the shipped plant at 7–21 m/s, while the weave itself falls to about
3.4 rad/s there (as the calibration's eigenvector-named weave does); taking the nearest
eigenvalue at the next grid speed jumped onto that mode under a 200 N·m/rad spring.  The
continuation agrees at every grid speed with nearest-eigenvalue tracking on plant models
built every 0.05 m/s (roll 0, every element value of Figs 8–10).  Every function returns
``(figure, numbers)``; ``numbers`` holds what the report quotes.
"""

from __future__ import annotations

import math
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from synth.calibration.targets import cusp_frequency, negative_real_crossings  # noqa: E402
from synth.design.closed_loop import closed_loop_eigenvalues, closed_loop_matrices  # noqa: E402
from synth.design.parameterization import NOMINAL_DAMPER  # noqa: E402
from synth.design.robustness import WEAVE_BAND, WOBBLE_BAND  # noqa: E402
from synth.errors import ParameterError  # noqa: E402
from synth.lti import ModelGrid  # noqa: E402

ELEMENTS = {  # element: (values, unit, admittance(value) -> (num, den))
    "damper": ((3.5, NOMINAL_DAMPER, 14.0), "N·m·s/rad", lambda v: ([v], [1.0])),
    "spring": ((100.0, 200.0, 400.0), "N·m/rad", lambda v: ([v], [1.0, 0.0])),
    "inerter": ((0.1, 0.15, 0.2), "kg·m²", lambda v: ([v, 0.0], [1.0])),
}


def at_roll(grid: ModelGrid, roll_deg: float) -> ModelGrid:
    """The models at ``roll_deg`` (deg), in increasing speed."""
    idx = np.flatnonzero(np.isclose(grid.roll_deg, roll_deg))
    if idx.size == 0:
        raise ParameterError(f"roll {roll_deg} deg is not in the grid")
    return grid.subset(idx[np.argsort(grid.speed[idx])])


def nearest_rolls(grid: ModelGrid, wanted: Sequence[float] = (0, 15, 30, 45)) -> list[float]:
    """The grid's roll angles nearest to ``wanted`` (deg), without repeats."""
    rolls = np.unique(grid.roll_deg)
    return list(dict.fromkeys(float(rolls[np.argmin(np.abs(rolls - w))]) for w in wanted))


def pick(ev: np.ndarray, band: tuple[float, float]) -> complex:
    """Least-damped eigenvalue with Im λ in ``band`` (NaN if none)."""
    sel = ev[(ev.imag > band[0]) & (ev.imag < band[1])]
    if sel.size == 0:
        return complex(np.nan, np.nan)
    return complex(sel[np.argmax(sel.real / np.abs(sel))])


#: Continuation: the eigenvalue nearest the followed one must be at most this fraction of the
#: distance to the second nearest, else the step is halved (so a step never hands the mode
#: over to a neighbour, including its own conjugate on reaching the real axis).
CLEAR_MATCH = 0.25
#: Continuation: the finest step, as a fraction of one grid interval, before the mode is
#: declared lost (it met another eigenvalue: a real-axis collision or a true crossing).
MIN_STEP = 2.0 ** -14


def _continue_between(start: np.ndarray, end: np.ndarray, lam: complex
                      ) -> tuple[complex | None, complex | None]:
    """The eigenvalue of ``end`` reached from the eigenvalue ``lam`` of ``start`` along the
    straight homotopy (1 − t)·start + t·end, t: 0 → 1, with adaptive steps, as
    ``(eigenvalue, None)``; ``(None, rival)`` if the mode cannot be followed: it meets the
    eigenvalue ``rival`` (its own conjugate when it turns into a real pair)."""
    t, h = 0.0, 0.25
    while t < 1.0:
        h = min(h, 1.0 - t)
        ev = np.linalg.eigvals((1.0 - (t + h)) * start + (t + h) * end)
        order = np.argsort(np.abs(ev - lam))
        near, rival = ev[order[0]], ev[order[1]]
        if abs(near - lam) <= CLEAR_MATCH * abs(rival - lam):
            lam = complex(near)
            t, h = t + h, min(2.0 * h, 0.25)
        elif h > MIN_STEP:
            h /= 2.0
        else:
            return None, complex(rival)
    return lam, None


#: Why a track ends above the lowest speed (:func:`follow_mode`).
REAL_PAIR = "turns into a real pair"
MEETS_MODE = "meets another mode"


def follow_mode(matrices: np.ndarray, band: tuple[float, float]
                ) -> tuple[np.ndarray, str | None]:
    """One mode per model of a speed sweep, and why its track ends early (None if it
    does not).  ``matrices`` (n_models, N, N) are the state matrices in increasing speed.
    The mode is the band pick (:func:`pick`) at the highest speed, followed down in speed
    by eigenvalue continuation along the straight line between neighbouring models'
    matrices (:func:`_continue_between`), so it keeps its identity wherever it goes;
    picking the nearest eigenvalue at the next grid speed instead jumped onto a
    speed-independent 12.3 rad/s mode of the shipped plant (Fig 9, 200 N·m/rad spring,
    17 → 15 m/s), the weave having moved farther in one 2 m/s step than that mode's
    distance.  NaN from where the mode cannot be followed down (:data:`REAL_PAIR` when it
    meets its conjugate on the real axis and stops being an oscillation,
    :data:`MEETS_MODE` otherwise), and throughout if the band holds no mode at the highest
    speed (reason None)."""
    matrices = np.asarray(matrices)
    out = np.full(len(matrices), complex(np.nan, np.nan))
    if not len(matrices):
        return out, None
    current = pick(np.linalg.eigvals(matrices[-1]), band)
    if not np.isfinite(current.real):
        return out, None
    out[-1] = current
    for i in range(len(matrices) - 2, -1, -1):
        reached, rival = _continue_between(matrices[i + 1], matrices[i], current)
        if reached is None or reached.imag <= 0:
            real_pair = reached is not None or rival.imag <= 0
            return out, REAL_PAIR if real_pair else MEETS_MODE
        out[i] = current = reached
    return out, None


def follow(matrices: np.ndarray, band: tuple[float, float]) -> np.ndarray:
    """The track of :func:`follow_mode` alone: shape (n_models,), NaN where not followed."""
    return follow_mode(matrices, band)[0]


def tracks(matrices: np.ndarray) -> dict[str, np.ndarray]:
    """Wobble and weave per model of a speed sweep (state matrices (n_models, N, N) in
    increasing speed), shape (n_models,), followed by continuation from the highest speed
    (:func:`follow_mode`)."""
    return {"wobble": follow(matrices, WOBBLE_BAND), "weave": follow(matrices, WEAVE_BAND)}


def _locus_axes(ax, title: str) -> None:
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlim(-25, 8)
    ax.set_ylim(0, 90)
    ax.set_xlabel("real part Re λ (1/s)")
    ax.set_ylabel("imaginary part Im λ (rad/s)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)


def _scatter_locus(ax, sub: ModelGrid, matrices: np.ndarray, show_legend: bool):
    norm = matplotlib.colors.Normalize(float(sub.speed.min()), float(sub.speed.max()))
    cmap = plt.get_cmap("viridis")
    for e in np.linalg.eigvals(matrices):
        e = e[e.imag > 0]
        ax.scatter(e.real, e.imag, s=4, color="0.75", zorder=1)
    picks = tracks(matrices)
    for (name, lam), marker in zip(picks.items(), ("o", "s")):
        ok = np.isfinite(lam.real)
        ax.scatter(lam.real[ok], lam.imag[ok], s=22, marker=marker, c=sub.speed[ok], cmap=cmap,
                   norm=norm, edgecolor="k", linewidth=0.3, zorder=3)
    if show_legend:
        ax.scatter([], [], marker="o", color="0.5", edgecolor="k", label="wobble (picked)")
        ax.scatter([], [], marker="s", color="0.5", edgecolor="k", label="weave (picked)")
        ax.scatter([], [], s=4, color="0.75", label="other modes")
        ax.legend(loc="upper left", fontsize=8)
    return matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), picks


def onset_speed(speeds: np.ndarray, lam: np.ndarray) -> float | None:
    """Lowest speed (m/s, interpolated) at which Re λ turns positive; None if never."""
    re = lam.real
    for i in range(len(speeds) - 1):
        if np.isfinite(re[i]) and np.isfinite(re[i + 1]) and re[i] < 0 <= re[i + 1]:
            return float(speeds[i] + (speeds[i + 1] - speeds[i]) * (-re[i]) / (re[i + 1] - re[i]))
    if np.isfinite(re[0]) and re[0] >= 0:
        return float(speeds[0])
    return None


def straight_running_locus(grid: ModelGrid):
    """Fig 5: open-loop eigenvalues at the lowest roll angle, speed as the parameter."""
    sub = at_roll(grid, float(grid.roll_deg.min()))
    fig, ax = plt.subplots(figsize=(7, 5.5))
    sm, picks = _scatter_locus(ax, sub, sub.A, True)
    fig.colorbar(sm, ax=ax, label="speed (m/s)")
    _locus_axes(ax, f"straight running (roll {sub.roll_deg[0]:g} deg), no steering damper, "
                    f"{sub.speed.min():g}–{sub.speed.max():g} m/s")
    wob, wea = picks["wobble"], picks["weave"]
    numbers = {"speed_min": float(sub.speed.min()), "speed_max": float(sub.speed.max()),
               "wobble_frequency_min": float(np.nanmin(wob.imag)),
               "wobble_frequency_max": float(np.nanmax(wob.imag)),
               "wobble_onset_speed": onset_speed(sub.speed, wob),
               "weave_frequency_low_speed": float(wea[0].imag),
               "weave_frequency_high_speed": float(wea[-1].imag)}
    return fig, numbers


def rolled_loci(grid: ModelGrid, damper: float = NOMINAL_DAMPER):
    """Fig 6: root loci with speed at four roll angles, with the nominal damper."""
    rolls = nearest_rolls(grid)
    fig, axes = plt.subplots(2, 2, figsize=(10, 8.5), sharex=True, sharey=True)
    numbers = {"damper": damper, "rolls_deg": rolls, "per_roll": {}}
    sm = None
    for ax, roll in zip(axes.flat, rolls):
        sub = at_roll(grid, roll)
        matrices = closed_loop_matrices(sub, np.array([damper]), np.array([1.0]))
        sm, picks = _scatter_locus(ax, sub, matrices, roll == rolls[0])
        _locus_axes(ax, f"roll {roll:g} deg, damper {damper:g} N·m·s/rad")
        z = {k: -v.real / np.abs(v) for k, v in picks.items()}
        numbers["per_roll"][f"{roll:g}"] = {
            "wobble_zeta_low_speed": float(z["wobble"][0]),
            "wobble_zeta_high_speed": float(z["wobble"][-1]),
            "weave_zeta_high_speed": float(z["weave"][-1]),
            "speed_low": float(sub.speed[0]), "speed_high": float(sub.speed[-1])}
    for ax in list(axes.flat)[len(rolls):]:
        ax.axis("off")
    for ax in axes.flat:
        ax.label_outer()          # shared axes: label only the outer ones
    fig.colorbar(sm, ax=axes, label="speed (m/s)", shrink=0.8)
    return fig, numbers


def loop_response(grid: ModelGrid, index: int, omega: np.ndarray) -> np.ndarray:
    """sG(jω) (rad/(N·m·s)) of model ``index``."""
    G = grid.subset([index]).frequency_response(omega)[0, :, 0]
    return 1j * omega * G


def nyquist_points(grid: ModelGrid, index: int) -> dict:
    """Crossings A (wobble), C (weave) and the cusp B of sG(jω) for model ``index``.

    A crossing at ω with value x < 0 is the stability boundary of the damper c = −1/x; it
    is named wobble or weave by the band ω lies in.  A: the wobble crossing nearest the
    origin; C: the weave crossing farthest from it; B: the cusp between them.
    """
    sub = grid.subset([index])
    fun = lambda w: 1j * w * sub.frequency_response(np.atleast_1d(w))[0, :, 0]  # noqa: E731
    crossings = negative_real_crossings(fun, np.linspace(5.0, 150.0, 3000))
    wob = [(w, x) for w, x in crossings if WOBBLE_BAND[0] <= w <= WOBBLE_BAND[1]]
    wea = [(w, x) for w, x in crossings if WEAVE_BAND[0] <= w < WEAVE_BAND[1]]
    A = max(wob, key=lambda p: p[1], default=None)
    C = min(wea, key=lambda p: p[1], default=None)
    B = cusp_frequency(fun, (C[0], A[0])) if A and C and A[0] > C[0] else None
    out = {"A_frequency": A[0] if A else None, "A_value": A[1] if A else None,
           "C_frequency": C[0] if C else None, "C_value": C[1] if C else None,
           "B_frequency": B if B is not None and np.isfinite(B) else None,
           "nominal_point": -1.0 / NOMINAL_DAMPER}
    if A and C:
        out["damper_range"] = [-1.0 / A[1], -1.0 / C[1]]
        if out["damper_range"][0] < out["damper_range"][1]:
            out["damper_range_check"] = damper_range_check(grid, index, *out["damper_range"])
    return out


def damper_range_check(grid: ModelGrid, index: int, low: float, high: float,
                       factor: float = 1.02) -> dict:
    """The damper range read from the Nyquist crossings (``low`` < c < ``high``, N·m·s/rad)
    checked on closed-loop eigenvalues of model ``index``: every oscillatory mode
    (|Im λ| > 1 rad/s) stable at ``low``·factor, the geometric middle and ``high``/factor,
    and at ``low``/factor and ``high``·factor the least stable mode unstable, with its
    frequency (rad/s) and the band it lies in (wobble below the range, weave above)."""
    sub = grid.subset([index])
    mid = math.sqrt(low * high)
    out = {"factor": factor, "points": []}
    for c, where in ((low / factor, "below"), (low * factor, "inside"), (mid, "inside"),
                     (high / factor, "inside"), (high * factor, "above")):
        ev = closed_loop_eigenvalues(sub, np.array([c]), np.array([1.0]))[0]
        ev = ev[np.abs(ev.imag) > 1.0]
        worst = ev[np.argmax(ev.real)]
        omega = abs(float(worst.imag))
        band = ("wobble" if WOBBLE_BAND[0] <= omega <= WOBBLE_BAND[1] else
                "weave" if WEAVE_BAND[0] <= omega < WEAVE_BAND[1] else "other")
        out["points"].append({"c": c, "where": where, "max_real_part": float(worst.real),
                              "omega": omega, "mode": band})
    pts = out["points"]
    out["inside_stable"] = all(p["max_real_part"] < 0 for p in pts if p["where"] == "inside")
    out["below_unstable_mode"] = pts[0]["mode"] if pts[0]["max_real_part"] >= 0 else None
    out["above_unstable_mode"] = pts[-1]["mode"] if pts[-1]["max_real_part"] >= 0 else None
    return out


def square_frame(points: np.ndarray, pad: float = 0.08) -> tuple[tuple[float, float],
                                                                    tuple[float, float]]:
    """x and y limits of equal span framing the complex ``points`` with ``pad`` (a fraction
    of the span) on each side, for equal-aspect plots."""
    x0, x1 = float(points.real.min()), float(points.real.max())
    y0, y1 = float(points.imag.min()), float(points.imag.max())
    half = (1 + 2 * pad) * max(x1 - x0, y1 - y0, 1e-12) / 2
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return (cx - half, cx + half), (cy - half, cy + half)


def nyquist_plot(grid: ModelGrid):
    """Fig 7: sG(jω) at the lowest roll and highest speed with A, B, C and −1/c marked."""
    roll, speed = float(grid.roll_deg.min()), float(grid.speed.max())
    index = int(np.flatnonzero(np.isclose(grid.roll_deg, roll) & np.isclose(grid.speed, speed))[0])
    omega = np.logspace(0.7, 2.2, 3000)
    H = loop_response(grid, index, omega)
    pts = nyquist_points(grid, index)
    fig, ax = plt.subplots(figsize=(6.5, 6))
    ax.plot(H.real, H.imag, color="k", lw=1, label="sG(jω), ω 5–160 rad/s")
    for key, colour in (("A", "tab:red"), ("C", "tab:blue")):
        if pts[f"{key}_value"] is not None:
            ax.plot(pts[f"{key}_value"], 0.0, "o", color=colour,
                    label=f"{key}: {pts[f'{key}_frequency']:.1f} rad/s")
    if pts["B_frequency"] is not None:
        b = loop_response(grid, index, np.array([pts["B_frequency"]]))[0]
        ax.plot(b.real, b.imag, "D", color="tab:green", label=f"B (cusp): {pts['B_frequency']:.1f} rad/s")
    ax.plot(-1.0 / NOMINAL_DAMPER, 0.0, "x", color="m", ms=9, mew=2,
            label=f"−1/c, c = {NOMINAL_DAMPER} N·m·s/rad")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    marked = [pts[f"{key}_value"] for key in ("A", "C") if pts[f"{key}_value"] is not None]
    # Frame the curve, the damper's −1/c, every marked crossing (A can lie far out) and the
    # origin; points beyond the 95th percentile of |sG| on 10–100 rad/s (a resonance's
    # excursion) are left out, so the frame is not all empty space.
    scale = 1.15 * max([float(np.percentile(np.abs(H[(omega > 10) & (omega < 100)]), 95)),
                        1.5 / NOMINAL_DAMPER] + [abs(m) for m in marked])
    framed = np.concatenate([H[np.abs(H) <= scale],
                             np.array(marked + [-1.0 / NOMINAL_DAMPER, 0.0], dtype=complex)])
    xlim, ylim = square_frame(framed)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("Re sG(jω) (rad/(N·m·s))")
    ax.set_ylabel("Im sG(jω) (rad/(N·m·s))")
    ax.set_title(f"Nyquist plot of sG(jω), roll {roll:g} deg, {speed:g} m/s, no damper", fontsize=10)
    ax.grid(alpha=0.3)
    # below the axes: the tighter frame leaves no corner free of the curve
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2)
    return fig, {"roll_deg": roll, "speed": speed, **pts}


def lowest_followed_speed(speeds: np.ndarray, lam: np.ndarray) -> float | None:
    """Lowest speed (m/s) down to which a track from :func:`follow` holds the mode; None
    if it holds it nowhere."""
    ok = np.isfinite(lam.real)
    return float(np.min(speeds[ok])) if ok.any() else None


def element_effect(grid: ModelGrid, element: str):
    """Figs 8–10: wobble and weave with speed under a steering damper, spring or inerter
    alone (three values each, and none), at the lowest roll angle.  A track that ends above
    the lowest speed (:func:`follow_mode`) is marked by a cross at its last point and its
    reason is stated; ``numbers`` records the lowest speed followed and the reason."""
    values, unit, admittance = ELEMENTS[element]
    sub = at_roll(grid, float(grid.roll_deg.min()))
    fig, ax = plt.subplots(figsize=(7.5, 6))
    colours = plt.get_cmap("plasma")(np.linspace(0.0, 0.85, len(values) + 1))
    numbers = {"element": element, "unit": unit, "values": list(values), "per_value": {},
               "speed_min": float(sub.speed.min())}
    shown, reasons = [], set()
    for value, colour in zip((0.0,) + values, colours):
        if value == 0.0:
            matrices, label = sub.A, "none"
        else:
            num, den = admittance(value)
            matrices = closed_loop_matrices(sub, np.array(num), np.array(den))
            label = f"{value:g} {unit}"
        entry = numbers["per_value"][f"{value:g}"] = {}
        for name, band, marker in (("wobble", WOBBLE_BAND, "o"), ("weave", WEAVE_BAND, "s")):
            lam, end = follow_mode(matrices, band)
            ax.plot(lam.real, lam.imag, marker=marker, ms=3, lw=1, color=colour,
                    label=f"{name}, {element} {label}")
            lowest = lowest_followed_speed(sub.speed, lam)
            if value == 0.0 and lowest is not None:     # which end is which speed
                for i, dy in ((np.flatnonzero(np.isfinite(lam.real))[0], -12), (len(lam) - 1, 4)):
                    ax.annotate(f"{sub.speed[i]:g} m/s", (lam[i].real, lam[i].imag),
                                xytext=(4, dy), textcoords="offset points", fontsize=7,
                                color=colour, zorder=5,
                                bbox=dict(boxstyle="square,pad=0.1", fc="w", ec="none", alpha=0.8))
            if end is not None and lowest is not None:
                last = lam[np.flatnonzero(np.isfinite(lam.real))[0]]
                ax.plot(last.real, last.imag, "x", color="k", ms=8, mew=1.5, zorder=4)
                ax.annotate(f"{lowest:g} m/s", (last.real, last.imag), xytext=(5, -10),
                            textcoords="offset points", fontsize=7, color=colour)
                reasons.add(end)
            entry.update({f"{name}_frequency_min": float(np.nanmin(lam.imag)),
                          f"{name}_frequency_max": float(np.nanmax(lam.imag)),
                          f"{name}_max_real_part": float(np.nanmax(lam.real)),
                          f"{name}_min_real_part": float(np.nanmin(lam.real)),
                          f"{name}_lowest_speed": lowest, f"{name}_end": end})
            shown.append(lam[np.isfinite(lam.real)])
    _locus_axes(ax, f"effect of a steering {element}, roll {sub.roll_deg[0]:g} deg, "
                    f"{sub.speed.min():g}–{sub.speed.max():g} m/s")
    drawn = np.concatenate(shown)
    # frame every drawn point (a stiff spring takes the weave beyond Re −25 at 15 m/s);
    # the upper limit leaves room above the wobble for the note
    ax.set_xlim(min(-25.0, 5.0 * np.floor(drawn.real.min() / 5.0) - 1.0), 8.0)
    ax.set_ylim(0.0, max(60.0, 10.0 * np.ceil(drawn.imag.max() / 10.0) + 10.0))
    if reasons:
        ax.plot([], [], "x", color="k", ms=8, mew=1.5,
                label="track ends (lowest speed followed): mode " + " / ".join(sorted(reasons)))
    # below the axes: inside, the legend hid the low-speed weave (bottom left)
    ax.legend(fontsize=7, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.11))
    return fig, numbers


#: Figs 15 and 23 frame the parts of the curves within this distance of −1 (at most).
NEAR_MINUS_ONE = 4.0


def nyquist_near_minus_one(grid: ModelGrid, designs: dict, roll_deg: float, speed: float,
                           half_width: float | None = None):
    """Nyquist plots of L(jω) = jωY(jω)G(jω) at one trim, zoomed on −1 (Figs 15, 23).

    Dense frequencies (6000, log-spaced 3–300 rad/s) so lightly damped resonances are
    drawn as curves; the unit circle round −1 shows the study's γ-distance idea.  Returns
    ``(figure, {label: closest |1 + L|})``.
    """
    index = np.flatnonzero(np.isclose(grid.roll_deg, roll_deg) & np.isclose(grid.speed, speed))
    if index.size == 0:
        raise ParameterError(f"trim roll {roll_deg} deg, speed {speed} m/s is not in the grid")
    omega = np.logspace(np.log10(3.0), np.log10(300.0), 6000)
    G = grid.subset(index[:1]).frequency_response(omega)[0, :, 0]
    fig, ax = plt.subplots(figsize=(6.5, 6))
    closest, curves = {}, []
    for label, (num, den) in designs.items():
        L = 1j * omega * np.polyval(num, 1j * omega) / np.polyval(den, 1j * omega) * G
        curves.append(L)
        closest[label] = float(np.min(np.abs(1 + L)))
        ax.plot(L.real, L.imag, lw=1.2, label=f"{label} (min |1+L| = {closest[label]:.3g})")
    theta = np.linspace(0, 2 * np.pi, 200)
    ax.plot(-1 + np.cos(theta), np.sin(theta), "k:", lw=0.8, label="unit circle round −1")
    ax.plot([-1], [0], "k+", ms=10, mew=1.5)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    if half_width is None:       # frame the loops round −1 (up to 4 away), at least ±2.5
        near = np.concatenate([c[np.abs(1 + c) <= NEAR_MINUS_ONE] for c in curves] or [[]])
        reach = np.max(np.abs(np.concatenate([(1 + near).real, (1 + near).imag, [0.0]])))
        half_width = float(min(NEAR_MINUS_ONE, max(2.5, 1.06 * reach)))
    ax.set_xlim(-1 - half_width, -1 + half_width)
    ax.set_ylim(-half_width, half_width)
    ax.set_aspect("equal")
    ax.set_xlabel("Re L(jω) (dimensionless)")
    ax.set_ylabel("Im L(jω) (dimensionless)")
    ax.set_title(f"Nyquist plots of L = jωYG near −1, roll {roll_deg:g} deg, {speed:g} m/s "
                 "(ω 3–300 rad/s)", fontsize=10)
    ax.grid(alpha=0.3)
    # below the axes: inside, the legend hid the large loops of the networks
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2)
    return fig, closest


def zoom_locus(fig, real: tuple[float, float] = (-25.0, 8.0), imag: tuple[float, float] = (0.0, 90.0)):
    """Limit a root-locus figure to the lightly damped region (Re λ in ``real`` 1/s, Im λ in
    ``imag`` rad/s), where wobble, weave and the rider mode live; returns ``fig``."""
    ax = fig.axes[0]
    ax.set_xlim(*real)
    ax.set_ylim(*imag)
    ax.grid(alpha=0.3)
    return fig
