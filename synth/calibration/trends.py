"""The study's qualitative trends (docs/problem.md) as boolean checks with the numbers behind them.

Every check closes the loop from the linear model's G (``T = −Y(s)·sδ``,
:func:`synth.calibration.targets.closed_loop_matrix`); nothing is put inside the plant.
Thresholds for "hardly" are stated in the checks (10 % frequency change, 0.03 damping
ratio).  Each check returns a :class:`Trend` with ``holds`` and the measured numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from synth.calibration import targets as T
from synth.calibration.linear_models import Linearised, PlantEvaluator
from synth.calibration.measure import NOMINAL_DAMPER
from synth.errors import TrimError
from synth.lti import PAPER_SPEEDS, ModelGrid

#: Relative frequency change counted as "hardly moves".
HARDLY_FREQUENCY = 0.10
#: Damping-ratio change counted as "hardly touches".
HARDLY_DAMPING = 0.03
TREND_SPEEDS = (15.0, 35.0, 55.0, 75.0)
ROLLS = (0.0, 10.0, 20.0, 30.0, 40.0, 45.0)
#: Speeds (m/s) of the roll trends: Ω's lowest and highest speed (the study's "low speed"
#: and "high speed" with the nominal damper are ends of the envelope Ω; 10 m/s, used
#: before, is not a speed of Ω) and two between.
ROLL_SPEEDS = (PAPER_SPEEDS[0], 25.0, 45.0, PAPER_SPEEDS[-1])


@dataclass
class Trend:
    """One qualitative trend: its statement, whether it holds and the numbers."""

    name: str
    statement: str
    holds: bool
    numbers: dict[str, Any] = field(default_factory=dict)


def closed_modes(lin: Linearised, damper: float = 0.0, spring: float = 0.0, inerter: float = 0.0) -> list:
    return lin.namer(T.closed_loop_matrix(lin.model, damper, spring, inerter))


def _fz(mode) -> tuple[float, float]:
    if mode is None:
        return float("nan"), float("nan")
    return float(abs(mode.eigenvalue.imag)), T.damping_ratio(mode.eigenvalue)


def element_table(sweep: Sequence[Linearised], element: str, values: Sequence[float],
                  base_damper: float = 0.0) -> dict[str, Any]:
    """Wobble and weave (frequency rad/s, damping ratio) per speed and element value."""
    table: dict[str, Any] = {}
    for lin in sweep:
        row = {}
        for value in values:
            kwargs = {"damper": base_damper, element: value} if element != "damper" else {"damper": value}
            modes = closed_modes(lin, **kwargs)
            row[value] = {"wobble": _fz(T.wobble(modes)), "weave": _fz(T.weave(modes))}
        table[lin.model.speed] = row
    return table


def damper_trend(sweep: Sequence[Linearised]) -> Trend:
    values = (0.5 * NOMINAL_DAMPER, NOMINAL_DAMPER, 2.0 * NOMINAL_DAMPER)
    table = element_table(sweep, "damper", values)
    changes = []
    for speed, row in table.items():
        for mode in ("wobble", "weave"):
            f = np.array([row[v][mode][0] for v in values])
            if np.all(np.isfinite(f)):          # a mode the picks miss at some value is skipped
                changes.append(float(np.max(np.abs(f - f[1])) / f[1]))
    worst = float(max(changes)) if changes else float("nan")
    return Trend("damper_frequencies", "damper changes (×0.5…×2 nominal) hardly move wobble and weave "
                 f"frequencies (< {HARDLY_FREQUENCY:.0%})", bool(worst < HARDLY_FREQUENCY),
                 {"largest_relative_change": worst, "table": table})


def spring_trend(sweep: Sequence[Linearised]) -> Trend:
    values = (0.0, 100.0, 400.0)
    table = element_table(sweep, "spring", values)
    raises, unstable, weave_df, weave_dz, lost = [], [], [], [], []
    for speed, row in table.items():
        raises.append(row[400.0]["wobble"][0] > row[100.0]["wobble"][0] > row[0.0]["wobble"][0])
        if speed >= 35.0:
            unstable.append(all(row[v]["wobble"][1] < 0 for v in (100.0, 400.0)))
        f0, z0 = row[0.0]["weave"]
        df = [abs(row[v]["weave"][0] - f0) / f0 for v in (100.0, 400.0)]
        dz = [abs(row[v]["weave"][1] - z0) for v in (100.0, 400.0)]
        if not np.all(np.isfinite(df + dz)):
            # the weave pick found no weave at some spring: "hardly touches" is not shown
            # there (a NaN inside max() made the verdict depend on the speed order)
            lost.append(speed)
            continue
        weave_df.append(max(df))
        weave_dz.append(max(dz))
    weave_df, weave_dz = weave_df or [np.nan], weave_dz or [np.nan]
    holds = (all(raises) and all(unstable) and not lost and max(weave_df) < HARDLY_FREQUENCY
             and max(weave_dz) < HARDLY_DAMPING)
    return Trend("spring", "a spring of 100–400 N·m/rad raises the wobble frequency, leaves wobble "
                 f"unstable at 35 m/s and above, hardly touches weave (< {HARDLY_FREQUENCY:.0%} in "
                 f"frequency, < {HARDLY_DAMPING} in damping ratio, at every speed; a speed where the "
                 "weave is not found at some spring fails)", bool(holds),
                 {"wobble_frequency_rises_at_every_speed": all(raises),
                  "wobble_unstable_at_35_plus": all(unstable),
                  "largest_weave_frequency_change": float(max(weave_df)),
                  "largest_weave_damping_change": float(max(weave_dz)),
                  "speeds_without_weave": lost, "table": table})


#: Inerter values of the trend (kg·m²): the study's range 0.1–0.2 at both ends.
INERTER_VALUES = (0.1, 0.2)


def inerter_verdict(table: dict[float, Any]) -> Trend:
    """The inerter trend read from an :func:`element_table` over ``0`` and
    :data:`INERTER_VALUES`: at every speed the wobble frequency falls monotonically with b,
    and *every* inerter of the study's range (both ends, not only 0.2 kg·m²: a statement
    about "an inerter (0.1–0.2 kg·m²)" must hold for 0.1 as well) lowers the wobble
    damping ratio and raises the weave damping ratio against no inerter."""
    lowers, destab, weave_up = [], [], []
    for speed, row in table.items():
        f = [row[b]["wobble"][0] for b in (0.0,) + INERTER_VALUES]
        lowers.append(bool(all(later < earlier for earlier, later in zip(f, f[1:]))))
        destab.append(all(row[b]["wobble"][1] < row[0.0]["wobble"][1] for b in INERTER_VALUES))
        weave_up.append(all(row[b]["weave"][1] > row[0.0]["weave"][1] for b in INERTER_VALUES))
    holds = all(lowers) and all(destab) and all(weave_up)
    return Trend("inerter", "an inerter of 0.1–0.2 kg·m² lowers the wobble frequency, destabilises "
                 "wobble and improves weave damping (damping ratios; at 0.1 and at 0.2 kg·m², every "
                 "speed)", bool(holds),
                 {"wobble_frequency_lower": lowers, "wobble_damping_lower": destab,
                  "weave_damping_higher": weave_up, "table": table})


def inerter_trend(sweep: Sequence[Linearised]) -> Trend:
    return inerter_verdict(element_table(sweep, "inerter", (0.0,) + INERTER_VALUES))


def roll_tracks(turning: dict, damper: float = NOMINAL_DAMPER) -> dict[tuple[float, float], dict[str, Any]]:
    """Wobble and weave at every reached (roll, speed), with the nominal damper.

    At each speed the modes are picked by name upright (roll 0) and then followed in roll
    by continuity (the closed-loop eigenvalue nearest the previous one, accepted within
    30 % of its modulus): in a turn, in-plane and out-of-plane motions couple and the
    plant's energy-based names can call the wobble a pitch mode.
    """
    out: dict[tuple[float, float], dict[str, Any]] = {}
    speeds = sorted({v for _, v in turning})
    for v in speeds:
        previous: dict[str, Any] = {}
        for r in sorted(r for r, vv in turning if vv == v):
            lin = turning[(r, v)]
            if isinstance(lin, TrimError):
                out[(r, v)] = None
                previous = {}
                continue
            modes = [m for m in closed_modes(lin, damper=damper) if abs(m.eigenvalue.imag) > 1.0]
            picks = {}
            for name, chooser in (("wobble", T.wobble), ("weave", T.weave)):
                if name not in previous:
                    picks[name] = chooser(modes)
                elif previous[name] is None:
                    picks[name] = None
                else:
                    lam0 = previous[name].eigenvalue
                    near = min(modes, key=lambda m: abs(m.eigenvalue - lam0), default=None)
                    picks[name] = near if near is not None and abs(near.eigenvalue - lam0) < 0.3 * abs(lam0) else None
            out[(r, v)] = picks
            previous = picks
    return out


def roll_damping_table(turning: dict, damper: float = NOMINAL_DAMPER) -> dict[str, Any]:
    """{speed: {roll: (wobble ζ, weave ζ)}} with the nominal damper; unreachable → None."""
    out: dict[float, dict[float, Any]] = {}
    for (roll, speed), picks in sorted(roll_tracks(turning, damper).items(), key=lambda kv: (kv[0][1], kv[0][0])):
        if picks is None:
            out.setdefault(speed, {})[roll] = None
            continue
        out.setdefault(speed, {})[roll] = (_fz(picks["wobble"])[1], _fz(picks["weave"])[1])
    return out


def roll_trends(table: dict[str, Any]) -> list[Trend]:
    speeds = sorted(table)
    high, low = table[speeds[-1]], table[speeds[0]]
    rolls_h = [r for r in sorted(high) if high[r] is not None]
    rolls_l = [r for r in sorted(low) if low[r] is not None]
    weave_h = [high[r][1] for r in rolls_h]
    wobble_h = [high[r][0] for r in rolls_h]
    wobble_l = [low[r][0] for r in rolls_l]
    peak = rolls_h[int(np.nanargmax(wobble_h))] if rolls_h else float("nan")
    return [
        Trend("weave_roll_high_speed", f"at {speeds[-1]:g} m/s larger roll raises weave damping",
              bool(np.all(np.diff(weave_h) > 0)), {"rolls_deg": rolls_h, "weave_damping": weave_h}),
        Trend("wobble_roll_high_speed", f"at {speeds[-1]:g} m/s wobble damping rises with roll up to "
              "about 30 deg (peak in 20–40 deg), then falls",
              bool(20.0 <= peak <= 40.0 and wobble_h[-1] < max(wobble_h) and wobble_h[0] < max(wobble_h)),
              {"rolls_deg": rolls_h, "wobble_damping": wobble_h, "peak_roll_deg": peak}),
        Trend("wobble_roll_low_speed", f"at {speeds[0]:g} m/s wobble damping falls monotonically with roll",
              bool(np.all(np.diff(wobble_l) < 0)), {"rolls_deg": rolls_l, "wobble_damping": wobble_l}),
    ]


def closed_road_gain(model, omega: np.ndarray, damper: float = NOMINAL_DAMPER) -> np.ndarray:
    """|P11/(1 + jω c G)| (rad/m) at ``omega`` (rad/s): road displacement under both
    wheels (rear delayed by wheelbase/speed) to steer angle with the damper ``c``."""
    H = ModelGrid.stack([model]).frequency_response(np.asarray(omega, dtype=float))[0]
    delay = model.wheelbase / model.speed
    p11 = H[:, 1] + np.exp(-1j * omega * delay) * H[:, 2]
    return np.abs(p11 / (1 + 1j * omega * damper * H[:, 0]))


def road_forcing_table(turning: dict, damper: float = NOMINAL_DAMPER, points: int = 200) -> dict[str, Any]:
    """Peak closed-loop |P11| (rad/m, wheelbase filtered) near the weave and the wobble
    frequency (±30 %, ``points`` frequencies on each mode's own band: a fixed grid from
    3.2 rad/s cut off the band of the 3 rad/s low-speed weave) at every reached trim."""
    out: dict[tuple[float, float], Any] = {}
    tracks = roll_tracks(turning, damper)
    for key, lin in turning.items():
        if isinstance(lin, TrimError):
            continue
        peaks = {}
        for name, mode in (("weave", tracks[key]["weave"]), ("wobble", tracks[key]["wobble"])):
            if mode is None:
                peaks[name] = float("nan")
                continue
            f = abs(mode.eigenvalue.imag)
            band = np.linspace(0.7 * f, 1.3 * f, points)
            peaks[name] = float(closed_road_gain(lin.model, band, damper).max())
        out[key] = peaks
    return out


def road_trends(table: dict) -> list[Trend]:
    keys = [k for k in table if k[0] > 0]
    weave = {k: table[k]["weave"] for k in keys if np.isfinite(table[k]["weave"])}
    wobble = {k: table[k]["wobble"] for k in keys if np.isfinite(table[k]["wobble"])}
    rolls = sorted({k[0] for k in weave})
    by_roll = [max(v for k, v in weave.items() if k[0] == r) for r in rolls]
    weave_peak = rolls[int(np.argmax(by_roll))] if rolls else float("nan")
    wob_key = max(wobble, key=wobble.get) if wobble else (float("nan"), float("nan"))
    speeds = sorted({k[1] for k in keys})
    low_speed = speeds[: max(1, len(speeds) // 2)]
    return [
        Trend("weave_road_forcing", "weave's road-forcing vulnerability peaks at intermediate roll "
              "(about 15 deg: peak in 10–20 deg)", bool(10.0 <= weave_peak <= 20.0),
              {"rolls_deg": rolls, "peak_gain_by_roll": by_roll, "peak_roll_deg": weave_peak}),
        Trend("wobble_road_forcing", "wobble's road-forcing vulnerability peaks at low speed and high roll "
              "(worst trim in the lower half of the speeds and at 30 deg or more)",
              bool(wob_key[1] in low_speed and wob_key[0] >= 30.0),
              {"worst_roll_deg": wob_key[0], "worst_speed": wob_key[1],
               "worst_gain": wobble.get(wob_key, float("nan"))}),
    ]


def all_trends(evaluator: PlantEvaluator, sweep: Sequence[Linearised] | None = None,
               rolls: Sequence[float] = ROLLS, roll_speeds: Sequence[float] = ROLL_SPEEDS) -> list[Trend]:
    """Every trend of the study's list for one plant."""
    sweep = evaluator.straight(TREND_SPEEDS) if sweep is None else sweep
    turning = evaluator.turning(rolls, roll_speeds)
    unreachable = sorted(k for k, v in turning.items() if isinstance(v, TrimError))
    trends = [damper_trend(sweep), spring_trend(sweep), inerter_trend(sweep)]
    trends += roll_trends(roll_damping_table(turning))
    trends += road_trends(road_forcing_table(turning))
    for t in trends:
        t.numbers["unreachable_trims"] = unreachable
    return trends
