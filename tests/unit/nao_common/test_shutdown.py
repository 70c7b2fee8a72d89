"""until_shutdown: the end of a node's spin on SIGINT/SIGTERM, in every form rclpy gives it."""

from __future__ import annotations

import signal

import pytest
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

from nao_common.lean_spin_node import until_shutdown


@pytest.fixture()
def context():
    handler = signal.getsignal(signal.SIGINT)
    rclpy.init()
    try:
        yield rclpy.get_default_context()
    finally:
        rclpy.try_shutdown()
        signal.signal(signal.SIGINT, handler)  # until_shutdown replaces it after a shutdown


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


def test_the_signals_interrupt_after_the_block_is_absorbed(context):
    """rclpy shuts the context down before it chains to Python's SIGINT handler: the block can
    end on the shutdown first, and the KeyboardInterrupt come during the clean-up after it."""
    rclpy.shutdown()  # what rclpy's signal handler does first
    with until_shutdown():
        raise ExternalShutdownException()
    signal.raise_signal(signal.SIGINT)  # then Python's handler runs (would raise here)
    assert not rclpy.ok()


def test_a_block_that_ends_while_running_keeps_ctrl_c(context):
    with until_shutdown():
        pass
    with pytest.raises(KeyboardInterrupt):
        signal.raise_signal(signal.SIGINT)
