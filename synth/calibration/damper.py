"""The pure steering damper Y = c on a set of trims: its stable band and its optima.

The study's damper-only results (docs/problem.md, "The study's damper-only results"; its Tables 3–5
row SC-1) are calibration targets; this module measures the same quantities on our plant:

* the **stable band** of c: the interval containing the nominal damper 6.944 in which the
  stability rule holds at every trim (both clauses, the one implementation of
  :mod:`synth.design.stability_rule`: (a) Re λ ≤ −σ for |Im λ| > 1 rad/s, (b) slow modes
  within max(0, ρ_nom) + τ of the nominal damper's); each end is found by bisection
  (brentq, 1e-6 absolute) on the rule's smallest margin, and its *edge* is the trim,
  eigenvalue, frequency and clause that fail just outside it (named by frequency:
  ``wobble`` above :data:`WOBBLE_MIN` rad/s, ``weave`` between :data:`WEAVE_MIN` and it,
  ``low-speed weave/upper body`` below);
* the margin of clause (b) at the band's ends is reported (``rule_b_margin``);
* the **J_t optimum**: min over c of max over trims and modes with Im λ > 4 rad/s of
  tan φ = Im λ/(−Re λ) (a 1-D problem: a scan of the band and a bounded scalar
  minimisation around the best scan point, 1e-6 in c);
* the **J_f optimum**: min over c of max over trims and the 100 design frequencies of
  max(|P11/(1 + jω c G)|, γ/|1 + jω c G|), γ = 16, wheelbase filtering (docs/problem.md), likewise.

The closed loops are formed here from the linear models (a pure damper needs no network
algebra); the verdict is the rule's own (:func:`synth.design.stability_rule.model_margins`);
``tests/calibration/test_damper.py`` cross-checks the whole against ``synth.design``.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from synth.calibration import targets as T
from synth.design.stability_rule import (
    DEFAULT_RULE, StabilityRule, mode_margins, nominal_slow_real_parts,
    slow_bounds_from_reference,
)
from synth.lti import FrequencyResponseSet, design_frequencies

SIGMA = DEFAULT_RULE.sigma      # rule (a) margin, 1/s (the rule's setting)
TAU = DEFAULT_RULE.tau          # rule (b) allowance, 1/s
OSCILLATORY = DEFAULT_RULE.cutoff
JT_THRESHOLD = 4.0    # J_t considers modes with Im λ above this, rad/s
GAMMA = 16.0          # J_f's Nyquist-distance weight (docs/problem.md)
NOMINAL = DEFAULT_RULE.nominal_damper
WOBBLE_MIN = 35.0     # rad/s: above this an edge mode is called wobble
WEAVE_MIN = 5.0       # rad/s: below this it is the low-speed weave / upper-body mode


#: The study's damper-only results (its Tables 3–5, row SC-1; released as
#: calibration targets): band ends (N·m·s/rad) and their edges, the J_t and J_f optima.
STUDY = {
    "band_low": 6.1328, "band_high": 9.1992,
    "low_edge": {"mode": "wobble", "roll_deg": 45.0, "speed": 11.0, "omega": 54.40},
    "high_edge": {"mode": "weave", "roll_deg": 0.0, "speed": 75.0, "omega": 28.36},
    "jt": {"c": 7.2526, "J": 112.99, "roll_deg": 45.0, "speed": 11.0, "omega": 54.56,
           "mode": "wobble"},
    "jf": {"c": 8.0695, "J": 109.84, "roll_deg": 45.0, "speed": 9.0, "omega": 52.97},
}


def study_vs_ours(ch: dict[str, Any]) -> list[list[Any]]:
    """Rows [quantity, study, ours, relative error (%)] of :func:`characteristics` against
    :data:`STUDY` (trims as "(roll deg, speed m/s)" text, errors of numbers only)."""
    def err(ours, study):
        return None if ours is None or not math.isfinite(ours) else 100 * (ours - study) / study

    def trim(d):
        return None if not d else f"{d.get('mode', '')} ({d['roll_deg']:g} deg, {d['speed']:g} m/s)".strip()

    b = ch["band"]
    jt, jf = as_the_study_reports(ch.get("jt")) or {}, as_the_study_reports(ch.get("jf")) or {}
    rows = [["stable band, low end (N·m·s/rad)", STUDY["band_low"], b["low"],
             err(b["low"], STUDY["band_low"])],
            ["stable band, high end (N·m·s/rad)", STUDY["band_high"], b["high"],
             err(b["high"], STUDY["band_high"])]]
    for end in ("low", "high"):
        e, st = b.get(end + "_edge"), STUDY[end + "_edge"]
        rows.append([f"{end} edge: mode and trim", trim(st), trim(e), None])
        rows.append([f"{end} edge: frequency (rad/s)", st["omega"], e["omega"] if e else None,
                     err(e["omega"], st["omega"]) if e else None])
    for key, name in (("jt", "J_t"), ("jf", "J_f")):
        r, st = (jt, STUDY["jt"]) if key == "jt" else (jf, STUDY["jf"])
        rows += [[f"{name}-optimal damper c (N·m·s/rad)", st["c"], r.get("c"),
                  err(r.get("c"), st["c"]) if r else None],
                 [f"{name} at its optimum", st["J"], r.get("J"),
                  err(r.get("J"), st["J"]) if r else None],
                 [f"{name} optimum: worst trim", trim(st), trim(r) if r else None, None]]
        ties = "; ".join(trim(t) for t in r.get("ties", []))
        if ties:
            rows.append([f"{name} optimum: tied trims (within {TIE_RTOL:g})", None, ties, None])
    return rows


def mode_name(omega: float) -> str:
    if omega > WOBBLE_MIN:
        return "wobble"
    return "weave" if omega > WEAVE_MIN else "low-speed weave/upper body"


class DamperLoop:
    """Closed loops T = −c sδ of a list of linear models (batched eigenvalues)."""

    def __init__(self, models: Sequence, keys: Sequence[tuple[float, float]],
                 rule: StabilityRule = DEFAULT_RULE):
        self.keys = [tuple(map(float, k)) for k in keys]
        self.rule = rule
        A, b, ca = [], [], []
        for m in models:
            Am, bm, cm = T.steer_maps(m)
            A.append(Am)
            b.append(bm)
            ca.append(cm @ Am)
        self.A, self.b, self.ca = np.array(A), np.array(b), np.array(ca)
        self.models = list(models)
        self.slow_bound = slow_bounds_from_reference(
            nominal_slow_real_parts(self.eigenvalues(rule.nominal_damper), rule), rule)

    def eigenvalues(self, c: float) -> np.ndarray:
        return np.linalg.eigvals(self.A - c * self.b[:, :, None] * self.ca[:, None, :])

    def abscissa(self, c: float) -> tuple[float, int, complex]:
        """Largest Re λ over |Im λ| > 1 rad/s, its trim index and eigenvalue."""
        ev = self.eigenvalues(c)
        re = np.where(np.abs(ev.imag) > OSCILLATORY, ev.real, -np.inf)
        i, j = np.unravel_index(int(np.argmax(re)), re.shape)
        return float(re[i, j]), int(i), complex(ev[i, j])

    def rule_margin(self, c: float) -> tuple[float, int, complex]:
        """The stability rule's smallest margin (1/s, ≥ 0: admissible), its trim index and
        eigenvalue, under the damper c."""
        ev = self.eigenvalues(c)
        m = mode_margins(ev, self.slow_bound, self.rule)
        i, j = np.unravel_index(int(np.argmin(m)), m.shape)
        return float(m[i, j]), int(i), complex(ev[i, j])

    def slow_abscissae(self, c: float) -> np.ndarray:
        """Per trim, the largest Re λ over |Im λ| ≤ 1 rad/s (rule (b))."""
        ev = self.eigenvalues(c)
        return np.where(np.abs(ev.imag) <= OSCILLATORY, ev.real, -np.inf).max(axis=1)

    def jt(self, c: float) -> tuple[float, int, complex]:
        ev = self.eigenvalues(c)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(ev.real < 0, ev.imag / -ev.real, np.inf)
        t = np.where(ev.imag > JT_THRESHOLD, t, -np.inf)
        i, j = np.unravel_index(int(np.argmax(t)), t.shape)
        return float(t[i, j]), int(i), complex(ev[i, j])


def _argmin_1d(f, lo: float, hi: float, n: int = 41) -> float:
    cs = np.linspace(lo, hi, n)
    vals = [f(c) for c in cs]
    k = int(np.argmin(vals))
    a, b = cs[max(k - 1, 0)], cs[min(k + 1, n - 1)]
    r = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": 1e-6})
    return float(r.x) if r.fun <= vals[k] else float(cs[k])


def band(loop: DamperLoop, nominal: float = NOMINAL,
         lo: float = 0.2, hi: float = 80.0) -> dict[str, Any]:
    """The stable band containing ``nominal`` (or the stable interval nearest it): the
    dampers for which the stability rule (``loop.rule``) holds at every trim."""
    f = lambda c: -loop.rule_margin(c)[0]  # noqa: E731   (≤ 0: the rule holds)
    cs = np.unique(np.concatenate([np.geomspace(lo, hi, 60), [nominal]]))
    stable = np.array([f(c) <= 0 for c in cs])
    out: dict[str, Any] = {"sigma": loop.rule.sigma, "tau": loop.rule.tau}
    if not stable.any():
        return {**out, "low": math.nan, "high": math.nan}
    k = int(np.argmin(np.where(stable, np.abs(np.log(cs / nominal)), np.inf)))
    i = j = k
    while i > 0 and stable[i - 1]:
        i -= 1
    while j < len(cs) - 1 and stable[j + 1]:
        j += 1
    for name, inside, outside, step in (("low", i, i - 1, 0.999), ("high", j, j + 1, 1.001)):
        if outside < 0 or outside >= len(cs):
            out[name] = float(cs[inside])
            out[name + "_edge"] = None
            continue
        c = brentq(f, cs[outside], cs[inside], xtol=1e-6)
        _, m, lam = loop.rule_margin(c * step)
        roll, speed = loop.keys[m]
        out[name] = float(c)
        out[name + "_edge"] = {"roll_deg": roll, "speed": speed, "omega": abs(lam.imag),
                               "mode": mode_name(abs(lam.imag)),
                               "clause": "a" if abs(lam.imag) > loop.rule.cutoff else "b"}
    # clause (b)'s own margin at both ends (the slow modes against the nominal damper's)
    out["rule_b_margin"] = float(min((loop.slow_bound - loop.slow_abscissae(out[e])).min()
                                     for e in ("low", "high")))
    return out


#: Relative distance in tan φ within which other trims are listed as ties of the J_t
#: optimum (a minimax optimum of a 1-D problem has two active trims: the study's "weave
#: similarly lightly damped" to the 0.009 wobble).
TIE_RTOL = 2e-3


def jt_optimum(loop: DamperLoop, lo: float, hi: float) -> dict[str, Any]:
    c = _argmin_1d(lambda x: loop.jt(x)[0], lo, hi)
    J, m, lam = loop.jt(c)
    roll, speed = loop.keys[m]
    ev = loop.eigenvalues(c)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(ev.real < 0, ev.imag / -ev.real, np.inf)
    t = np.where(ev.imag > JT_THRESHOLD, t, -np.inf)
    per = t.max(axis=1)
    ties = []
    for i in np.flatnonzero(per >= J * (1 - TIE_RTOL)):
        if i == m:
            continue
        w = float(ev[i, int(np.argmax(t[i]))].imag)
        ties.append({"roll_deg": loop.keys[i][0], "speed": loop.keys[i][1], "omega": w,
                     "mode": mode_name(w), "J": float(per[i])})
    return {"c": c, "J": J, "zeta": -lam.real / abs(lam), "roll_deg": roll, "speed": speed,
            "omega": lam.imag, "mode": mode_name(lam.imag), "ties": ties}


def jf_per_frequency(fr, c: float, gamma: float = GAMMA) -> np.ndarray:
    """J_f's integrand of the damper ``c`` (N·m·s/rad): max(|P11/(1 + jωcG)|, γ/|1 + jωcG|)
    per trim and design frequency (n_models, n_frequencies)."""
    d = 1.0 + 1j * fr.omega[None, :] * c * fr.G
    return np.maximum(np.abs(fr.P11 / d), gamma / np.abs(d))


def jf_value(fr, c: float, gamma: float = GAMMA) -> tuple[float, int, int]:
    """(J_f, trim index, frequency index) of the damper ``c`` (N·m·s/rad)."""
    F = jf_per_frequency(fr, c, gamma)
    i, j = np.unravel_index(int(np.argmax(F)), F.shape)
    return float(F[i, j]), int(i), int(j)


def jf_optimum(fr, lo: float, hi: float) -> dict[str, Any]:
    """The J_f-optimal damper in [lo, hi] (N·m·s/rad), its worst trim and frequency, and the
    trims within :data:`TIE_RTOL` of J_f there (``ties``): the optimum of this 1-D minimax
    problem is where a falling branch (high-roll wobble) meets a rising one (high-speed
    weave), so which of the two is the argmax is decided by the minimiser's last digits."""
    c = _argmin_1d(lambda x: jf_value(fr, x)[0], lo, hi)
    J, m, j = jf_value(fr, c)
    F = jf_per_frequency(fr, c)
    per = F.max(axis=1)
    ties = []
    for i in np.flatnonzero(per >= J * (1 - TIE_RTOL)):
        if i == m:
            continue
        w = float(fr.omega[int(np.argmax(F[i]))])
        ties.append({"roll_deg": float(fr.roll_deg[i]), "speed": float(fr.speed[i]), "omega": w,
                     "mode": mode_name(w), "J": float(per[i])})
    return {"c": c, "J": J, "roll_deg": float(fr.roll_deg[m]), "speed": float(fr.speed[m]),
            "omega": float(fr.omega[j]), "mode": mode_name(float(fr.omega[j])), "ties": ties}


