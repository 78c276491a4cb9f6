"""Admittance families searched by the convex design: all PR functions of degree n, or a
fixed network structure (SC-2, SC-3, SC-4) written as constraints on (N, D).

Every family is described by constraints on the coefficient vectors (highest power first,
length n+1) that are **linear in N for fixed D and linear in D for fixed N**, so that each
alternating step of :mod:`synth.design.convex.iterative` stays convex:

    E_N(D)·N = 0,  G_N(D)·N ≥ 0   (admittance step: D fixed)
    E_D(N)·D = 0,  G_D(N)·D ≥ 0   (impedance step:  N fixed)

The structural relations are homogeneous in the powers of s, so they hold unchanged after a
frequency scaling s → ω_s ŝ (coefficient k multiplied by ω_s^k).  With D monic:

* SC-2 ``s(k,c,b)``:  N = a1 s, D = s² + d1 s + d0;  k = a1, c = a1/d1, b = a1/d0.
* SC-3 ``s(b,p(k,c))``:  N = a2 s² + a1 s,  a2 d0 = a1 d1;  c = a2, k = a1, b = a2/d1.
* SC-4 ``s(c1,p(c2,k,b))``:  a0 d2 = a2 d0,  a2 d1 ≥ a1 d2;
  c1 = a2, b = a2/(d1 − a1/a2), c2 = b a1/a2, k = b d0.

(derived from the admittances in :mod:`synth.networks.named`; the tests rebuild every
element-value set through :meth:`synth.networks.Network.admittance`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synth.errors import ParameterError
from synth.networks import named_network, sc2_from_natural, sc3_from_natural, sc4_from_natural

__all__ = ["DesignFamily", "Family", "pr_family", "network_family", "FAMILY_NAMES"]

#: Fixed-structure families with a convex-per-block description.
FAMILY_NAMES = ("SC-2", "SC-3", "SC-4")

#: Ratio of the "stiff" elements to the damper in a damper-like start (dimensionless).
_STIFF = 30.0

Rows = tuple[np.ndarray, np.ndarray]


def _none(m: int) -> Rows:
    return np.zeros((0, m)), np.zeros((0, m))


#: Notch-like biquadratic starts of the degree-2 PR family: (ω_poles/ω_zeros, ζ_zeros,
#: ζ_poles).  The first shape alone served plant v2; on plant v3 none of its four members
#: stabilises (the 3 rad/s weave goes unstable), so the notch class never ran and the cold
#: convex SC-5 ended at J_f 38.26 in the damper-like basin, against SQP's 37.27 from the
#: study's SC-4 notch.  The second shape (a notch with a peak just above it, like that
#: optimum: zeros 27.9 rad/s ζ 0.14, poles 30.9 rad/s ζ 0.19) has stabilising members at
#: 0.5 and 0.7 ω_s, and a run from them reaches 37.27 (``docs/design_notes.md``, "Starts
#: of the convex method").
NOTCH_SHAPES = ((0.8, 0.1, 0.5), (1.1, 0.15, 0.2))


@dataclass(frozen=True)
class DesignFamily:
    """A searched set of admittances N/D with deg N, deg D ≤ ``degree``.

    Attributes
    ----------
    name : str
        ``"PR"`` (all positive-real functions of the degree) or a network name
        (``"SC-2"`` … ``"SC-4"``, fixed structures).
    degree : int
        The largest degree of N and D (the McMillan degree bound).
    """

    name: str
    degree: int

    @property
    def size(self) -> int:
        return self.degree + 1

    @property
    def fixed_structure(self) -> bool:
        return self.name != "PR"

    def numerator_rows(self, den: np.ndarray) -> Rows:
        """(E, G): E·N = 0 and G·N ≥ 0 for the given denominator D."""
        if self.name == "PR":
            return _none(self.size)
        d2, d1, d0 = den[:3]
        if self.name == "SC-2":
            return np.array([[1.0, 0, 0], [0, 0, 1.0]]), np.zeros((0, 3))
        if self.name == "SC-3":
            return np.array([[0, 0, 1.0], [d0, -d1, 0]]), np.zeros((0, 3))
        return np.array([[-d0, 0, d2]]), np.array([[d1, -d2, 0]])          # SC-4

    def denominator_rows(self, num: np.ndarray) -> Rows:
        """(E, G): E·D = 0 and G·D ≥ 0 for the given numerator N."""
        if self.name in ("PR", "SC-2"):
            return _none(self.size)
        a2, a1, a0 = num[:3]
        if self.name == "SC-3":
            return np.array([[0, -a1, a2]]), np.zeros((0, 3))
        return np.array([[a0, 0, -a2]]), np.array([[-a1, a2, 0]])          # SC-4

    def element_values(self, num: np.ndarray, den: np.ndarray) -> dict[str, float] | None:
        """Element values (k N·m/rad, c N·m·s/rad, b kg·m²) of a family member, physical
        coefficients; ``None`` for the PR family (realise it with synth.realize)."""
        if not self.fixed_structure:
            return None
        num, den = _pad(num, 3), _pad(den, 3)
        a2, a1, a0 = num / den[0]
        _, d1, d0 = den / den[0]
        if self.name == "SC-2":
            return {"k": a1, "c": a1 / d1, "b": a1 / d0}
        if self.name == "SC-3":
            return {"b": a2 / d1, "k": a1, "c": a2}
        b = a2 / (d1 - a1 / a2)
        return {"c1": a2, "c2": b * a1 / a2, "k": b * d0, "b": b}

    def damper_like(self, c: float, omega_s: float) -> tuple[np.ndarray, np.ndarray]:
        """A member close to the damper Y = c in the band around ``omega_s`` (rad/s).

        PR family: c·Π(s + ω_s a_i)/Π(s + ω_s a_i), a_i spread geometrically on [1/2, 2]
        (a common factor: McMillan degree 0 written with degree-n coefficients).
        Networks: the damper with the other elements "stiff" (admittance ≫ c in the band).
        """
        if not self.fixed_structure:
            roots = omega_s * np.geomspace(0.5, 2.0, self.degree) if self.degree else []
            den = np.atleast_1d(np.real(np.poly(-np.asarray(roots))))
            return c * den, den
        net = named_network(self.name)
        if self.name == "SC-2":
            values = {"k": _STIFF * c * omega_s, "c": c, "b": _STIFF * c / omega_s}
        elif self.name == "SC-3":
            values = {"b": _STIFF * c / omega_s, "k": c * omega_s / _STIFF, "c": c}
        else:
            values = {"c1": c, "c2": _STIFF * c, "k": c * omega_s, "b": c / omega_s}
        num, den = net.admittance(values)
        return _pad(num, 3), _pad(den, 3)

    def spread_members(self, c: float, omega_s: float) -> list[tuple[np.ndarray, np.ndarray]]:
        """Members spread over natural frequency (ω_s·{0.05, 0.2, ½, ¾, 1, 3/2} rad/s) and damping,
        each scaled so that |Y(jω_s)| = c (Y is linear in the scale element).

        Fixed structures: their natural parameterisation (SC-2: ωn, ζ; SC-3: ωn, ζ; SC-4:
        ωn, ζ1, ζ2).  PR family of degree 2: notch-like biquadratics, zeros ω1 = ωn and
        poles ω2, for the same ωn in two shapes (:data:`NOTCH_SHAPES`: poles below the
        zeros, a broad rise before a notch; poles just above them, a notch followed by a
        peak; both PR by the biquadratic theorem); other degrees: none (they start from
        lower-degree optima).
        """
        if not self.fixed_structure:
            if self.degree != 2:
                return []
            out = []
            for ratio, zeta_num, zeta_den in NOTCH_SHAPES:
                for wn in omega_s * np.array([0.5, 0.7, 1.0, 1.4]):
                    wd = ratio * wn
                    num = np.array([1.0, 2 * zeta_num * wn, wn**2])
                    den = np.array([1.0, 2 * zeta_den * wd, wd**2])
                    y = abs(np.polyval(num, 1j * omega_s) / np.polyval(den, 1j * omega_s))
                    out.append((num * c / y, den))
            return out
        out = []
        for wn in omega_s * np.array([0.05, 0.2, 0.5, 0.75, 1.0, 1.5]):
            for shape in _shapes(self.name):
                values = _natural_values(self.name, wn, shape)
                num, den = named_network(self.name).admittance(values)
                y = abs(np.polyval(num, 1j * omega_s) / np.polyval(den, 1j * omega_s))
                out.append((_pad(num * c / y, 3), _pad(den, 3)))
        return out

    def contains(self, num: np.ndarray, den: np.ndarray, rtol: float = 1e-9) -> bool:
        """Whether (N, D) satisfies this family's relations (relative tolerance ``rtol``)."""
        num, den = _pad(num, self.size), _pad(den, self.size)
        scale = np.abs(num).max() * np.abs(den).max() + 1e-300
        E, G = self.numerator_rows(den)
        return bool(np.all(np.abs(E @ num) <= rtol * scale * 10)
                    and np.all(G @ num >= -rtol * scale * 10))


