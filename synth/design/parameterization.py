"""Optimisation variables of a design target: a network's elements, or SC-5's biquadratic.

A :class:`Parameterization` maps an unconstrained-looking vector ``z`` to an admittance.
Networks use logarithms of element values, so every iterate is a passive network
(SC-1…SC-4: element values > 0 is passivity); SC-5 uses non-negative coefficients and adds
the biquadratic PR condition (``docs/problem.md``, "Elements") as an inequality.

* :class:`NetworkParameterization`: ``z = log(values)``, values in
  ``network.element_names`` order (k in N·m/rad, c in N·m·s/rad, b in kg·m²).
* :class:`BiquadraticParameterization` (SC-5): square roots of the scaled coefficients of
  ``Y = (a2 s² + a1 s + a0)/(d2 s² + d1 s + d0)``, each in [0, SC5_U_MAX], constrained by
  the biquadratic PR test ``a1 d1 ≥ (√(a0 d2) − √(a2 d0))²``.  Zero is a bound, not a
  limit, so the closure of the PR biquadratic set is covered: the degenerate ones
  (d0 = 0, a2 = 0, a0 = 0, d2 = 0: SC-2, SC-3, p(k,s(c,b)), a parallel inerter …) are
  points of it.  Natural parameters (k, ω1, ω2, ζ1, ζ2) are accepted and reported where
  they exist.

``design_target("SC-2")`` / ``design_target("s(k,c,b)")`` / ``design_target("SC-5")``
returns the right one.  Hand starts (the study's published hand designs where the study
gives them; otherwise our own documented starts) come with :func:`hand_start`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from synth.errors import ParameterError
from synth.networks import HAND_DESIGNS, NAMED_NETWORKS, Biquadratic, Network, parse, resolve_network
from synth.networks.named import _normalize_name, sc2_from_natural

#: The study's nominal steering damper (N·m·s/rad).
NOMINAL_DAMPER = 6.944
#: Frequency (rad/s) at which generic and random starts are scaled to |Y| = NOMINAL_DAMPER
#: (the study's cusp B of the straight-running Nyquist plot).
MATCH_FREQUENCY = 33.8

SC5_NAMES = ("k", "omega1", "omega2", "zeta1", "zeta2")


class Parameterization:
    """Interface: names, z ↔ params, admittance, batched response, extra constraints."""

    label: str
    names: tuple[str, ...]

    @property
    def size(self) -> int:
        return len(self.names)

    def params(self, z: np.ndarray) -> dict[str, float]:
        return dict(zip(self.names, np.exp(np.asarray(z, float)).tolist()))

    def z_from(self, params: Mapping[str, float]) -> np.ndarray:
        unknown = sorted(set(params) - set(self.names))
        missing = [n for n in self.names if n not in params]
        if unknown or missing:
            raise ParameterError(f"{self.label}: parameters must be exactly {list(self.names)}"
                                 f" (unknown {unknown}, missing {missing})")
        vals = np.array([float(params[n]) for n in self.names])
        bad = ~np.isfinite(vals) | (vals <= 0)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ParameterError(f"{self.label}: parameter {self.names[i]} must be positive and "
                                 f"finite, got {vals[i]}")
        return np.log(vals)

    def admittance(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def response(self, Z: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Y(jω) for every row of Z (n_vec, size): complex (n_vec, n_freq)."""
        raise NotImplementedError

    def constraints(self, z: np.ndarray) -> np.ndarray:
        """Extra inequality constraints (≥ 0 feasible); empty for networks."""
        return np.zeros(0)

    def equalities(self, z: np.ndarray) -> np.ndarray:
        """Equality constraints (= 0) fixing redundant directions; empty for networks."""
        return np.zeros(0)

    def random_starts(self, rng: np.random.Generator, count: int, spread: float) -> list[np.ndarray]:
        raise NotImplementedError

    #: Box bounds of every variable (log values within [1e-6, 1e7] in SI units).
    bounds: tuple[float, float] = (math.log(1e-6), math.log(1e7))

    def value(self, z: np.ndarray, j: int) -> float:
        """Physical value of parameter ``names[j]`` at ``z`` (SI units)."""
        return float(math.exp(z[j]))

    def scaled(self, z: np.ndarray, j: int, log_factor: float) -> np.ndarray:
        """``z`` with parameter ``names[j]`` multiplied by exp(log_factor)."""
        out = np.array(z, float)
        out[j] += log_factor
        return out


