"""Convert ROS messages to and from plain Python data and YAML, by introspection.

Works on any generated rosidl message class (no rclpy needed): the class's
``get_fields_and_field_types()`` gives the field names and ``SLOT_TYPES`` the
``rosidl_parser.definition`` type of each field, which says how to convert it.

Python representations the generated classes use, and what they become here:

============================  ==========================  =======================
field type                    stored in the message       plain data
============================  ==========================  =======================
nested message                message instance            dict (field order kept)
numeric fixed array ``T[N]``  ``numpy.ndarray`` (dtype)   list of int / float
numeric sequence ``T[]``      ``array.array`` (typecode)  list of int / float
``byte`` / ``octet``          ``bytes`` of length 1       int in [0, 255]
other arrays and sequences    list                        list
numpy scalars                 ``numpy.generic``           int / float / bool
strings                       str                         str
============================  ==========================  =======================

The reverse direction (:func:`set_message_fields`, :func:`message_from_yaml`) rebuilds
each field with the exact Python type its class stores, and checks what the generated
setters only check under ``ROS_PYTHON_CHECK_FIELDS=1``: unknown fields, value types,
integer ranges, string bounds, array lengths and sequence bounds. Every problem raises
:class:`MessageYamlError` naming the dotted path of the offending field.

As in ``ros2 topic pub``, the string ``now`` for a ``builtin_interfaces/Time`` field and
``auto`` for a ``std_msgs/Header`` field stamp the current time.
"""

from __future__ import annotations

import array
import importlib
import math
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping
from typing import Any

import numpy
import yaml
from rosidl_parser.definition import (
    AbstractGenericString,
    AbstractNestedType,
    AbstractSequence,
    AbstractType,
    Array,
    BasicType,
    BoundedSequence,
    BoundedString,
    BoundedWString,
    NamespacedType,
)


class MessageYamlError(ValueError):
    """A value cannot be converted to (or from) the message field it is meant for."""


# Numeric IDL types: (numpy dtype of fixed arrays, array.array typecode of sequences).
_NUMERIC_TYPES: dict[str, tuple[str, str]] = {
    "float": ("float32", "f"),
    "double": ("float64", "d"),
    "long double": ("float64", "d"),
    "int8": ("int8", "b"),
    "uint8": ("uint8", "B"),
    "int16": ("int16", "h"),
    "uint16": ("uint16", "H"),
    "int32": ("int32", "i"),
    "uint32": ("uint32", "I"),
    "int64": ("int64", "q"),
    "uint64": ("uint64", "Q"),
    "short": ("int16", "h"),
    "unsigned short": ("uint16", "H"),
    "long": ("int32", "i"),
    "unsigned long": ("uint32", "I"),
    "long long": ("int64", "q"),
    "unsigned long long": ("uint64", "Q"),
}
_FLOAT_TYPES = ("float", "double", "long double")
_FLOAT32_MAX = 3.4028234663852886e38

NowNs = Callable[[], int]
"""Returns the current time as integer nanoseconds since the epoch."""


# --------------------------------------------------------------------------- introspection


def is_message(obj: Any) -> bool:
    """True for a generated message instance or class (has fields and SLOT_TYPES)."""
    return hasattr(obj, "get_fields_and_field_types") and hasattr(obj, "SLOT_TYPES")


def message_fields(msg_or_cls: Any) -> list[tuple[str, AbstractType]]:
    """``[(field name, rosidl_parser type)]`` of a message class or instance, in order."""
    names = list(msg_or_cls.get_fields_and_field_types())
    return list(zip(names, msg_or_cls.SLOT_TYPES, strict=True))


def message_type_name(msg_or_cls: Any) -> str:
    """``pkg/msg/Name`` of a message class or instance."""
    cls = msg_or_cls if isinstance(msg_or_cls, type) else type(msg_or_cls)
    parts = cls.__module__.split(".")
    return f"{parts[0]}/{parts[1]}/{cls.__name__}"


def namespaced_class(slot_type: NamespacedType) -> type:
    """Import the message class a ``NamespacedType`` (e.g. ``nao_msgs.msg.Footstep``) names."""
    module_name = ".".join(slot_type.namespaces)
    try:
        return getattr(importlib.import_module(module_name), slot_type.name)
    except (ImportError, AttributeError):
        raise MessageYamlError(
            f"message type {'/'.join([*slot_type.namespaces, slot_type.name])} is not installed"
        ) from None


