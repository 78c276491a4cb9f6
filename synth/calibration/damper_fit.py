"""Fit residuals of the study's damper-only results (issue 18), on a subset of Ω.

The leading residuals of the calibration since plant v2 (issue 18's decision 1: the damper's
band and its edges first, then its optima).  Each evaluation trims and linearises the
parameter set at :data:`ROLLS` × :data:`SPEEDS` (55 trims, ~2–3 s on one core; the
A-and-C objective :func:`damper_residuals_ac` adds the 8 trims of :data:`EXTRA_AC`), and
finds, per trim, the damper values where it loses rule (a) (σ = 1e-3) by a scan of
:data:`SCAN` (log-spaced, interpolated): the lower critical damper (wobble-like, the
trim needs at least this much) and the upper one (weave-like).  Then:

* band ends = max over trims of the lower, min of the upper critical damper
  (study 6.1328 and 9.1992, residual tolerance 3 %);
* the edges on the study's trims: the largest lower critical damper among the trims
  within 2 roll steps of 45 deg and at ≤ 15 m/s must be the band's lower end (same
  tolerance), the upper critical damper at 0 deg, ≥ 71 m/s the upper end; the
  frequencies there 54.40 (5 %) and 28.36 rad/s (3 %);
* A at 75 m/s: its frequency 47.6 rad/s (3 %) and its damper near 5.6 (soft, ±2);
* the J_t optimum inside the band: c = 7.2526 (5 %), log J_t/112.99 (0.2).

The full-grid values are measured afterwards by :mod:`synth.calibration.damper`.

Objectives: :func:`damper_residuals` (weights :data:`WEIGHTS`, plant v2's, the default
of ``synth plant calibrate``) and :func:`damper_residuals_ac` (issue 18's A-and-C trial
of plant v3: weights :data:`WEIGHTS_AC` and the extra trims :data:`EXTRA_AC`; see
``docs/calibration.md``, "Plant v3 trial").
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from synth.calibration import parameter_set as ps
from synth.calibration.damper import SIGMA, STUDY, DamperLoop, _argmin_1d
from synth.calibration.linear_models import PlantEvaluator
from synth.errors import SynthError, TrimError

ROLLS = (0.0, 15.0, 30.0, 39.0, 45.0)
SPEEDS = (7.0, 9.0, 11.0, 13.0, 15.0, 21.0, 31.0, 41.0, 55.0, 71.0, 75.0)
#: Extra trims of the A-and-C objective, (rolls, speeds) products between the points of :data:`ROLLS` ×
#: :data:`SPEEDS` where a mode competing for the band's upper edge peaks on the full grid:
#: the low-speed upper-body/weave mode near 18-21 deg at 7-9 m/s (the trial's first fit:
#: (18 deg, 7 m/s) at c = 8.89) and straight-running weave at 61-67 m/s (its second:
#: (0 deg, 63 m/s) at c = 8.79, below the 75 m/s weave's).
EXTRA_AC = (((18.0, 21.0), (7.0, 9.0)), ((0.0,), (61.0, 63.0, 65.0, 67.0)))
SCAN = np.geomspace(0.3, 40.0, 181)
RESIDUALS = 10
#: Weights of the residuals (plant v2's second fit): the lower edge on the study's trims
#: (×2.5) and its frequency (×2) lead, A (not reachable near the fit, see the report) ×0.3.
WEIGHTS = np.array([1.0, 1.0, 2.5, 1.0, 2.0, 1.0, 0.3, 0.3, 1.0, 1.0])
#: Weights of the A-and-C objective: the upper edge on the study's trims ×2.5, C's
#: frequency ×3, A's frequency ×1.5 and its damper ×1 (A exists near the fit: low twist
#: damping, a heavier steer body; docs/calibration.md).
WEIGHTS_AC = np.array([1.0, 1.0, 2.5, 2.5, 2.0, 3.0, 1.5, 1.0, 1.0, 1.0])


def _near_low(k):
    return k[0] >= 39.0 and k[1] <= 15.0


def _near_high(k):
    return k[0] <= 6.0 and k[1] >= 71.0


def critical_dampers(loop: DamperLoop) -> dict[tuple[float, float], tuple[float, float, float, float]]:
    """Per trim (c_lo, ω_lo, c_hi, ω_hi): the stable interval of :data:`SCAN` (0 / inf
    where it reaches the scan's end), interpolated in log c, with the frequency of the
    mode that fails just outside."""
    nt = len(loop.keys)
    ab, fr = np.empty((len(SCAN), nt)), np.empty((len(SCAN), nt))
    rows = np.arange(nt)
    for i, c in enumerate(SCAN):
        ev = loop.eigenvalues(c)
        re = np.where(np.abs(ev.imag) > 1.0, ev.real, -np.inf)
        j = np.argmax(re, axis=1)
        ab[i], fr[i] = re[rows, j] + SIGMA, np.abs(ev[rows, j].imag)
    lc = np.log(SCAN)
    out = {}
    for t, key in enumerate(loop.keys):
        stable = np.flatnonzero(ab[:, t] <= 0)
        if stable.size == 0:
            out[key] = (math.inf, math.nan, 0.0, math.nan)
            continue
        a, b = stable[0], stable[-1]
        if a == 0:
            lo = (0.0, math.nan)
        else:
            f0, f1 = ab[a - 1, t], ab[a, t]
            lo = (math.exp(lc[a - 1] + (lc[a] - lc[a - 1]) * f0 / (f0 - f1)), fr[a - 1, t])
        if b == len(SCAN) - 1:
            hi = (math.inf, math.nan)
        else:
            f0, f1 = ab[b, t], ab[b + 1, t]
            hi = (math.exp(lc[b] + (lc[b + 1] - lc[b]) * f0 / (f0 - f1)), fr[b + 1, t])
        out[key] = (*lo, *hi)
    return out


def analyse(layout: dict[str, Any], extra: tuple = ()) -> dict[str, Any]:
    """Band, edges, A, C and J_t optimum on the subset (plus the ``extra`` (rolls,
    speeds) products) for a layout."""
    ev = PlantEvaluator(ps.parameters_of(layout))
    turning = ev.turning(ROLLS, SPEEDS)
    for rolls, speeds in extra:
        turning.update(ev.turning(rolls, speeds))
    keys = sorted(k for k, v in turning.items() if not isinstance(v, TrimError))
    loop = DamperLoop([turning[k].model for k in keys], keys)
    d = critical_dampers(loop)
    lo_k = max(keys, key=lambda k: d[k][0])
    hi_k = min(keys, key=lambda k: d[k][2])
    kl = max((k for k in keys if _near_low(k)), key=lambda k: d[k][0])
    kh = min((k for k in keys if _near_high(k)), key=lambda k: d[k][2])
    res = {"band_low": d[lo_k][0], "low_trim": lo_k, "low_omega": d[lo_k][1],
           "band_high": d[hi_k][2], "high_trim": hi_k, "high_omega": d[hi_k][3],
           "near_low": d[kl][0], "near_low_omega": d[kl][1], "near_low_trim": kl,
           "near_high": d[kh][2], "near_high_omega": d[kh][3], "near_high_trim": kh,
           "A_damper": d[(0.0, 75.0)][0], "A_omega": d[(0.0, 75.0)][1],
           "C_damper": d[(0.0, 75.0)][2], "C_omega": d[(0.0, 75.0)][3],
           "jt_c": math.nan, "jt": math.nan}
    if res["band_low"] < res["band_high"]:
        c = _argmin_1d(lambda x: loop.jt(x)[0], res["band_low"], res["band_high"], n=25)
        J, m, lam = loop.jt(c)
        res.update(jt_c=c, jt=J, jt_trim=loop.keys[m], jt_omega=lam.imag)
    return res


def residuals(res: dict[str, Any]) -> np.ndarray:
    def f(x, default=3.0):
        return x if math.isfinite(x) else default

    lo, hi = STUDY["band_low"], STUDY["band_high"]
    w_lo, w_hi = STUDY["low_edge"]["omega"], STUDY["high_edge"]["omega"]
    tl, th = 0.03 * lo, 0.03 * hi
    r = [f((res["band_low"] - lo) / tl, 10.0), f((res["band_high"] - hi) / th, 10.0),
         f((res["near_low"] - res["band_low"]) / tl, 10.0), f((res["near_high"] - res["band_high"]) / th, 10.0),
         f((res["near_low_omega"] - w_lo) / (0.05 * w_lo)), f((res["near_high_omega"] - w_hi) / (0.03 * w_hi)),
         f((res["A_omega"] - 47.6) / (0.03 * 47.6)), f(0.5 * (res["A_damper"] - 5.6), 3.0)]
    if math.isfinite(res["jt"]):
        c, J = STUDY["jt"]["c"], STUDY["jt"]["J"]
        r += [(res["jt_c"] - c) / (0.05 * c), math.log(res["jt"] / J) / 0.2]
    else:
        r += [5.0, 5.0]
    return np.array(r, dtype=float)


def damper_residuals(layout: dict[str, Any], weights: np.ndarray | None = None,
                     extra: tuple = ()) -> np.ndarray:
    """:func:`residuals` of :func:`analyse` times ``weights`` (default :data:`WEIGHTS`;
    an impossible trim costs 10 per residual)."""
    w = WEIGHTS if weights is None else np.asarray(weights, dtype=float)
    try:
        return residuals(analyse(layout, extra)) * w
    except (SynthError, ValueError):
        return np.full(RESIDUALS, 10.0)


def damper_residuals_ac(layout: dict[str, Any]) -> np.ndarray:
    """The A-and-C objective (plant v3 trial): :data:`WEIGHTS_AC` on the subset plus
    :data:`EXTRA_AC` (a module-level function, so worker processes can pickle it)."""
    return damper_residuals(layout, WEIGHTS_AC, EXTRA_AC)
