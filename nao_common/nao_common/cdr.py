"""ROS messages as CDR bytes through rosbags' (de)serializer, for high-rate topics (no rclpy).

rclpy builds a Python object per nested message and converts it to C for every publish and
take. For the 25-transform ``tf2_msgs/TFMessage`` of the state publisher, measured on the
2-core machine: rclpy 593 µs to build and 270 µs to serialize, 550 µs to deserialize;
rosbags 97 µs to build and 163 µs to serialize, 173 µs to deserialize. rclpy publishes
``bytes`` as they are (``Publisher.publish``) and hands them over from ``raw=True``
subscriptions, so the two meet on the wire. CDR padding bytes may differ from rclpy's;
the messages are equal.
"""

from __future__ import annotations

import functools

TF_MESSAGE = "tf2_msgs/msg/TFMessage"


@functools.cache
def typestore():
    """The ROS 2 Jazzy message definitions of rosbags (built once per process)."""
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


def types():
    """The message classes by name, e.g. ``types()["tf2_msgs/msg/TFMessage"]``."""
    return typestore().types


def serialize(msg: object, typename: str) -> bytes:
    """CDR bytes (with the encapsulation header, as rclpy's) of a rosbags message."""
    return bytes(typestore().serialize_cdr(msg, typename))


def deserialize(data: bytes, typename: str) -> object:
    """The rosbags message of CDR ``data``; ValueError if it is not a ``typename``."""
    try:
        return typestore().deserialize_cdr(bytes(data), typename)
    except Exception as error:  # rosbags raises struct, index, unicode and its own errors
        raise ValueError(f"not a serialized {typename.rsplit('/', 1)[-1]}: {error}") from error
