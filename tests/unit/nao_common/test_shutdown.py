"""until_shutdown: the end of a node's spin on SIGINT/SIGTERM, in every form rclpy gives it."""

from __future__ import annotations

import signal
import threading
import time

import pytest
import rclpy
import std_msgs.msg._string
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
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


def test_an_interrupt_inside_a_message_conversion_ends_quietly(context, monkeypatch):
    """The signal's KeyboardInterrupt raised while rclpy's take_message builds the Python
    message: pybind11 reports it as a RuntimeError (the walking node's shutdown traceback)."""
    node = rclpy.create_node("interrupted_take")
    executor = SingleThreadedExecutor()
    try:
        taken = []
        node.create_subscription(std_msgs.msg.String, "interrupted_take", taken.append, 10)
        publisher = node.create_publisher(std_msgs.msg.String, "interrupted_take", 10)
        message = std_msgs.msg.String(data="last")
        executor.add_node(node)

        def interrupted_init(self, **kwargs):  # what a SIGINT in the constructor amounts to
            rclpy.shutdown()  # one order of the race: rclpy's signal thread ends the context,
            raise KeyboardInterrupt  # then Python raises the interrupt

        errors = []
        with until_shutdown():
            deadline = time.monotonic() + 10.0
            while rclpy.ok() and time.monotonic() < deadline:
                publisher.publish(message)
                time.sleep(0.01)
                with monkeypatch.context() as patch:
                    patch.setattr(std_msgs.msg._string.String, "__init__", interrupted_init)
                    try:
                        executor.spin_once(timeout_sec=0.1)
                    except RuntimeError as error:  # the form it takes, seen here first
                        errors.append(str(error))
                        raise
        assert taken == [] and not rclpy.ok()
        assert errors and "to Python object" in errors[0]
    finally:
        executor.shutdown()
        node.destroy_node()


def test_the_conversion_error_before_the_context_is_down_ends_quietly(context):
    """The signal's KeyboardInterrupt can beat rclpy's signal thread to it: the error comes
    while the context is still valid, and the shutdown follows within milliseconds."""
    shutdown = threading.Timer(0.05, rclpy.shutdown)
    shutdown.start()
    try:
        with until_shutdown():
            raise RuntimeError("Unable to convert call argument '0' to Python object")
    finally:
        shutdown.join()
    assert not rclpy.ok()


def test_after_the_interrupt_the_block_ends_once_the_context_is_down(context):
    """SIGINT: Python's KeyboardInterrupt and rclpy's signal thread shutting the context down
    race; the caller's clean-up (destroy_node) must come after the shutdown, not during it
    (destroying publishers during it crashed Fast DDS)."""
    shutdown = threading.Timer(0.05, rclpy.shutdown)
    shutdown.start()
    try:
        with until_shutdown():
            raise KeyboardInterrupt
        assert not rclpy.ok()
    finally:
        shutdown.join()


def test_a_runtime_error_while_running_propagates(context):
    started = time.monotonic()
    with pytest.raises(RuntimeError), until_shutdown(grace=0.2):
        raise RuntimeError("Unable to convert call argument '0' to Python object")
    assert time.monotonic() - started >= 0.2 and rclpy.ok()


def test_a_real_rcl_error_while_running_propagates(context):
    with pytest.raises(_rclpy.RCLError), until_shutdown(grace=0.2):
        raise _rclpy.RCLError("a real failure")


@pytest.mark.parametrize("error", [KeyboardInterrupt, ExternalShutdownException])
def test_signals_end_quietly(context, error):
    with until_shutdown(grace=0.1):
        raise error()


def test_other_errors_propagate(context):
    with pytest.raises(ValueError), until_shutdown():
        raise ValueError("bad parameter")


def test_the_signals_interrupt_after_the_block_is_absorbed(context):
    """rclpy's signal thread can shut the context down before Python raises the SIGINT's
    KeyboardInterrupt: the block can end on the shutdown first, and the interrupt come during
    the clean-up after it."""
    rclpy.shutdown()  # what rclpy's signal thread does
    with until_shutdown():
        raise ExternalShutdownException()
    signal.raise_signal(signal.SIGINT)  # then Python's handler runs (would raise here)
    assert not rclpy.ok()


def test_a_block_that_ends_while_running_keeps_ctrl_c(context):
    with until_shutdown():
        pass
    with pytest.raises(KeyboardInterrupt):
        signal.raise_signal(signal.SIGINT)
