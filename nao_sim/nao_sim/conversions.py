"""Simulator readings -> ROS messages (and commands -> core types). The only module of nao_sim
that knows message layouts; no rclpy here (messages import without it)."""

from __future__ import annotations

import functools
import math

import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, Imu, JointState, PointCloud2, PointField

from nao_msgs.msg import FootPressure, JointCommand
from nao_sim.sensors import ImuReading, PressureReading
from nao_sim.simulation import GroundTruth

IMU_FRAME = "imu"
DEPTH_FRAME = "CameraDepth_optical_frame"
WORLD_FRAME = "world"
BASE_FRAME = "base_link"


def stamp_from_ns(nanoseconds: int) -> Time:
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def ns_from_stamp(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def clock_to_msg(stamp: Time) -> Clock:
    return Clock(clock=stamp)


def joint_state_to_msg(names: tuple[str, ...], position: np.ndarray, velocity: np.ndarray,
                       effort: np.ndarray, stamp: Time, msg: JointState | None = None
                       ) -> JointState:
    """A ``JointState``; with ``msg``, that message is refilled in place and returned (the
    simulator reuses one message per topic: constructors cost more than the data)."""
    if msg is None:
        msg = JointState()
    msg.header.stamp = stamp
    msg.name = list(names)
    msg.position = position.tolist()
    msg.velocity = velocity.tolist()
    msg.effort = effort.tolist()
    return msg


def imu_to_msg(reading: ImuReading, stamp: Time, orientation_std: float,
               gyro_std: tuple[float, float, float],
               accel_std: tuple[float, float, float], msg: Imu | None = None) -> Imu:
    """An ``Imu`` in frame ``imu`` with diagonal covariances from the noise standard
    deviations; ``msg`` as in :func:`joint_state_to_msg`."""
    if msg is None:
        msg = Imu()
    msg.header.stamp = stamp
    msg.header.frame_id = IMU_FRAME
    o = msg.orientation
    o.w, o.x, o.y, o.z = reading.quaternion_wxyz.tolist()
    w, a = msg.angular_velocity, msg.linear_acceleration
    w.x, w.y, w.z = reading.angular_velocity.tolist()
    a.x, a.y, a.z = reading.linear_acceleration.tolist()
    msg.orientation_covariance = _diagonal_covariance((orientation_std,) * 3)
    msg.angular_velocity_covariance = _diagonal_covariance(tuple(gyro_std))
    msg.linear_acceleration_covariance = _diagonal_covariance(tuple(accel_std))
    return msg


@functools.lru_cache(maxsize=16)
def _diagonal_covariance(std: tuple[float, float, float]) -> np.ndarray:
    """Row-major 3 x 3 covariance of independent axes with standard deviations ``std``
    (read-only: messages share it)."""
    covariance = np.diag(np.square(std)).reshape(-1)
    covariance.flags.writeable = False
    return covariance


def foot_pressure_to_msg(reading: PressureReading, stamp: Time, contact_threshold: float,
                         msg: FootPressure | None = None) -> FootPressure:
    """A ``FootPressure`` (a foot is in contact above ``contact_threshold`` N); ``msg`` as in
    :func:`joint_state_to_msg`."""
    if msg is None:
        msg = FootPressure()
    msg.header.stamp = stamp
    msg.left = reading.left.astype(float)
    msg.right = reading.right.astype(float)
    msg.left_total = reading.left_total
    msg.right_total = reading.right_total
    msg.left_cop.x, msg.left_cop.y = reading.left_cop.tolist()
    msg.right_cop.x, msg.right_cop.y = reading.right_cop.tolist()
    msg.left_contact = reading.left_total > contact_threshold
    msg.right_contact = reading.right_total > contact_threshold
    return msg


XYZ_FIELDS = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
              for i, n in enumerate("xyz")]


