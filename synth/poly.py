"""Real polynomials as coefficient arrays, highest power first, and the coefficient parser.

These are the conventions of :func:`numpy.polyval`.  Every rational function in this
package is a pair ``(num, den)`` of such arrays.  The one parser of coefficient lists
typed by a user is :func:`parse_coefficients`.
"""

from __future__ import annotations

import math

import numpy as np

from synth.errors import ParameterError

__all__ = ["as_coefficients", "trim_leading", "degree", "trailing_zeros", "add", "multiply",
           "derivative", "strip_common_s", "normalize", "cancel_common_roots",
           "parse_coefficients"]


def as_coefficients(p: object, name: str = "polynomial") -> np.ndarray:
    """A 1-D float array of coefficients, leading zeros removed; raises on NaN/inf/empty.

    Parameters
    ----------
    p : array_like
        Coefficients, highest power first.
    name : str, optional
        What they are, named in errors.

    Returns
    -------
    numpy.ndarray
        1-D float array, leading zeros removed.

    Raises
    ------
    ParameterError
        For an empty, non-1-D or non-finite input.
    """
    arr = np.atleast_1d(np.asarray(p, dtype=float))
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError(f"{name} must be a non-empty 1-D list of coefficients")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} has a non-finite coefficient: {arr.tolist()}")
    return trim_leading(arr)


def trim_leading(p: np.ndarray, atol: float = 0.0) -> np.ndarray:
    """Drop leading coefficients with |a| <= atol (keeps at least one coefficient).

    Parameters
    ----------
    p : numpy.ndarray
        Coefficients, highest power first.
    atol : float, optional
        Leading coefficients with |a| ≤ atol are dropped.

    Returns
    -------
    numpy.ndarray
        At least one coefficient (``[0.]`` for the zero polynomial).
    """
    nz = np.flatnonzero(np.abs(p) > atol)
    return p[nz[0]:] if nz.size else p[-1:] * 0.0


def degree(p: np.ndarray) -> int:
    """Degree of p (−1 for the zero polynomial).

    Parameters
    ----------
    p : array_like
        Coefficients, highest power first.

    Returns
    -------
    int
        The degree; −1 for the zero polynomial.
    """
    p = np.atleast_1d(np.asarray(p, dtype=float))
    nz = np.flatnonzero(p)
    return -1 if nz.size == 0 else p.size - 1 - nz[0]


def trailing_zeros(p: np.ndarray) -> int:
    """Multiplicity of the root s = 0 of a nonzero polynomial (exact zero coefficients).

    Parameters
    ----------
    p : numpy.ndarray
        A nonzero polynomial.

    Returns
    -------
    int
        Multiplicity of the root s = 0.
    """
    nz = np.flatnonzero(p)
    return int(p.size - 1 - nz[-1])


def add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a + b, leading zeros dropped.

    Parameters
    ----------
    a, b : numpy.ndarray
        Coefficients, highest power first.

    Returns
    -------
    numpy.ndarray
        a + b.
    """
    if a.size < b.size:
        a, b = b, a
    out = a.astype(float, copy=True)
    out[a.size - b.size:] += b
    return trim_leading(out)


def multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a · b, leading zeros dropped.

    Parameters
    ----------
    a, b : numpy.ndarray
        Coefficients, highest power first.

    Returns
    -------
    numpy.ndarray
        a · b.
    """
    return trim_leading(np.convolve(a, b).astype(float))


def derivative(p: np.ndarray) -> np.ndarray:
    """dp/ds (the derivative of a constant is ``[0.]``).

    Parameters
    ----------
    p : numpy.ndarray
        Coefficients, highest power first.

    Returns
    -------
    numpy.ndarray
        dp/ds.
    """
    return trim_leading(np.polyder(p).astype(float)) if p.size > 1 else np.zeros(1)


