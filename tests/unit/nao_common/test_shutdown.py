"""until_shutdown: the end of a node's spin on SIGINT/SIGTERM, in every form rclpy gives it."""

from __future__ import annotations

import pytest
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

from nao_common.lean_spin_node import until_shutdown


@pytest.fixture()
def context():
    rclpy.init()
    try:
        yield rclpy.get_default_context()
    finally:
        rclpy.try_shutdown()


def test_the_wait_set_error_after_shutdown_ends_quietly(context):
    rclpy.shutdown()  # what rclpy's signal handler does
    reached = []
    with until_shutdown():
        # the executor's next wait set, created after the check that the context was ok
        _rclpy.WaitSet(0, 1, 0, 0, 0, 0, context.handle)
        reached.append("created")
    assert reached == []


def test_a_real_rcl_error_while_running_propagates(context):
    with pytest.raises(_rclpy.RCLError), until_shutdown():
        raise _rclpy.RCLError("a real failure")


@pytest.mark.parametrize("error", [KeyboardInterrupt, ExternalShutdownException])
def test_signals_end_quietly(context, error):
    with until_shutdown():
        raise error()


def test_other_errors_propagate(context):
    with pytest.raises(ValueError), until_shutdown():
        raise ValueError("bad parameter")
