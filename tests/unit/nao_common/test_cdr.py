"""rosbags' CDR against rclpy's: the same messages both ways."""

from __future__ import annotations

import pytest
from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Header

from nao_common import cdr


def test_bytes_cross_between_rosbags_and_rclpy():
    t = cdr.types()
    msg = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=3, nanosec=7),
                                   frame_id="l_sole")
    data = cdr.serialize(msg, "std_msgs/msg/Header")
    assert isinstance(data, bytes)
    assert deserialize_message(data, Header) == Header(frame_id="l_sole", stamp=Time(sec=3,
                                                                                 nanosec=7))
    back = cdr.deserialize(serialize_message(Header(frame_id="odom")), "std_msgs/msg/Header")
    assert back.frame_id == "odom" and back.stamp.sec == 0


def test_garbage_is_a_value_error():
    with pytest.raises(ValueError, match="not a serialized Header"):
        cdr.deserialize(b"\x00\x01\x00\x00\xff\xff\xff\x7f", "std_msgs/msg/Header")