def message_constants(msg_or_cls: Any) -> dict[str, Any]:
    """Constants of a message class (``uint8 LEFT=0`` -> ``{'LEFT': 0}``), in definition order.

    The generated metaclass keeps them in its private ``__constants`` dict (name-mangled
    to ``_Metaclass_<Name>__constants``); field defaults are not constants and are left out.
    """
    cls = msg_or_cls if isinstance(msg_or_cls, type) else type(msg_or_cls)
    for klass in type(cls).__mro__:
        for key, value in vars(klass).items():
            if key.endswith("__constants") and isinstance(value, dict):
                return dict(value)
    return {}


# --------------------------------------------------------------------------- to plain data


def _plain_scalar(value: Any) -> Any:
    """A Python scalar for a stored basic value (numpy scalar, 1-byte bytes, str, ...)."""
    if isinstance(value, numpy.generic):
        return value.item()
    if isinstance(value, bytes | bytearray) and len(value) == 1:
        return value[0]
    return value


def _truncate(items: list, limit: int | None) -> list:
    if limit is not None and len(items) > limit:
        return [*items[:limit], "..."]
    return items


def _to_plain(value: Any, slot_type: AbstractType, options: dict[str, Any]) -> Any:
    limit = options["truncate_length"]
    if isinstance(slot_type, NamespacedType):
        return message_to_ordereddict(value, **options)
    if isinstance(slot_type, AbstractNestedType):
        if options["no_arr"]:
            if isinstance(slot_type, Array):
                return f"<array type: {_type_label(slot_type.value_type)}[{slot_type.size}]>"
            return f"<sequence type: {_type_label(slot_type.value_type)}, length: {len(value)}>"
        element_type = slot_type.value_type
        if isinstance(value, bytes | bytearray):  # uint8/octet sequences may be set from bytes
            items: list = list(value)
        elif isinstance(value, numpy.ndarray | array.array):
            items = value.tolist()
        else:
            items = [_to_plain(item, element_type, options) for item in value]
        return _truncate(items, limit)
    if isinstance(slot_type, AbstractGenericString):
        if options["no_str"]:
            return f"<string length: {len(value)}>"
        if limit is not None and len(value) > limit:
            return value[:limit] + "..."
        return value
    return _plain_scalar(value)


def _type_label(slot_type: AbstractType) -> str:
    if isinstance(slot_type, BasicType):
        return slot_type.typename
    if isinstance(slot_type, NamespacedType):
        return "/".join([*slot_type.namespaces, slot_type.name])
    return "string"


def message_to_ordereddict(
    msg: Any,
    *,
    truncate_length: int | None = None,
    no_arr: bool = False,
    no_str: bool = False,
) -> OrderedDict[str, Any]:
    """Plain data of a message: nested dicts, lists, Python scalars, in field order.

    Args:
        truncate_length: cut strings, arrays and sequences longer than this many
            characters / elements (a trailing ``'...'`` marks the cut); None keeps all.
        no_arr: replace every array and sequence by a ``'<sequence type: ...>'`` summary.
        no_str: replace every string by a ``'<string length: N>'`` summary.
    """
    options = {"truncate_length": truncate_length, "no_arr": no_arr, "no_str": no_str}
    return OrderedDict(
        (name, _to_plain(getattr(msg, name), slot_type, options))
        for name, slot_type in message_fields(msg)
    )