def _shapes(name: str) -> list[tuple[float, ...]]:
    if name == "SC-4":
        return [(0.1, 0.2), (0.1, 0.5), (0.3, 1.3)]
    return [(z,) for z in (0.25, 0.7, 2.0)]


def _natural_values(name: str, omega_n: float, shape: tuple[float, ...]) -> dict[str, float]:
    if name == "SC-2":
        return sc2_from_natural(omega_n=omega_n, zeta=shape[0], k=1.0)
    if name == "SC-3":
        return sc3_from_natural(omega_n=omega_n, zeta=shape[0], c=1.0)
    return sc4_from_natural(zeta1=shape[0], zeta2=shape[1], omega_n=omega_n, c1=1.0)


#: Former name (kept: the module is importable); not :class:`topologies.Family`.
Family = DesignFamily


def pr_family(degree: int) -> DesignFamily:
    """All PR admittances N/D with deg N, deg D ≤ ``degree`` (McMillan degree ≤ degree).

    Parameters
    ----------
    degree : int
        The order, 0 … 12.

    Returns
    -------
    DesignFamily
        The family ``("PR", degree)``.

    Raises
    ------
    ParameterError
        A degree outside 0 … 12 or not an integer.
    """
    if not (isinstance(degree, int) and 0 <= degree <= 12):
        raise ParameterError(f"order must be an integer in 0 … 12, got {degree!r}")
    return DesignFamily("PR", degree)


def network_family(name: str) -> DesignFamily:
    """The fixed-structure family of SC-2, SC-3 or SC-4 (degree 2).

    Parameters
    ----------
    name : str
        ``"SC-2"``, ``"SC-3"`` or ``"SC-4"`` (also ``"sc3"``, ``"SC_3"``).

    Returns
    -------
    DesignFamily
        The family, of degree 2.

    Raises
    ------
    ParameterError
        Any other name.
    """
    key = name.strip().upper().replace("_", "-")
    if key.startswith("SC") and not key.startswith("SC-"):
        key = "SC-" + key[2:]
    if key not in FAMILY_NAMES:
        raise ParameterError(f"the convex method supports the families {list(FAMILY_NAMES)} "
                             f"and --order N (all PR functions), not {name!r}")
    return DesignFamily(key, 2)


def _pad(p: np.ndarray, size: int) -> np.ndarray:
    p = np.asarray(p, dtype=float)
    if p.size > size:
        if np.any(p[: p.size - size]):
            raise ParameterError(f"polynomial {p.tolist()} has degree above {size - 1}")
        return p[p.size - size:]
    return np.concatenate([np.zeros(size - p.size), p])
