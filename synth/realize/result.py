"""The result of a realisation and its independent check.

Verification evaluates the produced network's own admittance (its tree by
:meth:`Network.frequency_response`, a graph by nodal analysis — never the algebra that
built it) against the target
num/den at ``VERIFY_POINTS`` = 200 log-spaced frequencies spanning the function's
poles and zeros (a decade beyond the smallest and the largest nonzero root magnitude), and
reports the largest relative error max |Y_net − Y| / |Y|.  A realisation is accepted when
that error is at most ``VERIFY_RTOL`` = 1e-8: the extraction steps lose a few digits each
(root finding, polynomial division), and 1e-8 still exposes any wrong element value,
which would show as an error of order one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from synth.netlist import to_spice
from synth.networks import Kind, Network, SeriesParallelNetwork
from synth.networks.elements import UNITS
from synth.realize.nodal import NodalEvaluator

VERIFY_POINTS = 200
VERIFY_RTOL = 1e-8

#: A plausible flywheel for a steering-compensator inerter: steel disc of 0.1 m diameter,
#: 10 mm thick (m ≈ 0.62 kg, J = m r²/2 ≈ 7.7e-4 kg·m²).
FLYWHEEL_J = 7.7e-4


def verification_frequencies(num, den, points: int = VERIFY_POINTS) -> np.ndarray:
    """Log-spaced ω (rad/s) a decade beyond the smallest and largest nonzero pole/zero."""
    roots = []
    for p in (np.trim_zeros(np.asarray(num, float), "f"), np.trim_zeros(np.asarray(den, float), "f")):
        if p.size > 1:
            roots.extend(np.abs(np.roots(p)))
    mags = np.array([r for r in roots if r > 0])
    lo, hi = (mags.min() / 10, mags.max() * 10) if mags.size else (0.1, 10.0)
    return np.logspace(math.log10(lo), math.log10(hi), points)


def verify(network: Network, values: dict[str, float], num, den, omega=None) -> float:
    """max over ω of |Y_net(jω) − Y(jω)| / |Y(jω)| (see the module docstring).

    Parameters
    ----------
    network : Network
        The realised network.
    values : dict of str to float
        Its element values (N·m/rad, N·m·s/rad, kg·m²).
    num : array_like
        Numerator coefficients, highest power first.
    den : array_like
        Denominator coefficients, highest power first.
    omega : array_like, optional
        Frequencies (rad/s); default the 200 verification frequencies.

    Returns
    -------
    float
        The largest relative error of the network's admittance against num/den.
    """
    omega = verification_frequencies(num, den) if omega is None else np.asarray(omega, float)
    sj = 1j * omega
    target = np.polyval(num, sj) / np.polyval(den, sj)
    return float(np.max(np.abs(response(network, values, omega) - target) / np.abs(target)))


def response(network: Network, values: dict[str, float], omega: np.ndarray) -> np.ndarray:
    """Y_net(jω) of the network itself: its tree algebra, or for a graph nodal analysis.

    A graph network's own :meth:`Network.frequency_response` enumerates spanning trees,
    exponential in the size (a 30-element RPFG bridge network takes minutes); nodal
    analysis (determinants of the admittance matrix) is polynomial and equally independent
    of how the network was built.
    """
    if isinstance(network, SeriesParallelNetwork):
        return network.frequency_response(values, omega)

    x = np.array([values[n] for n in network.element_names], dtype=float)
    return NodalEvaluator(network).response(x[None, :], np.asarray(omega, float))[0]


def flywheel_note(name: str, b: float, j: float = FLYWHEEL_J) -> str:
    """How to build inerter ``name`` = b kg·m² from a flywheel J through a gear ratio n."""
    n = math.sqrt(b / j)
    return (f"inerter {name} = {b:.4g} kg·m²: a flywheel of J = {j:.2g} kg·m² (steel disc "
            f"⌀100 mm × 10 mm) geared up by n = {n:.3g} (b = J n²) — e.g. a rack-and-pinion or "
            f"ball-screw drive of that ratio; real devices add gear inertia and friction")


@dataclass
class Realization:
    """A network that realises a target admittance, with its check.

    ``network`` is None only for a Brune realisation that needs an ideal transformer (a
    lever): then ``needs_transformer`` is True and ``spice`` / ``description`` describe it
    with coupled inductors.

    Attributes
    ----------
    network : Network or None
        The realising spring–damper–inerter network.
    values : dict[str, float]
        Element values by name: k in N·m/rad, c in N·m·s/rad, b in kg·m².
    method : str
        The realisation method that produced it (e.g. ``"catalogue"``, ``"bott-duffin"``).
    verification_error : float
        Largest relative error |Y_net − Y|/|Y| of the network's own response against the
        target over the verification frequencies (dimensionless).
    target : (numpy.ndarray, numpy.ndarray)
        The realised target (num, den), highest power first (Y in N·m·s/rad).
    needs_transformer : bool, optional
        True for a Brune realisation with ideal transformers.
    notes : list[str], optional
        Notes of the methods tried and the steps taken.
    description : str, optional
        A text description (the Brune sections when there is no network).
    spice_text : str, optional
        The SPICE subcircuit when it cannot be written from ``network`` (Brune with
        transformers).
    transformer_elements : int, optional
        Reactive elements inside Brune transformer sections.
    reduction : ReducedTarget, optional
        Set when a reduced target was realised (``realize(..., reduce=TOL)`` removed
        something, :class:`synth.realize.reduce.ReducedTarget`): its ``original`` is the
        caller's target, and ``target`` is then the reduced one.
    original_error_band : float, optional
        With ``reduction``: the network's largest relative error against the original
        target over the reduction band.
    original_error : float, optional
        With ``reduction``: the same over the original's own verification frequencies.
    """

    network: Network | None
    values: dict[str, float]
    method: str
    verification_error: float
    target: tuple[np.ndarray, np.ndarray]
    needs_transformer: bool = False
    notes: list[str] = field(default_factory=list)
    description: str = ""
    spice_text: str | None = None
    transformer_elements: int = 0  # reactive elements inside Brune transformer sections
    #: Set when a reduced target was realised (``realize(..., reduce=TOL)`` removed
    #: something): the reduction (:class:`synth.realize.reduce.ReducedTarget`) whose
    #: ``original`` is the caller's target; ``target`` is then the reduced one.
    reduction: object | None = None
    #: The network against the ORIGINAL target: max relative error over the reduction
    #: band, and over the original's own verification frequencies (set with ``reduction``).
    original_error_band: float | None = None
    original_error: float | None = None

    @property
    def target_realised(self) -> str:
        """"exact" (the caller's target) or "reduced" (a reduced target, see ``reduction``)."""
        return "reduced" if self.reduction is not None else "exact"

    @property
    def element_count(self) -> int:
        return len(self.values) + self.transformer_elements

    @property
    def reactive_count(self) -> int:
        return sum(1 for n in self.values if n[0] in "kb") + self.transformer_elements

    def spice(self, name: str = "compensator") -> str:
        """SPICE subcircuit (force–current analogy)."""
        if self.spice_text is not None:  # Brune with transformers: written as "compensator"
            import re

            return re.sub(r"^(\.subckt|\.ends) compensator\b", lambda m: f"{m.group(1)} {name}",
                          self.spice_text, flags=re.MULTILINE)

        return to_spice(self.network, self.values, name)

    def network_json(self):
        if self.network is None:
            return None
        if isinstance(self.network, SeriesParallelNetwork):
            return str(self.network)
        return self.network.to_json()

    def to_dict(self) -> dict:
        kinds = {"k": Kind.SPRING, "c": Kind.DAMPER, "b": Kind.INERTER}
        elements = [{"name": n, "kind": n[0], "word": kinds[n[0]].word, "value": v,
                     "unit": UNITS[kinds[n[0]]]} for n, v in self.values.items()]
        return {
            "network": self.network_json(),
            "method": self.method,
            "elements": elements,
            "element_count": self.element_count,
            "counts": {kind: sum(1 for n in self.values if n[0] == kind) for kind in "kcb"},
            "reactive_count": self.reactive_count,
            "verification_error": self.verification_error,
            "verification": {"points": VERIFY_POINTS, "rtol": VERIFY_RTOL,
                             "omega_range_rad_s": [float(w) for w in
                                                   verification_frequencies(*self.target)[[0, -1]]]},
            "needs_transformer": self.needs_transformer,
            "target_realised": self.target_realised,
            "reduction": None if self.reduction is None else self.reduction.to_dict(),
            "original_target": None if self.reduction is None else {
                "num": list(map(float, self.reduction.original[0])),
                "den": list(map(float, self.reduction.original[1]))},
            "error_vs_original": None if self.reduction is None else {
                "band": self.original_error_band,
                "band_rad_s": list(self.reduction.band),
                "verification_range": self.original_error},
            "target": {"num": list(map(float, self.target[0])), "den": list(map(float, self.target[1]))},
            "notes": list(self.notes),
            "description": self.description,
        }
#: Former spelling (kept: public name).
Realisation = Realization


