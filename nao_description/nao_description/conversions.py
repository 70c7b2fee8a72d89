"""Conversions between ROS messages and the kinematics types (no rclpy).

``pin.SE3`` <-> ``geometry_msgs/Transform``; ``sensor_msgs/JointState`` -> joint angles;
transform lists -> ``tf2_msgs/TFMessage`` (as a message, or as CDR bytes built by rosbags).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import pinocchio as pin
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Quaternion, Transform, TransformStamped, Vector3
from sensor_msgs.msg import JointState

from nao_common import cdr
from tf2_msgs.msg import TFMessage


def se3_values(pose: pin.SE3) -> tuple[float, float, float, float, float, float, float]:
    """(x, y, z [m], qx, qy, qz, qw) of a ``pin.SE3`` (unit quaternion)."""
    x, y, z = (float(v) for v in pose.translation)
    q = pin.Quaternion(pose.rotation)
    return x, y, z, q.x, q.y, q.z, q.w


def se3_to_transform(pose: pin.SE3) -> Transform:
    """``pin.SE3`` -> ``geometry_msgs/Transform`` (translation [m], unit quaternion)."""
    x, y, z, qx, qy, qz, qw = se3_values(pose)
    return Transform(translation=Vector3(x=x, y=y, z=z),
                     rotation=Quaternion(x=qx, y=qy, z=qz, w=qw))


def transform_to_se3(transform: Transform) -> pin.SE3:
    """``geometry_msgs/Transform`` -> ``pin.SE3`` (the quaternion is normalised)."""
    r, t = transform.rotation, transform.translation
    rotation = pin.Quaternion(r.w, r.x, r.y, r.z).normalized().toRotationMatrix()
    return pin.SE3(rotation, np.array([t.x, t.y, t.z]))


def transform_stamped(parent: str, child: str, pose: pin.SE3, stamp: Time) -> TransformStamped:
    """A ``TransformStamped`` of ``child`` in ``parent`` (``parentMchild``)."""
    msg = TransformStamped(child_frame_id=child, transform=se3_to_transform(pose))
    msg.header.frame_id = parent
    msg.header.stamp = stamp
    return msg


def tf_message(transforms: Iterable[tuple[str, str, pin.SE3]], stamp: Time) -> TFMessage:
    """One ``TFMessage`` holding every ``(parent, child, parentMchild)``, all with ``stamp``."""
    return TFMessage(transforms=[transform_stamped(p, c, pose, stamp)
                                 for p, c, pose in transforms])


def tf_message_cdr(transforms: Iterable[tuple[str, str, pin.SE3]], stamp: Time) -> bytes:
    """:func:`tf_message` serialized, built by rosbags (3.3x faster than rclpy's messages at
    the state publisher's 25 transforms: :mod:`nao_common.cdr`); publish the bytes."""
    t = cdr.types()
    vector, quaternion = t["geometry_msgs/msg/Vector3"], t["geometry_msgs/msg/Quaternion"]
    header, stamped = t["std_msgs/msg/Header"], t["geometry_msgs/msg/TransformStamped"]
    transform = t["geometry_msgs/msg/Transform"]
    when = t["builtin_interfaces/msg/Time"](sec=stamp.sec, nanosec=stamp.nanosec)
    items = []
    for parent, child, pose in transforms:
        x, y, z, qx, qy, qz, qw = se3_values(pose)
        items.append(stamped(header=header(stamp=when, frame_id=parent), child_frame_id=child,
                             transform=transform(translation=vector(x=x, y=y, z=z),
                                                 rotation=quaternion(x=qx, y=qy, z=qz, w=qw))))
    return cdr.serialize(t[cdr.TF_MESSAGE](transforms=items), cdr.TF_MESSAGE)


def joint_state_positions(msg: JointState) -> dict[str, float]:
    """``{name: position}`` of a ``JointState``; ``ValueError`` if names and positions differ
    in length or a position is not finite (a NaN angle would be kept as the joint's last known
    one and poison every transform below it; velocities and efforts are ignored)."""
    if len(msg.name) != len(msg.position):
        raise ValueError(f"JointState has {len(msg.name)} names but {len(msg.position)} "
                         "positions")
    positions = {name: float(position) for name, position in zip(msg.name, msg.position,
                                                                 strict=True)}
    bad = [name for name, value in positions.items() if not math.isfinite(value)]
    if bad:
        raise ValueError(f"JointState has non-finite positions for {', '.join(bad)}")
    return positions


def is_zero_stamp(stamp: Time) -> bool:
    """True for an unset header stamp (0 s, 0 ns)."""
    return stamp.sec == 0 and stamp.nanosec == 0
