"""Pluggable tyre force models.

Conventions (SAE, as in the whole plant): x forward along the wheel heading, y right,
z down.  Inputs are the vertical load ``Fz`` (N, positive in compression), the
longitudinal slip ``kappa = −v_sx/V_x``, the lateral slip angle ``alpha = atan(−v_sy/V_x)``
(rad; positive when the contact slides to the left) and the camber angle ``gamma`` (rad,
positive when the wheel leans right).  Outputs ``Fx, Fy`` (N, on the tyre from the road,
along the wheel heading and its ground-plane normal) and the aligning moment ``Mz``
(N·m about the downward vertical).

Every function is complex-analytic in its inputs (no ``abs``/``max`` of state-dependent
quantities), so the plant is differentiated by the complex step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from synth.errors import ParameterError

_SMOOTH = 1e-12  # |x| ≈ sqrt(x² + _SMOOTH): analytic and exact to 1e-6 rad


def _abs(x):
    return np.sqrt(x * x + _SMOOTH)


def _sign(x):
    return np.sign(np.real(x))


def _mf(B, C, E, x):
    """The Magic Formula argument ``C atan(Bx − E(Bx − atan Bx))``."""
    bx = B * x
    return C * np.arctan(bx - E * (bx - np.arctan(bx)))


class TyreModel:
    """Base class: steady forces from load, slips and camber, plus lateral relaxation.

    Relaxed tyres (``relaxed``) lag the **slip angle**: the plant carries a relaxed slip
    angle α' per tyre with ``σ/V_x dα'/dt + α' = α`` and evaluates :meth:`forces` at
    (Fz, κ, α', γ), so the lateral force and the aligning moment follow the lagged slip
    while camber (and κ) act at once (see :mod:`synth.plant.model`).
    """

    #: Whether the slip angle is relaxed (a first-order state per tyre).
    relaxed: bool = True
    #: Camber relaxation length as a multiple r of σ (0: camber acts at once, the plant-v2
    #: form).  With r > 0 the plant also lags the camber the forces see:
    #: ``r σ/V_x dγ'/dt + γ' = γ`` (see :mod:`synth.plant.model`).
    camber_relaxation_ratio: float = 0.0

    def forces(self, Fz, kappa, alpha, gamma):
        raise NotImplementedError

    def forces_from_velocities(self, Fz, v_sx, v_sy, V_x, gamma):
        """Forces from slip velocities (m/s) of the contact and forward speed ``V_x`` (m/s)."""
        kappa = -v_sx / V_x
        alpha = np.arctan(-v_sy / V_x)
        return self.forces(Fz, kappa, alpha, gamma)

    def relaxation_length(self, Fz, V_x=0.0, gamma=0.0):
        """Lateral relaxation length σ (m) at load ``Fz`` (N), forward speed ``V_x`` (m/s)
        and camber ``gamma`` (rad)."""
        raise NotImplementedError

    def describe(self) -> dict[str, Any]:
        return {"model": type(self).__name__}


@dataclass
class LinearTyre(TyreModel):
    """Linear tyre: ``Fy = Fz (C_α α + C_γ γ)``, ``Fx = Fz C_κ κ``, ``Mz = −trail·Fy_α``.

    Coefficients are normalised by the load (1/rad); ``relaxation`` σ in m (constant).  As
    for every relaxed tyre the plant evaluates it at the relaxed slip angle, so the slip
    force and ``Mz`` lag while the camber force acts at once.

    Parameters
    ----------
    cornering : float
        C_α, cornering stiffness per unit load (1/rad).
    camber : float
        C_γ, camber stiffness per unit load (1/rad).
    longitudinal : float
        C_κ, longitudinal slip stiffness per unit load (dimensionless).
    trail : float
        Pneumatic trail (m).
    relaxation : float
        Relaxation length σ (m).
    camber_relaxation_ratio : float
        r of the camber lag ``r σ/V dγ'/dt + γ' = γ`` (0: camber acts at once, every
        shipped plant).
    """

    cornering: float = 15.0
    camber: float = 0.8
    longitudinal: float = 25.0
    trail: float = 0.03
    relaxation: float = 0.2
    camber_relaxation_ratio: float = 0.0

    def forces(self, Fz, kappa, alpha, gamma):
        fy_slip = Fz * self.cornering * alpha
        return Fz * self.longitudinal * kappa, fy_slip + Fz * self.camber * gamma, -self.trail * fy_slip

    def relaxation_length(self, Fz, V_x=0.0, gamma=0.0):
        return self.relaxation + 0.0 * Fz

    def describe(self):
        out = {"model": "LinearTyre", "cornering": self.cornering, "camber": self.camber,
               "longitudinal": self.longitudinal, "trail": self.trail, "relaxation": self.relaxation}
        if self.camber_relaxation_ratio:
            out["camber_relaxation_ratio"] = self.camber_relaxation_ratio
        return out


@dataclass
class PenaltyTyre(TyreModel):
    """Rolling-constraint limit: ``F = −c·v_slip`` in both directions, no moment, no lag.

    As the contact damping ``c`` (N·s/m) tends to infinity the contact slip velocity tends
    to zero: the knife-edge, no-slip rolling constraint of the Whipple bicycle (valid down
    to zero speed, unlike a slip-angle tyre).

    Parameters
    ----------
    damping : float
        Contact damping c (N·s/m).
    relaxed : bool
        Carry a relaxed slip state (normally not: the constraint has no lag).
    """

    damping: float = 1e7
    relaxed: bool = False

    def forces_from_velocities(self, Fz, v_sx, v_sy, V_x, gamma):
        return -self.damping * v_sx, -self.damping * v_sy, 0.0 * v_sx

    def relaxation_length(self, Fz, V_x=0.0, gamma=0.0):
        return 0.0 * Fz

    def describe(self):
        return {"model": "PenaltyTyre", "damping": self.damping}


@dataclass
class MagicFormulaMC(TyreModel):
    """The motorcycle Magic Formula (MF-MC) of Sharp, Evangelou & Limebeer (2004), with the
    coefficient names of ``gsxr1000.json``.

    Written in ISO axes (Pacejka) and mirrored into SAE: ``Fy_SAE(α, γ) = −Fy_ISO(−α, −γ)``,
    ``Mz_SAE(α, γ) = −Mz_ISO(−α, −γ)``; with ``rby3`` dropped (the default) the model is
    exactly left/right symmetric.

    **Sources.**  The paper itself (SEL 2004, Vehicle System Dynamics 42) and Pacejka's
    MF-MC chapter were *not* available to the project; only their abstracts.  The equations
    below follow a tyre review (2026-12-13) that read two public implementations of this
    model: MBSim's ``MagicFormulaSharp`` (mbsim-env/mbsim,
    ``kernel/mbsim/constitutive_laws/magic_formula_sharp.cc``, whose parameter names pKy1..7,
    pEy4, qBz9, qDz8..11, rBy3 … are those of the json) and an independent MATLAB script; the
    two agree.  That they are faithful to SEL 2004 is an inference (highly likely, not
    verified against the paper); equation numbers of the paper are therefore not quoted.
    Inferences of the name mapping: ``pcy1 = Cy``, ``pcy2 = Cγ``, ``pey5 = Eγ`` (from the
    json's order and MBSim's names), ``pdy2 = pdy3 = 0`` (absent from the json; honoured if
    present), ``qez3`` (in the json, not in MBSim) kept as a ``dfz²`` term of ``Et``.

    Formulas (``dfz = (Fz − Fz0)/Fz0``; ISO signs; ``mf(B, C, E, x) = C atan(Bx − E(Bx − atan Bx))``):

    * longitudinal: ``Fx0 = Dx sin(mf(Bx, Cx, Ex, κ))``, ``Cx = pcx1``,
      ``Dx = (pdx1 + pdx2 dfz) Fz``, ``Kx = Fz (pkx1 + pkx2 dfz) exp(pkx3 dfz)``,
      ``Bx = Kx/(Cx Dx)``, ``Ex = (pex1 + pex2 dfz + pex3 dfz²)(1 − pex4 sgn κ)``;
    * lateral: ``Fy0 = Dy sin(mf(By, Cy, Ey, α) + mf(Bγ, Cγ, Eγ, γ))`` with
      ``Dy = pdy1 exp(pdy2 dfz) Fz/(1 + pdy3 γ²)``,
      ``Kyα = pky1 Fz0 sin(pky2 atan(Fz/((pky3 + pky4 γ²) Fz0)))/(1 + pky5 γ²)``,
      ``By = Kyα/(Cy Dy)``, ``Ey = pey1 + pey2 γ² + pey4 γ sgn α``,
      ``Kyγ = (pky6 + pky7 dfz) Fz``, ``Bγ = Kyγ/(Cγ Dy)``, ``Eγ = pey5``;
    * combined slip: ``Fx = Gxα Fx0``, ``Gxα = cos(rcx1 atan(rbx1 cos(atan(rbx2 κ)) α))``;
      ``Fy = Gyκ Fy0``, ``Gyκ = cos(rcy1 atan(rby1 cos(atan(rby2 (α − rby3))) κ))`` (``rby3``
      only with ``keep_rby3=True``: a fitted asymmetry that breaks the mirror symmetry);
    * aligning moment: ``Mz = (−t Gyκ Fy0(α, γ = 0) + Mzr) cos α`` — the trail multiplies the
      camber-free lateral force; camber enters through ``Mzr`` only — with
      ``t = Dt cos(mf(Bt, Ct, Et, αt,eq))``, ``αt,eq² = α² + (Kx κ/Kyα0)²``,
      ``Bt = (qbz1 + qbz2 dfz)(1 + qbz5 |γ| + qbz6 γ²)``, ``Ct = qcz1``,
      ``Dt = Fz (R0/Fz0)(qdz1 + qdz2 dfz)(1 + qdz3 |γ| + qdz4 γ²)``,
      ``Et = (qez1 + qez2 dfz + qez3 dfz²)(1 + qez5 γ (2/π) atan(Bt Ct α))``;
      ``Mzr = Dr cos(atan(Br αr,eq))``, ``αr,eq² = αr² + (Kx κ/Kyα0)²``,
      ``αr = α + (qhz3 + qhz4 dfz) γ``, ``Br = qbz9 + qbz10 By0 Cy``,
      ``Dr = Fz R0 ((qdz8 + qdz9 dfz) γ + (qdz10 + qdz11 dfz) γ|γ|)``; ``Kyα0``, ``By0`` at γ = 0.
      ``t`` and ``cos(atan(Br x))`` are even in their slip argument, so the sign factors of
      the equivalent slips are immaterial and are left out (the functions stay analytic).
    * **R0 = the crown radius** (``crown_radius``, m) — MBSim's moment length scale (its older
      code uses "unloaded radius − rim radius", the newer ``getCrownRadius()``; the MATLAB
      script uses 0.08 m).  Inference for the paper.  The plant sets it to the crown radius of
      the wheel the tyre is mounted on (:func:`synth.plant.params.from_layout`);
      ``unloaded_radius`` (the wheel radius) is kept for information only.
    * relaxation (see :meth:`relaxation_length`): ``σ = Kyα(Fz, γ)(c1 + c2 V + c3 V²)``.

    No ``s·Fx`` term and no vertical shifts (no coefficients for them).  The overturning
    moment comes from the contact point moving round the toroidal crown (plant geometry).

    Parameters
    ----------
    coefficients : dict of str to float
        The MF-MC coefficients by name (pcx1 … qdz11), dimensionless or as the
        formulas above require.
    nominal_load : float
        Fz0 (N).
    relaxation_coefficients : sequence of float
        (c1, c2, c3) of σ = Kyα (c1 + c2 V + c3 V²) (σ in m, V in m/s).
    unloaded_radius : float
        The wheel radius (m), for information.
    relaxed : bool
        Lag the slip angle (a first-order state per tyre).
    crown_radius : float, optional
        R0, the moment length scale (m); set by the plant from the wheel.
    keep_rby3 : bool
        Keep the fitted asymmetry rBy3 (breaks the left/right symmetry).
    camber_relaxation_ratio : float
        r of the camber lag ``r σ/V dγ'/dt + γ' = γ`` (0: camber acts at once, every
        shipped plant).
    """

    coefficients: dict[str, float]
    nominal_load: float
    relaxation_coefficients: Sequence[float]
    unloaded_radius: float = 0.3
    relaxed: bool = True
    crown_radius: float | None = None
    keep_rby3: bool = False
    camber_relaxation_ratio: float = 0.0
    _c: dict[str, float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._c = {k.lower(): float(v) for k, v in self.coefficients.items()}
        r = self.camber_relaxation_ratio
        if not (np.isfinite(r) and 0.0 <= r <= 5.0):
            raise ParameterError(f"parameter 'camber_relaxation_ratio': {r!r} is not in [0, 5] "
                                 "(camber relaxation length / side-slip relaxation length)")

    def _k(self, name: str) -> float:
        return self._c.get(name, 0.0)

    @property
    def moment_radius(self) -> float:
        """R0 of ``Dt`` and ``Dr``: the crown radius (m)."""
        if self.crown_radius is None:
            raise ValueError("MagicFormulaMC: crown_radius (the moment length scale R0) is not set")
        return self.crown_radius

    # ------------------------------------------------------------------ pieces
    def cornering_stiffness(self, Fz, gamma=0.0):
        """Kyα (N/rad) at load Fz (N) and camber γ (rad)."""
        k, fz0 = self._k, self.nominal_load
        g2 = gamma * gamma
        return (k("pky1") * fz0 * np.sin(k("pky2") * np.arctan(Fz / ((k("pky3") + k("pky4") * g2) * fz0)))
                / (1 + k("pky5") * g2))

    def camber_stiffness(self, Fz):
        """Kyγ (N/rad) at load Fz (N)."""
        k, fz0 = self._k, self.nominal_load
        return (k("pky6") + k("pky7") * (Fz - fz0) / fz0) * Fz

    def _dy(self, Fz, gamma):
        k, fz0 = self._k, self.nominal_load
        return Fz * k("pdy1") * np.exp(k("pdy2") * (Fz - fz0) / fz0) / (1 + k("pdy3") * gamma * gamma)

    def _fy0(self, Fz, alpha, gamma):
        """Pure-slip lateral force (ISO)."""
        k = self._k
        cy, cg = k("pcy1"), k("pcy2")
        dy = self._dy(Fz, gamma)
        by = self.cornering_stiffness(Fz, gamma) / (cy * dy)
        bg = self.camber_stiffness(Fz) / (cg * dy)
        ey = k("pey1") + k("pey2") * gamma * gamma + k("pey4") * gamma * _sign(alpha)
        return dy * np.sin(_mf(by, cy, ey, alpha) + _mf(bg, cg, k("pey5"), gamma))

    def _iso(self, Fz, kappa, alpha, gamma):
        k, fz0, r0 = self._k, self.nominal_load, self.moment_radius
        dfz = (Fz - fz0) / fz0
        g2 = gamma * gamma
        abs_g = _abs(gamma)
        # longitudinal
        cx = k("pcx1")
        dx = (k("pdx1") + k("pdx2") * dfz) * Fz
        kx = Fz * (k("pkx1") + k("pkx2") * dfz) * np.exp(k("pkx3") * dfz)
        ex = (k("pex1") + k("pex2") * dfz + k("pex3") * dfz ** 2) * (1 - k("pex4") * _sign(kappa))
        fx0 = dx * np.sin(_mf(kx / (cx * dx), cx, ex, kappa))
        # combined-slip weights
        gxa = np.cos(k("rcx1") * np.arctan(k("rbx1") * np.cos(np.arctan(k("rbx2") * kappa)) * alpha))
        shift = k("rby3") if self.keep_rby3 else 0.0
        gyk = np.cos(k("rcy1") * np.arctan(k("rby1") * np.cos(np.arctan(k("rby2") * (alpha - shift))) * kappa))
        fy = gyk * self._fy0(Fz, alpha, gamma)
        # aligning moment: trail × camber-free lateral force + residual moment
        cy = k("pcy1")
        kya0 = self.cornering_stiffness(Fz, 0.0)
        by0 = kya0 / (cy * self._dy(Fz, 0.0))
        kk = kx * kappa / kya0
        alpha_t = np.sqrt(alpha * alpha + kk * kk)
        alpha_s = alpha + (k("qhz3") + k("qhz4") * dfz) * gamma
        alpha_r = np.sqrt(alpha_s * alpha_s + kk * kk)
        bt = (k("qbz1") + k("qbz2") * dfz) * (1 + k("qbz5") * abs_g + k("qbz6") * g2)
        ct = k("qcz1")
        dt = Fz * (r0 / fz0) * (k("qdz1") + k("qdz2") * dfz) * (1 + k("qdz3") * abs_g + k("qdz4") * g2)
        et = (k("qez1") + k("qez2") * dfz + k("qez3") * dfz ** 2) * (
            1 + k("qez5") * gamma * (2 / np.pi) * np.arctan(bt * ct * alpha))
        trail = dt * np.cos(_mf(bt, ct, et, alpha_t))
        br = k("qbz9") + k("qbz10") * by0 * cy
        dr = Fz * r0 * ((k("qdz8") + k("qdz9") * dfz) * gamma + (k("qdz10") + k("qdz11") * dfz) * gamma * abs_g)
        mzr = dr * np.cos(np.arctan(br * alpha_r))
        fy_g0 = gyk * self._fy0(Fz, alpha, 0.0 * gamma)
        mz = (-trail * fy_g0 + mzr) * np.cos(alpha)
        return gxa * fx0, fy, mz

    # ------------------------------------------------------------------ interface
    def forces(self, Fz, kappa, alpha, gamma):
        fx, fy_iso, mz_iso = self._iso(Fz, kappa, -alpha, -gamma)
        return fx, -fy_iso, -mz_iso

    def relaxation_length(self, Fz, V_x=0.0, gamma=0.0):
        """σ = Kyα(Fz, γ)·(c1 + c2 V + c3 V²) (m), ``V`` = forward speed ``V_x`` (m/s).

        ``c1 + c2 V + c3 V²`` (m/N) is the lateral carcass compliance ``1/K_y``, growing with
        speed; ``(c1, c2, c3)`` are the three numbers of the json (thesis Table 9.5).  Reading:
        MBSim's ``MagicFormulaSharp`` uses ``sRelax = Kyα (c1 + c2 V + c3 V²)`` with V the
        forward velocity and carries exactly the json's rear triple (9.694e-6, −1.333e-8,
        1.898e-9); that this is the thesis's law is an inference (the table's text was not
        available).  About 0.17/0.21 m (front/rear) at Fz0 and 10 m/s, 0.30/0.42 m at 75 m/s.
        ``V_x = 0`` (the default) gives the low-speed limit ``Kyα c1``.  A parameter set's
        ``relaxation_scale`` multiplies all three coefficients, hence σ.
        """
        c1, c2, c3 = self.relaxation_coefficients
        return self.cornering_stiffness(Fz, gamma) * (c1 + c2 * V_x + c3 * V_x * V_x)

    def peak_lateral_coefficient(self) -> float:
        """μ_y = pdy1 (the bound of |Fy|/Fz; at γ = 0 the pure-slip curve tends to pdy1·sin(Cy π/2))."""
        return self._k("pdy1")

    def describe(self):
        out = {"model": "MagicFormulaMC", "form": "SEL2004 (MBSim MagicFormulaSharp reading)",
                "coefficients": self._c, "nominal_load": self.nominal_load,
                "relaxation": list(self.relaxation_coefficients),
                "relaxation_law": "sigma = Kya(Fz, gamma) (c1 + c2 V + c3 V^2), V forward speed m/s",
                "R0": self.unloaded_radius, "crown_radius": self.crown_radius,
                "keep_rby3": self.keep_rby3}
        if self.camber_relaxation_ratio:      # only when set: v1/v2 keys (cache, artefacts) unchanged
            out["camber_relaxation_ratio"] = self.camber_relaxation_ratio
        return out