@dataclass
class NetworkParameterization(Parameterization):
    """Element values of a spring–damper–inerter network, z = log(values)."""

    network: Network
    label: str = ""

    def __post_init__(self) -> None:
        self.names = tuple(self.network.element_names)
        self.label = self.label or str(self.network)

    def admittance(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.network.admittance(np.exp(np.asarray(z, float)))

    def response(self, Z: np.ndarray, omega: np.ndarray) -> np.ndarray:
        return self.network.frequency_response(np.exp(np.atleast_2d(Z)), omega)

    def matched(self, z: np.ndarray) -> np.ndarray:
        """z shifted so |Y(j·33.8)| = 6.944 (admittances are homogeneous of degree 1)."""
        y = abs(self.response(z[None, :], np.array([MATCH_FREQUENCY]))[0, 0])
        return z + math.log(NOMINAL_DAMPER / y)

    def generic_start(self) -> np.ndarray:
        base = {"k": 200.0, "c": NOMINAL_DAMPER, "b": 0.2}
        return self.matched(np.log([base[e.kind.value] for e in self.network.elements]))

    def random_starts(self, rng: np.random.Generator, count: int, spread: float) -> list[np.ndarray]:
        base = self.generic_start()
        half = 0.5 * math.log(spread)
        return [self.matched(base + rng.uniform(-1, 1, self.size) * math.log(spread))
                + rng.uniform(-half, half) for _ in range(count)]


#: SC-5's optimisation variables, named after the coefficients they set.
SC5_COEFFICIENTS = ("a2", "a1", "a0", "d2", "d1", "d0")
#: Upper bound of SC-5's square-root variables (coefficients up to 1e6 in the scaled units).
SC5_U_MAX = 1e3
#: A leading denominator coefficient below this fraction of the next one is taken as zero:
#: its pole lies beyond 1e6·33.8 rad/s (changes Y on the design band by ≤ ~2e-6 relative),
#: and keeping it would put entries ~1e7 times the rest into the closed-loop matrix.
SC5_NEGLIGIBLE = 1e-6


@dataclass
class BiquadraticParameterization(Parameterization):
    """SC-5: every PR biquadratic, boundary included (the closure of the PR set).

    Variables u = (p2, p1, p0, q2, q1, q0) ∈ [0, SC5_U_MAX]⁶, in the scaled frequency
    σ = s/ω₀ (ω₀ = 33.8 rad/s) and scaled admittance Y/Y₀ (Y₀ = 6.944 N·m·s/rad):

        Y(s) = Y₀ (p2² σ² + p1² σ + p0²) / (q2² σ² + q1² σ + q0²).

    Every coefficient is ≥ 0 by construction and may be exactly 0 (a bound), so the
    degenerate biquadratics — d0 = 0 (a pole at the origin: a spring in parallel), a2 = 0,
    a0 = 0 (SC-2, SC-3 types), d2 = 0 (an inerter in parallel: improper) — are points of the
    set, not limits.  The biquadratic PR condition is, with √(a_i d_j) = p_i q_j,

        p1² q1² − (p0 q2 − p2 q0)² ≥ 0     (divided by (Σ q²)² to make it scale free).

    Y is invariant under u → t·u; the equality Σ q² = 1 (:meth:`equalities`) removes that
    direction, which SLSQP could otherwise follow to q = 0 (den ≡ 0).  Parameters are reported as the coefficients with the denominator's leading
    non-zero coefficient 1 (``a2 … d0``, SI units so that Y = Σ aᵢsⁱ / Σ dᵢsⁱ is in
    N·m·s/rad with s in rad/s), plus the natural parameters k, omega1, omega2,
    zeta1, zeta2 where they exist (a2, a0, d2, d0 > 0).  :meth:`z_from` accepts either set.
    """

    label: str = "SC-5"

    def __post_init__(self) -> None:
        self.names = SC5_COEFFICIENTS
        self.bounds = (0.0, SC5_U_MAX)

    # -- variables ↔ coefficients
    def coefficients(self, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(numerator, denominator) in s, highest power first, each (n_vec, 3)."""
        U = np.atleast_2d(np.asarray(Z, float))
        if U.shape[-1] != 6 or not np.all(np.isfinite(U)):
            raise ParameterError("SC-5 needs 6 finite variables (p2, p1, p0, q2, q1, q0)")
        P, Q = U[:, :3] ** 2, U[:, 3:] ** 2
        S = Q.sum(axis=1)
        if np.any(S <= 0):
            raise ParameterError("SC-5: the denominator is identically zero")
        Q = _drop_negligible_leading(Q)
        powers = MATCH_FREQUENCY ** -np.arange(2, -1, -1.0)      # σ^i = s^i/ω0^i
        num = NOMINAL_DAMPER * P * powers / S[:, None]
        den = Q * powers / S[:, None]
        return num, den

    def biquadratic(self, z: np.ndarray) -> Biquadratic:
        num, den = self.coefficients(z)
        lead = den[0][np.flatnonzero(den[0] > 0)[0]]
        return Biquadratic(*(num[0] / lead).tolist(), *(den[0] / lead).tolist())

    def params(self, z: np.ndarray) -> dict[str, float]:
        bq = self.biquadratic(z)
        out = dict(zip(SC5_COEFFICIENTS, (bq.a2, bq.a1, bq.a0, bq.d2, bq.d1, bq.d0)))
        if min(bq.a2, bq.a0, bq.d2, bq.d0) > 0:
            out.update(bq.natural())
        return out

    def z_from(self, params: Mapping[str, float]) -> np.ndarray:
        keys = set(params)
        if set(SC5_COEFFICIENTS) <= keys and keys <= set(SC5_COEFFICIENTS) | set(SC5_NAMES):
            coeffs = np.array([float(params[n]) for n in SC5_COEFFICIENTS])
            if not np.all(np.isfinite(coeffs)) or np.any(coeffs < 0) or not np.any(coeffs[3:] > 0):
                raise ParameterError("SC-5 coefficients must be finite and ≥ 0 with some d_i > 0, "
                                     f"got {dict(zip(SC5_COEFFICIENTS, coeffs.tolist()))}")
        elif keys == set(SC5_NAMES):
            vals = {n: float(params[n]) for n in SC5_NAMES}
            bad = [n for n, v in vals.items() if not (math.isfinite(v) and v > 0)]
            if bad:
                raise ParameterError(f"SC-5: parameter {bad[0]} must be positive and finite, "
                                     f"got {vals[bad[0]]}")
            bq = Biquadratic.from_natural(**vals)
            coeffs = np.array([bq.a2, bq.a1, bq.a0, bq.d2, bq.d1, bq.d0])
        else:
            raise ParameterError(f"SC-5: parameters must be the coefficients {list(SC5_COEFFICIENTS)}"
                                 f" or the natural parameters {list(SC5_NAMES)}; got {sorted(keys)}")
        return self.z_from_coefficients(coeffs[:3], coeffs[3:])

    @staticmethod
    def z_from_coefficients(num: np.ndarray, den: np.ndarray) -> np.ndarray:
        """Variables of Y = num/den (highest power first, degree ≤ 2, coefficients ≥ 0)."""
        num = np.concatenate([np.zeros(3 - len(num)), np.asarray(num, float)])
        den = np.concatenate([np.zeros(3 - len(den)), np.asarray(den, float)])
        if np.any(num < 0) or np.any(den < 0) or not np.any(den > 0) or len(num) > 3 or len(den) > 3:
            raise ParameterError(f"not a biquadratic with non-negative coefficients: {num}/{den}")
        powers = MATCH_FREQUENCY ** np.arange(2, -1, -1.0)
        P, Q = num * powers / NOMINAL_DAMPER, den * powers
        scale = Q.sum()
        return np.sqrt(np.concatenate([P, Q]) / scale)

    def admittance(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        num, den = self.coefficients(z)
        return num[0], den[0]

    def response(self, Z: np.ndarray, omega: np.ndarray) -> np.ndarray:
        num, den = self.coefficients(Z)
        s = 1j * np.asarray(omega, float)[None, :]
        return ((num[:, :1] * s + num[:, 1:2]) * s + num[:, 2:]) / (
            (den[:, :1] * s + den[:, 1:2]) * s + den[:, 2:])

    def constraints(self, z: np.ndarray) -> np.ndarray:
        """PR margin (p1q1)² − (p0q2 − p2q0)², over (Σq²)² (≥ 0 iff PR; scale free)."""
        U = np.asarray(z, float)
        p2, p1, p0 = U[:3]
        q = np.sqrt(_drop_negligible_leading(U[None, 3:] ** 2)[0])
        S = float(np.sum(U[3:] ** 2))
        return np.array([((p1 * q[1]) ** 2 - (p0 * q[0] - p2 * q[2]) ** 2) / S ** 2])

    def equalities(self, z: np.ndarray) -> np.ndarray:
        """Σ q² − 1: fixes the common scale (else SLSQP can step to q = 0, den ≡ 0)."""
        return np.array([float(np.sum(np.asarray(z, float)[3:] ** 2)) - 1.0])

    # -- robustness helpers: relative changes of one coefficient
    def value(self, z: np.ndarray, j: int) -> float:
        return float(self.params(z)[SC5_COEFFICIENTS[j]])

    def scaled(self, z: np.ndarray, j: int, log_factor: float) -> np.ndarray:
        out = np.array(z, float)
        out[j] *= math.exp(0.5 * log_factor)              # coefficient ∝ variable²
        return out

    def random_starts(self, rng: np.random.Generator, count: int, spread: float) -> list[np.ndarray]:
        out = []
        for _ in range(count):
            w1, w2 = np.exp(rng.uniform(np.log(10.0), np.log(80.0), 2))
            z1, z2 = np.exp(rng.uniform(np.log(0.05), np.log(2.0), 2))
            need = (w1 - w2) ** 2 / (4 * w1 * w2)
            if z1 * z2 < 1.2 * need:                      # lift onto the PR side
                lift = math.sqrt(1.2 * need / (z1 * z2))
                z1, z2 = z1 * lift, z2 * lift
            bq = Biquadratic.from_natural(1.0, w1, w2, z1, z2)
            y = abs(bq.frequency_response(np.array([MATCH_FREQUENCY]))[0])
            k = NOMINAL_DAMPER / y * math.exp(rng.uniform(-0.5, 0.5) * math.log(spread))
            out.append(self.z_from_coefficients(k * bq.numerator, bq.denominator))
        return out


def _drop_negligible_leading(Q: np.ndarray) -> np.ndarray:
    """Denominator rows (q2², q1², q0²) with a negligible leading coefficient set to 0."""
    Q = np.array(Q, float)
    q2, q1, q0 = Q[:, 0], Q[:, 1], Q[:, 2]              # views: the updates land in Q
    q2[(q2 > 0) & (q2 < SC5_NEGLIGIBLE * np.maximum(q1, q0))] = 0.0
    q1[(q2 == 0) & (q1 > 0) & (q1 < SC5_NEGLIGIBLE * q0)] = 0.0
    return Q


def design_target(name_or_text: str | Network | Parameterization) -> Parameterization:
    """A parameterisation for 'SC-1'…'SC-5', a network string / graph JSON, or a Network."""
    if isinstance(name_or_text, Parameterization):
        return name_or_text
    if isinstance(name_or_text, Network):
        return NetworkParameterization(name_or_text, label=_label_of(name_or_text))
    text = str(name_or_text)
    if _normalize_name(text) in ("SC-5", "BIQUADRATIC"):
        return BiquadraticParameterization()
    network = resolve_network(text)
    key = _normalize_name(text)
    return NetworkParameterization(network, label=key if key in NAMED_NETWORKS else str(network))


def _label_of(network: Network) -> str:
    for name, text in NAMED_NETWORKS.items():
        if str(network) == text:
            return name
    return str(network)


def hand_start(target: Parameterization) -> tuple[str, dict[str, float]]:
    """(label, params) of the hand start of a target.

    SC-1: the nominal damper 6.944 N·m·s/rad.  SC-3, SC-4: the study's published hand
    designs (``docs/problem.md``).  SC-2: *our* start (the study publishes none): ωn = 33.8 rad/s,
    ζ = √(bk)/(2c) = 0.5, k = 236 N·m/rad (c ≈ 7 N·m·s/rad).  SC-5: the SC-4 hand design's
    natural parameters (k = 10, ω1 = ω2 = 25 rad/s, ζ1 = 0.1, ζ2 = 0.4); SC-5's further
    default starts (the boundary networks' optima) are added by the SQP.  Any other network:
    every k = 200, c = 6.944, b = 0.2, rescaled to |Y(j·33.8)| = 6.944.
    Random starts: log-uniform shape within ``spread``, rescaled the same way, then one
    common factor log-uniform within √spread.
    """
    if isinstance(target, BiquadraticParameterization):
        return "hand (SC-4 notch as SC-5)", dict(zip(SC5_NAMES, (10.0, 25.0, 25.0, 0.1, 0.4)))
    assert isinstance(target, NetworkParameterization)
    label = _study_label(target)
    if label == "SC-1":
        return "hand (nominal damper)", {"c": NOMINAL_DAMPER}
    if label in HAND_DESIGNS:
        return "hand (study)", dict(HAND_DESIGNS[label])
    if label == "SC-2":
        return "hand (ours)", sc2_from_natural(omega_n=33.8, zeta=0.5, k=236.0)
    return "generic", target.params(target.generic_start())


def _study_label(target: "NetworkParameterization") -> str:
    """The study's name (SC-1 … SC-4) of a target whose network is one of them, whatever
    its label: the search names its networks by their strings, and ``s(k,c,b)`` started
    from the generic values instead of SC-2's start (quick paper, plant v3: J_f 106.8
    against SQP's 39.67 from SC-2's hand start)."""
    if target.label in NAMED_NETWORKS:
        return target.label
    def canonical(net) -> str:
        return str(net.canonical()) if hasattr(net, "canonical") else str(net)

    mine = canonical(target.network)
    for name, text in NAMED_NETWORKS.items():
        if canonical(parse(text)) == mine:
            return name
    return target.label


def admittance_of(network: str, params: Mapping[str, float]) -> tuple:
    """(num, den, response) of a network with element values, or of SC-5.

    Parameters
    ----------
    network : str
        SC-1 … SC-5 or a network string.
    params : mapping of str to float
        Element values (N·m/rad, N·m·s/rad, kg·m²); for SC-5 either the natural parameters
        (k, omega1, omega2, zeta1, zeta2) or the coefficients a2, a1, a0, d2, d1, d0.

    Returns
    -------
    tuple
        ``(num, den, response)``: coefficients highest power first and a function of ω
        (rad/s) giving Y(jω).

    Raises
    ------
    ParameterError
        For unknown or missing values, or an SC-5 that is not positive-real.
    """
    target = design_target(network)
    if isinstance(target, BiquadraticParameterization) and set(params) == {
            "a2", "a1", "a0", "d2", "d1", "d0"}:
        bq = Biquadratic.positive_real(**params)
        return bq.numerator, bq.denominator, bq.frequency_response
    z = target.z_from(params)
    if isinstance(target, BiquadraticParameterization):
        target.biquadratic(z).require_positive_real()
    num, den = target.admittance(z)
    return num, den, lambda omega: target.response(z[None, :], omega)[0]
