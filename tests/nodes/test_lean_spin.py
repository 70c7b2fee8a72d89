"""``spin_lean`` (the simulator's and stand controller's spin loop) over real DDS: it delivers
messages in order, runs timers, serves services (its own and the parameter services), picks up
entities created while it spins, and ends when its context shuts down."""

from __future__ import annotations

import threading

import pytest
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Int32
from std_srvs.srv import Trigger

from nao_common.lean_spin_node import spin_lean

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


class Echo(Node):
    """Answers every /lean_in with /lean_out (value + 1000), counts its timer, serves
    /lean_trigger."""

    def __init__(self, context) -> None:
        super().__init__("lean_echo", context=context)
        self.declare_parameter("gain", 2.5)
        self.pub = self.create_publisher(Int32, "/lean_out", QOS)
        self.create_subscription(Int32, "/lean_in", self.on_in, QOS)
        self.create_service(Trigger, "/lean_trigger", self.on_trigger)
        self.timer_calls = 0
        self.create_timer(0.02, self.on_timer)
        self.late: list[int] = []

    def on_in(self, msg: Int32) -> None:
        self.pub.publish(Int32(data=msg.data + 1000))
        if msg.data == 5 and not self.late:  # a subscription made inside a callback
            self.create_subscription(Int32, "/lean_late", lambda m: self.late.append(m.data),
                                     QOS)

    def on_timer(self) -> None:
        self.timer_calls += 1

    def on_trigger(self, request, response):
        response.success, response.message = True, f"timer ran {self.timer_calls} times"
        return response


@pytest.fixture
def echo():
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = Echo(context)
    outcome: list[BaseException | None] = []

    def run() -> None:
        try:
            spin_lean(node)
            outcome.append(None)
        except BaseException as error:  # noqa: B036 - the test inspects it
            outcome.append(error)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    yield node, context, thread, outcome
    if context.ok():
        rclpy.shutdown(context=context)
    thread.join(timeout=5.0)
    node.destroy_node()


def test_messages_timers_and_services_are_served_until_shutdown(ros_node, echo):
    node, context, thread, outcome = echo
    received: list[int] = []
    ros_node.create_subscription(Int32, "/lean_out", lambda m: received.append(m.data), QOS)
    pub = ros_node.create_publisher(Int32, "/lean_in", QOS)
    assert ros_node.spin_until(lambda: pub.get_subscription_count() > 0
                               and ros_node.count_publishers("/lean_out") > 0, 20.0)
    # the reader side of /lean_out may match a moment after the writer side
    assert ros_node.spin_until(
        lambda: pub.publish(Int32(data=-1)) or -1 + 1000 in received, 20.0)
    for i in range(80):  # fewer than the history depth: none may be dropped
        pub.publish(Int32(data=i))

    def answers() -> list[int]:
        return [v for v in received if v >= 1000]

    assert ros_node.spin_until(lambda: len(answers()) >= 80, 20.0)
    assert answers() == [i + 1000 for i in range(80)]

    client = ros_node.create_client(Trigger, "/lean_trigger")
    assert client.wait_for_service(timeout_sec=20.0)
    future = client.call_async(Trigger.Request())
    assert ros_node.spin_until(future.done, 20.0)
    assert future.result().success and node.timer_calls > 0

    parameters = AsyncParameterClient(ros_node, "lean_echo")
    assert parameters.wait_for_services(timeout_sec=20.0)
    future = parameters.get_parameters(["gain"])
    assert ros_node.spin_until(future.done, 20.0)
    assert future.result().values[0].double_value == 2.5

    late = ros_node.create_publisher(Int32, "/lean_late", QOS)
    assert ros_node.spin_until(lambda: late.get_subscription_count() > 0, 20.0)
    assert ros_node.spin_until(lambda: late.publish(Int32(data=7)) or node.late, 20.0)

    rclpy.shutdown(context=context)
    thread.join(timeout=10.0)
    assert not thread.is_alive()
    assert len(outcome) == 1 and isinstance(outcome[0], ExternalShutdownException)
