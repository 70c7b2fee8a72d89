"""nao_walking.conversions: one tick of sensor messages, and the refusal of a non-finite one
(a NaN quaternion passed the fall check and stayed in the leg odometry's feet)."""

from __future__ import annotations

import math

import pytest
from sensor_msgs.msg import Imu, JointState

from nao_msgs.msg import FootPressure
from nao_walking.conversions import ConversionError, sensors_from_msgs


def messages():
    joints = JointState(name=["HeadYaw", "LKneePitch"], position=[0.0, 0.5],
                        velocity=[0.0, 0.1])
    joints.header.stamp.sec, joints.header.stamp.nanosec = 3, 20_000_000
    imu = Imu()
    imu.orientation.w = 1.0
    pressure = FootPressure(left_total=26.0, right_total=25.0)
    return joints, imu, pressure


def test_a_tick_of_sensors():
    sensors = sensors_from_msgs(*messages())
    assert sensors.time == pytest.approx(3.02)
    assert sensors.joints == {"HeadYaw": 0.0, "LKneePitch": 0.5}
    assert (sensors.force_left, sensors.force_right) == (26.0, 25.0)


@pytest.mark.parametrize(("spoil", "what"), [
    (lambda j, i, p: j.position.__setitem__(1, math.nan), "joint positions"),
    (lambda j, i, p: j.velocity.__setitem__(0, math.inf), "joint velocities"),
    (lambda j, i, p: setattr(i.orientation, "x", math.nan), "IMU orientation"),
    (lambda j, i, p: setattr(i.angular_velocity, "z", -math.inf), "IMU angular velocity"),
    (lambda j, i, p: setattr(p, "left_total", math.nan), "foot pressure"),
    (lambda j, i, p: setattr(p.right_cop, "y", math.nan), "foot pressure"),
])
def test_a_non_finite_reading_is_refused(spoil, what):
    joints, imu, pressure = messages()
    spoil(joints, imu, pressure)
    with pytest.raises(ConversionError, match=f"non-finite {what}"):
        sensors_from_msgs(joints, imu, pressure)


@pytest.mark.parametrize("w, x", [(0.0, 0.0), (0.5, 0.0), (1.0, 0.3)])
def test_an_imu_orientation_that_is_not_a_unit_quaternion_is_refused(w, x):
    """All zeros is REP-145's "no orientation": normalised, it read as an upright torso."""
    joints, imu, pressure = messages()
    imu.orientation.w, imu.orientation.x = w, x
    with pytest.raises(ConversionError, match="not a unit quaternion"):
        sensors_from_msgs(joints, imu, pressure)