def as_the_study_reports(optimum: dict[str, Any] | None) -> dict[str, Any] | None:
    """A J_t or J_f optimum with its worst case as the study reports it: at a tie (see
    :data:`TIE_RTOL`) the wobble, the study's subject ("the optimal damper barely holds
    low-speed, high-roll wobble"); the other tied trims stay listed in ``ties``."""
    if not optimum or optimum.get("mode") == "wobble":
        return optimum
    wobble = [t for t in optimum.get("ties", []) if t["mode"] == "wobble"]
    if not wobble:
        return optimum
    keys = ("roll_deg", "speed", "omega", "mode")
    first = max(wobble, key=lambda t: t["J"])
    argmax = {**{k: optimum[k] for k in keys}, "J": optimum["J"]}
    others = [t for t in optimum["ties"] if t is not first] + [argmax]
    return {**optimum, **{k: first[k] for k in keys}, "ties": others}


def characteristics(grid, fr=None) -> dict[str, Any]:
    """Band, edges, J_t and J_f optima of the damper on a :class:`~synth.lti.ModelGrid`
    (``fr``: its responses on the design frequencies, computed if not given).  The
    optima are searched inside the band: stability is a hard constraint of both criteria)."""

    keys = list(zip(map(float, grid.roll_deg), map(float, grid.speed)))
    loop = DamperLoop([grid.model(i) for i in range(len(grid))], keys)
    b = band(loop)
    out: dict[str, Any] = {"band": b}
    ok = math.isfinite(b["low"]) and math.isfinite(b["high"])
    out["jt"] = jt_optimum(loop, b["low"], b["high"]) if ok else None
    fr = FrequencyResponseSet.from_grid(grid, design_frequencies()) if fr is None else fr
    lo, hi = b["low"], b["high"]
    out["jf"] = jf_optimum(fr, lo, hi) if ok else None
    return out


