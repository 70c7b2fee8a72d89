"""Ending a node's ``main()`` on SIGINT / SIGTERM without a traceback (rclpy adapter).

rclpy's signal handlers shut the default context down; a spinning executor then raises
``ExternalShutdownException`` (or ``KeyboardInterrupt`` reaches Python first). When the signal
lands between the executor's ``context.ok()`` check and the creation of its next wait set,
rclpy raises ``RCLError: failed to initialize wait set: the given context is not valid``
instead (seen once in a fresh clone's test run: the talker demo's log held that traceback).
:func:`until_shutdown` treats all three as the end of the node, and re-raises an ``RCLError``
while the context is still valid (a real error).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy


@contextmanager
def until_shutdown() -> Iterator[None]:
    """``with until_shutdown(): rclpy.spin(node)``: leaves the block quietly on shutdown."""
    try:
        yield
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except _rclpy.RCLError:
        if rclpy.ok():
            raise
