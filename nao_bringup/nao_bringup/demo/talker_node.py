"""Talker: publishes ``std_msgs/String`` on ``chatter``.

Parameters (both may be set while it runs, e.g. ``nao param set /talker rate 5.0``):
    rate (float, Hz): publishing rate, default 2.0; a rate <= 0 is refused.
    message (str): text before the counter, default ``"Hello World"``.
"""

from __future__ import annotations

import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import String

from nao_common.lean_spin_node import until_shutdown


class Talker(Node):
    def __init__(self) -> None:
        super().__init__("talker")
        rate = float(self.declare_parameter("rate", 2.0).value)
        if rate <= 0.0:
            raise ValueError(f"parameter 'rate' must be > 0 Hz (got {rate})")
        self.text = str(self.declare_parameter("message", "Hello World").value)
        self.count = 0
        self.publisher = self.create_publisher(String, "chatter", 10)
        self.timer = self.create_timer(1.0 / rate, self.publish)
        self.add_on_set_parameters_callback(self.check_parameters)
        self.add_post_set_parameters_callback(self.apply_parameters)

    def check_parameters(self, parameters) -> SetParametersResult:
        for p in parameters:
            if p.name == "rate" and not (isinstance(p.value, float) and p.value > 0.0):
                return SetParametersResult(successful=False,
                                           reason=f"rate must be > 0 Hz, got {p.value}")
        return SetParametersResult(successful=True)

    def apply_parameters(self, parameters) -> None:
        for p in parameters:
            if p.name == "rate":
                self.timer.cancel()
                self.destroy_timer(self.timer)
                self.timer = self.create_timer(1.0 / p.value, self.publish)
            elif p.name == "message":
                self.text = str(p.value)

    def publish(self) -> None:
        msg = String(data=f"{self.text}: {self.count}")
        self.publisher.publish(msg)
        self.get_logger().info(f"Publishing: '{msg.data}'")
        self.count += 1


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    node = Talker()
    try:
        with until_shutdown():
            rclpy.spin(node)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