def strip_common_s(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cancel the common power of s (trailing zero coefficients in both).

    Parameters
    ----------
    num, den : numpy.ndarray
        Coefficients, highest power first.

    Returns
    -------
    tuple of numpy.ndarray
        (num, den) with the common power of s cancelled.
    """
    def trailing_zeros(p: np.ndarray) -> int:
        nz = np.flatnonzero(p)
        return p.size if nz.size == 0 else p.size - 1 - nz[-1]

    m = min(trailing_zeros(num), trailing_zeros(den))
    if m and np.any(num) and np.any(den):
        num, den = num[: num.size - m], den[: den.size - m]
    return num, den


def normalize(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scale so the leading denominator coefficient is 1; trims leading zeros.

    Parameters
    ----------
    num, den : numpy.ndarray
        Coefficients, highest power first.

    Returns
    -------
    tuple of numpy.ndarray
        (num, den) with den monic.

    Raises
    ------
    ParameterError
        For a zero denominator.
    """
    num, den = trim_leading(np.asarray(num, float)), trim_leading(np.asarray(den, float))
    if not np.any(den):
        raise ParameterError("denominator is identically zero")
    lead = den[0]
    return num / lead, den / lead


def cancel_common_roots(num: np.ndarray, den: np.ndarray, rtol: float = 1e-7
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Remove common roots of num and den that agree to ``rtol`` relative to their size.

    A root pair ``(z, p)`` cancels when ``|z − p| <= rtol · max(1, |p|)``.  The remaining
    roots are recombined with the original leading coefficients, so the function value
    is unchanged away from the cancelled points.  ``rtol`` defaults to 1e-7, about the
    square root of machine precision, the accuracy of a double root found by
    :func:`numpy.roots`.

    Parameters
    ----------
    num, den : numpy.ndarray
        Coefficients, highest power first.
    rtol : float, optional
        Roots closer than rtol·max(1, |p|) cancel.

    Returns
    -------
    tuple of numpy.ndarray
        (num, den) without the common roots.
    """
    num, den = strip_common_s(trim_leading(num), trim_leading(den))
    if degree(num) < 1 or degree(den) < 1:
        return num, den
    zeros, poles = list(np.roots(num)), list(np.roots(den))
    kept_zeros = []
    for z in zeros:
        dist = [abs(z - p) for p in poles]
        j = int(np.argmin(dist)) if dist else -1
        if j >= 0 and dist[j] <= rtol * max(1.0, abs(poles[j])):
            poles.pop(j)
        else:
            kept_zeros.append(z)
    if len(kept_zeros) == len(zeros):
        return num, den
    new_num = num[0] * np.real_if_close(np.poly(kept_zeros), tol=1e6).real if kept_zeros else num[:1]
    new_den = den[0] * np.real_if_close(np.poly(poles), tol=1e6).real if poles else den[:1]
    return np.atleast_1d(new_num).astype(float), np.atleast_1d(new_den).astype(float)


def parse_coefficients(text: str, name: str = "coefficients") -> np.ndarray:
    """Parse a coefficient list typed by a user, highest power first.

    Items are separated by commas (``"1, -2.5, 3e2"``) or, in a list without commas, by
    white space (``"1 -2.5 3e2"``).  The text is never evaluated.

    Parameters
    ----------
    text : str
        The list.
    name : str, optional
        What the list is (e.g. ``"--num"``), named in error messages.

    Returns
    -------
    numpy.ndarray
        The coefficients as floats, as given (leading zeros kept).

    Raises
    ------
    ParameterError
        For an empty list, an empty item (``"1,,2"``), a non-number or a non-finite value.
    """
    if not isinstance(text, str) or not text.strip():
        raise ParameterError(f"{name}: empty coefficient list (expected e.g. '1,2,3')")
    items = text.split(",") if "," in text else text.split()
    values = []
    for position, item in enumerate(items):
        item = item.strip()
        if not item:
            raise ParameterError(f"{name}: empty item at position {position} in {text!r}")
        try:
            value = float(item)
        except ValueError:
            raise ParameterError(f"{name}: {item!r} is not a number (in {text!r})") from None
        if not math.isfinite(value):
            raise ParameterError(f"{name}: {item!r} is not finite (in {text!r})")
        values.append(value)
    return np.array(values, dtype=float)


#: Former spelling.
normalise = normalize
