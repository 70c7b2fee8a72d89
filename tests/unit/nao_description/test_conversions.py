"""Kinematics <-> ROS message conversions: the rosbags-built /tf bytes are the message."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message

from nao_description.conversions import (
    se3_to_transform,
    tf_message,
    tf_message_cdr,
    transform_to_se3,
)
from tf2_msgs.msg import TFMessage


def _poses(count: int) -> list[tuple[str, str, pin.SE3]]:
    rng = np.random.default_rng(3)
    return [(f"link_{i}", f"link_{i + 1}", pin.SE3.Random()) for i in range(count)] + [
        ("base_link", "Head", pin.SE3(np.eye(3), rng.normal(size=3)))]


def test_tf_message_cdr_is_the_tf_message():
    poses = _poses(25)
    stamp = Time(sec=7, nanosec=130_000_000)
    assert deserialize_message(tf_message_cdr(poses, stamp), TFMessage) == tf_message(poses,
                                                                                       stamp)
    assert deserialize_message(tf_message_cdr([], stamp), TFMessage) == TFMessage()


def test_se3_round_trip():
    pose = pin.SE3.Random()
    back = transform_to_se3(se3_to_transform(pose))
    assert back.homogeneous == pytest.approx(pose.homogeneous, abs=1e-12)
