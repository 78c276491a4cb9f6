"""The study's candidate networks SC-1 … SC-5 and their reparameterisations.

=====  ===================  ===================================================
name   network              admittance
=====  ===================  ===================================================
SC-1   ``c``                c
SC-2   ``s(k,c,b)``         k s/(s² + s k/c + k/b);  ωn = √(k/b), ζ = √(bk)/(2c)
SC-3   ``s(b,p(k,c))``      c s (s + k/c)/(s² + s c/b + k/b); ωn = √(k/b), ζ = c/(2√(kb))
SC-4   ``s(c1,p(c2,k,b))``  c1 (s² + s c2/b + k/b)/(s² + s (c1+c2)/b + k/b)
SC-5   any PR biquadratic   (a2 s² + a1 s + a0)/(d2 s² + d1 s + d0)
=====  ===================  ===================================================

Units: k in N·m/rad, c in N·m·s/rad, b in kg·m², ω in rad/s.

Example (the study's SC-3 lead network)::

    >>> sc3_from_natural(omega_n=33.8, zeta=0.5, c=5.744)
    {'b': 0.16994..., 'k': 194.147..., 'c': 5.744}
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from synth.errors import ParameterError
from synth.networks.network import SeriesParallelNetwork, parse

NAMED_NETWORKS = {
    "SC-1": "c",
    "SC-2": "s(k,c,b)",
    "SC-3": "s(b,p(k,c))",
    "SC-4": "s(c1,p(c2,k,b))",
}


def named_network(name: str) -> SeriesParallelNetwork:
    """SC-1 … SC-4 as networks (case-insensitive, 'SC2' and 'sc-2' accepted).

    Parameters
    ----------
    name : str
        SC-1 … SC-4 (``SC2``, ``sc_2`` also accepted).

    Returns
    -------
    SeriesParallelNetwork
        The study's network of that name.

    Raises
    ------
    ParameterError
        For an unknown name.
    """
    key = _normalize_name(name)
    if key not in NAMED_NETWORKS:
        raise ParameterError(f"unknown named network {name!r}; known: {sorted(NAMED_NETWORKS)} "
                             "(SC-5 is a family of admittances, not a network: see Biquadratic)")
    net = parse(NAMED_NETWORKS[key])
    assert isinstance(net, SeriesParallelNetwork)
    return net


def _normalize_name(name: str) -> str:
    key = name.strip().upper().replace("_", "-")
    if key.startswith("SC") and not key.startswith("SC-"):
        key = "SC-" + key[2:]
    return key


def resolve_network(text: str):
    """A network from a name (SC-1 … SC-4) or a network string / graph JSON.

    Parameters
    ----------
    text : str
        SC-1 … SC-4 or a network in text.

    Returns
    -------
    Network
        The named network or the parsed one.
    """
    if _normalize_name(text) in NAMED_NETWORKS:
        return named_network(text)
    return parse(text)


def _positive(**kw: float) -> None:
    for k, v in kw.items():
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ParameterError(f"{k} must be positive and finite, got {v!r}")


# -- SC-2 -------------------------------------------------------------------------
def sc2_natural(k: float, c: float, b: float) -> dict[str, float]:
    """SC-2 element values → ωn = √(k/b) (rad/s), ζ = √(bk)/(2c).

    Parameters
    ----------
    k : float
        Spring stiffness, N·m/rad.
    c : float
        Damping, N·m·s/rad.
    b : float
        Inertance, kg·m².

    Returns
    -------
    dict of str to float
        ``omega_n`` (rad/s) and ``zeta``.
    """
    _positive(k=k, c=c, b=b)
    return {"omega_n": math.sqrt(k / b), "zeta": math.sqrt(b * k) / (2 * c)}


def sc2_from_natural(omega_n: float, zeta: float, k: float) -> dict[str, float]:
    """SC-2 from ωn, ζ and k: b = k/ωn², c = √(bk)/(2ζ) = k/(2ζωn).

    Parameters
    ----------
    omega_n : float
        Natural frequency ωn, rad/s.
    zeta : float
        Damping ratio ζ.
    k : float
        Spring stiffness, N·m/rad.

    Returns
    -------
    dict of str to float
        Element values k, c, b.
    """
    _positive(omega_n=omega_n, zeta=zeta, k=k)
    return {"k": k, "c": k / (2 * zeta * omega_n), "b": k / omega_n**2}


# -- SC-3 -------------------------------------------------------------------------
def sc3_natural(b: float, k: float, c: float) -> dict[str, float]:
    """SC-3 element values → ωn = √(k/b) (rad/s), ζ = c/(2√(kb)).

    Parameters
    ----------
    b : float
        Inertance, kg·m².
    k : float
        Spring stiffness, N·m/rad.
    c : float
        Damping, N·m·s/rad.

    Returns
    -------
    dict of str to float
        ``omega_n`` (rad/s) and ``zeta``.
    """
    _positive(b=b, k=k, c=c)
    return {"omega_n": math.sqrt(k / b), "zeta": c / (2 * math.sqrt(k * b))}


def sc3_from_natural(omega_n: float, zeta: float, c: float) -> dict[str, float]:
    """SC-3 back-substitution of the hand design: b = c/(2ζωn), k = cωn/(2ζ).

    Parameters
    ----------
    omega_n : float
        Natural frequency ωn, rad/s.
    zeta : float
        Damping ratio ζ.
    c : float
        Damping, N·m·s/rad.

    Returns
    -------
    dict of str to float
        Element values b, k, c.
    """
    _positive(omega_n=omega_n, zeta=zeta, c=c)
    return {"b": c / (2 * zeta * omega_n), "k": c * omega_n / (2 * zeta), "c": c}


# -- SC-4 -------------------------------------------------------------------------
def sc4_natural(c1: float, c2: float, k: float, b: float) -> dict[str, float]:
    """SC-4 element values → ωn = √(k/b), ζ1 = c2/(2√(bk)), ζ2 = (c1+c2)/(2√(bk)).

    Parameters
    ----------
    c1 : float
        Series damper, N·m·s/rad.
    c2 : float
        Parallel damper, N·m·s/rad.
    k : float
        Spring stiffness, N·m/rad.
    b : float
        Inertance, kg·m².

    Returns
    -------
    dict of str to float
        ``omega_n`` (rad/s), ``zeta1`` and ``zeta2``.
    """
    _positive(c1=c1, c2=c2, k=k, b=b)
    root = math.sqrt(b * k)
    return {"omega_n": math.sqrt(k / b), "zeta1": c2 / (2 * root),
            "zeta2": (c1 + c2) / (2 * root), "c1": c1}


def sc4_from_natural(zeta1: float, zeta2: float, omega_n: float, c1: float) -> dict[str, float]:
    """SC-4 notch back-substitution: from ζ1 < ζ2, ωn and c1.

    ζ2 − ζ1 = c1/(2√(bk)) and ωn = √(k/b) give b = c1/(2ωn(ζ2−ζ1)), k = bωn²,
    c2 = 2ζ1√(bk) = c1 ζ1/(ζ2 − ζ1).

    Parameters
    ----------
    zeta1 : float
        Numerator damping ratio ζ1 (< ζ2).
    zeta2 : float
        Denominator damping ratio ζ2.
    omega_n : float
        Natural frequency ωn, rad/s.
    c1 : float
        Series damper, N·m·s/rad.

    Returns
    -------
    dict of str to float
        Element values c1, c2, k, b.
    """
    _positive(zeta1=zeta1, zeta2=zeta2, omega_n=omega_n, c1=c1)
    if zeta2 <= zeta1:
        raise ParameterError(f"SC-4 needs zeta2 > zeta1 (got {zeta1}, {zeta2})")
    b = c1 / (2 * omega_n * (zeta2 - zeta1))
    return {"c1": c1, "c2": c1 * zeta1 / (zeta2 - zeta1), "k": b * omega_n**2, "b": b}


#: The study's published hand designs (element values; ``docs/problem.md``, "Elements").
HAND_DESIGNS = {
    "SC-3": sc3_from_natural(omega_n=33.8, zeta=0.5, c=5.744),
    "SC-4": sc4_from_natural(zeta1=0.1, zeta2=0.4, omega_n=25.0, c1=10.0),
}


# -- SC-5 -------------------------------------------------------------------------
@dataclass(frozen=True)
class Biquadratic:
    """SC-5: Y = (a2 s² + a1 s + a0)/(d2 s² + d1 s + d0), all coefficients ≥ 0.

    The natural parameterisation (regular case a2, a0, d2, d0 > 0) is
    k = a2/d2, ω1 = √(a0/a2), ω2 = √(d0/d2), ζ1 = a1/(2√(a0 a2)), ζ2 = d1/(2√(d0 d2)),
    i.e. Y = k (s² + 2ζ1ω1 s + ω1²)/(s² + 2ζ2ω2 s + ω2²).  PR iff
    ζ1 ζ2 ≥ (ω1 − ω2)²/(4 ω1 ω2) (the biquadratic PR test, ``docs/problem.md``).

    Attributes
    ----------
    a2, a1, a0 : float
        Numerator coefficients, highest power first (Y in N·m·s/rad).
    d2, d1, d0 : float
        Denominator coefficients, highest power first.
    """

    a2: float
    a1: float
    a0: float
    d2: float
    d1: float
    d0: float

    @classmethod
    def from_natural(cls, k: float, omega1: float, omega2: float, zeta1: float, zeta2: float
                     ) -> "Biquadratic":
        _positive(k=k, omega1=omega1, omega2=omega2)
        if zeta1 < 0 or zeta2 < 0:
            raise ParameterError("damping ratios must be non-negative")
        return cls(k, 2 * k * zeta1 * omega1, k * omega1**2, 1.0, 2 * zeta2 * omega2, omega2**2)

    def natural(self) -> dict[str, float]:
        if min(self.a2, self.a0, self.d2, self.d0) <= 0:
            raise ParameterError("natural parameters need a2, a0, d2, d0 > 0")
        w1, w2 = math.sqrt(self.a0 / self.a2), math.sqrt(self.d0 / self.d2)
        return {"k": self.a2 / self.d2, "omega1": w1, "omega2": w2,
                "zeta1": self.a1 / (2 * math.sqrt(self.a0 * self.a2)),
                "zeta2": self.d1 / (2 * math.sqrt(self.d0 * self.d2))}

    @property
    def numerator(self) -> np.ndarray:
        return np.array([self.a2, self.a1, self.a0])

    @property
    def denominator(self) -> np.ndarray:
        return np.array([self.d2, self.d1, self.d0])

    def pr_margin(self) -> float:
        """a1 d1 − (√(a0 d2) − √(a2 d0))²: ≥ 0 iff PR (given non-negative coefficients)."""
        return self.a1 * self.d1 - (math.sqrt(self.a0 * self.d2) - math.sqrt(self.a2 * self.d0))**2

    @classmethod
    def positive_real(cls, a2: float, a1: float, a0: float, d2: float, d1: float, d0: float
                      ) -> "Biquadratic":
        """The SC-5 biquadratic of these coefficients, refused unless it is positive-real.

        Parameters
        ----------
        a2, a1, a0, d2, d1, d0 : float
            Numerator and denominator coefficients, highest power first (N·m·s/rad for the
            admittance's gain).

        Returns
        -------
        Biquadratic

        Raises
        ------
        ParameterError
            For a negative coefficient, an identically zero denominator, or a function
            that fails the biquadratic PR test.
        """
        if min(a2, a1, a0, d2, d1, d0) < 0 or not (d2 > 0 or d1 > 0 or d0 > 0):
            raise ParameterError("SC-5 coefficients must be non-negative with some d_i > 0")
        bq = cls(a2, a1, a0, d2, d1, d0)
        bq.require_positive_real()
        return bq

    def require_positive_real(self) -> None:
        """Refuse a biquadratic that is not positive-real, naming the test's margin."""
        margin = self.pr_margin()
        if margin < -1e-12 * max(self.a1 * self.d1, 1e-300):
            raise ParameterError(f"SC-5 must be positive-real: a1·d1 − (√(a0·d2) − √(a2·d0))² = "
                                 f"{margin:.4g} < 0")

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        sj = 1j * np.asarray(omega, dtype=float)
        return np.polyval(self.numerator, sj) / np.polyval(self.denominator, sj)
