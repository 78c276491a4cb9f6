"""Machine families: a declarative file of parameter ranges, its variants and samples.

A *family* is one parameter set (the base machine, default the calibrated ``gsxr1000``)
and a few of its values that vary from machine to machine: who rides it, how worn, warm
and inflated its tyres are, how stiff its frame is.  It is written as a small TOML (or
JSON) file::

    name = "gsxr1000"
    parameter_set = "gsxr1000"          # base set: a name of synth/data or a JSON path
    description = "..."

    [[parameter]]
    path = "rider.mass_kg"              # a path (below)
    nominal = 72.0                       # optional: default = the base set's value
    range = [55.0, 100.0]                # absolute [low, high] ...
    distribution = "uniform"             # "uniform" | "normal" (truncated to the range)
    group = "rider"                      # optional: entries of one group move together
    reason = "why this range"            #   in the design variants (default: own path)

    [[parameter]]
    path = "compliances.frame_twist_stiffness_Nm_per_rad"
    relative = [-0.25, 0.25]             # ... or relative to the nominal (fractions)
    # offset = [-0.005, 0.005]           # ... or absolute offsets from the nominal
    distribution = "normal"
    sd = 0.125                           # normal only: standard deviation, as a fraction
    reason = "..."                       #   of the half-range (default 0.5)

**Paths.**  Every numeric value of the parameter file's layout
(``masses_kg.front_wheel_Mfw``, ``points_m.p8_centre_of_mass_main_frame.x``, …; see
:func:`synth.calibration.parameter_set.value_paths`) except the derived ones
(:data:`~synth.calibration.parameter_set.DERIVED_PATHS`, recomputed from the others:
static loads, preloads, lean stiffness), plus these physical handles (:data:`HANDLES`):

* ``rider.mass_kg`` — the rider's mass (kg).  The upper-body share of the facts file
  (0.62) is kept: the upper body gets ``share·Δm`` (its inertia scaled with its mass, same
  gyration radii; the lean restraint keeps its frequency and damping ratio), the lower
  body's ``(1 − share)·Δm`` is a point mass at (0.50, −0.80) m (the parameter set's
  lower-body centre) added to the main frame with its centre of mass and inertia
  (parallel axes).  Static loads and preloads follow (``update_derived``).
* ``tyres.front.cornering_stiffness_scale``, ``tyres.rear.…`` — multiply the MF-MC
  cornering stiffness Kyα (``pky1``).  The carcass compliance is kept, so the relaxation
  length σ = Kyα/K_y follows Kyα.
* ``tyres.front.camber_stiffness_scale``, ``tyres.rear.…`` — multiply Kyγ (``pky6`` and
  ``pky7``).
* ``geometry.trail_m`` — mechanical trail (m): the steering axis (head points p2–p4) is
  moved parallel, fore/aft, as a change of fork offset does; the wheelbase is kept.
* ``steering_head.inertia_scale`` — multiplies the front steer body's inertia tensor
  (so its inertia about the steering axis by the same factor).

**Checks** (:class:`FamilyError`, naming the entry): an unknown or derived path, a range
that is empty or does not contain its nominal, a distribution that is not known, a
negative or zero value of a quantity that must be positive, and a machine at either end
of any range that the plant's own validation refuses.

Variants (:func:`design_variants`): the nominal machine plus the 8 runs of a two-level
fractional factorial design (resolution III, ``2^(k−p)`` with the generators of
:data:`FACTORIAL_8`) over the family's groups (k ≤ 7): every group at each end of its
range in 4 of the 8 runs, all main effects orthogonal.  Samples (:func:`sample`): seeded
draws from the distributions, checked to differ from every design variant.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from synth.errors import ParameterError, SynthError
from synth.lti import version_key
from synth.calibration import parameter_set as ps
from synth.plant import resolve_parameter_file
from synth.plant.tyres import MagicFormulaMC

__all__ = ["FamilyError", "FamilyParameter", "MachineFamily", "Machine", "load_family",
           "parse_family", "design_variants", "corner_variants", "sample", "machine_parameters",
           "HANDLES", "DEFAULT_FAMILY", "resolve_parameter_file", "FACTORIAL_8", "trail_of", "rider_mass_of"]

#: The shipped default family of the calibrated GSX-R1000.
DEFAULT_FAMILY = Path(__file__).resolve().parent.parent / "data" / "family_gsxr1000.toml"

#: The rider's lower-body centre of mass (x, z) in m, as the gsxr1000 parameter set places
#: it when it lumps the lower body into the main frame (synth.calibration.parameter_set).
RIDER_LOWER_BODY_POINT = (0.50, -0.80)

#: Physical handles beside the layout paths (see the module docstring).
HANDLES = ("rider.mass_kg", "tyres.front.cornering_stiffness_scale",
           "tyres.rear.cornering_stiffness_scale", "tyres.front.camber_stiffness_scale",
           "tyres.rear.camber_stiffness_scale", "geometry.trail_m", "steering_head.inertia_scale")

#: Columns of the 8-run two-level design: the full factorial in A, B, C and their
#: interactions (signs ±1); up to 7 factors, resolution III.
_A = np.array([-1, 1, -1, 1, -1, 1, -1, 1])
_B = np.array([-1, -1, 1, 1, -1, -1, 1, 1])
_C = np.array([-1, -1, -1, -1, 1, 1, 1, 1])
FACTORIAL_8 = {"A": _A, "B": _B, "C": _C, "AB": _A * _B, "AC": _A * _C, "BC": _B * _C,
               "ABC": _A * _B * _C}

DISTRIBUTIONS = ("uniform", "normal")
_POSITIVE_WORDS = ("mass", "stiffness", "scale", "radius", "density", ".Ixx", ".Iyy", ".Izz",
                   "spin_Iyy", "diametral_Ixx", "frequency")
_NONNEGATIVE_WORDS = ("damp", "drag", "lift")


class FamilyError(SynthError, ValueError):
    """A family file or family request that cannot describe a machine family."""


@dataclass(frozen=True)
class FamilyParameter:
    """One varying value: ``path`` (layout path or handle), ``nominal``, ``low``/``high``
    (same units as the path), ``distribution``, ``sd`` (normal: fraction of the
    half-range), ``group`` (design variants) and the ``reason`` for the range."""

    path: str
    nominal: float
    low: float
    high: float
    distribution: str
    reason: str
    group: str
    sd: float = 0.5

    def as_dict(self) -> dict[str, Any]:
        return {"path": self.path, "nominal": self.nominal, "range": [self.low, self.high],
                "distribution": self.distribution, "sd": self.sd, "group": self.group,
                "reason": self.reason}


@dataclass(frozen=True)
class Machine:
    """One member of a family: a name and the family's values (path → value)."""

    name: str
    values: dict[str, float]
    kind: str = "variant"          # "nominal", "variant", "corner" or "sample"

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "kind": self.kind, "values": dict(self.values)}


