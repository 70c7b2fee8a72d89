"""ROS messages <-> walking core types (no rclpy here; message classes import without it).

Footstep messages carry sole poses as ``geometry_msgs/Pose``; the walking controller keeps
soles flat on the ground, so a pose must have a (nearly) vertical z axis: its roll and pitch
are checked and only its yaw is used.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, Quaternion, TransformStamped, Vector3
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState

from nao_msgs.msg import FootPressure, Footstep, JointCommand, WalkingState
from nao_walking.footsteps import FootPose
from nao_walking.footsteps import Footstep as CoreFootstep
from nao_walking.walk_controller import Sensors, TickOutput, WalkStatus
from tf2_msgs.msg import TFMessage

MAX_TILT = 0.1  # rad of roll/pitch a footstep pose may have (flat ground)


class ConversionError(ValueError):
    """A message that can not be turned into a core type (the text says why)."""


def stamp_ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def quaternion_yaw_tilt(q: Quaternion) -> tuple[float, float]:
    """(yaw, tilt of the z axis from vertical) [rad] of a quaternion; raises on a bad one."""
    values = (q.w, q.x, q.y, q.z)
    if not all(math.isfinite(v) for v in values):
        raise ConversionError("non-finite orientation")
    norm = math.sqrt(sum(v * v for v in values))
    if abs(norm - 1.0) > 1e-3:
        raise ConversionError(f"orientation is not a unit quaternion (norm {norm:.4f})")
    rotation = pin.Quaternion(q.w, q.x, q.y, q.z).normalized().toRotationMatrix()
    tilt = math.acos(max(-1.0, min(1.0, rotation[2, 2])))
    return math.atan2(rotation[1, 0], rotation[0, 0]), tilt


def foot_pose_from_msg(pose: Pose) -> FootPose:
    p = pose.position
    if not all(math.isfinite(v) for v in (p.x, p.y, p.z)):
        raise ConversionError("non-finite position")
    yaw, tilt = quaternion_yaw_tilt(pose.orientation)
    if tilt > MAX_TILT:
        raise ConversionError(f"sole tilted by {math.degrees(tilt):.1f} deg (flat ground only)")
    return FootPose(float(p.x), float(p.y), yaw, float(p.z))


def footstep_from_msg(msg: Footstep) -> CoreFootstep:
    if msg.foot not in (Footstep.LEFT, Footstep.RIGHT):
        raise ConversionError(f"unknown foot {msg.foot} (LEFT={Footstep.LEFT}, "
                              f"RIGHT={Footstep.RIGHT})")
    return CoreFootstep("l" if msg.foot == Footstep.LEFT else "r",
                        foot_pose_from_msg(msg.pose), float(msg.swing_height),
                        float(msg.step_duration), float(msg.transfer_duration))


def footstep_to_msg(step: CoreFootstep) -> Footstep:
    msg = Footstep(foot=Footstep.LEFT if step.side == "l" else Footstep.RIGHT,
                   swing_height=step.swing_height, step_duration=step.step_duration,
                   transfer_duration=step.transfer_duration)
    msg.pose = pose_to_msg(step.pose)
    return msg


def pose_to_msg(pose: FootPose) -> Pose:
    msg = Pose()
    msg.position = Point(x=pose.x, y=pose.y, z=pose.z)
    msg.orientation = Quaternion(w=math.cos(pose.yaw / 2), z=math.sin(pose.yaw / 2))
    return msg


UNIT_TOLERANCE = 0.01  # how far from 1 the IMU quaternion's norm may be (float32 sources)


def sensors_from_msgs(joints: JointState, imu: Imu, pressure: FootPressure) -> Sensors:
    """One tick of sensors (times from the joint state stamp); raises ConversionError for a
    non-finite value (one NaN would reach the leg odometry's feet and stay there) and for an
    IMU orientation that is not a unit quaternion (pinocchio would normalise a zero one into
    an upright torso, and fall detection would not see a fall)."""
    names = list(joints.name)
    positions = dict(zip(names, (float(v) for v in joints.position), strict=False))
    velocities = dict(zip(names, (float(v) for v in joints.velocity), strict=False)) \
        if len(joints.velocity) == len(names) else None
    q = imu.orientation
    w = imu.angular_velocity
    readings = {"joint positions": positions.values(),
                "joint velocities": velocities.values() if velocities else (),
                "IMU orientation": (q.w, q.x, q.y, q.z), "IMU angular velocity": (w.x, w.y, w.z),
                "foot pressure": (pressure.left_total, pressure.right_total, pressure.left_cop.x,
                                  pressure.left_cop.y, pressure.right_cop.x,
                                  pressure.right_cop.y)}
    for what, values in readings.items():
        if not all(math.isfinite(v) for v in values):
            raise ConversionError(f"non-finite {what}")
    norm = math.sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z)
    if abs(norm - 1.0) > UNIT_TOLERANCE:  # all zeros: REP-145's "no orientation"
        raise ConversionError(f"the IMU orientation is not a unit quaternion (norm {norm:.3g})")
    return Sensors(stamp_ns(joints.header.stamp) * 1e-9, positions,
                   np.array([w.x, w.y, w.z]),
                   np.array([q.w, q.x, q.y, q.z]), float(pressure.left_total),
                   float(pressure.right_total),
                   np.array([pressure.left_cop.x, pressure.left_cop.y]),
                   np.array([pressure.right_cop.x, pressure.right_cop.y]), velocities)


def command_to_msg(out: TickOutput, tick: int, stamp: Time) -> JointCommand:
    msg = JointCommand(tick=tick, name=list(out.names), position=out.positions.tolist(),
                       stiffness=out.stiffness.tolist())
    msg.header.stamp = stamp
    return msg


def state_to_msg(status: WalkStatus, stamp: Time, frame: str) -> WalkingState:
    msg = WalkingState(phase=status.phase, support_foot=status.support,
                       step_index=status.step_index, steps_remaining=max(status.steps_remaining, 0),
                       mode=status.mode)
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    msg.com = Point(x=float(status.com[0]), y=float(status.com[1]), z=float(status.com[2]))
    msg.com_velocity = Vector3(x=float(status.com_velocity[0]), y=float(status.com_velocity[1]),
                               z=float(status.com_velocity[2]))
    msg.zmp_reference = Point(x=float(status.zmp_reference[0]),
                              y=float(status.zmp_reference[1]))
    msg.zmp_measured = Point(x=float(status.zmp_measured[0]), y=float(status.zmp_measured[1]))
    return msg


def odometry_to_msgs(torso: pin.SE3, twist: np.ndarray, stamp: Time, odom_frame: str,
                     base_frame: str, pose_covariance: Sequence[float] = (0.0,) * 6,
                     twist_covariance: Sequence[float] = (0.0,) * 6,
                     footprint: tuple[str, pin.SE3] | None = None
                     ) -> tuple[Odometry, TFMessage]:
    """``/odom`` (pose of base_link in odom, twist in base_link) and the matching TF; the
    covariances' diagonals (x, y, z, roll, pitch, yaw) as diff_drive_controller gives them.
    ``footprint``: (frame, T_base_footprint), sent in the same TF message."""
    quat = pin.Quaternion(torso.rotation)
    orientation = Quaternion(w=quat.w, x=quat.x, y=quat.y, z=quat.z)
    t = torso.translation
    odom = Odometry()
    odom.header.stamp = stamp
    odom.header.frame_id = odom_frame
    odom.child_frame_id = base_frame
    odom.pose.pose.position = Point(x=float(t[0]), y=float(t[1]), z=float(t[2]))
    odom.pose.pose.orientation = orientation
    odom.twist.twist.linear = Vector3(x=float(twist[0]), y=float(twist[1]), z=float(twist[2]))
    odom.twist.twist.angular = Vector3(x=float(twist[3]), y=float(twist[4]), z=float(twist[5]))
    odom.pose.covariance = np.diag(np.asarray(pose_covariance, float)).ravel()
    odom.twist.covariance = np.diag(np.asarray(twist_covariance, float)).ravel()
    transform = TransformStamped()
    transform.header = odom.header
    transform.child_frame_id = base_frame
    transform.transform.translation = Vector3(x=float(t[0]), y=float(t[1]), z=float(t[2]))
    transform.transform.rotation = orientation
    transforms = [transform]
    if footprint is not None:
        frame, pose = footprint
        q, p = pin.Quaternion(pose.rotation), pose.translation
        child = TransformStamped()
        child.header.stamp, child.header.frame_id, child.child_frame_id = stamp, base_frame, frame
        child.transform.translation = Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2]))
        child.transform.rotation = Quaternion(w=q.w, x=q.x, y=q.y, z=q.z)
        transforms.append(child)
    return odom, TFMessage(transforms=transforms)
