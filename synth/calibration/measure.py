"""Measure every calibration target (docs/problem.md) on one parameter set.

:data:`TARGETS` lists the numeric targets (docs/problem.md, "Published characteristics"): a value
or a band, and the tolerance that makes a residual of 1 (the published tolerance where
it gives one, e.g. 3 % for A and C, 3 m/s for the wobble onset, 15 % for the damper's
position; for "about"/"near" values the tolerance is stated in the table).  :func:`measure`
evaluates them on straight-running sweeps (5–85 m/s), the 75 m/s loop sG(jω) and, for
the feasibility targets, closed loops with the nominal damper on a representative subset
of Ω (:data:`FEASIBILITY_ROLLS` × :data:`FEASIBILITY_SPEEDS`; the report repeats the
check on the full shipped grid, :func:`feasibility_of_models`);
:mod:`synth.calibration.trends` adds the qualitative trends.

Feasibility targets (docs/problem.md): "Nominal steering damper: 6.944 N·m·s/rad", "−1/6.944 = −0.144
lies roughly midway between A and C. Too little damping: wobble unstable; too much: weave
unstable" and "A conventional steering damper damps wobble but destabilises weave, so only
a narrow band of damper values is safe", with the hard stability constraint "every
closed-loop eigenvalue with |Im λ| > 1 rad/s lies in the open left half-plane, at every
point of Ω" (which the study's optimised damper SC-1 met; "The rider upper-body mode,
unstable at low speed ... must therefore be stabilised").  Hence: with the nominal damper
the closed loop is stable at every point of Ω (:data:`OSCILLATORY` threshold), and the
band of damper values that stabilises every point of Ω contains 6.944.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from synth.calibration import targets as T
from synth.calibration.damper import DamperLoop
from synth.calibration.linear_models import Linearised, PlantEvaluator
from synth.errors import TrimError

#: Nominal steering damper of the study (N·m·s/rad).
NOMINAL_DAMPER = 6.944
#: Straight-running sweep of the study (m/s).
SWEEP_SPEEDS = tuple(float(v) for v in np.arange(5.0, 85.1, 2.5))
#: Coarser sweep used inside the optimiser (m/s).
FIT_SPEEDS = tuple(float(v) for v in np.arange(5.0, 85.1, 5.0))
NYQUIST_SPEED = 75.0
#: Representative subset of Ω for the feasibility targets inside the fit (deg, m/s): low
#: speed (upper-body/weave), high speed (weave, wobble), small and large roll.
FEASIBILITY_ROLLS = (0.0, 9.0, 21.0, 33.0, 45.0)
FEASIBILITY_SPEEDS = (7.0, 9.0, 13.0, 25.0, 45.0, 75.0)
#: |Im λ| above which a closed-loop eigenvalue must be stable (rad/s, docs/problem.md).
OSCILLATORY = 1.0
#: Damper values scanned for the stabilising band (N·m·s/rad), refined by bisection.
BAND_DAMPERS = tuple(float(c) for c in np.geomspace(0.25, 80.0, 48))
#: Stability margin the fit asks of the subset (1/s), so that the finer full grid of Ω
#: between the subset's points is stable too (the target itself is Re λ < 0).
FEASIBILITY_MARGIN = 0.05


@dataclass(frozen=True)
class Target:
    """A numeric target: ``value`` or a ``band`` (lo, hi), and the ``tolerance`` (same
    unit) giving a residual of 1."""

    name: str
    description: str
    unit: str
    tolerance: float
    value: float | None = None
    band: tuple[float, float] | None = None

    def residual(self, measured: float) -> float:
        """Signed scaled error; a missing measurement (NaN) costs 3 tolerances."""
        if measured is None or not math.isfinite(measured):
            return 3.0
        if self.band is not None:
            lo, hi = self.band
            excess = measured - hi if measured > hi else (measured - lo if measured < lo else 0.0)
            return excess / self.tolerance
        return (measured - self.value) / self.tolerance

    def met(self, measured: float) -> bool:
        """Met only inside the band (issue 18's decision 4): ``lo ≤ measured ≤ hi`` for a band
        target (strictly on the side of an infinite band, so the stability targets are
        hard: Re λ < 0, not ≤ one tolerance above it), ``|measured − value| ≤ tolerance``
        for a value target (its band is value ± tolerance)."""
        if measured is None or not math.isfinite(measured):
            return False
        if self.band is not None:
            lo, hi = self.band
            above = measured > lo if math.isinf(hi) else measured >= lo
            below = measured < hi if math.isinf(lo) else measured <= hi
            return bool(above and below)
        return abs(measured - self.value) <= self.tolerance

    def describe_target(self) -> str:
        if self.band is not None:
            return f"{self.band[0]:g}–{self.band[1]:g} {self.unit} (±{self.tolerance:g})"
        return f"{self.value:g} ± {self.tolerance:g} {self.unit}"


TARGETS = (
    Target("wobble_frequency_min", "lowest wobble frequency, straight, no damper, 5–85 m/s",
           "rad/s", 1.0, band=(47.0, 57.0)),
    Target("wobble_frequency_max", "highest wobble frequency, straight, no damper, 5–85 m/s",
           "rad/s", 1.0, band=(47.0, 57.0)),
    Target("wobble_onset_speed", "speed where wobble goes unstable (no damper)", "m/s", 3.0, value=25.0),
    Target("wobble_unstable_share_above_onset", "share of sweep speeds above the onset with wobble unstable",
           "-", 0.1, value=1.0),
    Target("weave_frequency_low", "weave frequency at 5 m/s ('about 10')", "rad/s", 2.0, value=10.0),
    Target("weave_frequency_high", "weave frequency at 85 m/s ('about 28')", "rad/s", 2.0, value=28.0),
    Target("A_frequency", "negative-real-axis crossing A of sG(jω) at 75 m/s (3 %)", "rad/s",
           0.03 * 47.6, value=47.6),
    Target("C_frequency", "negative-real-axis crossing C of sG(jω) at 75 m/s (3 %)", "rad/s",
           0.03 * 28.4, value=28.4),
    Target("B_cusp_frequency", "cusp B of sG(jω) at 75 m/s ('near', 5 %)", "rad/s", 0.05 * 33.8, value=33.8),
    Target("damper_position", "(−1/6.944 − midpoint of A, C)/|midpoint| (15 %)", "-", 0.15, value=0.0),
    Target("upper_body_real_part_low_speed", "Re λ of the rider upper-body mode at 5 m/s (unstable: > 0)",
           "1/s", 0.1, band=(0.0, math.inf)),
    Target("nominal_damper_abscissa", "largest Re λ (|Im λ| > 1 rad/s) of the closed loop with the nominal "
           "damper 6.944 over Ω (fit: the subset; report: the shipped grid); stable: < 0", "1/s", 0.1,
           band=(-math.inf, 0.0)),
    # the study's damper-only results (its Tables 3-5, row SC-1), measured on the
    # shipped grid over Ω by synth.calibration.damper (σ = 1e-3); tolerances = "done when"
    Target("damper_band_low", "lower end of the stable damper band over Ω (study 6.1328, 5 %)",
           "N·m·s/rad", 0.05 * 6.1328, value=6.1328),
    Target("damper_band_high", "upper end of the stable damper band over Ω (study 9.1992, 5 %)",
           "N·m·s/rad", 0.05 * 9.1992, value=9.1992),
    Target("damper_low_edge_is_wobble", "mode unstable just below the band is wobble (1 = yes)", "-", 0.5,
           value=1.0),
    Target("damper_low_edge_roll", "roll of the lower band edge's trim (study 45, 2 steps)", "deg", 6.0,
           value=45.0),
    Target("damper_low_edge_speed", "speed of the lower band edge's trim (study 11, 2 steps)", "m/s", 4.0,
           value=11.0),
    Target("damper_low_edge_frequency", "frequency of the lower edge's mode (study 54.40, 10 %)", "rad/s",
           5.44, value=54.40),
    Target("damper_high_edge_is_weave", "mode unstable just above the band is weave (1 = yes)", "-", 0.5,
           value=1.0),
    Target("damper_high_edge_roll", "roll of the upper band edge's trim (study 0, 2 steps)", "deg", 6.0,
           value=0.0),
    Target("damper_high_edge_speed", "speed of the upper band edge's trim (study 75, 2 steps)", "m/s", 4.0,
           value=75.0),
    Target("damper_high_edge_frequency", "frequency of the upper edge's mode (study 28.36, 10 %)", "rad/s",
           2.836, value=28.36),
    Target("damper_jt_optimum_c", "J_t-optimal damper (study 7.2526, 10 %)", "N·m·s/rad", 0.72526,
           value=7.2526),
    Target("damper_jt_optimum_J", "J_t at the optimal damper (study 112.99, 25 %)", "-", 28.25, value=112.99),
    Target("damper_jt_worst_roll", "roll of J_t's worst trim (study 45; high roll: ≥ 39)", "deg", 6.0,
           value=45.0),
    Target("damper_jt_worst_speed", "speed of J_t's worst trim (study 11; ≤ 15)", "m/s", 4.0, value=11.0),
    Target("damper_jf_optimum_c", "J_f-optimal damper (study 8.0695, 10 %)", "N·m·s/rad", 0.80695,
           value=8.0695),
    Target("damper_jf_optimum_J", "J_f at the optimal damper (study 109.84, 25 %)", "-", 27.46, value=109.84),
    Target("damper_jf_worst_roll", "roll of J_f's worst trim (study 45; high roll: ≥ 39)", "deg", 6.0,
           value=45.0),
    Target("damper_jf_worst_speed", "speed of J_f's worst trim (study 9; ≤ 15 m/s)", "m/s", 6.0, value=9.0),
    Target("C_value", "C on the negative real axis at 75 m/s: −1/9.1992 (study's weave edge, 10 %)", "-",
           0.0109, value=-1.0 / 9.1992),
    Target("A_value", "A on the negative real axis at 75 m/s: near −0.18 (wobble boundary c ≈ 5.6, 15 %)",
           "-", 0.027, value=-0.18),
    Target("upper_body_crossing_frequency", "frequency where the upper-body mode crosses the imaginary axis "
           "('near 2.5', 20 %)", "rad/s", 0.5, value=2.5),
)
TARGET_BY_NAME = {t.name: t for t in TARGETS}


@dataclass
class Measurement:
    """Measured target values plus the tracks they came from (for plots and the report)."""

    values: dict[str, float]
    speeds: np.ndarray
    wobble: np.ndarray
    weave: np.ndarray
    upper_body: np.ndarray
    crossings: list = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    def residuals(self) -> np.ndarray:
        return np.array([t.residual(self.values.get(t.name, float("nan"))) for t in TARGETS])


def _finite(x: complex) -> bool:
    return bool(np.isfinite(x.real))


def sweep_values(speeds: Sequence[float], sweep: Sequence[Linearised]) -> dict[str, Any]:
    """Wobble, weave and upper-body tracks and their target values from a sweep."""
    modes = [s.modes for s in sweep]
    wob, wea, ub = T.track(modes, T.wobble), T.track(modes, T.weave), T.track(modes, T.upper_body)
    v = np.asarray(speeds, dtype=float)
    freq = np.abs(wob.imag)
    ups = [c for c in T.stability_crossings(v, wob) if not c.unstable_below]
    onset = min(c.speed for c in ups) if ups else float("nan")
    above = v > onset if math.isfinite(onset) else np.zeros_like(v, dtype=bool)
    share = float(np.mean(wob.real[above] > 0)) if above.any() else float("nan")
    up_cross = [c for c in T.stability_crossings(v, ub) if c.unstable_below]
    crossings = {"wobble_onset": min(ups, key=lambda c: c.speed) if ups else None,
                 "upper_body": up_cross[0] if up_cross else None}
    values = {
        "wobble_frequency_min": float(np.nanmin(freq)) if np.isfinite(freq).any() else float("nan"),
        "wobble_frequency_max": float(np.nanmax(freq)) if np.isfinite(freq).any() else float("nan"),
        "wobble_onset_speed": onset,
        "wobble_unstable_share_above_onset": share,
        "weave_frequency_low": float(abs(wea[0].imag)) if _finite(wea[0]) else float("nan"),
        "weave_frequency_high": float(abs(wea[-1].imag)) if _finite(wea[-1]) else float("nan"),
        "upper_body_real_part_low_speed": float(ub[0].real) if _finite(ub[0]) else float("nan"),
        "upper_body_crossing_frequency": up_cross[0].frequency if up_cross else float("nan"),
        "upper_body_crossing_speed": up_cross[0].speed if up_cross else float("nan"),
        # 1: the weave pick at the lowest speed is the upper-body pick, so one eigenvalue
        # carries both the "about 10 rad/s" weave target and the "near 2.5 rad/s" crossing
        "weave_low_is_upper_body_mode": float(_finite(wea[0]) and _finite(ub[0]) and wea[0] == ub[0]),
    }
    return {"values": values, "wobble": wob, "weave": wea, "upper_body": ub, "crossings": crossings}


def refine_sweep_crossings(evaluator: PlantEvaluator, speeds: Sequence[float],
                           sv: dict[str, Any]) -> dict[str, float]:
    """The wobble onset and the upper-body crossing of :func:`sweep_values` (linear
    interpolation between sweep speeds) refined on straight trims between the two sweep
    speeds around each (:func:`synth.calibration.targets.refine_crossing`, 1e-3 m/s)."""
    v = np.asarray(speeds, dtype=float)
    out: dict[str, float] = {}
    for key, chooser in (("wobble_onset", T.wobble), ("upper_body", T.upper_body)):
        c = sv["crossings"][key]
        if c is None:
            continue
        i = int(np.clip(np.searchsorted(v, c.speed), 1, len(v) - 1))

        def eigenvalue_at(speed: float, chooser=chooser) -> complex:
            mode = chooser(evaluator.straight([speed])[0].modes)
            return complex(np.nan, np.nan) if mode is None else complex(mode.eigenvalue)

        r = T.refine_crossing(eigenvalue_at, c, (float(v[i - 1]), float(v[i])))
        if key == "wobble_onset":
            out["wobble_onset_speed"] = r.speed
        else:
            out["upper_body_crossing_frequency"] = r.frequency
            out["upper_body_crossing_speed"] = r.speed
    return out


def nyquist_values(lin: Linearised, damper: float = NOMINAL_DAMPER,
                   omega: np.ndarray | None = None) -> dict[str, Any]:
    """A, C, the cusp B and the damper's position from sG(jω) of one straight model."""
    omega = np.linspace(5.0, 150.0, 3000) if omega is None else omega
    fun = lambda w: T.loop_response(lin.model, w)  # noqa: E731
    crossings = T.classify_crossings(lin.model, T.negative_real_crossings(fun, omega), lin.namer)
    A, C = T.points_A_and_C(crossings)
    band = (C.omega if C else 15.0, A.omega if A else 60.0)
    cusp = T.cusp_frequency(fun, band) if band[1] > band[0] else float("nan")
    position = T.damper_position(damper, A.value, C.value) if (A and C) else float("nan")
    values = {
        "A_frequency": A.omega if A else float("nan"), "A_value": A.value if A else float("nan"),
        "C_frequency": C.omega if C else float("nan"), "C_value": C.value if C else float("nan"),
        "B_cusp_frequency": cusp, "damper_position": position,
    }
    return {"values": values, "crossings": crossings}


def oscillatory_abscissa(model, damper: float) -> float:
    """Largest Re λ (1/s) over the closed-loop eigenvalues with |Im λ| > :data:`OSCILLATORY`
    under the damper ``damper`` (N·m·s/rad); −inf if there is none."""
    lam = np.linalg.eigvals(T.closed_loop_matrix(model, damper=damper))
    lam = lam[np.abs(lam.imag) > OSCILLATORY]
    return float(lam.real.max()) if lam.size else -math.inf


def damper_band(models: Sequence, nominal: float = NOMINAL_DAMPER,
                dampers: Sequence[float] = BAND_DAMPERS) -> tuple[float, float]:
    """The interval of dampers (N·m·s/rad) for which the stability rule holds at every
    model (:mod:`synth.design.stability_rule`, through :class:`synth.calibration.damper.
    DamperLoop`): the stable interval of the scan :data:`BAND_DAMPERS` containing
    ``nominal`` or, if ``nominal`` fails the rule, the stable interval nearest to it; ends
    refined by bisection (1e-4 relative); an end at the scan's limit is reported as that
    limit.  (NaN, NaN) if no scanned damper satisfies the rule at every model."""
    loop = DamperLoop(models, [(0.0, 0.0)] * len(models))

    def _stable(x: float) -> bool:
        return loop.rule_margin(x)[0] >= 0.0

    c = np.array(sorted(set(dampers) | {float(nominal)}))
    stable = np.array([_stable(x) for x in c])
    if not stable.any():
        return float("nan"), float("nan")
    runs, i = [], 0
    while i < len(c):
        if stable[i]:
            j = i
            while j + 1 < len(c) and stable[j + 1]:
                j += 1
            runs.append((i, j))
            i = j + 1
        else:
            i += 1
    k = int(np.argmin(np.abs(c - nominal)))
    i0, j0 = min(runs, key=lambda r: 0 if r[0] <= k <= r[1] else min(abs(c[r[0]] - nominal), abs(c[r[1]] - nominal)))

    def edge(inside: float, outside: float) -> float:
        while abs(outside - inside) > 1e-4 * inside:
            mid = math.sqrt(inside * outside)
            if _stable(mid):
                inside = mid
            else:
                outside = mid
        return inside

    lo = c[i0] if i0 == 0 else edge(c[i0], c[i0 - 1])
    hi = c[j0] if j0 == len(c) - 1 else edge(c[j0], c[j0 + 1])
    return float(lo), float(hi)


def feasibility_of_models(models: Sequence, keys: Sequence[tuple[float, float]],
                          damper: float = NOMINAL_DAMPER) -> dict[str, Any]:
    """Feasibility values of a set of linear models at (roll deg, speed m/s) ``keys``:
    the closed-loop abscissa with ``damper`` at each, its worst point and the band."""
    abscissae = np.array([oscillatory_abscissa(m, damper) for m in models])
    worst = int(np.argmax(abscissae)) if len(models) else -1
    lo, hi = damper_band(models, damper) if len(models) else (float("nan"), float("nan"))
    return {"abscissae": abscissae, "keys": [tuple(map(float, k)) for k in keys],
            "values": {"nominal_damper_abscissa": float(abscissae[worst]) if len(models) else float("nan"),
                       "damper_band_low": lo, "damper_band_high": hi,
                       "worst_roll_deg": keys[worst][0] if len(models) else float("nan"),
                       "worst_speed": keys[worst][1] if len(models) else float("nan")}}


def feasibility_values(evaluator: PlantEvaluator, rolls: Sequence[float] = FEASIBILITY_ROLLS,
                       speeds: Sequence[float] = FEASIBILITY_SPEEDS) -> dict[str, Any]:
    """:func:`feasibility_of_models` on trims at ``rolls`` × ``speeds`` (unreachable trims
    are left out and counted)."""

    turning = evaluator.turning(rolls, speeds)
    keys = sorted(k for k, v in turning.items() if not isinstance(v, TrimError))
    out = feasibility_of_models([turning[k].model for k in keys], keys)
    out["unreachable"] = sorted(k for k, v in turning.items() if isinstance(v, TrimError))
    return out


def measure(evaluator: PlantEvaluator, speeds: Sequence[float] = SWEEP_SPEEDS,
            feasibility: bool = True) -> Measurement:
    """Every numeric target of :data:`TARGETS` for one plant (``feasibility=False``
    skips the turning trims of the feasibility targets: they stay NaN)."""
    speeds = tuple(float(v) for v in speeds)
    sweep = evaluator.straight(speeds)
    sv = sweep_values(speeds, sweep)
    sv["values"].update(refine_sweep_crossings(evaluator, speeds, sv))
    at75 = sweep[speeds.index(NYQUIST_SPEED)] if NYQUIST_SPEED in speeds else evaluator.straight([NYQUIST_SPEED])[0]
    nv = nyquist_values(at75)
    values = {**sv["values"], **nv["values"]}
    extra: dict[str, Any] = {"sweep": sweep}
    if feasibility:
        fv = feasibility_values(evaluator)
        values.update(fv["values"])
        extra["feasibility"] = fv
    return Measurement(values=values, speeds=np.array(speeds), wobble=sv["wobble"], weave=sv["weave"],
                       upper_body=sv["upper_body"], crossings=nv["crossings"], extra=extra)


def _hinge(x: float) -> float:
    return max(0.0, x)


def _nearest_finite(track: np.ndarray, index: int) -> complex:
    """The track's value at ``index`` or, if it is NaN there, at the nearest finite index."""
    finite = np.nonzero(np.isfinite(track.real))[0]
    if finite.size == 0:
        return complex(np.nan, np.nan)
    return complex(track[finite[np.argmin(np.abs(finite - index))]])


def fit_residuals(m: Measurement) -> np.ndarray:
    """Residuals the optimiser minimises: the same published statements as :data:`TARGETS`,
    written so that they stay informative where a target cannot be measured yet.

    * wobble frequency in 47–57 rad/s and wobble stable below 25 m/s, unstable above,
      at every sweep speed (hinges, each weighted 1/√n so a whole sweep counts like one
      target; tolerance 1 rad/s and 0.5 1/s, and a 3 m/s dead band around 25 m/s);
    * the wobble onset speed itself (25 ± 3 m/s, the measured target value: refined
      between sweep speeds by :func:`measure`) where the sweep has one (the hinges above carry the information where it does not);
    * weave frequency about 10 rad/s at the lowest and 28 rad/s at the highest speed;
    * A and C frequencies (3 %), the cusp (5 %) and the damper's position (15 %); while
      A or C does not exist their frequency is replaced by that of the wobble or weave
      mode at 75 m/s (each crossing lies at its mode's frequency when that mode is
      marginal), and the damper position by a 3-tolerance penalty;
    * the upper-body mode unstable at the lowest speed and crossing at 2.5 rad/s (its
      frequency at the lowest speed when it does not cross);
    * feasibility: at every point of the subset of Ω, the closed loop with the nominal
      damper has its oscillatory abscissa below −:data:`FEASIBILITY_MARGIN` (hinge,
      tolerance 0.1 1/s, weight 1 per point: the constraint is hard); an unreachable
      trim costs nothing here (the artefact lists it), an unmeasured subset 3 per point.
      (The band targets follow: a stable nominal damper lies inside the band.)
    """
    v = m.speeds
    n = len(v)
    w = 1.0 / np.sqrt(n)
    wob, wea, ub = m.wobble, m.weave, m.upper_body
    r: list[float] = []
    for i in range(n):
        lam = _nearest_finite(wob, i)
        f = abs(lam.imag)
        r.append(w * (_hinge(47.0 - f) + _hinge(f - 57.0)) / 1.0)
        if v[i] <= 22.0:
            r.append(w * _hinge(lam.real) / 0.5)
        elif v[i] >= 28.0:
            r.append(w * _hinge(-lam.real) / 0.5)
    onset = m.values.get("wobble_onset_speed", float("nan"))
    r.append((onset - 25.0) / 3.0 if math.isfinite(onset) else 0.0)
    r.append((abs(_nearest_finite(wea, 0).imag) - 10.0) / 2.0)
    r.append((abs(_nearest_finite(wea, n - 1).imag) - 28.0) / 2.0)
    i75 = int(np.argmin(np.abs(v - NYQUIST_SPEED)))
    vals = m.values
    a = vals.get("A_frequency", np.nan)
    c = vals.get("C_frequency", np.nan)
    a = a if np.isfinite(a) else abs(_nearest_finite(wob, i75).imag)
    c = c if np.isfinite(c) else abs(_nearest_finite(wea, i75).imag)
    r.append((a - 47.6) / (0.03 * 47.6))
    r.append((c - 28.4) / (0.03 * 28.4))
    b = vals.get("B_cusp_frequency", np.nan)
    r.append((b - 33.8) / (0.05 * 33.8) if np.isfinite(b) else 3.0)
    d = vals.get("damper_position", np.nan)
    r.append(d / 0.15 if np.isfinite(d) else 3.0)
    lam0 = _nearest_finite(ub, 0)
    r.append(_hinge(-lam0.real) / 0.1 if np.isfinite(lam0.real) else 3.0)
    uc = vals.get("upper_body_crossing_frequency", np.nan)
    uc = uc if np.isfinite(uc) else abs(lam0.imag)
    r.append((uc - 2.5) / 0.5 if np.isfinite(uc) else 3.0)
    r.extend(feasibility_residuals(m))
    return np.nan_to_num(np.array(r), nan=3.0)


FEASIBILITY_COUNT = len(FEASIBILITY_ROLLS) * len(FEASIBILITY_SPEEDS)


def feasibility_residuals(m: Measurement) -> list[float]:
    """One hinge residual per point of the feasibility subset (see :func:`fit_residuals`)."""
    fv = m.extra.get("feasibility")
    if fv is None:
        return [3.0] * FEASIBILITY_COUNT
    by_key = dict(zip(fv["keys"], fv["abscissae"]))
    out = []
    for v in FEASIBILITY_SPEEDS:
        for roll in FEASIBILITY_ROLLS:
            a = by_key.get((float(roll), float(v)))
            out.append(0.0 if a is None else _hinge(a + FEASIBILITY_MARGIN) / 0.1)
    return out
