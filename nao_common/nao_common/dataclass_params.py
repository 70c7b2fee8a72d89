"""Parameters dataclasses <-> flat ROS parameter dictionaries with dotted names.

``SimParams(depth=DepthParams(width=160))`` flattens to ``{"depth.width": 160, ...}``, the
names the node declares; :func:`from_flat` builds the dataclass back from the values the node
received, converting tuples (ROS has no tuple type) and ints given for floats, and refusing
NaN and infinities (no parameter here means "unlimited" by inf).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, TypeVar

T = TypeVar("T")


def to_flat(obj: Any, prefix: str = "") -> dict[str, Any]:
    """Nested dataclass -> ``{dotted.name: value}`` (tuples become lists)."""
    flat: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        name = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(value):
            flat.update(to_flat(value, f"{name}."))
        else:
            flat[name] = list(value) if isinstance(value, tuple) else value
    return flat


def from_flat(cls: type[T], flat: dict[str, Any], prefix: str = "") -> T:
    """``{dotted.name: value}`` -> a ``cls`` instance; missing names keep their defaults.

    Raises:
        ValueError: a value has the wrong type for its field.
    """
    default = cls()
    values = {}
    for f in dataclasses.fields(cls):
        name = f"{prefix}{f.name}"
        current = getattr(default, f.name)
        if dataclasses.is_dataclass(current):
            values[f.name] = from_flat(type(current), flat, f"{name}.")
        elif name in flat:
            values[f.name] = convert(name, flat[name], current)
    return cls(**values)


def convert(name: str, value: Any, default: Any) -> Any:
    """``value`` of parameter ``name`` as the type of ``default`` (ints taken for floats).

    Raises:
        ValueError: the value has the wrong type, naming the parameter.
    """
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"parameter '{name}' must be a bool")
        return value
    if isinstance(default, float):
        if not finite_number(value):
            raise ValueError(f"parameter '{name}' must be a finite number, not {value!r}")
        return float(value)
    if isinstance(default, tuple):
        if not isinstance(value, (list, tuple)) or len(value) != len(default):
            raise ValueError(f"parameter '{name}' must be a list of {len(default)} values")
        if not all(finite_number(v) for v in value):
            raise ValueError(f"parameter '{name}' must be {len(default)} finite numbers, not "
                             f"{list(value)!r}")
        return tuple(float(v) for v in value)
    if not isinstance(value, type(default)):
        raise ValueError(f"parameter '{name}' must be of type {type(default).__name__}")
    return value


def finite_number(value: Any) -> bool:
    """An int or a finite float, not a bool (NaN would pass every ``x <= 0`` check after: the
    test of every numeric parameter value)."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


def flatten_parameters(mapping: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested parameter mappings -> ``{dotted.name: value}`` (as ROS reads params files)."""
    flat: dict[str, Any] = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten_parameters(value, f"{name}."))
        else:
            flat[name] = value
    return flat
