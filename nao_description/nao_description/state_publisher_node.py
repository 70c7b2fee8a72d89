"""State publisher: ``/joint_states`` -> ``/tf``; fixed frames on ``/tf_static``; the URDF.

Our ``robot_state_publisher`` for the NAO (the model is built in, from the packaged MJCF).

Topics:
    ``/joint_states`` (sub, ``sensor_msgs/JointState``, best effort depth 10 so that reliable
    and best-effort publishers both match): angles of any subset of the 26 joints. Its QoS
    can be overridden at start with the standard read-only parameters
    ``qos_overrides./joint_states.subscription.{reliability,depth,history}``
    (e.g. reliable with a deep history, so that a replay loses nothing on a loaded host).
    ``/tf`` (pub, ``tf2_msgs/TFMessage``, reliable depth 100; published as CDR bytes that
    rosbags builds, :mod:`nao_common.cdr`): per joint state, one message
    with ``parent link -> child link`` of every moved link whose joint is known, stamped with
    the joint state's stamp (or now when it is zero).
    ``/tf_static`` (pub, reliable transient local depth 1): once, the whole set of fixed frames
    (sensors, REP-120 frames) in one message.
    ``/robot_description`` (pub, ``std_msgs/String``, reliable transient local depth 1): the URDF.

The tree is rooted at ``base_link``; ``odom -> base_link`` comes from the estimator.
"""

from __future__ import annotations

import sys

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from nao_common import cdr
from nao_common.lean_spin_node import spin_lean, start_node, until_shutdown
from nao_common.qos_overrides import overridable_subscription
from nao_description.conversions import (
    is_zero_stamp,
    joint_state_positions,
    tf_message,
    tf_message_cdr,
)
from nao_description.state_publisher import StatePublisherCore
from nao_description.urdf import nao_urdf
from tf2_msgs.msg import TFMessage

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)
JOINT_STATES_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT,
                              durability=DurabilityPolicy.VOLATILE)


class StatePublisher(Node):
    """Publishes the TF tree and the URDF of the NAO."""

    def __init__(self) -> None:
        super().__init__("robot_state_publisher")
        self.core = StatePublisherCore()
        cdr.typestore()  # built now (0.1 s), not at the first /joint_states
        self._last_stamp: tuple[int, int] | None = None
        self._sent_at_stamp: set[str] = set()  # links published at _last_stamp
        self.tf = self.create_publisher(TFMessage, "/tf", TF_QOS)
        self.tf_static = self.create_publisher(TFMessage, "/tf_static", LATCHED)
        self.description = self.create_publisher(String, "/robot_description", LATCHED)
        self.description.publish(String(data=nao_urdf()))
        stamp = self.get_clock().now().to_msg()
        self.tf_static.publish(tf_message(self.core.static_transforms(), stamp))
        overridable_subscription(self, JointState, "/joint_states", self.on_joint_state,
                                 JOINT_STATES_QOS)
        self.get_logger().info("publishing /tf_static and /robot_description; "
                               "waiting for /joint_states")

    def on_joint_state(self, msg: JointState) -> None:
        try:
            positions = joint_state_positions(msg)
        except ValueError as error:
            self.get_logger().warning(f"ignoring joint state: {error}",
                                      throttle_duration_sec=5.0)
            return
        transforms = self.core.update(positions)
        if not transforms:
            return
        if is_zero_stamp(msg.header.stamp):
            stamp = self.get_clock().now().to_msg()
        else:
            stamp = msg.header.stamp
            key = (stamp.sec, stamp.nanosec)
            if key != self._last_stamp:
                self._last_stamp, self._sent_at_stamp = key, set()
            # each link once per stamp: a resent tick (a stalled lockstep) would make tf2 warn
            # TF_REPEATED_DATA per link, but another publisher's joints at the stamp are new
            transforms = [t for t in transforms if t[1] not in self._sent_at_stamp]
            if not transforms:
                return
            self._sent_at_stamp.update(t[1] for t in transforms)
        self.tf.publish(tf_message_cdr(transforms, stamp))  # bytes: rosbags builds them faster


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    node = None
    refused = False  # the parameters were refused (not: a signal during the start)
    try:
        with until_shutdown():  # a signal while the node is built ends it quietly too
            node = start_node(StatePublisher, "robot_state_publisher")
            refused = node is None
            if node is not None:
                spin_lean(node)  # /joint_states at 100 Hz: the light loop halves the CPU
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if refused:
        sys.exit(1)


if __name__ == "__main__":
    main()
