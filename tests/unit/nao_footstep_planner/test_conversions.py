"""Planner maps from messages: malformed maps are refused with the reason."""

from __future__ import annotations

import math

import pytest
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid
from rclpy.serialization import serialize_message

from nao_footstep_planner.conversions import map_source, tf_edges_from_cdr
from tf2_msgs.msg import TFMessage


def grid(width: int = 3, height: int = 2) -> OccupancyGrid:
    msg = OccupancyGrid()
    msg.info.width, msg.info.height, msg.info.resolution = width, height, 0.05
    msg.data = [0] * (width * height)
    return msg


def test_a_good_map_and_its_unset_orientation():
    source = map_source(grid())
    assert source.data.shape == (2, 3) and source.resolution == pytest.approx(0.05)
    assert source.origin == (0.0, 0.0, 0.0)  # an all-zero quaternion counts as identity


@pytest.mark.parametrize(("change", "reason"), [
    (lambda m: setattr(m.info.origin.position, "x", math.nan), "origin .* must be finite"),
    (lambda m: setattr(m.info.origin.position, "y", math.inf), "origin .* must be finite"),
    (lambda m: setattr(m.info.origin.orientation, "z", math.nan), "origin .* must be finite"),
    (lambda m: setattr(m.info, "resolution", 0.0), "resolution must be positive"),
    (lambda m: setattr(m, "data", [0] * 5), "map data has 5 cells, expected 3 x 2"),
])
def test_malformed_maps_are_refused(change, reason):
    msg = grid()
    change(msg)
    with pytest.raises(ValueError, match=reason):
        map_source(msg)


def test_tf_edges_from_cdr_reads_what_rclpy_serialized():
    msg = TFMessage()
    for i, (x, qz) in enumerate(((0.1, 0.0), (-2.5, 0.6), (1e-3, -0.8))):
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = f"frame_{i}", f"child_frame_{i}_é"
        t.header.stamp.sec, t.header.stamp.nanosec = 12 + i, 250_000_000
        t.transform.translation.x, t.transform.translation.z = x, 0.3
        t.transform.rotation.z, t.transform.rotation.w = qz, math.sqrt(1 - qz * qz)
        msg.transforms.append(t)
    edges = tf_edges_from_cdr(serialize_message(msg))
    assert [(parent, child) for parent, child, *_ in edges] == [
        (t.header.frame_id, t.child_frame_id) for t in msg.transforms]
    for (_, _, translation, quaternion, stamp), t in zip(edges, msg.transforms, strict=True):
        r = t.transform.rotation
        assert translation == (t.transform.translation.x, 0.0, 0.3)
        assert quaternion == (r.x, r.y, r.z, r.w)
        assert stamp == pytest.approx(t.header.stamp.sec + 0.25)
    assert tf_edges_from_cdr(serialize_message(TFMessage())) == []


def test_tf_edges_from_cdr_refuses_what_is_not_a_tf_message():
    with pytest.raises(ValueError, match="not a serialized TFMessage"):
        tf_edges_from_cdr(b"\x00\x01\x00\x00\x05\x00\x00\x00")
