"""Test helper node for the CLI tests: topics, services and parameters to inspect.

Publishes ``/chatter`` (std_msgs/String, ``hello <n>``) and ``/foot_pressure``
(nao_msgs/FootPressure with left = [1, 2, 3, 4] N) at ``--rate`` Hz, serves
``/set_flag`` (std_srvs/SetBool) and ``/basic_types`` (test_msgs/BasicTypes: answers
int64_value = request int64 + int32, string_value upper-cased, float64_value doubled),
and declares parameters ``gain`` (1.5), ``robot_name`` ('nao'), ``enabled`` (true),
``limits`` ([1, 2, 3]) and ``nested.depth`` (7). Prints ``ready`` once all exist.
"""

from __future__ import annotations

import argparse
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import SetBool
from test_msgs.srv import BasicTypes

from nao_msgs.msg import FootPressure


class CliTalker(Node):
    def __init__(self, rate_hz: float) -> None:
        super().__init__("cli_test_talker")
        self.declare_parameter("gain", 1.5)
        self.declare_parameter("robot_name", "nao")
        self.declare_parameter("enabled", True)
        self.declare_parameter("limits", [1, 2, 3])
        self.declare_parameter("nested.depth", 7)
        self.chatter = self.create_publisher(String, "chatter", 10)
        self.pressure = self.create_publisher(FootPressure, "foot_pressure", 10)
        self.silent = self.create_publisher(String, "silent", 10)  # never publishes
        self.create_service(SetBool, "set_flag", self.on_set_flag)
        self.create_service(BasicTypes, "basic_types", self.on_basic_types)
        self.count = 0
        self.create_timer(1.0 / rate_hz, self.on_timer)

    def on_timer(self) -> None:
        self.count += 1
        self.chatter.publish(String(data=f"hello {self.count}"))
        msg = FootPressure(left=[1.0, 2.0, 3.0, 4.0], left_total=10.0, left_contact=True)
        msg.header.frame_id = "l_sole"
        self.pressure.publish(msg)

    def on_set_flag(self, request: SetBool.Request, response: SetBool.Response):
        response.success = True
        response.message = f"flag set to {request.data}"
        return response

    def on_basic_types(self, request: BasicTypes.Request, response: BasicTypes.Response):
        response.int64_value = request.int64_value + request.int32_value
        response.string_value = request.string_value.upper()
        response.float64_value = 2.0 * request.float64_value
        response.bool_value = not request.bool_value
        return response


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rate", type=float, default=20.0, help="publishing rate [Hz]")
    args = parser.parse_args(argv)
    rclpy.init(args=[])
    node = CliTalker(args.rate)
    print("ready", flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main(sys.argv[1:])
