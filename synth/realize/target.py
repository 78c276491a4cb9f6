"""The validated target of a realisation: a positive-real Y = num/den, den monic."""

from __future__ import annotations

import numpy as np

from synth.errors import NotPositiveRealError, ParameterError
from synth.poly import as_coefficients
from synth.pr import is_positive_real
from synth.realize.rational import Immittance

__all__ = ["prepare"]


def prepare(num, den) -> tuple[np.ndarray, np.ndarray]:
    """Validated, reduced target (den monic); refuses non-PR input naming the condition.

    Parameters
    ----------
    num : array_like
        Numerator coefficients, highest power first.
    den : array_like
        Denominator coefficients, highest power first.

    Returns
    -------
    tuple of numpy.ndarray
        (num, den) reduced, the denominator monic.

    Raises
    ------
    NotPositiveRealError
        For Y ≡ 0 or a function that is not positive-real.
    """
    num = as_coefficients(num, "numerator")
    den = as_coefficients(den, "denominator")
    if not np.any(den):
        raise ParameterError("the denominator is identically zero")
    if not np.any(num):
        raise NotPositiveRealError("Y ≡ 0 is an open circuit: there is no network to build")
    result = is_positive_real(num, den)
    if not result.positive_real:
        raise NotPositiveRealError(f"cannot realise a function that is {result.reason}")
    f = Immittance.make(num, den, "Y")
    return f.num, f.den
