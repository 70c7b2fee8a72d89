"""Publishers and subscriptions whose QoS a user can override at start (rclpy adapter).

The standard ROS 2 mechanism: ``QoSOverridingOptions.with_default_policies()`` declares the
read-only parameters ``qos_overrides.<topic>.<publisher|subscription>.{reliability,depth,
history}`` (rclpy has no durability override), e.g. a deeper writer history so that a fast
lockstep simulation loses nothing to a slow observer. A bad value is raised by rclpy as a
RuntimeError ("Unexpected QoS override for policy ...", or rcl's "invalid allocator" for a
negative depth); here it becomes a ValueError naming the topic, which
:func:`~nao_common.lean_spin_node.start_node` turns into one line and exit 1.
"""

from __future__ import annotations

from typing import Any

from rclpy.node import Node
from rclpy.qos_overriding_options import QoSOverridingOptions


def overridable_publisher(node: Node, msg_type: Any, topic: str, qos: Any, **kwargs: Any):
    """``node.create_publisher`` with QoS overrides (see the module docstring)."""
    return _with_overrides(node, node.create_publisher, topic, msg_type, topic, qos, **kwargs)


def overridable_subscription(node: Node, msg_type: Any, topic: str, callback: Any, qos: Any,
                             **kwargs: Any):
    """``node.create_subscription`` with QoS overrides (see the module docstring)."""
    return _with_overrides(node, node.create_subscription, topic, msg_type, topic, callback,
                           qos, **kwargs)


def _with_overrides(node: Node, create: Any, topic: str, *args: Any, **kwargs: Any):
    try:
        return create(*args, qos_overriding_options=QoSOverridingOptions.with_default_policies(),
                      **kwargs)
    except RuntimeError as error:
        if not node.context.ok() or "context" in str(error).lower():
            raise  # not the overrides: the process is being stopped
        raise ValueError(f"{topic} QoS overrides: {error}") from error
