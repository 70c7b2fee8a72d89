"""nao_sim.conversions: the yaw of a reset pose's quaternion."""

from __future__ import annotations

import math

import pytest

from nao_sim.conversions import yaw_from_quaternion


@pytest.mark.parametrize("yaw", [0.0, 0.3, -1.2, math.pi / 2, 3.0])
def test_yaw_of_a_unit_quaternion_about_z(yaw):
    assert yaw_from_quaternion(math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)) == \
        pytest.approx(yaw)


def test_yaw_ignores_a_small_tilt():
    # yaw 0.5 then a roll of 0.1 (intrinsic): the x axis stays at heading 0.5
    cy, sy, cr, sr = math.cos(0.25), math.sin(0.25), math.cos(0.05), math.sin(0.05)
    w, x, y, z = cy * cr, cy * sr, sy * sr, sy * cr
    assert yaw_from_quaternion(w, x, y, z) == pytest.approx(0.5)


@pytest.mark.parametrize(("q", "reason"), [((1.0, 0.0, 0.0, 1.0), "not a unit quaternion"),
                                           ((0.0, 0.0, 0.0, 0.0), "not a unit quaternion"),
                                           ((math.nan, 0.0, 0.0, 1.0), "non-finite")])
def test_bad_quaternions_are_refused(q, reason):
    with pytest.raises(ValueError, match=reason):
        yaw_from_quaternion(*q)
