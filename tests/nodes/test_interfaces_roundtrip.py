"""Every nao_msgs message, service and action, and tf2_msgs/TFMessage, crosses DDS between two
separate processes unchanged (the echo process compares what it got with the same sample)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from nao_common.action_client import ActionClient

HELPERS = Path(__file__).parent / "helpers"
sys.path.insert(0, str(HELPERS))
from sample_interfaces import INTERFACE_TYPES, import_type, sample_message  # noqa: E402

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
TIMEOUT = 20.0


def topic_of(type_name: str) -> str:
    package, _, name = type_name.split("/")
    return f"/roundtrip/{package}_{name}"


@pytest.fixture(scope="module")
def echo_process(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("echo")
    proc = subprocess.Popen([sys.executable, str(HELPERS / "interface_echo_node.py")], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    # its few hundred endpoints take a while on a loaded host: the tests' 20 s start after it
    seen = []
    for line in proc.stdout:  # (pytest's own timeout guards a node that never gets there)
        seen.append(line)
        if "ready" in line:
            break
    yield proc
    proc.send_signal(signal.SIGINT)
    try:
        output, _ = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        output, _ = proc.communicate()
    output = "".join(seen) + output
    assert "Traceback" not in output, output


@pytest.fixture(scope="module")
def node(echo_process):
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = Node("roundtrip_tester", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    node.executor_ = executor
    yield node
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=context)


def spin_until(node: Node, condition, timeout: float = TIMEOUT) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        node.executor_.spin_once(timeout_sec=0.05)
    return condition()


@pytest.mark.parametrize("type_name", INTERFACE_TYPES["msg"])
def test_message_round_trip(node, type_name):
    cls = import_type(type_name)
    sent = sample_message(cls, 1)
    received = []
    sub = node.create_subscription(cls, topic_of(type_name) + "/echo", received.append, QOS)
    pub = node.create_publisher(cls, topic_of(type_name), QOS)
    try:
        assert spin_until(node, lambda: pub.get_subscription_count() > 0
                          and sub.get_publisher_count() > 0), "echo process not discovered"
        deadline = time.monotonic() + TIMEOUT
        while not received and time.monotonic() < deadline:
            pub.publish(sent)
            spin_until(node, lambda: bool(received), timeout=0.5)
        assert received, f"no echo of {type_name}"
        assert received[0] == sent
    finally:
        node.destroy_subscription(sub)
        node.destroy_publisher(pub)


@pytest.mark.parametrize("type_name", INTERFACE_TYPES["srv"])
def test_service_round_trip(node, type_name):
    cls = import_type(type_name)
    client = node.create_client(cls, topic_of(type_name))
    try:
        assert spin_until(node, client.service_is_ready), "service not available"
        future = client.call_async(sample_message(cls.Request, 2))
        assert spin_until(node, future.done)
        assert future.result() == sample_message(cls.Response, 3)
    finally:
        node.destroy_client(client)


@pytest.mark.parametrize("type_name", INTERFACE_TYPES["action"])
def test_action_round_trip(node, type_name):
    cls = import_type(type_name)
    client = ActionClient(node, cls, topic_of(type_name))
    feedback = []
    try:
        assert spin_until(node, client.server_is_ready), "action server not available"
        goal_future = client.send_goal_async(sample_message(cls.Goal, 4),
                                             feedback_callback=lambda f: feedback.append(f))
        assert spin_until(node, goal_future.done)
        handle = goal_future.result()
        assert handle.accepted
        result_future = handle.get_result_async()
        assert spin_until(node, result_future.done)
        assert result_future.result().result == sample_message(cls.Result, 6)
        assert spin_until(node, lambda: bool(feedback), timeout=5.0)
        assert feedback[0].feedback == sample_message(cls.Feedback, 5)
    finally:
        client.destroy()
