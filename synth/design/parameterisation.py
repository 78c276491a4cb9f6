"""Compatibility shim: the old module path of :mod:`synth.design.parameterization`.

The package spells identifiers the American way (``realize``, ``linearize``,
``parameterization``).  This module keeps ``synth.design.parameterisation`` and the
class names ``Parameterisation``, ``NetworkParameterisation`` and
``BiquadraticParameterisation`` importable for code written before the rename; new code
imports :mod:`synth.design.parameterization`.
"""

from synth.design.parameterization import (
    MATCH_FREQUENCY, NOMINAL_DAMPER, SC5_COEFFICIENTS, SC5_NAMES, SC5_NEGLIGIBLE, SC5_U_MAX,
    BiquadraticParameterization, NetworkParameterization, Parameterization, admittance_of,
    design_target, hand_start,
)

Parameterisation = Parameterization
NetworkParameterisation = NetworkParameterization
BiquadraticParameterisation = BiquadraticParameterization

__all__ = ["MATCH_FREQUENCY", "NOMINAL_DAMPER", "SC5_COEFFICIENTS", "SC5_NAMES",
           "SC5_NEGLIGIBLE", "SC5_U_MAX", "BiquadraticParameterization",
           "NetworkParameterization", "Parameterization", "admittance_of", "design_target",
           "hand_start", "Parameterisation", "NetworkParameterisation",
           "BiquadraticParameterisation"]
