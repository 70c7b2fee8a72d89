"""Static transform publisher: one fixed ``frame_id -> child_frame_id`` on ``/tf_static``.

The counterpart of tf2_ros' ``static_transform_publisher`` (tf2_ros is not installable here).
Until localization publishes ``map -> odom``, system files use it to place the odometry frame
at the robot's spawn pose in the map.

Parameters:
    frame_id (str): parent frame, default ``map``.
    child_frame_id (str): child frame, default ``odom``.
    x, y, z (float): translation [m] of the child in the parent frame.
    roll, pitch, yaw (float): rotation [rad], ROS fixed-axis RPY (R = Rz Ry Rx).

Publishes ``/tf_static`` once (reliable, transient local, depth 1: late joiners get it). The
parameters are read once and read-only; a bad one ends the node with one line and exit 1.
"""

from __future__ import annotations

import sys

import rclpy
from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from nao_common.dataclass_params import finite_number
from nao_common.lean_spin_node import spin_waking, start_node, until_shutdown
from nao_common.ros_params import declare_flat
from nao_common.tf_tree import quaternion_from_rpy
from tf2_msgs.msg import TFMessage

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class StaticTransformPublisher(Node):
    def __init__(self) -> None:
        super().__init__("static_transform_publisher")
        frames = declare_flat(self, {"frame_id": "map", "child_frame_id": "odom"})  # read-only
        parent, child = (str(frames[k]).lstrip("/") for k in ("frame_id", "child_frame_id"))
        values = declare_flat(self, dict.fromkeys(("x", "y", "z", "roll", "pitch", "yaw"), 0.0))
        bad = [name for name, value in values.items() if not finite_number(value)]
        if bad or not parent or not child or parent == child:
            raise ValueError(f"bad static transform '{parent}' -> '{child}'"
                             + (f": not a finite number: {', '.join(bad)}" if bad else ""))
        values = {name: float(value) for name, value in values.items()}  # ints allowed
        t = TransformStamped()
        t.header.stamp = self.get_clock().now().to_msg()
        t.header.frame_id, t.child_frame_id = parent, child
        t.transform.translation.x = values["x"]
        t.transform.translation.y = values["y"]
        t.transform.translation.z = values["z"]
        q = t.transform.rotation
        q.x, q.y, q.z, q.w = quaternion_from_rpy(values["roll"], values["pitch"], values["yaw"])
        self.publisher = self.create_publisher(TFMessage, "/tf_static", LATCHED)
        self.publisher.publish(TFMessage(transforms=[t]))
        self.get_logger().info(
            f"{parent} -> {child}: ({values['x']:g}, {values['y']:g}, {values['z']:g}) m, "
            f"rpy ({values['roll']:g}, {values['pitch']:g}, {values['yaw']:g}) rad")


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    node = None
    refused = False  # the parameters were refused (not: a signal during the start)
    try:
        with until_shutdown():
            node = start_node(StaticTransformPublisher, "static_transform_publisher")
            refused = node is None
            if node is not None:
                spin_waking(node)  # an idle node must still end on SIGTERM
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if refused:
        sys.exit(1)


if __name__ == "__main__":
    main()
