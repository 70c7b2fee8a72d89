"""Planner maps from messages: malformed maps are refused with the reason."""

from __future__ import annotations

import math

import pytest
from nav_msgs.msg import OccupancyGrid

from nao_footstep_planner.conversions import map_source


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