def _to_builtin(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {key: _to_builtin(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_to_builtin(item) for item in value]
    return value


def message_to_dict(msg: Any, **options: Any) -> dict[str, Any]:
    """Like :func:`message_to_ordereddict`, with plain ``dict`` all the way down."""
    return _to_builtin(message_to_ordereddict(msg, **options))


def to_yaml(data: Any, *, flow_style: bool = False) -> str:
    """YAML text of plain data in ``ros2 topic echo`` style (block style, keys unsorted)."""
    return yaml.safe_dump(
        _to_builtin(data),
        default_flow_style=flow_style,
        sort_keys=False,
        allow_unicode=True,
        width=1_000_000,
    )


def message_to_yaml(msg: Any, *, flow_style: bool = False, **options: Any) -> str:
    """YAML text of a message, as ``ros2 topic echo`` prints it (without the ``---``).

    ``options`` are those of :func:`message_to_ordereddict`.
    """
    return to_yaml(message_to_ordereddict(msg, **options), flow_style=flow_style)


def get_field(msg: Any, path: str) -> Any:
    """The value at a dotted field path (``pose.position.x``); list items by index (``steps.0``).

    Raises:
        MessageYamlError: a path component names no field.
    """
    value = msg
    for part in [p for p in path.split(".") if p]:
        if is_message(value):
            if part not in value.get_fields_and_field_types():
                raise MessageYamlError(
                    f"'{path}': {message_type_name(value)} has no field '{part}'"
                )
            value = getattr(value, part)
        elif isinstance(value, list | tuple | numpy.ndarray | array.array) and part.isdigit():
            try:
                value = value[int(part)]
            except IndexError:
                raise MessageYamlError(f"'{path}': index {part} out of range") from None
        else:
            raise MessageYamlError(f"'{path}': cannot select '{part}' in a non-message value")
    return value


def value_to_plain(value: Any, **options: Any) -> Any:
    """Plain data of any field value (message, array, sequence or scalar)."""
    if is_message(value):
        return message_to_ordereddict(value, **options)
    if isinstance(value, numpy.ndarray | array.array):
        return value.tolist()
    if isinstance(value, list | tuple):
        return [value_to_plain(item, **options) for item in value]
    return _plain_scalar(value)


# --------------------------------------------------------------------------- from plain data


def _describe(value: Any) -> str:
    text = repr(value)
    if len(text) > 40:
        text = text[:37] + "..."
    return f"{type(value).__name__} {text}"


def _fail(path: str, message: str) -> MessageYamlError:
    return MessageYamlError(f"field '{path}': {message}")


def _integer_range(typename: str) -> tuple[int, int]:
    info = numpy.iinfo(_NUMERIC_TYPES[typename][0])
    return int(info.min), int(info.max)


def _basic_value(value: Any, typename: str, path: str) -> Any:
    """Convert one basic value to what the generated setter stores."""
    if isinstance(value, numpy.generic):
        value = value.item()
    if typename == "boolean":
        if isinstance(value, bool):
            return value
        if isinstance(value, int) and value in (0, 1):
            return bool(value)
        raise _fail(path, f"expected a boolean (true/false), got {_describe(value)}")
    if typename in ("octet",):
        if isinstance(value, bytes | bytearray) and len(value) == 1:
            return bytes(value)
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 255:
            return bytes([value])
        raise _fail(path, f"expected a byte (integer 0..255), got {_describe(value)}")
    if typename in ("char", "wchar"):
        if isinstance(value, str) and len(value) == 1:
            return value
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value < 0x110000:
            return chr(value)
        raise _fail(path, f"expected a single character, got {_describe(value)}")
    if typename in _FLOAT_TYPES:
        if isinstance(value, str):  # PyYAML reads 1e-3 (no dot) as a string
            try:
                value = float(value)
            except ValueError:
                pass
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise _fail(path, f"expected a number, got {_describe(value)}")
        result = float(value)
        if typename == "float" and math.isfinite(result) and abs(result) > _FLOAT32_MAX:
            raise _fail(path, f"{result} is out of range of float32")
        return result
    if typename in _NUMERIC_TYPES:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise _fail(path, f"expected an integer ({typename}), got {_describe(value)}")
        low, high = _integer_range(typename)
        if not low <= value <= high:
            raise _fail(path, f"{value} is out of range of {typename} [{low}, {high}]")
        return value
    raise _fail(path, f"unsupported field type '{typename}'")


def _string_value(value: Any, slot_type: AbstractGenericString, path: str) -> str:
    if isinstance(value, int | float) and not isinstance(value, bool):
        value = str(value)  # `data: 42` for a string field means the text "42"
    if not isinstance(value, str):
        raise _fail(path, f"expected a string, got {_describe(value)}")
    bounded = isinstance(slot_type, BoundedString | BoundedWString)
    if bounded and len(value) > slot_type.maximum_size:
        raise _fail(
            path, f"string of length {len(value)} exceeds its bound of {slot_type.maximum_size}"
        )
    return value


def _is_listlike(value: Any) -> bool:
    return isinstance(value, list | tuple | numpy.ndarray | array.array | bytes | bytearray)


def _nested_value(value: Any, slot_type: AbstractNestedType, path: str, now_ns: NowNs) -> Any:
    if not _is_listlike(value):
        raise _fail(path, f"expected a list, got {_describe(value)}")
    items = list(value)
    if isinstance(slot_type, Array) and len(items) != slot_type.size:
        raise _fail(path, f"expected exactly {slot_type.size} elements, got {len(items)}")
    if isinstance(slot_type, BoundedSequence) and len(items) > slot_type.maximum_size:
        raise _fail(
            path, f"{len(items)} elements exceed the sequence bound of {slot_type.maximum_size}"
        )
    element_type = slot_type.value_type
    converted = [
        _field_value(item, element_type, f"{path}[{index}]", None, now_ns)
        for index, item in enumerate(items)
    ]
    if isinstance(element_type, BasicType) and element_type.typename in _NUMERIC_TYPES:
        dtype, typecode = _NUMERIC_TYPES[element_type.typename]
        if isinstance(slot_type, Array):
            return numpy.array(converted, dtype=dtype)
        if isinstance(slot_type, AbstractSequence):
            return array.array(typecode, converted)
    return converted


def _stamp(time_msg: Any, now_ns: NowNs) -> None:
    sec, nanosec = divmod(int(now_ns()), 1_000_000_000)
    time_msg.sec = sec
    time_msg.nanosec = nanosec


def _message_value(
    value: Any, slot_type: NamespacedType, path: str, current: Any, now_ns: NowNs
) -> Any:
    cls = type(current) if current is not None else namespaced_class(slot_type)
    if isinstance(value, cls):
        return value
    msg = current if current is not None else cls()
    full_name = "/".join([*slot_type.namespaces, slot_type.name])
    if value == "now" and full_name == "builtin_interfaces/msg/Time":
        _stamp(msg, now_ns)
        return msg
    if value == "auto" and full_name == "std_msgs/msg/Header":
        _stamp(msg.stamp, now_ns)
        return msg
    if value is None:
        value = {}
    if not isinstance(value, Mapping):
        raise _fail(path, f"expected a mapping of {full_name} fields, got {_describe(value)}")
    _set_fields(msg, value, path, now_ns)
    return msg


def _field_value(
    value: Any, slot_type: AbstractType, path: str, current: Any, now_ns: NowNs
) -> Any:
    if isinstance(slot_type, NamespacedType):
        return _message_value(value, slot_type, path, current, now_ns)
    if isinstance(slot_type, AbstractNestedType):
        return _nested_value(value, slot_type, path, now_ns)
    if isinstance(slot_type, AbstractGenericString):
        return _string_value(value, slot_type, path)
    if isinstance(slot_type, BasicType):
        return _basic_value(value, slot_type.typename, path)
    raise _fail(path, f"unsupported field type {type(slot_type).__name__}")


def _set_fields(msg: Any, values: Mapping[str, Any], prefix: str, now_ns: NowNs) -> None:
    fields = dict(message_fields(msg))
    for name, value in values.items():
        path = f"{prefix}.{name}" if prefix else str(name)
        if name not in fields:
            raise MessageYamlError(
                f"field '{path}': {message_type_name(msg)} has no field '{name}' "
                f"(fields: {', '.join(fields) or 'none'})"
            )
        slot_type = fields[name]
        current = getattr(msg, name) if isinstance(slot_type, NamespacedType) else None
        setattr(msg, name, _field_value(value, slot_type, path, current, now_ns))


def set_message_fields(msg: Any, values: Mapping[str, Any], *, now_ns: NowNs | None = None) -> Any:
    """Set the fields of ``msg`` from plain data (as YAML parses it); returns ``msg``.

    Fields absent from ``values`` keep their current value. Nested messages are filled
    in place, sequences of messages are built from their element class.

    Args:
        now_ns: clock used for ``now`` / ``auto`` stamps [ns since epoch]; wall time if None.

    Raises:
        MessageYamlError: unknown field, wrong value type, out-of-range number, wrong
            fixed-array length, too long bounded sequence or string.
    """
    if not isinstance(values, Mapping):
        raise MessageYamlError(
            f"expected a mapping of {message_type_name(msg)} field names to values, "
            f"got {_describe(values)}"
        )
    _set_fields(msg, values, "", now_ns or time.time_ns)
    return msg


def message_from_dict(cls: type, values: Mapping[str, Any] | None, **kwargs: Any) -> Any:
    """A new ``cls`` message filled from plain data (None -> all defaults)."""
    return set_message_fields(cls(), {} if values is None else values, **kwargs)  # 0, []: errors


def parse_yaml(text: str | None, what: str = "values") -> Any:
    """``yaml.safe_load`` that raises :class:`MessageYamlError` with a one-line reason."""
    if text is None:
        return None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        mark = getattr(error, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        raise MessageYamlError(f"malformed YAML in {what}: {problem}{where}") from None


def message_from_yaml(cls: type, text: str | None, **kwargs: Any) -> Any:
    """A new ``cls`` message from YAML text such as ``"{data: hello}"``; empty -> defaults.

    Raises:
        MessageYamlError: malformed YAML, not a mapping, or a field error (see
            :func:`set_message_fields`).
    """
    values = parse_yaml(text)
    if values is None:
        values = {}
    return set_message_fields(cls(), values, **kwargs)


def contains_stamp_keyword(values: Any) -> bool:
    """True when plain data holds a ``now`` / ``auto`` stamp keyword (re-evaluate per use)."""
    if isinstance(values, Mapping):
        return any(contains_stamp_keyword(item) for item in values.values())
    if isinstance(values, list):
        return any(contains_stamp_keyword(item) for item in values)
    return values in ("now", "auto")
