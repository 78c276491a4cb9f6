"""The plant check of a reduced target: is the reduction harmless on the plant?

A realisation may reduce a near-degenerate target before realising it
(:mod:`synth.realize.reduce`).  The reduction is judged by its error on a band; this
module judges it where it matters, on the plant: J_f and the stability rule of the
original target, of the reduced one and of the realised network's own response.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from synth.design.criteria import evaluate_admittance

__all__ = ["reduction_plant_check"]


def reduction_plant_check(original: tuple[Sequence[float], Sequence[float]],
                          reduced: tuple[Sequence[float], Sequence[float]],
                          grid: Any, fr: Any = None,
                          network_response: np.ndarray | None = None) -> dict[str, Any]:
    """J_f and stability on the plant of the original and the reduced target (and the
    realised network).

    Parameters
    ----------
    original : (num, den)
        The target as given: admittance coefficients, highest power first (numerator in
        N·m·s/rad units, as :func:`~synth.design.criteria.evaluate_admittance`).
    reduced : (num, den)
        The reduced target that was realised.
    grid : ModelGrid or DesignProblem
        The plant's linear models (a DesignProblem brings its own responses).
    fr : FrequencyResponseSet, optional
        Responses of ``grid`` on the design frequencies (not needed with a DesignProblem).
    network_response : numpy.ndarray, optional
        The realised network's own admittance Y(jω) on the design frequencies of ``fr``
        (rad/s), if a network was realised.

    Returns
    -------
    dict
        ``"original"``, ``"reduced"`` (and ``"network"``), each with ``"Jf"``,
        ``"stable"`` and ``"worst_real_part"`` (the rule's worst real part, 1/s); and
        ``"Jf_relative_change"``, |J_f(reduced) − J_f(original)| / |J_f(original)|.
    """
    cases = {"original": (*original, None), "reduced": (*reduced, None)}
    if network_response is not None:
        cases["network"] = (*reduced, network_response)
    out: dict[str, Any] = {}
    for label, (num, den, y) in cases.items():
        res = evaluate_admittance(np.asarray(num, float), np.asarray(den, float), y, grid, fr,
                                  "Jf")
        out[label] = {"Jf": float(res.J), "stable": bool(res.stable),
                      "worst_real_part": float(res.stability.worst_real_part)}
    out["Jf_relative_change"] = abs(out["reduced"]["Jf"] - out["original"]["Jf"]) / abs(
        out["original"]["Jf"])
    return out
