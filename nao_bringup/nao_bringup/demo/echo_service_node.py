"""Echo service: a ``std_srvs/srv/Trigger`` server on ``echo`` that answers
``success: true`` and its ``reply`` parameter, counting the calls.

Parameters (may be set while it runs):
    reply (str): message of every response, default ``"echo"``.
"""

from __future__ import annotations

import rclpy
from rclpy.node import Node
from std_srvs.srv import Trigger

from nao_common.lean_spin_node import until_shutdown


class EchoService(Node):
    def __init__(self) -> None:
        super().__init__("echo_service")
        self.reply = str(self.declare_parameter("reply", "echo").value)
        self.calls = 0
        self.service = self.create_service(Trigger, "echo", self.on_request)
        self.add_post_set_parameters_callback(self.apply_parameters)

    def apply_parameters(self, parameters) -> None:
        for p in parameters:
            if p.name == "reply":
                self.reply = str(p.value)  # takes effect at the next call

    def on_request(self, _request: Trigger.Request,
                   response: Trigger.Response) -> Trigger.Response:
        self.calls += 1
        response.success = True
        response.message = f"{self.reply} {self.calls}"
        self.get_logger().info(f"Answered call {self.calls}")
        return response


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    node = EchoService()
    try:
        with until_shutdown():
            rclpy.spin(node)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
