"""Stand controller: answers every ``/joint_states`` with the ``JointCommand`` for that tick,
blending to the ``stand`` keyframe and holding it (works in the simulator's lockstep mode; spun
by :func:`nao_common.lean_spin_node.spin_lean`, which halves its CPU time per tick).

The tick of a sensor message is its stamp divided by ``control_period``; a jump back in time
or a tick gap larger than one second (a ``/sim/reset``) restarts the blend from the measured
posture.
"""

from __future__ import annotations

import sys

import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from nao_common.dataclass_params import convert, from_flat, to_flat
from nao_common.lean_spin_node import spin_lean, start_node, until_shutdown
from nao_common.ros_params import declare_flat
from nao_description.joints import ACTUATED_JOINT_NAMES
from nao_msgs.msg import JointCommand
from nao_sim.conversions import ns_from_stamp
from nao_sim.posture import PostureInterpolator, PostureParams

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class StandController(Node):
    def __init__(self) -> None:
        super().__init__("stand_controller")
        defaults = to_flat(PostureParams()) | {"control_period": 0.01}
        flat = declare_flat(self, defaults)
        period = convert("control_period", flat.pop("control_period"), 0.01)
        if period <= 0:  # (convert refuses NaN and inf)
            raise ValueError(f"control_period must be a positive number of seconds, got {period}")
        self.period_ns = round(period * 1e9)
        self.params = from_flat(PostureParams, flat)
        self.posture = PostureInterpolator(self.params)
        self.last_tick: int | None = None
        self.pub = self.create_publisher(JointCommand, "/joint_commands", QOS)
        self.create_subscription(JointState, "/joint_states", self.on_joint_states, QOS)
        self._index: list[int] | None = None
        self._names: list[str] | None = None  # the name list the index was made for
        # one command message, refilled every tick (names and stiffness never change)
        self._command = JointCommand(name=list(ACTUATED_JOINT_NAMES),
                                     stiffness=[self.params.stiffness] * len(ACTUATED_JOINT_NAMES))

    def on_joint_states(self, msg: JointState) -> None:
        stamp_ns = ns_from_stamp(msg.header.stamp)
        tick = round(stamp_ns / self.period_ns)
        t = stamp_ns * 1e-9
        names = list(msg.name)
        if names != self._names:  # another publisher, a bag, a hand-made message
            try:
                index = [names.index(n) for n in ACTUATED_JOINT_NAMES]
            except ValueError:
                self.get_logger().error("joint_states lacks NAO joints; ignoring it",
                                        throttle_duration_sec=5.0)
                return
            self._index, self._names = index, names
        if len(msg.position) != len(names):  # checked on every message: a legal JointState
            self.get_logger().error("joint_states has names and positions of different "
                                    "lengths; ignoring it", throttle_duration_sec=5.0)
            return
        restarted = self.last_tick is None or tick < self.last_tick or (
            tick - self.last_tick > round(1e9 / self.period_ns))
        if restarted:
            measured = np.asarray(msg.position)[self._index]
            if not np.all(np.isfinite(measured)):
                self.get_logger().error("joint_states has non-finite positions to start the "
                                        "blend from; ignoring it", throttle_duration_sec=5.0)
                return
            self.posture.begin(measured, t)
        self.last_tick = tick
        command = self._command
        command.tick = tick
        command.position = self.posture.targets(t).tolist()
        command.header.stamp = msg.header.stamp
        self.pub.publish(command)


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    refused = False  # the parameters were refused (not: a signal during the start)
    try:
        with until_shutdown():
            node = start_node(StandController, "stand_controller")
            refused = node is None
            if node is not None:
                spin_lean(node)
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if refused:
        sys.exit(1)


if __name__ == "__main__":
    main()
