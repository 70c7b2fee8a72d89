"""Test helper node: a ``test_msgs/action/Fibonacci`` server on ``/cli_fibonacci``.

Publishes one feedback per term (one every 0.2 s) and succeeds with the sequence; a negative
order aborts, an order above 40 is rejected, a cancel request is accepted (the goal then ends
CANCELED with the terms so far; a multi-threaded executor serves it while a goal runs). Prints
``ready`` once the server exists. An argument serves another action name (rclpy's remapping
rules do not reach an action's topics and services).
"""

from __future__ import annotations

import time

import rclpy
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node
from test_msgs.action import Fibonacci


class CliActionServer(Node):
    def __init__(self, name: str = "cli_fibonacci") -> None:
        super().__init__("cli_test_action_server")
        self.server = ActionServer(self, Fibonacci, name, self.execute,
                                   goal_callback=self.on_goal,
                                   cancel_callback=lambda _: CancelResponse.ACCEPT,
                                   callback_group=ReentrantCallbackGroup())

    def on_goal(self, goal: Fibonacci.Goal) -> GoalResponse:
        return GoalResponse.REJECT if goal.order > 40 else GoalResponse.ACCEPT

    def execute(self, handle) -> Fibonacci.Result:
        order = handle.request.order
        if order < 0:
            handle.abort()
            return Fibonacci.Result()
        sequence = [0, 1][:max(order, 0) + 1]
        while len(sequence) <= order:
            time.sleep(0.2)  # a term every 0.2 s: the client sees the feedback stream
            if handle.is_cancel_requested:
                handle.canceled()
                print("canceled", flush=True)
                return Fibonacci.Result(sequence=sequence)
            sequence.append(sequence[-1] + sequence[-2])
            handle.publish_feedback(Fibonacci.Feedback(sequence=sequence))
        handle.succeed()
        return Fibonacci.Result(sequence=sequence)


def main() -> None:
    import sys

    rclpy.init(args=[])
    node = CliActionServer(sys.argv[1] if len(sys.argv) > 1 else "cli_fibonacci")
    print("ready", flush=True)
    try:
        rclpy.spin(node, executor=MultiThreadedExecutor(num_threads=2))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
