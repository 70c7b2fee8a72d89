"""Talker: publishes ``std_msgs/String`` on ``chatter``.

Parameters:
    rate (float, Hz): publishing rate, default 2.0.
    message (str): text before the counter, default ``"Hello World"``.
"""

from __future__ import annotations

import rclpy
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
