"""Declaring a node's parameters from a flat ``{dotted.name: default}`` dictionary (ROS side of
:mod:`nao_common.dataclass_params`).

rclpy fixes a parameter's type to its default's, so ``x: 1`` for a float parameter would stop
the node at start with ``InvalidParameterTypeException``. Float parameters (and lists of
floats) are therefore declared with dynamic typing: an int (or a list of ints) arrives as such
and :func:`~nao_common.dataclass_params.from_flat` converts it, and rejects other types by name.
(A list mixing ints and floats is refused by rcl itself when it reads a params file; the
orchestrator writes system files' inline lists as floats for that reason.) The values are read
once, at start, so the parameters are declared read-only: ``ros2 param set`` (or ``nao param
set``) is refused with rcl's "read-only" reason instead of succeeding without effect.
"""

from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node


def declare_flat(node: Node, defaults: dict[str, Any]) -> dict[str, Any]:
    """Declare every parameter of ``defaults`` on ``node``; return the values it received."""
    for name, value in defaults.items():
        numeric = isinstance(value, float) or (
            isinstance(value, list) and value and all(isinstance(v, float) for v in value))
        descriptor = ParameterDescriptor(dynamic_typing=bool(numeric), read_only=True)
        node.declare_parameter(name, value, descriptor)
    return {name: node.get_parameter(name).value for name in defaults}