def target_values(ch: dict[str, Any]) -> dict[str, float]:
    """The calibration-target values (:data:`synth.calibration.measure.TARGETS`) of
    :func:`characteristics`."""
    b, jt, jf = ch["band"], ch.get("jt"), ch.get("jf")
    nan = math.nan
    out = {"damper_band_low": b["low"], "damper_band_high": b["high"]}
    for end, mode in (("low", "wobble"), ("high", "weave")):
        e = b.get(end + "_edge")
        out[f"damper_{end}_edge_roll"] = e["roll_deg"] if e else nan
        out[f"damper_{end}_edge_speed"] = e["speed"] if e else nan
        out[f"damper_{end}_edge_frequency"] = e["omega"] if e else nan
        out[f"damper_{end}_edge_is_{mode}"] = float(e["mode"] == mode) if e else nan
    out["damper_rule_b_margin"] = b.get("rule_b_margin", nan)
    # at a tie (the minimax optimum of a 1-D problem) the wobble is the one reported, as
    # the study reports its optima's worst cases; the report lists every tie
    jt, jf = as_the_study_reports(jt), as_the_study_reports(jf)
    for name, r in (("jt", jt), ("jf", jf)):
        out[f"damper_{name}_optimum_c"] = r["c"] if r else nan
        out[f"damper_{name}_optimum_J"] = r["J"] if r else nan
        out[f"damper_{name}_worst_roll"] = r["roll_deg"] if r else nan
        out[f"damper_{name}_worst_speed"] = r["speed"] if r else nan
        out[f"damper_{name}_worst_frequency"] = r["omega"] if r else nan
    out["damper_jt_worst_zeta"] = jt["zeta"] if jt else nan
    return out