@dataclass(frozen=True)
class MachineFamily:
    """A base parameter set and its varying values (see the module docstring)."""

    name: str
    parameter_set: str
    parameters: tuple[FamilyParameter, ...]
    description: str = ""
    source: str = ""
    design_level: float = 1.0
    _layout: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def paths(self) -> list[str]:
        return [p.path for p in self.parameters]

    @property
    def groups(self) -> list[str]:
        """Groups in order of first appearance."""
        out: list[str] = []
        for p in self.parameters:
            if p.group not in out:
                out.append(p.group)
        return out

    @property
    def version(self) -> str:
        """Key of the base set and every entry (cache keys of the family's results)."""
        return version_key(self.parameter_set, _layout_digest(self._layout), self.design_level,
                           [p.as_dict() for p in self.parameters])

    def base_layout(self) -> dict[str, Any]:
        """A deep copy of the base parameter set's layout."""
        return copy.deepcopy(self._layout)

    def nominal(self) -> Machine:
        return Machine("nominal", {p.path: p.nominal for p in self.parameters}, "nominal")

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "parameter_set": self.parameter_set,
                "description": self.description, "version": self.version,
                "design_level": self.design_level,
                "parameters": [p.as_dict() for p in self.parameters]}


# --------------------------------------------------------------------------- parsing

