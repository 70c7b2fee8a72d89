"""Map data <-> ROS messages: layout (row 0 at the origin), values, unknown cells, origin."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_mapping.map_io import GridInfo, HeightMapData, OccupancyMap
from nao_mapping.map_msgs import (
    height_map_from_msg,
    height_map_to_msg,
    occupancy_from_msg,
    occupancy_to_msg,
)


def test_occupancy_grid_round_trip_keeps_rows_values_and_origin():
    data = np.zeros((3, 5), np.int8)
    data[0, 4] = 100  # row 0 = the origin's row, +x to the right
    data[2, 0] = -1
    data[1, 2] = 37
    info = GridInfo(0.05, (1.5, -2.0, 0.7))
    msg = occupancy_to_msg(OccupancyMap(data, info), "map")
    assert (msg.info.width, msg.info.height) == (5, 3) and msg.header.frame_id == "map"
    assert msg.data[4] == 100 and msg.data[2 * 5 + 0] == -1 and msg.data[5 + 2] == 37
    q = msg.info.origin.orientation
    assert (q.z, q.w) == pytest.approx((math.sin(0.35), math.cos(0.35)))
    back = occupancy_from_msg(msg)
    np.testing.assert_array_equal(back.data, data)
    assert back.info.resolution == pytest.approx(0.05)
    assert back.info.origin == pytest.approx((1.5, -2.0, 0.7))


def test_height_map_round_trip_keeps_nan_and_float32_values():
    heights = np.array([[0.0, 0.02, np.nan], [0.25, -0.01, 0.125]], np.float32)
    msg = height_map_to_msg(HeightMapData(heights, GridInfo(0.01, (0.0, 0.0, 0.0))), "map")
    assert (msg.info.width, msg.info.height) == (3, 2)
    back = height_map_from_msg(msg)
    np.testing.assert_array_equal(back.heights, heights)  # NaN where NaN
    assert back.heights.dtype == np.float32
