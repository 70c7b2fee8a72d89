"""nao_sim.conversions: the yaw of a reset pose's quaternion; camera_info against a rendered
image."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nao_sim.conversions import camera_info_to_msg, stamp_from_ns, yaw_from_quaternion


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


@pytest.mark.parametrize(("x", "y"), [(0.0, 0.0), (0.3, 0.0), (0.0, 0.2), (-0.25, -0.15)])
def test_camera_info_projects_where_mujoco_renders(x, y):
    """A bright sphere 2 m in front of a MuJoCo camera renders centred where camera_info's
    pinhole model projects its centre (ROS pixel coordinates: integers at pixel centres)."""
    width, height, fov = 160, 120, 60.0
    model = mujoco.MjModel.from_xml_string(f"""
        <mujoco><visual><global offwidth="{width}" offheight="{height}"/>
          <headlight ambient="1 1 1" diffuse="0 0 0" specular="0 0 0"/></visual>
          <worldbody><camera name="c" fovy="{fov}"/>
            <geom type="sphere" size="0.05" pos="{x} {y} -2" rgba="1 1 1 1"/></worldbody>
        </mujoco>""")
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with mujoco.Renderer(model, height, width) as renderer:
        renderer.update_scene(data, camera="c")
        weight = renderer.render().astype(float).sum(axis=2)
    rows, cols = np.mgrid[0:height, 0:width]
    weight /= weight.sum()
    k = camera_info_to_msg(width, height, fov, stamp_from_ns(0), "c").k
    # optical frame (x right, y down, z ahead) = MuJoCo camera frame (x right, y up, z back)
    u, v = k[2] + k[0] * x / 2.0, k[5] + k[4] * -y / 2.0
    assert (weight * cols).sum() == pytest.approx(u, abs=0.15)
    assert (weight * rows).sum() == pytest.approx(v, abs=0.15)