def load_family(path: str | Path | None = None) -> MachineFamily:
    """Read and validate a family file (``.toml`` or ``.json``; default the shipped
    GSX-R1000 family :data:`DEFAULT_FAMILY`)."""
    path = DEFAULT_FAMILY if path is None else Path(path)
    if not path.exists():
        raise FamilyError(f"family file {str(path)!r} does not exist")
    text = path.read_text()
    try:
        data = json.loads(text) if path.suffix == ".json" else tomllib.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        raise FamilyError(f"family file {path}: not valid {'JSON' if path.suffix == '.json' else 'TOML'}"
                          f" ({exc})") from None
    return parse_family(data, source=str(path))


def parse_family(data: Mapping[str, Any], source: str = "<dict>") -> MachineFamily:
    """Validate a parsed family (see the module docstring for the schema and checks)."""
    where = f"family {source}"
    if not isinstance(data, Mapping):
        raise FamilyError(f"{where}: the top level must be a table")
    unknown = set(data) - {"name", "parameter_set", "description", "design_level", "parameter"}
    if unknown:
        raise FamilyError(f"{where}: unknown key(s) {sorted(unknown)} (name, parameter_set, "
                          "description, design_level, [[parameter]])")
    level = _number(data.get("design_level", 1.0), f"{where}: design_level")
    if not 0 < level <= 1:
        raise FamilyError(f"{where}: design_level must lie in (0, 1], got {level:g}")
    set_name = str(data.get("parameter_set", "gsxr1000"))
    layout = _base_layout(set_name, where)
    entries = data.get("parameter")
    if not isinstance(entries, list) or not entries:
        raise FamilyError(f"{where}: needs at least one [[parameter]] entry")
    params: list[FamilyParameter] = []
    for i, entry in enumerate(entries):
        params.append(_parse_entry(entry, layout, f"{where}, parameter {i + 1}"))
    paths = [p.path for p in params]
    dup = sorted({p for p in paths if paths.count(p) > 1})
    if dup:
        raise FamilyError(f"{where}: path(s) {dup} given more than once")
    family = MachineFamily(str(data.get("name", set_name)), set_name, tuple(params),
                    str(data.get("description", "")), source, level, layout)
    for p in params:                                   # both ends must be a machine
        for end in (p.low, p.high):
            values = {q.path: q.nominal for q in params}
            values[p.path] = end
            try:
                machine_parameters(family, Machine("check", values))
            except ParameterError as exc:
                raise FamilyError(f"{where}: {p.path} = {end:g} gives no physical machine: "
                                  f"{exc}") from None
    return family


def _base_layout(name: str, where: str) -> dict[str, Any]:

    try:
        layout = ps.load_layout(resolve_parameter_file(name))
    except (OSError, ValueError, SynthError) as exc:
        raise FamilyError(f"{where}: parameter_set {name!r} cannot be read ({exc})") from None
    if "masses_kg" not in layout:
        raise FamilyError(f"{where}: parameter_set {name!r} is not a layout parameter set "
                          "(no 'masses_kg')")
    return layout


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise FamilyError(f"{what} must be a finite number, got {value!r}")
    return float(value)


