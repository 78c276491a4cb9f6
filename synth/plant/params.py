"""Motorcycle parameter sets: loading, conversion to the model layout, validation.

A :class:`MotorcycleParameters` holds one machine in the layout of the Sharp & Limebeer
(2001) model (see ``synth/data/sl2001.json``): bodies, the 14 points (``[x, z]`` in the
nominal upright configuration, SAE axes, metres, origin on the ground below the rear
wheel centre), wheels and tyres, suspension, compliances and aerodynamics.

Estimates made where the files are silent (documented, overridable by keyword):

* wheel diametral inertia = half the spin inertia (thin disc) when not given;
* the fork body (``front_suspension_body``) has no rotary inertia besides its mass;
* ``Ixz`` in the files is read as the off-diagonal *entry* of the inertia tensor
  (the Meijaard et al. 2007 convention);
* rolling-resistance coefficient 0.015 (motorcycle tyres, 0.01–0.02), acting as a torque
  ``f_rr·Fz·R`` opposing wheel spin;
* sl2001's Koenen tyre formulas are not reproduced: by default its tyres are the
  MF-MC tyres of the study (``gsxr1000.json``), with sl2001's own radii, crown radii and
  radial stiffnesses (the crown radius is also the MF-MC moment length scale R0);
* the steering damper of the file is kept in ``steering_damper`` but is **not** part of
  the plant unless ``include_steering_damper=True`` (the compensator closes the loop).
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from synth.errors import ParameterError
from synth.lti import version_key
from synth.plant.kinematics import BODIES, POINTS
from synth.plant.tyres import LinearTyre, MagicFormulaMC, PenaltyTyre, TyreModel

#: Freedoms that can be locked (removed) by a parameter set.
OPTIONAL_FREEDOMS = ("lean", "twist", "fork", "swingarm")


@dataclass(frozen=True)
class Wheel:
    """One wheel and its tyre: radius R (m, centre to crown), crown radius ρ (m),
    radial stiffness (N/m), mass (kg), spin and diametral inertia (kg·m²)."""

    radius: float
    crown_radius: float
    radial_stiffness: float
    mass: float
    spin_inertia: float
    diametral_inertia: float
    tyre: TyreModel


@dataclass(frozen=True)
class MotorcycleParameters:
    """A complete parameter set of the model layout (SI units, SAE axes).

    Parameters
    ----------
    name : str
        The set's name (it enters the version key).
    masses : dict of str to float
        Body → mass (kg), for the bodies of :data:`BODIES`.
    inertias : dict of str to ndarray
        Body → 3×3 inertia tensor about its centre of mass, body axes (kg·m²).
    points : dict of str to (float, float)
        Layout points "p1" … "p14" → (x, z) in the side view (m).
    steer_axis_angle : float
        Steering axis from the vertical (rad).
    front, rear : Wheel
        The wheels with their tyres.
    front_spring, front_damper, front_preload : float
        Fork spring (N/m), damper (N·s/m) and preload (N, spring force at zero travel).
    rear_spring, rear_damper, rear_preload : float
        The same for the rear unit between p12 and p13.
    lean_stiffness, lean_damping : float
        Rider upper-body lean restraint (N·m/rad, N·m·s/rad).
    twist_stiffness, twist_damping : float
        Frame twist freedom (N·m/rad, N·m·s/rad).
    steering_stiffness, steering_damper : float
        Steering restraint (N·m/rad) and the nominal steering damper (N·m·s/rad).
    include_steering_damper : bool
        Whether the plant itself carries ``steering_damper`` (the design problem puts
        the compensator in the loop instead).
    drag_area, lift_area : float
        C_D·A and C_L·A (m²).
    air_density : float
        kg/m³.
    rolling_resistance : float
        Rolling-resistance coefficient (dimensionless).
    gravity : float
        m/s².
    locked : tuple of str
        Freedoms removed (names of :data:`OPTIONAL_FREEDOMS`).
    source : str
        Where the values come from.
    extra : dict
        Anything else a layout carries (kept, not used by the equations).
    """

    name: str
    masses: dict[str, float]                      # body → kg (BODIES)
    inertias: dict[str, np.ndarray]               # body → 3×3 tensor about CoM, body axes
    points: dict[str, tuple[float, float]]        # "p1".."p14" → (x, z) m
    steer_axis_angle: float                       # rad from vertical
    front: Wheel
    rear: Wheel
    front_spring: float = 0.0                     # N/m along the fork
    front_damper: float = 0.0                     # N·s/m
    front_preload: float = 0.0                    # N, spring force at zero fork travel
    rear_spring: float = 0.0                      # N/m along the p12–p13 unit
    rear_damper: float = 0.0
    rear_preload: float = 0.0
    lean_stiffness: float = 0.0                   # N·m/rad
    lean_damping: float = 0.0                     # N·m·s/rad
    twist_stiffness: float = 0.0
    twist_damping: float = 0.0
    steering_stiffness: float = 0.0
    steering_damper: float = 0.0
    include_steering_damper: bool = False
    drag_area: float = 0.0                        # C_D·A, m²
    lift_area: float = 0.0                        # C_L·A, m²
    air_density: float = 1.226                    # kg/m³
    rolling_resistance: float = 0.0               # f_rr (dimensionless)
    gravity: float = 9.81                         # m/s²
    locked: tuple[str, ...] = ()                  # freedoms removed (OPTIONAL_FREEDOMS)
    source: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        validate(self)

    def geometry_vector(self) -> np.ndarray:
        """Arguments ``g`` of the generated kinematics, in :data:`synth.plant.kinematics.GEOMETRY` order."""
        values = [self.steer_axis_angle]
        for p in POINTS:
            x, z = self.points[p]
            values += [x, z]
        return np.array(values, dtype=float)

    def as_dict(self) -> dict[str, Any]:
        """JSON-serialisable description (used for version keys)."""
        def convert(obj):
            if isinstance(obj, np.ndarray):
                return obj.tolist()
            if isinstance(obj, TyreModel):
                return obj.describe()
            if dataclasses.is_dataclass(obj):
                return {f.name: convert(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
            if isinstance(obj, dict):
                return {k: convert(v) for k, v in obj.items()}
            if isinstance(obj, (list, tuple)):
                return [convert(v) for v in obj]
            return obj
        return convert(self)

    @property
    def version(self) -> str:
        """Stable hash of every parameter (cache key part)."""
        return version_key(self.as_dict())

    def replace(self, **changes: Any) -> "MotorcycleParameters":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


def _require(condition: bool, field_name: str, message: str) -> None:
    if not condition:
        raise ParameterError(f"parameter '{field_name}': {message}")


class RealisabilityWarning(UserWarning):
    """A parameter is accepted but no physical body has it (e.g. principal moments of
    inertia that violate the triangle inequality); the offending field is named."""


#: Relative slack of the triangle inequality: float rounding only, so planar bodies
#: (I1 + I2 = I3 exactly, e.g. a thin-disc wheel) do not warn.
TRIANGLE_SLACK = 1e-9


def _warn_unless_realisable(field_name: str, moments: np.ndarray) -> None:
    """Warn if principal moments (kg·m²) break I1 + I2 ≥ I3 (every rigid body obeys it:
    I1 + I2 − I3 = 2∫x3² dm ≥ 0)."""
    m = np.sort(np.asarray(moments, dtype=float))
    if m[2] > 0 and m[0] + m[1] < m[2] * (1.0 - TRIANGLE_SLACK):
        warnings.warn(
            f"parameter '{field_name}': principal moments {np.round(m, 6).tolist()} kg·m² "
            f"violate the triangle inequality ({m[0]:.6g} + {m[1]:.6g} < {m[2]:.6g}); no rigid "
            "body has them (a lumped or rounded data set?) — used as given",
            RealisabilityWarning, stacklevel=3)


def validate(p: MotorcycleParameters) -> None:
    """Check masses, inertias and geometry; raise :class:`ParameterError` naming the field.

    Principal moments that no rigid body can have (triangle inequality) only warn
    (:class:`RealisabilityWarning`): sl2001's published main frame, 6.9 + 21.1 < 34.1
    kg·m² about its principal axes, violates it, and it is the published set.
    """
    for body in BODIES:
        _require(body in p.masses, f"masses.{body}", "missing")
        m = p.masses[body]
        _require(np.isfinite(m) and m >= 0, f"masses.{body}", f"must be a non-negative mass, got {m}")
    for body in ("main", "front_wheel", "rear_wheel"):
        _require(p.masses[body] > 0, f"masses.{body}", f"must be positive, got {p.masses[body]}")
    for body, inertia in p.inertias.items():
        I = np.asarray(inertia, dtype=float)
        _require(I.shape == (3, 3), f"inertias.{body}", f"must be 3×3, got shape {I.shape}")
        _require(np.allclose(I, I.T), f"inertias.{body}", "must be symmetric")
        eig = np.linalg.eigvalsh(I)
        if p.masses.get(body, 0.0) > 0 and body not in ("fork",):
            _require(eig.min() > 0, f"inertias.{body}",
                     f"must be positive definite, eigenvalues {np.round(eig, 6).tolist()}")
        else:
            _require(eig.min() >= -1e-12, f"inertias.{body}", "must be positive semi-definite")
        _warn_unless_realisable(f"inertias.{body}", eig)
    for name in POINTS + ("p12", "p13"):
        _require(name in p.points, f"points.{name}", "missing")
        _require(all(np.isfinite(p.points[name])), f"points.{name}", "must be finite")
    _require(-np.pi / 2 < p.steer_axis_angle < np.pi / 2, "steer_axis_angle",
             f"must lie in (-90, 90) deg, got {np.degrees(p.steer_axis_angle):.1f} deg")
    for label, wheel, centre in (("front", p.front, "p6"), ("rear", p.rear, "p7")):
        _warn_unless_realisable(f"{label}.spin_inertia/diametral_inertia",
                                np.array([wheel.diametral_inertia, wheel.diametral_inertia,
                                          wheel.spin_inertia]))
        _require(wheel.radius > 0, f"{label}.radius", f"must be positive, got {wheel.radius}")
        _require(0 <= wheel.crown_radius < wheel.radius, f"{label}.crown_radius",
                 f"must be in [0, radius), got {wheel.crown_radius}")
        _require(wheel.radial_stiffness > 0, f"{label}.radial_stiffness", "must be positive")
        _require(wheel.spin_inertia > 0, f"{label}.spin_inertia", "must be positive")
        z = p.points[centre][1]
        _require(z < 0 and abs(-z - wheel.radius) < 0.1 * wheel.radius, f"points.{centre}",
                 f"wheel centre height {-z:.3f} m inconsistent with {label} wheel radius "
                 f"{wheel.radius:.3f} m")
    _require(p.points["p6"][0] > p.points["p7"][0], "points.p6",
             "front wheel centre must lie ahead of the rear wheel centre")
    for name in ("front_spring", "rear_spring", "lean_stiffness", "twist_stiffness"):
        freedom = {"front_spring": "fork", "rear_spring": "swingarm", "lean_stiffness": "lean",
                   "twist_stiffness": "twist"}[name]
        if freedom not in p.locked:
            _require(getattr(p, name) > 0, name, f"must be positive while '{freedom}' is free")
    for name in ("front_damper", "rear_damper", "lean_damping", "twist_damping",
                 "steering_stiffness", "steering_damper", "drag_area", "rolling_resistance"):
        _require(getattr(p, name) >= 0, name, "must be non-negative")
    for name in p.locked:
        _require(name in OPTIONAL_FREEDOMS, "locked", f"unknown freedom '{name}'")
    if "swingarm" not in p.locked:
        L = np.hypot(*(np.subtract(p.points["p13"], p.points["p12"])))
        _require(L > 1e-3, "points.p12", "rear spring points p12 and p13 coincide")


# --------------------------------------------------------------------------- loading

#: Names users meet for the shipped machines → their packaged parameter files.
#: ("gsxr1000" is the calibrated machine; ``gsxr1000.json`` holds the published facts the
#: calibration starts from, not a parameter set.)
SHIPPED_ALIASES = {"gsxr1000": "gsxr1000_params", "gsxr1000_v3": "gsxr1000_params"}


def resolve_parameter_file(name: str) -> Path:
    """The layout file of a parameter-set name or JSON path.

    Parameters
    ----------
    name : str
        ``gsxr1000`` (and ``gsxr1000_v3``: the shipped calibrated machine) →
        ``gsxr1000_params.json``; the previous plants ``gsxr1000_v2`` →
        ``gsxr1000_v2_params.json`` and ``gsxr1000_v1`` → ``gsxr1000_v1_params.json``;
        ``sl2001`` → ``sl2001.json``, any ``synth/data/<name>.json``, or an existing ``.json`` path.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ParameterError
        If no such file exists.
    """
    candidate = Path(name)
    if candidate.suffix == ".json":
        if not candidate.exists():
            raise ParameterError(f"parameter file {name!r} does not exist")
        return candidate
    folder = Path(str(resources.files("synth") / "data"))
    for stem in (SHIPPED_ALIASES.get(name, name), name + "_params", name):
        path = folder / f"{stem}.json"
        if path.exists():
            return path
    raise ParameterError(f"parameter set {name!r} not found (no synth/data/{name}_params.json "
                         f"or {name}.json)")


def data_path(name: str) -> Path:
    """Path of a packaged data file ``synth/data/<name>.json`` (or a path as given)."""
    candidate = Path(name)
    if candidate.suffix == ".json" and candidate.exists():
        return candidate
    ref = resources.files("synth") / "data" / f"{name}.json"
    path = Path(str(ref))
    if not path.exists():
        raise ParameterError(f"parameter set '{name}' not found (no {path})")
    return path


def _read(name: str) -> dict[str, Any]:
    with open(data_path(name)) as fh:
        return json.load(fh)


def _inertia(entry: dict[str, float], field_name: str) -> np.ndarray:
    try:
        ixx, iyy, izz = float(entry["Ixx"]), float(entry["Iyy"]), float(entry["Izz"])
    except KeyError as exc:
        raise ParameterError(f"parameter '{field_name}': missing {exc.args[0]}") from None
    ixz = float(entry.get("Ixz", 0.0))
    return np.array([[ixx, 0.0, ixz], [0.0, iyy, 0.0], [ixz, 0.0, izz]])


def mfmc_tyres(source: str = "gsxr1000", relaxation: dict[str, Any] | None = None,
               relaxation_scale: dict[str, float] | None = None,
               camber_relaxation_ratio: dict[str, float] | None = None) -> tuple[MagicFormulaMC, MagicFormulaMC]:
    """Front and rear MF-MC tyres from a facts file (default the study's tyres).

    ``relaxation`` ({"front": [c1, c2, c3], "rear": …}, see
    :meth:`MagicFormulaMC.relaxation_length`) replaces the facts file's coefficients, and
    ``relaxation_scale`` ({"front": s, "rear": s}, dimensionless) multiplies them.
    ``camber_relaxation_ratio`` ({"front": r, "rear": r}) sets the camber relaxation length
    as r times σ (absent or 0: camber acts at once, as in plant v1/v2).
    """
    tyres = _read(source)["tyres_motorcycle_magic_formula"]
    relax = tyres["relaxation"] if relaxation is None else relaxation
    out = []
    for side, key in (("front", "front_120_70_ZR17"), ("rear", "rear_180_55_ZR17")):
        t = tyres[key]
        scale = 1.0 if relaxation_scale is None else float(relaxation_scale[side])
        coefficients = [scale * float(c) for c in relax[side]]
        ratio = 0.0 if camber_relaxation_ratio is None else float(camber_relaxation_ratio[side])
        out.append(MagicFormulaMC(t["coefficients"], t["nominal_load_Fz0_N"], coefficients,
                                  crown_radius=t.get("crown_radius_m"), camber_relaxation_ratio=ratio))
    return tuple(out)


def layout_tyres(data: dict[str, Any]) -> tuple[MagicFormulaMC, MagicFormulaMC] | None:
    """The MF-MC tyres a layout names in its ``tyres_motorcycle_magic_formula`` section
    (facts file ``source``, its own ``relaxation`` coefficients times ``relaxation_scale``,
    as the gsxr1000 parameter file has them), or ``None`` if it has no such section."""
    section = data.get("tyres_motorcycle_magic_formula")
    if not isinstance(section, dict):
        return None
    source = str(section.get("source", "gsxr1000")).removesuffix(".json")
    try:
        return mfmc_tyres(source, section.get("relaxation"), section.get("relaxation_scale"),
                          section.get("camber_relaxation_ratio"))
    except (KeyError, TypeError, ValueError) as exc:
        raise ParameterError(f"parameter 'tyres_motorcycle_magic_formula': {exc!r}") from None


def from_layout(data: dict[str, Any], tyres: tuple[TyreModel, TyreModel] | None = None,
                **overrides: Any) -> MotorcycleParameters:
    """Build parameters from a file of the sl2001 layout (``data`` = parsed JSON)."""
    def get(*keys):
        node = data
        for k in keys:
            if not isinstance(node, dict) or k not in node:
                raise ParameterError(f"parameter '{'.'.join(keys)}': missing")
            node = node[k]
        return node

    masses_in = get("masses_kg")
    masses = {
        "main": float(masses_in["main_frame_Mmain"]),
        "rider": float(masses_in["rider_upper_body_Mubr"]),
        "steer": float(masses_in["front_steer_body_Mff_str"]),
        "fork": float(masses_in["front_suspension_body_Mff_sus"]),
        "front_wheel": float(masses_in["front_wheel_Mfw"]),
        "swingarm": float(masses_in["swinging_arm_Mswg_arm"]),
        "rear_wheel": float(masses_in["rear_wheel_Mrw"]),
    }
    inert = get("inertias_kgm2")
    ww = get("wheels_and_tyres")
    fspin, rspin = float(inert["front_wheel_spin_Iyy"]), float(inert["rear_wheel_spin_Iyy"])
    fdia = float(inert.get("front_wheel_diametral_Ixx", fspin / 2))
    rdia = float(inert.get("rear_wheel_diametral_Ixx", rspin / 2))
    inertias = {
        "main": _inertia(inert["main_frame"], "inertias_kgm2.main_frame"),
        "rider": _inertia(inert["rider_upper_body"], "inertias_kgm2.rider_upper_body"),
        "steer": _inertia(inert["front_steer_body"], "inertias_kgm2.front_steer_body"),
        "fork": np.zeros((3, 3)),
        "front_wheel": np.diag([fdia, fspin, fdia]),
        "swingarm": np.zeros((3, 3)),
        "rear_wheel": np.diag([rdia, rspin, rdia]),
    }
    points = {}
    for key, value in get("points_m").items():
        short = key.split("_")[0]
        points[short] = (float(value[0]), float(value[1]))
    if tyres is None:              # the layout's own tyre section, else the study's tyres
        tyres = layout_tyres(data) or mfmc_tyres()
    # MF-MC moment length scale R0 = the crown radius of the wheel the tyre is mounted on
    tyres = tuple(
        dataclasses.replace(t, unloaded_radius=float(ww[f"{side}_wheel_radius_m"]),
                            crown_radius=float(ww[f"{side}_tyre_crown_radius_m"]))
        if isinstance(t, MagicFormulaMC) else t
        for t, side in zip(tyres, ("front", "rear")))
    front = Wheel(float(ww["front_wheel_radius_m"]), float(ww["front_tyre_crown_radius_m"]),
                  float(ww["front_tyre_radial_stiffness_N_per_m"]), masses["front_wheel"],
                  fspin, fdia, tyres[0])
    rear = Wheel(float(ww["rear_wheel_radius_m"]), float(ww["rear_tyre_crown_radius_m"]),
                 float(ww["rear_tyre_radial_stiffness_N_per_m"]), masses["rear_wheel"],
                 rspin, rdia, tyres[1])
    sus, comp, aero = get("suspension"), get("compliances"), get("aerodynamics")
    kwargs: dict[str, Any] = dict(
        name=str(data.get("name", "unnamed")), masses=masses, inertias=inertias, points=points,
        steer_axis_angle=float(get("steering_axis_inclination_from_vertical_rad")),
        front=front, rear=rear,
        front_spring=float(sus["front_spring_N_per_m"]), front_damper=float(sus["front_damper_Ns_per_m"]),
        front_preload=float(sus["front_spring_preload_N"]),
        rear_spring=float(sus["rear_spring_N_per_m"]), rear_damper=float(sus["rear_damper_Ns_per_m"]),
        rear_preload=float(sus["rear_spring_preload_N"]),
        lean_stiffness=float(comp["rider_upper_body_lean_stiffness_Nm_per_rad"]),
        lean_damping=float(comp["rider_upper_body_lean_damping_Nms_per_rad"]),
        twist_stiffness=float(comp["frame_twist_stiffness_Nm_per_rad"]),
        twist_damping=float(comp["frame_twist_damping_Nms_per_rad"]),
        steering_stiffness=float(comp["steering_stiffness_Nm_per_rad"]),
        steering_damper=float(comp["steering_damper_Nms_per_rad"]),
        drag_area=float(aero["drag_area_CDA_m2"]), lift_area=float(aero["lift_area_CLA_m2"]),
        air_density=float(aero["air_density_kg_per_m3"]),
        rolling_resistance=0.015, source=str(data.get("provenance", "")),
    )
    kwargs.update(overrides)
    return MotorcycleParameters(**kwargs)


def whipple_parameters(data: dict[str, Any] | None = None, contact_damping: float = 1e7,
                       radial_stiffness: float = 1e10) -> MotorcycleParameters:
    """The Meijaard et al. (2007) benchmark bicycle in the model layout.

    Knife-edge wheels (crown radius 0), rigid (suspension, twist and rider lean locked),
    no aerodynamics or rolling resistance.  The rolling constraints are imposed by the
    penalty contact :class:`PenaltyTyre` (force = −``contact_damping`` × slip velocity,
    N·s/m) and a radial stiffness ``radial_stiffness`` (N/m); see
    :mod:`synth.plant.whipple` for the extrapolation to the rigid limit.
    """
    d = _read("whipple_benchmark") if data is None else data
    lam = float(d["steer_axis_tilt_lambda_rad"])
    w, c = float(d["wheelbase_w_m"]), float(d["trail_c_m"])
    rr, rf = float(d["rear_wheel"]["radius_m"]), float(d["front_wheel"]["radius_m"])
    B, H = d["rear_body_and_frame"], d["front_handlebar_and_fork"]
    masses = {"main": float(B["mass_kg"]), "rider": 0.0, "steer": float(H["mass_kg"]),
              "fork": 0.0, "front_wheel": float(d["front_wheel"]["mass_kg"]),
              "swingarm": 0.0, "rear_wheel": float(d["rear_wheel"]["mass_kg"])}
    inertias = {
        "main": _inertia(B, "rear_body_and_frame"),
        "rider": np.zeros((3, 3)),
        "steer": _inertia(H, "front_handlebar_and_fork"),
        "fork": np.zeros((3, 3)),
        "front_wheel": np.diag([d["front_wheel"]["Ixx"], d["front_wheel"]["Iyy"], d["front_wheel"]["Izz"]]),
        "swingarm": np.zeros((3, 3)),
        "rear_wheel": np.diag([d["rear_wheel"]["Ixx"], d["rear_wheel"]["Iyy"], d["rear_wheel"]["Izz"]]),
    }
    zh = float(H["z_m"])
    p2 = (w + c + zh * np.tan(lam), zh)      # on the steering axis, at the fork CoM height
    points = {
        "p1": (float(B["x_m"]), float(B["z_m"])), "p2": p2, "p3": (float(H["x_m"]), zh),
        "p4": (w, -rf), "p5": (w, -rf), "p6": (w, -rf), "p7": (0.0, -rr),
        "p8": (float(B["x_m"]), float(B["z_m"])), "p9": (float(B["x_m"]), float(B["z_m"])),
        "p10": (float(B["x_m"]), float(B["z_m"])), "p11": (0.2, -rr), "p12": (0.0, -rr),
        "p13": (0.0, -rr - 0.3), "p14": (0.2, -rr),
    }
    tyre = PenaltyTyre(contact_damping)
    front = Wheel(rf, 0.0, radial_stiffness, masses["front_wheel"], float(d["front_wheel"]["Iyy"]),
                  float(d["front_wheel"]["Ixx"]), tyre)
    rear = Wheel(rr, 0.0, radial_stiffness, masses["rear_wheel"], float(d["rear_wheel"]["Iyy"]),
                 float(d["rear_wheel"]["Ixx"]), tyre)
    return MotorcycleParameters(
        name="whipple_benchmark", masses=masses, inertias=inertias, points=points,
        steer_axis_angle=lam, front=front, rear=rear, gravity=float(d["gravity_m_per_s2"]),
        locked=OPTIONAL_FREEDOMS, source=str(d.get("provenance", "")),
        extra={"published": d.get("published_results", {})},
    )


def load_parameters(name: str, tyre: str = "mfmc", **overrides: Any) -> MotorcycleParameters:
    """Load a named parameter set.

    ``name``: ``"sl2001"`` (or any file of its layout, by name in ``synth/data`` or path),
    ``"whipple"``/``"whipple_benchmark"``.  ``tyre``: ``"mfmc"`` (the study's MF-MC tyres)
    or ``"linear"`` (:class:`LinearTyre`, for tests).

    Parameters
    ----------
    name : str
        A parameter-set name (``"gsxr1000"``, ``"sl2001"``, ``"whipple"`` …) or a path
        to a file of one of their layouts.
    tyre : {"mfmc", "linear"}
        The tyre model.
    **overrides
        Fields of :class:`MotorcycleParameters` to replace.

    Returns
    -------
    MotorcycleParameters
    """
    if name in ("whipple", "whipple_benchmark"):
        return whipple_parameters(**overrides)
    data = _read(SHIPPED_ALIASES.get(name, name))
    if "masses_kg" not in data:
        raise ParameterError(
            f"parameter set '{name}' is not a complete parameter set of the sl2001 layout "
            "(it has no 'masses_kg'); the shipped calibrated machine is 'gsxr1000'")
    tyres = (LinearTyre(), LinearTyre()) if tyre == "linear" else None
    if tyre not in ("mfmc", "linear"):
        raise ParameterError(f"parameter 'tyre': unknown tyre model '{tyre}' (mfmc, linear)")
    return from_layout(data, tyres=tyres, **overrides)
