"""Look up ROS interface classes (messages, services, actions) from their type names.

Type names are accepted in both spellings ROS users meet: ``pkg/msg/Type`` (the
rosidl/DDS form, used by ``get_topic_names_and_types`` and rosbag2) and ``pkg/Type``
(ros2cli's short form). No rclpy here: the generated classes import without it.
"""

from __future__ import annotations

import importlib
from typing import Any

KINDS = ("msg", "srv", "action")
ARTICLED = {"msg": "a message", "srv": "a service", "action": "an action"}


class InterfaceError(LookupError):
    """The type name is malformed or names no installed interface."""


def split_type_name(type_name: str, kind: str = "msg") -> tuple[str, str, str]:
    """Return ``(package, kind, name)`` for ``pkg/kind/Name`` or ``pkg/Name``."""
    parts = type_name.strip().split("/")
    if len(parts) == 2 and all(parts):
        return parts[0], kind, parts[1]
    if len(parts) == 3 and all(parts) and parts[1] in KINDS:
        return parts[0], parts[1], parts[2]
    raise InterfaceError(
        f"malformed type name '{type_name}' (expected pkg/{kind}/Name or pkg/Name)")


def full_type_name(type_name: str, kind: str = "msg") -> str:
    """Normalize to the ``pkg/kind/Name`` spelling."""
    return "/".join(split_type_name(type_name, kind))


def get_interface(type_name: str, kind: str = "msg") -> Any:
    """Import and return the generated class of ``type_name``.

    Raises:
        InterfaceError: the name is malformed or names another kind (``pkg/msg/T`` asked for
            as a service), or the package or the type is not installed.
    """
    package, named, name = split_type_name(type_name, kind)
    if named != kind:
        raise InterfaceError(f"'{type_name}' is {ARTICLED[named]} type, not {ARTICLED[kind]} "
                             f"type")
    try:
        module = importlib.import_module(f"{package}.{kind}")
    except ImportError:
        raise InterfaceError(f"unknown {kind} type '{type_name}': package '{package}' "
                             f"has no {kind} interfaces installed") from None
    cls = getattr(module, name, None)
    if cls is None or not isinstance(cls, type):
        raise InterfaceError(f"unknown {kind} type '{type_name}'")
    return cls


def get_message_class(type_name: str) -> Any:
    return get_interface(type_name, "msg")


def get_service_class(type_name: str) -> Any:
    return get_interface(type_name, "srv")


def get_action_class(type_name: str) -> Any:
    return get_interface(type_name, "action")


def type_name_of(cls: Any) -> str:
    """``pkg/kind/Name`` of a generated interface class (e.g. ``std_msgs/msg/String``)."""
    module = cls.__module__.split(".")
    return f"{module[0]}/{module[1]}/{cls.__name__}"