def points_to_msg(points: np.ndarray, stamp: Time, frame_id: str = DEPTH_FRAME) -> PointCloud2:
    """(N, 3) float32 points -> an unordered PointCloud2 (height 1) with x, y, z fields."""
    points = np.ascontiguousarray(points, dtype=np.float32)
    msg = PointCloud2(height=1, width=len(points), fields=XYZ_FIELDS, is_bigendian=False,
                      point_step=12, row_step=12 * len(points), is_dense=True)
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.data = points.tobytes()
    return msg


def points_from_msg(msg: PointCloud2) -> np.ndarray:
    """Inverse of :func:`points_to_msg` (x, y, z float32 fields at offsets 0, 4, 8)."""
    raw = np.frombuffer(bytes(msg.data), dtype=np.float32)
    return raw.reshape(-1, msg.point_step // 4)[:, :3]


def ground_truth_to_msg(truth: GroundTruth, stamp: Time, msg: Odometry | None = None
                        ) -> Odometry:
    """The torso's pose in ``world`` and twist in ``base_link`` (no covariance: exact);
    ``msg`` as in :func:`joint_state_to_msg`."""
    if msg is None:
        msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = WORLD_FRAME
    msg.child_frame_id = BASE_FRAME
    pose, twist = msg.pose.pose, msg.twist.twist
    p, o = pose.position, pose.orientation
    p.x, p.y, p.z = truth.position.tolist()
    o.w, o.x, o.y, o.z = truth.quaternion_wxyz.tolist()
    twist.linear.x, twist.linear.y, twist.linear.z = truth.linear_velocity.tolist()
    twist.angular.x, twist.angular.y, twist.angular.z = truth.angular_velocity.tolist()
    return msg


def image_to_msg(rgb: np.ndarray, stamp: Time, frame_id: str) -> Image:
    msg = Image(height=rgb.shape[0], width=rgb.shape[1], encoding="rgb8", is_bigendian=0,
                step=3 * rgb.shape[1])
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.data = np.ascontiguousarray(rgb, dtype=np.uint8).tobytes()
    return msg


def camera_info_to_msg(width: int, height: int, fov_y_deg: float, stamp: Time,
                       frame_id: str) -> CameraInfo:
    """Pinhole intrinsics of a MuJoCo camera: square pixels, f = (height / 2) / tan(fovy / 2),
    no distortion, and the principal point at the image centre in ROS pixel coordinates, whose
    integers are pixel centres (sensor_msgs/CameraInfo, OpenCV): ((width - 1) / 2,
    (height - 1) / 2). MuJoCo's optical axis passes through the middle of the image, which for
    an even width lies between two pixels (measured: a sphere on the axis renders centred at
    column 79.5 of 160)."""
    f = (height / 2) / np.tan(np.radians(fov_y_deg) / 2)
    cx, cy = (width - 1) / 2, (height - 1) / 2
    msg = CameraInfo(width=width, height=height, distortion_model="plumb_bob",
                     d=[0.0] * 5, k=[f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0],
                     r=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                     p=[f, 0.0, cx, 0.0, 0.0, f, cy, 0.0, 0.0, 0.0, 1.0, 0.0])
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    return msg


def yaw_from_quaternion(w: float, x: float, y: float, z: float) -> float:
    """Yaw [rad] of a unit quaternion, ``atan2(2 (w z + x y), 1 - 2 (y² + z²))``; raises
    ValueError for a non-finite one or a norm off 1 by more than 1e-3 (the formula assumes a
    unit quaternion: {w: 1, z: 1} would give 116.6° instead of 90°)."""
    values = (w, x, y, z)
    if not all(math.isfinite(v) for v in values):
        raise ValueError("orientation has non-finite values")
    norm = math.sqrt(sum(v * v for v in values))
    if abs(norm - 1.0) > 1e-3:
        raise ValueError(f"orientation is not a unit quaternion (norm {norm:.4f})")
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def command_from_msg(msg: JointCommand) -> tuple[list[str], np.ndarray, np.ndarray]:
    return (list(msg.name), np.asarray(msg.position, dtype=float),
            np.asarray(msg.stiffness, dtype=float))
