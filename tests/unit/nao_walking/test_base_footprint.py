"""REP-120 base_footprint from the torso pose in odom and the soles in base_link."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from builtin_interfaces.msg import Time

from nao_walking.conversions import odometry_to_msgs
from nao_walking.state_estimation import base_footprint, yaw_of


def sole(x: float, y: float, z: float) -> pin.SE3:
    return pin.SE3(np.eye(3), np.array([x, y, z]))


def test_a_level_torso_above_level_feet():
    t = base_footprint(pin.SE3(np.eye(3), np.array([1.0, 2.0, 0.3])),
                       sole(0.01, 0.05, -0.3), sole(-0.01, -0.05, -0.32))
    assert np.allclose(t.rotation, np.eye(3))
    assert t.translation == pytest.approx((0.0, 0.0, -0.32))  # the lower sole's floor


def test_a_tilted_torso_gets_a_level_footprint_with_its_yaw():
    rotation = pin.rpy.rpyToMatrix(0.1, -0.2, 0.7)
    T_odom_base = pin.SE3(rotation, np.array([0.5, -0.3, 0.31]))
    left, right = sole(0.02, 0.06, -0.31), sole(-0.03, -0.04, -0.29)
    T_odom_fp = T_odom_base * base_footprint(T_odom_base, left, right)
    roll, pitch, yaw = pin.rpy.matrixToRpy(T_odom_fp.rotation)
    assert (roll, pitch) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert yaw == pytest.approx(yaw_of(rotation))
    soles = [(T_odom_base * s).translation for s in (left, right)]
    assert T_odom_fp.translation[:2] == pytest.approx(0.5 * (soles[0][:2] + soles[1][:2]))
    assert T_odom_fp.translation[2] == pytest.approx(min(soles[0][2], soles[1][2]))


def test_the_footprint_rides_in_the_odometry_tf_message():
    torso = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, math.pi / 4), np.array([1.0, 0.0, 0.3]))
    footprint = pin.SE3(np.eye(3), np.array([0.0, 0.0, -0.3]))
    _, tf = odometry_to_msgs(torso, np.zeros(6), Time(sec=3), "odom", "base_link",
                             footprint=("base_footprint", footprint))
    base, foot = tf.transforms
    assert (base.header.frame_id, base.child_frame_id) == ("odom", "base_link")
    assert (foot.header.frame_id, foot.child_frame_id) == ("base_link", "base_footprint")
    assert foot.header.stamp.sec == 3 and foot.transform.translation.z == pytest.approx(-0.3)
    assert foot.transform.rotation.w == pytest.approx(1.0)
    _, alone = odometry_to_msgs(torso, np.zeros(6), Time(sec=3), "odom", "base_link")
    assert len(alone.transforms) == 1
