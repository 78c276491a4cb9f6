"""Named scalar parameters of a parameter set, read and changed by dotted path.

Sensitivity studies (the study's Fig 30: how the wobble damping responds to the machine's
own parameters) need to move one scalar buried anywhere in a
:class:`~synth.plant.params.MotorcycleParameters`: a top-level field, a body mass, one entry
of an inertia tensor, one coordinate of a layout point, a wheel property.  A dotted path
names it::

    twist_stiffness          N·m/rad        (top-level float field)
    masses.steer             kg             (dict entry)
    inertias.steer.zz        kg·m²          (tensor entry: xx, yy, zz, xz; xz moves both
                                             symmetric entries)
    points.p3.x              m              (layout point coordinate, x or z)
    front.crown_radius       m              (wheel field)

Example::

    >>> changed = with_values(params, {"twist_stiffness": 1.01 * read(params, "twist_stiffness")})

The copy is validated again, so a change that breaks physics fails loudly.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable, Mapping

import numpy as np

from synth.errors import ParameterError
from synth.lti import ModelGrid
from synth.plant.engine import build_grid
from synth.plant.params import MotorcycleParameters

_TENSOR = {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}
_POINT = {"x": 0, "z": 1}


def read(params: MotorcycleParameters, path: str) -> float:
    """The value of the scalar parameter named ``path`` (see the module docstring)."""
    head, *rest = path.split(".")
    if not hasattr(params, head) or head == "extra":
        raise ParameterError(f"unknown plant parameter {path!r}")
    return _read(getattr(params, head), rest, path)


def with_values(params: MotorcycleParameters, values: Mapping[str, float]) -> MotorcycleParameters:
    """A validated copy of ``params`` with each named scalar set to its new value."""
    changes: dict[str, Any] = {}
    for path, value in values.items():
        head, *rest = path.split(".")
        read(params, path)                       # names the path if it does not exist
        current = changes.get(head, getattr(params, head))
        changes[head] = _write(current, rest, float(value), path)
    return dataclasses.replace(params, **changes)


def trim_builder(params: MotorcycleParameters, roll_deg: float, speed: float
                 ) -> Callable[[Mapping[str, float]], ModelGrid]:
    """``values → one-trim ModelGrid`` at (roll_deg deg, speed m/s): the trim and linear model
    of ``params`` with the named scalars changed (rebuilt each call, never cached on disk,
    since sensitivity studies visit thousands of one-off parameter sets)."""
    def build(values: Mapping[str, float]) -> ModelGrid:
        return build_grid(with_values(params, values), [roll_deg], [speed], cache=False,
                          workers=1)[0]
    return build


def scalar_names(params: MotorcycleParameters) -> list[str]:
    """Every dotted path :func:`read` accepts for ``params`` (tyre coefficients excluded)."""
    names = []
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        if isinstance(v, float):
            names.append(f.name)
        elif f.name == "masses":
            names += [f"masses.{b}" for b in v]
        elif f.name == "inertias":
            names += [f"inertias.{b}.{c}" for b in v for c in _TENSOR]
        elif f.name == "points":
            names += [f"points.{p}.{c}" for p in v for c in _POINT]
        elif f.name in ("front", "rear"):
            names += [f"{f.name}.{g.name}" for g in dataclasses.fields(v)
                      if isinstance(getattr(v, g.name), float)]
    return names


def _read(obj: Any, rest: list[str], path: str) -> float:
    if not rest:
        if isinstance(obj, (int, float)) and not isinstance(obj, bool):
            return float(obj)
        raise ParameterError(f"plant parameter {path!r} is not a scalar")
    key, *tail = rest
    if isinstance(obj, dict):
        if key not in obj:
            raise ParameterError(f"unknown plant parameter {path!r} ({key!r} not in {sorted(obj)})")
        return _read(obj[key], tail, path)
    if isinstance(obj, np.ndarray) and obj.shape == (3, 3) and not tail and key in _TENSOR:
        return float(obj[_TENSOR[key]])
    if isinstance(obj, tuple) and len(obj) == 2 and not tail and key in _POINT:
        return float(obj[_POINT[key]])
    if dataclasses.is_dataclass(obj) and hasattr(obj, key):
        return _read(getattr(obj, key), tail, path)
    raise ParameterError(f"unknown plant parameter {path!r}")


def _write(obj: Any, rest: list[str], value: float, path: str) -> Any:
    if not rest:
        return value
    key, *tail = rest
    if isinstance(obj, dict):
        out = dict(obj)
        out[key] = _write(obj[key], tail, value, path)
        return out
    if isinstance(obj, np.ndarray):
        out = obj.copy()
        i, j = _TENSOR[key]
        out[i, j] = out[j, i] = value            # inertia tensors stay symmetric
        return out
    if isinstance(obj, tuple):
        out = list(obj)
        out[_POINT[key]] = value
        return tuple(out)
    return dataclasses.replace(obj, **{key: _write(getattr(obj, key), tail, value, path)})
