"""Listener: subscribes to ``std_msgs/String`` on ``chatter`` and logs every message."""

from __future__ import annotations

import rclpy
from rclpy.node import Node
from std_msgs.msg import String

from nao_common.lean_spin_node import until_shutdown


class Listener(Node):
    def __init__(self) -> None:
        super().__init__("listener")
        self.subscription = self.create_subscription(String, "chatter", self.on_message, 10)

    def on_message(self, msg: String) -> None:
        self.get_logger().info(f"I heard: '{msg.data}'")


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    node = Listener()
    try:
        with until_shutdown():
            rclpy.spin(node)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