def _pair(value: Any, what: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise FamilyError(f"{what} must be a pair [low, high], got {value!r}")
    return _number(value[0], what), _number(value[1], what)


def _parse_entry(entry: Any, layout: dict[str, Any], where: str) -> FamilyParameter:
    if not isinstance(entry, Mapping):
        raise FamilyError(f"{where}: must be a table")
    unknown = set(entry) - {"path", "nominal", "range", "relative", "offset", "distribution",
                            "sd", "group", "reason"}
    if unknown:
        raise FamilyError(f"{where}: unknown key(s) {sorted(unknown)}")
    path = entry.get("path")
    if not isinstance(path, str) or not path:
        raise FamilyError(f"{where}: needs a 'path'")
    where = f"{where} ({path})"
    base = nominal_value(layout, path, where)
    nominal = base if entry.get("nominal") is None else _number(entry["nominal"], f"{where}: nominal")
    given = [k for k in ("range", "relative", "offset") if k in entry]
    if len(given) != 1:
        raise FamilyError(f"{where}: give exactly one of range, relative, offset (got {given or 'none'})")
    lo, hi = _pair(entry[given[0]], f"{where}: {given[0]}")
    if given[0] == "relative":
        lo, hi = nominal * (1 + lo), nominal * (1 + hi)
    elif given[0] == "offset":
        lo, hi = nominal + lo, nominal + hi
    if not lo < hi:
        raise FamilyError(f"{where}: empty range [{lo:g}, {hi:g}] (low must be below high)")
    if not lo <= nominal <= hi:
        raise FamilyError(f"{where}: nominal {nominal:g} outside its range [{lo:g}, {hi:g}]")
    _check_sign(path, lo, where)
    dist = entry.get("distribution", "uniform")
    if dist not in DISTRIBUTIONS:
        raise FamilyError(f"{where}: unknown distribution {dist!r} (one of {', '.join(DISTRIBUTIONS)})")
    sd = _number(entry.get("sd", 0.5), f"{where}: sd")
    if sd <= 0:
        raise FamilyError(f"{where}: sd must be positive, got {sd:g}")
    reason = entry.get("reason")
    if not isinstance(reason, str) or not reason.strip():
        raise FamilyError(f"{where}: needs a 'reason' for its range")
    group = str(entry.get("group", path))
    return FamilyParameter(path, nominal, lo, hi, dist, reason.strip(), group, sd)


def _check_sign(path: str, low: float, where: str) -> None:
    name = path if path in HANDLES else path
    if path.startswith("points_m.") or path.endswith(".Ixz"):
        return
    if any(w in name for w in _POSITIVE_WORDS) and low <= 0:
        raise FamilyError(f"{where}: low end {low:g} is not physical (the value must be positive)")
    if any(w in name for w in _NONNEGATIVE_WORDS) and low < 0:
        raise FamilyError(f"{where}: low end {low:g} is not physical (the value must be non-negative)")


# --------------------------------------------------------------------------- values

def rider_mass_of(layout: dict[str, Any]) -> float:
    """Total rider mass (kg) of a layout: upper body / the facts file's upper-body share."""
    return layout["masses_kg"]["rider_upper_body_Mubr"] / _upper_share()


def _upper_share() -> float:
    return float(ps.read_json(ps.FACTS_SOURCE)["measured_values_of_the_study_machine"]["rider"]
                 ["upper_body_share"])


def trail_of(layout: dict[str, Any]) -> float:
    """Mechanical trail (m): where the steering axis through p2 meets the ground, less the
    front wheel centre's x (the upright contact point)."""
    pts = layout["points_m"]
    return (ps.steering_axis_ground_x(tuple(pts["p2_twist_axis_joint_with_main_frame"]),
                                      layout["steering_axis_inclination_from_vertical_rad"])
            - pts["p6_front_wheel_attachment"][0])


def nominal_value(layout: dict[str, Any], path: str, where: str = "") -> float:
    """The base set's value at ``path`` (handles: scales are 1)."""

    if path == "rider.mass_kg":
        return rider_mass_of(layout)
    if path == "geometry.trail_m":
        return trail_of(layout)
    if path in HANDLES:
        return 1.0
    if path in ps.DERIVED_PATHS:
        raise FamilyError(f"{where}: {path} is derived from other values (recomputed from "
                          "them); vary those instead")
    if path not in ps.value_paths(layout):
        raise FamilyError(f"{where}: unknown parameter path {path!r} (a numeric value of the "
                          f"parameter file, or one of {', '.join(HANDLES)})")
    value = ps.get_path(layout, path)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise FamilyError(f"{where}: {path} is not a scalar")
    return float(value)


def _parallel_axis(d: np.ndarray, m: float) -> np.ndarray:
    """m (|d|² E − d dᵀ) for an in-plane offset d = (x, z), as an (Ixx, Iyy, Izz, Ixz)
    change of the layout's tensor entries."""
    dx, dz = float(d[0]), float(d[1])
    return np.array([m * dz * dz, m * (dx * dx + dz * dz), m * dx * dx, -m * dx * dz])


def _apply_rider(layout: dict[str, Any], mass: float) -> None:

    share = _upper_share()
    m, inert, pts = layout["masses_kg"], layout["inertias_kgm2"], layout["points_m"]
    delta = mass - rider_mass_of(layout)
    if delta == 0.0:
        return
    i_joint_old = ps.lean_inertia_about_joint(layout)
    m_u_old = m["rider_upper_body_Mubr"]
    m_u_new = m_u_old + share * delta
    ratio = m_u_new / m_u_old
    for axis in ("Ixx", "Iyy", "Izz", "Ixz"):
        inert["rider_upper_body"][axis] *= ratio
    m["rider_upper_body_Mubr"] = m_u_new
    # lower body: a point mass at the lower-body centre joins (or leaves) the main frame
    d_low = (1.0 - share) * delta
    M, c = m["main_frame_Mmain"], np.array(pts["p8_centre_of_mass_main_frame"], float)
    r = np.array(RIDER_LOWER_BODY_POINT, float)
    M_new = M + d_low
    c_new = (M * c + d_low * r) / M_new
    tensor = np.array([inert["main_frame"][a] for a in ("Ixx", "Iyy", "Izz", "Ixz")])
    tensor = tensor + _parallel_axis(c - c_new, M) + _parallel_axis(r - c_new, d_low)
    for a, v in zip(("Ixx", "Iyy", "Izz", "Ixz"), tensor):
        inert["main_frame"][a] = float(v)
    m["main_frame_Mmain"] = M_new
    pts["p8_centre_of_mass_main_frame"] = [float(c_new[0]), float(c_new[1])]
    # lean restraint: frequency kept (update_derived), damping ratio kept (∝ I_joint)
    comp = layout["compliances"]
    comp["rider_upper_body_lean_damping_Nms_per_rad"] *= ps.lean_inertia_about_joint(layout) / i_joint_old


def _apply_trail(layout: dict[str, Any], trail: float) -> None:
    shift = trail - trail_of(layout)
    pts = layout["points_m"]
    for key in ("p2_twist_axis_joint_with_main_frame", "p3_centre_of_mass_front_steer_body",
                "p4_joint_front_suspension_and_steer_bodies"):
        pts[key] = [pts[key][0] + shift, pts[key][1]]


def _scaled_tyre(wheel, cornering: float, camber: float):

    tyre = wheel.tyre
    if not isinstance(tyre, MagicFormulaMC):
        raise ParameterError("tyre stiffness scales need MF-MC tyres")
    c = {k.lower(): float(v) for k, v in tyre.coefficients.items()}
    c["pky1"] *= cornering
    c["pky6"] = c.get("pky6", 0.0) * camber
    c["pky7"] = c.get("pky7", 0.0) * camber
    return dataclasses.replace(wheel, tyre=dataclasses.replace(tyre, coefficients=c))


def machine_parameters(family: MachineFamily, machine: Machine):
    """The :class:`~synth.plant.params.MotorcycleParameters` of one member of ``family``
    (validated by the plant; :class:`~synth.errors.ParameterError` if not physical)."""

    layout = family.base_layout()
    values = dict(machine.values)
    unknown = set(values) - set(family.paths)
    if unknown:
        raise FamilyError(f"machine {machine.name!r}: values for paths not in the family: "
                          f"{sorted(unknown)}")
    changed = False
    if "rider.mass_kg" in values:
        _apply_rider(layout, values["rider.mass_kg"])
        changed = True
    if "geometry.trail_m" in values:
        _apply_trail(layout, values["geometry.trail_m"])
        changed = True
    if "steering_head.inertia_scale" in values:
        s = values["steering_head.inertia_scale"]
        if s != 1.0:
            for a in ("Ixx", "Iyy", "Izz", "Ixz"):
                layout["inertias_kgm2"]["front_steer_body"][a] *= s
            changed = True
    for path, v in values.items():
        if path not in HANDLES:
            ps.set_path(layout, path, float(v))
            changed = True
    if changed:
        ps.update_derived(layout)
    params = ps.parameters_of(layout)
    scales = {side: (values.get(f"tyres.{side}.cornering_stiffness_scale", 1.0),
                     values.get(f"tyres.{side}.camber_stiffness_scale", 1.0))
              for side in ("front", "rear")}
    if any(s != (1.0, 1.0) for s in scales.values()):
        params = params.replace(front=_scaled_tyre(params.front, *scales["front"]),
                                rear=_scaled_tyre(params.rear, *scales["rear"]))
    return params


def _layout_digest(layout: dict[str, Any]) -> str:
    return version_key({k: v for k, v in layout.items() if k != "provenance"})


# --------------------------------------------------------------------------- members

def design_variants(family: MachineFamily, level: float | None = None) -> list[Machine]:
    """The nominal machine and the 8 runs of the 2^(k−p) resolution-III design over the
    family's groups (k ≤ 7 groups; every group at its low/high level in 4 runs each).

    ``level`` (default the family's ``design_level``): where the runs sit between the
    nominal (0) and the ends of the ranges (1), as a fraction of the distance."""
    level = family.design_level if level is None else float(level)
    if not 0 < level <= 1:
        raise FamilyError(f"design level must lie in (0, 1], got {level:g}")
    groups = family.groups
    if len(groups) > len(FACTORIAL_8):
        raise FamilyError(f"family {family.name}: {len(groups)} groups; the 8-run design takes "
                          f"at most {len(FACTORIAL_8)} (join entries with 'group')")
    columns = list(FACTORIAL_8.values())[: len(groups)]
    out = [family.nominal()]
    for run in range(8):
        values = {}
        for p in family.parameters:
            sign = columns[groups.index(p.group)][run]
            end = p.high if sign > 0 else p.low
            values[p.path] = p.nominal + level * (end - p.nominal)
        out.append(Machine(f"variant-{run + 1}", values, "variant"))
    return out


def corner_variants(family: MachineFamily, groups: Sequence[str] | None = None) -> list[Machine]:
    """Every corner (2^k) of the named groups (default all; at most 10), the other values
    nominal."""
    groups = list(family.groups if groups is None else groups)
    bad = [g for g in groups if g not in family.groups]
    if bad:
        raise FamilyError(f"family {family.name}: unknown group(s) {bad}")
    if len(groups) > 10:
        raise FamilyError(f"{2 ** len(groups)} corners: name at most 10 groups")
    out = []
    for i in range(2 ** len(groups)):
        values = {p.path: p.nominal for p in family.parameters}
        signs = [(i >> j) & 1 for j in range(len(groups))]
        for p in family.parameters:
            if p.group in groups:
                values[p.path] = p.high if signs[groups.index(p.group)] else p.low
        out.append(Machine(f"corner-{i}", values, "corner"))
    return out


def sample(family: MachineFamily, n: int, seed: int = 0,
           exclude: Sequence[Machine] | None = None) -> list[Machine]:
    """``n`` machines drawn independently from every entry's distribution (seeded: the
    same seed gives the same machines), none equal to a machine of ``exclude`` (default:
    the design variants)."""
    if n < 0:
        raise FamilyError(f"sample size must be non-negative, got {n}")
    exclude = design_variants(family) if exclude is None else list(exclude)
    taken = {tuple(round(m.values[p], 12) for p in family.paths) for m in exclude}
    rng = np.random.default_rng(seed)
    out: list[Machine] = []
    while len(out) < n:
        values = {p.path: _draw(p, rng) for p in family.parameters}
        if tuple(round(values[p], 12) for p in family.paths) in taken:
            continue                                   # probability zero for continuous draws
        out.append(Machine(f"sample-{seed}-{len(out) + 1}", values, "sample"))
    return out


def _draw(p: FamilyParameter, rng: np.random.Generator) -> float:
    if p.distribution == "uniform":
        return float(rng.uniform(p.low, p.high))
    centre, half = p.nominal, 0.5 * (p.high - p.low)
    while True:                                        # truncated normal by rejection
        x = centre + p.sd * half * rng.standard_normal()
        if p.low <= x <= p.high:
            return float(x)
