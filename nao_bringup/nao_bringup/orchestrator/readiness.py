"""Graph readiness checks: one hidden rclpy node, in its own context, that looks at the ROS
graph (no spinning needed: the graph cache is filled by the middleware's discovery threads).

A node declared ``ready: {topic: /x}`` is ready when a publisher endpoint of ``/x`` exists
that belongs to that node (its node name and namespace) and did not exist when the process was
started; ``ready: {service: /y}`` likewise for a server of ``/y`` (its request reader, DDS
topic ``rq/yRequest``). The owner check keeps other processes on the same domain from making
a node look ready; comparing endpoint ids against the ones present at start keeps a respawned
node from looking ready because the graph still lists the endpoints of the process that was
just killed (DDS forgets those only after the participant's lease expires).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Iterator, Mapping
from contextlib import contextmanager

import rclpy
from rclpy.context import Context
from rclpy.signals import SignalHandlerOptions

# Variables read by rcl/rmw when the context and participant are created.
_DISCOVERY_VARS = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS",
                   "ROS_LOCALHOST_ONLY", "RMW_IMPLEMENTATION", "FASTDDS_DEFAULT_PROFILES_FILE",
                   "FASTRTPS_DEFAULT_PROFILES_FILE")


@contextmanager
def _environment(env: Mapping[str, str]) -> Iterator[None]:
    """Temporarily give this process the children's discovery settings (rcl reads them
    from the process environment at init)."""
    saved = {key: os.environ.get(key) for key in _DISCOVERY_VARS}
    try:
        for key in _DISCOVERY_VARS:
            if key in env:
                os.environ[key] = env[key]
            else:
                os.environ.pop(key, None)
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


class GraphWatcher:
    """Read-only view of the ROS graph as the children see it.

    Args:
        env: the children's environment (``ROS_DOMAIN_ID``, discovery range, RMW).
    """

    def __init__(self, env: Mapping[str, str]) -> None:
        self._lock = threading.Lock()
        self._context = Context()
        with _environment(env):
            # rcl reads ROS_DOMAIN_ID as set (or unset: domain 0) for the children
            rclpy.init(args=[], context=self._context,
                       signal_handler_options=SignalHandlerOptions.NO)
            self._node = rclpy.create_node(
                f"_nao_up_graph_watcher_{os.getpid()}", context=self._context,
                enable_rosout=False, start_parameter_services=False)

    def endpoints(self, kind: str, name: str,
                  owner: tuple[str, str] | None = None) -> frozenset[bytes]:
        """Ids of the publishers of topic ``name`` (``kind='topic'``) or of the servers of
        service ``name`` (``kind='service'``), as currently discovered; only those of node
        ``owner = (node name, namespace)`` if given."""
        with self._lock:
            if kind == "topic":
                infos = self._node.get_publishers_info_by_topic(name)
            elif kind == "service":
                infos = self._node.get_subscriptions_info_by_topic(
                    f"rq{name}Request", no_mangle=True)
            else:
                raise ValueError(f"no graph check for '{kind}'")
        return frozenset(bytes(info.endpoint_gid) for info in infos
                         if owner is None or (info.node_name, info.node_namespace) == owner)

    def close(self) -> None:
        with self._lock:
            self._node.destroy_node()
            rclpy.try_shutdown(context=self._context)
