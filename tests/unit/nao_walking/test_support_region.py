"""The double-support ZMP rectangle lies inside the convex hull of the two (shrunk) soles,
holds the segment between the sole centres, and is the old side-by-side rectangle for
parallel feet side by side."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from nao_walking.footsteps import FootPose, sole_center, sole_half_extent
from nao_walking.support_region import chord_end, double_support_region

MARGIN = 0.015


def corners(center, yaw: float, half) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[sx * half[0], sy * half[1]] for sx in (-1, 1) for sy in (-1, 1)])
    return np.asarray(center) + local @ np.array([[c, s], [-s, c]])


def sole_corners(side: str, pose: FootPose, margin: float) -> np.ndarray:
    return corners(pose.transform(sole_center(side)), pose.yaw, sole_half_extent() - margin)


def inside(hull: ConvexHull, points: np.ndarray, tolerance: float = 1e-9) -> bool:
    return bool(np.all(points @ hull.equations[:, :2].T + hull.equations[:, 2] <= tolerance))


def test_chord_end_of_an_axis_aligned_and_a_turned_rectangle():
    assert chord_end((0.05, 0.03), 0.0, 0.0) == pytest.approx(0.05)
    assert chord_end((0.05, 0.03), 0.0, 0.04) is None
    assert chord_end((0.05, 0.03), math.pi / 2, 0.04) == pytest.approx(0.03)
    # a square turned 45 degrees: the chord at v shrinks linearly towards the corner
    d = 0.05 * math.sqrt(2.0)
    assert chord_end((0.05, 0.05), math.pi / 4, 0.02) == pytest.approx(d - 0.02)


def test_side_by_side_parallel_feet_give_the_full_rectangle():
    center, yaw, half = double_support_region(FootPose(0.0, 0.05, 0.0), FootPose(0.0, -0.05, 0.0),
                                              MARGIN)
    sole = sole_half_extent() - MARGIN
    left = FootPose(0.0, 0.05, 0.0).transform(sole_center("l"))
    right = FootPose(0.0, -0.05, 0.0).transform(sole_center("r"))
    distance = float(np.linalg.norm(left - right))
    assert yaw == pytest.approx(math.pi / 2)
    assert half == pytest.approx((distance / 2 + sole[1], sole[0]))


@pytest.mark.parametrize("seed", range(4))
def test_region_lies_in_the_hull_of_the_soles_and_holds_their_centres(seed):
    rng = np.random.default_rng(seed)
    for _ in range(100):
        yaw = rng.uniform(-math.pi, math.pi)
        ahead = rng.uniform(-0.1, 0.1)  # the left foot ahead of the right one (or behind)
        width = rng.uniform(0.09, 0.16)
        c, s = math.cos(yaw), math.sin(yaw)
        right = FootPose(rng.uniform(-1, 1), rng.uniform(-1, 1), yaw + rng.uniform(-0.2, 0.2))
        left = FootPose(right.x + c * ahead - s * width, right.y + s * ahead + c * width,
                        yaw + rng.uniform(-0.3, 0.3))
        margin = rng.choice([0.0, MARGIN])
        center, axis, half = double_support_region(left, right, margin)
        hull = ConvexHull(np.vstack([sole_corners("l", left, margin),
                                     sole_corners("r", right, margin)]))
        assert inside(hull, corners(center, axis, half)), (left, right, half)
        a, b = left.transform(sole_center("l")), right.transform(sole_center("r"))
        assert half[0] >= np.linalg.norm(a - b) / 2 - 1e-12
        assert half[1] > 0.005  # not a sliver


def test_the_old_rectangle_left_the_hull_with_one_foot_ahead():
    # what the fixed-width rectangle (sole length wide at any axis angle) did: 1 cm out
    left, right = FootPose(0.06, 0.05, 0.0), FootPose(0.0, -0.05, 0.0)
    a, b = left.transform(sole_center("l")), right.transform(sole_center("r"))
    axis = a - b
    sole = sole_half_extent() - MARGIN
    old = (np.linalg.norm(axis) / 2 + sole[1], sole[0])
    hull = ConvexHull(np.vstack([sole_corners("l", left, MARGIN),
                                 sole_corners("r", right, MARGIN)]))
    assert not inside(hull, corners(0.5 * (a + b), math.atan2(axis[1], axis[0]), old), 1e-3)
    center, yaw, half = double_support_region(left, right, MARGIN)
    assert inside(hull, corners(center, yaw, half))
