"""Kinematics core: zero-pose offsets, CoM, Jacobians, support polygon, manipulability."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import ConvexHull

from nao_description import dimensions as dim
from nao_description.frames import ALL_FRAMES, PARENTS
from nao_description.joints import JOINT_NAMES
from nao_description.kinematics import NaoKinematics, manipulability, sole_corners

SHARED_FRAMES = ("l_sole", "r_sole", "l_ankle", "r_ankle", "l_gripper", "r_gripper", "l_wrist",
                 "r_wrist", "torso", "gaze", "imu", "CameraTop_optical_frame",
                 "CameraBottom_optical_frame", "CameraDepth_optical_frame")
"""Frames used by the other packages (walking, simulator, perception)."""


def _zero(kin: NaoKinematics) -> None:
    kin.update(kin.neutral())


def _position(kin: NaoKinematics, frame: str) -> np.ndarray:
    return kin.frame_pose(frame).translation


def test_sole_is_thigh_tibia_and_foot_height_below_the_hip(kin: NaoKinematics) -> None:
    _zero(kin)
    for side, sign in (("L", 1.0), ("R", -1.0)):
        hip = _position(kin, f"{side}Pelvis")
        np.testing.assert_allclose(hip, (0.0, sign * dim.HIP_OFFSET_Y, -dim.HIP_OFFSET_Z),
                                   atol=1e-15)
        sole = _position(kin, f"{side.lower()}_sole")
        drop = dim.THIGH_LENGTH + dim.TIBIA_LENGTH + dim.FOOT_HEIGHT
        np.testing.assert_allclose(sole, hip - (0.0, 0.0, drop), atol=1e-15)
        ankle = _position(kin, f"{side.lower()}_ankle")
        np.testing.assert_allclose(ankle - sole, (0.0, 0.0, dim.FOOT_HEIGHT), atol=1e-15)
        knee = _position(kin, f"{side}Tibia")
        assert hip[2] - knee[2] == pytest.approx(dim.THIGH_LENGTH, abs=1e-15)


def test_arm_offsets_match_the_published_links(kin: NaoKinematics) -> None:
    q = kin.configuration({"LElbowRoll": 0.0, "RElbowRoll": 0.0})  # straight arms
    kin.update(q)
    for side, sign in (("L", 1.0), ("R", -1.0)):
        shoulder = _position(kin, f"{side}Shoulder")
        np.testing.assert_allclose(
            shoulder, (0.0, sign * dim.SHOULDER_OFFSET_Y, dim.SHOULDER_OFFSET_Z), atol=1e-15)
        elbow = _position(kin, f"{side}Elbow")
        np.testing.assert_allclose(elbow - shoulder,
                                   (dim.UPPER_ARM_LENGTH, sign * dim.ELBOW_OFFSET_Y, 0.0),
                                   atol=1e-15)
        wrist = _position(kin, f"{side.lower()}_wrist")
        np.testing.assert_allclose(wrist - elbow, (dim.LOWER_ARM_LENGTH, 0.0, 0.0), atol=1e-15)
        gripper = _position(kin, f"{side.lower()}_gripper")
        np.testing.assert_allclose(gripper - wrist, (dim.HAND_OFFSET_X, 0.0, -dim.HAND_OFFSET_Z),
                                   atol=1e-15)


def test_head_frames_match_the_published_offsets(kin: NaoKinematics) -> None:
    _zero(kin)
    np.testing.assert_allclose(_position(kin, "Head"), (0.0, 0.0, dim.NECK_OFFSET_Z), atol=1e-15)
    top = kin.relative_pose("Head", "CameraTop_frame")
    np.testing.assert_allclose(top.translation, (0.05871, 0.0, 0.06364), atol=1e-15)
    assert pin.rpy.matrixToRpy(top.rotation)[1] == pytest.approx(np.radians(1.2), abs=1e-12)
    bottom = kin.relative_pose("Head", "CameraBottom_frame")
    assert pin.rpy.matrixToRpy(bottom.rotation)[1] == pytest.approx(np.radians(39.7), abs=1e-12)
    optical = kin.relative_pose("CameraTop_frame", "CameraTop_optical_frame")
    np.testing.assert_allclose(optical.rotation, [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-15)
    np.testing.assert_allclose(_position(kin, "gaze"), _position(kin, "CameraTop_frame"))


def test_fsr_frames_lie_on_the_sole_plane(kin: NaoKinematics) -> None:
    kin.update(kin.random_configuration(np.random.default_rng(0)))
    for side in ("L", "R"):
        for corner in ("FL", "FR", "RL", "RR"):
            offset = kin.relative_pose(f"{side.lower()}_sole", f"{side}Fsr{corner}_frame")
            assert offset.translation[2] == pytest.approx(0.0, abs=1e-15)


def test_fixed_base_com_and_mass_equal_the_floating_ones(
        kin: NaoKinematics, kin_floating: NaoKinematics) -> None:
    assert kin.total_mass == pytest.approx(5.35975, abs=1e-12)
    assert kin_floating.total_mass == pytest.approx(kin.total_mass, abs=1e-12)
    rng = np.random.default_rng(3)
    base = pin.SE3(pin.rpy.rpyToMatrix(0.1, -0.2, 0.3), np.array([0.4, -0.1, 0.3]))
    for _ in range(20):
        joints = kin.joint_positions(kin.random_configuration(rng))
        kin.update(kin.configuration(joints))
        kin_floating.update(kin_floating.configuration(joints, base))
        np.testing.assert_allclose(base.act(kin.com()), kin_floating.com(), atol=1e-15)


def _jacobian_error(kin: NaoKinematics, q: np.ndarray, frame: str | None, h: float) -> float:
    """Largest |J - central finite difference| of a frame (6 rows) or of the CoM (frame None)."""
    kin.update(q)
    analytic = kin.com_jacobian() if frame is None else kin.frame_jacobian(frame)
    numeric = np.zeros_like(analytic)
    for i in range(kin.nv):
        dv = np.zeros(kin.nv)
        dv[i] = h
        kin.update(pin.integrate(kin.model, q, dv))
        plus = kin.com() if frame is None else kin.frame_pose(frame)
        kin.update(pin.integrate(kin.model, q, -dv))
        minus = kin.com() if frame is None else kin.frame_pose(frame)
        if frame is None:
            numeric[:, i] = (plus - minus) / (2 * h)
        else:
            numeric[:3, i] = (plus.translation - minus.translation) / (2 * h)
            numeric[3:, i] = pin.log3(plus.rotation @ minus.rotation.T) / (2 * h)
    return float(np.abs(analytic - numeric).max())


@pytest.mark.parametrize("floating", [False, True])
def test_jacobians_match_central_finite_differences(floating: bool) -> None:
    kin = NaoKinematics(floating_base=floating)
    rng = np.random.default_rng(11)
    base = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 1.0), np.array([0.1, 0.2, 0.3]))
    for _ in range(3):
        q = kin.random_configuration(rng, base if floating else None)
        for frame in SHARED_FRAMES:
            assert _jacobian_error(kin, q, frame, 1e-6) <= 1e-6, frame
        assert _jacobian_error(kin, q, None, 1e-6) <= 1e-6, "CoM"


def test_coupled_jacobian_moves_both_hip_yaw_pitch_joints(kin: NaoKinematics) -> None:
    q = kin.random_configuration(np.random.default_rng(5))
    kin.update(q)
    reduced = kin.frame_jacobian("r_sole") @ kin.coupling
    assert reduced.shape == (6, kin.nv - 1)
    leader = kin.v_index[JOINT_NAMES.index("LHipYawPitch")]
    column = reduced[:, leader if leader < kin.v_index[JOINT_NAMES.index("RHipYawPitch")]
                     else leader - 1]
    h = 1e-6
    angles = kin.joint_dict(q)
    poses = []
    for delta in (h, -h):
        moved = dict(angles, LHipYawPitch=angles["LHipYawPitch"] + delta)
        moved["RHipYawPitch"] = moved["LHipYawPitch"]
        kin.update(kin.configuration(moved))
        poses.append(kin.frame_pose("r_sole"))
    numeric = np.concatenate([(poses[0].translation - poses[1].translation) / (2 * h),
                              pin.log3(poses[0].rotation @ poses[1].rotation.T) / (2 * h)])
    np.testing.assert_allclose(column, numeric, atol=1e-7)
    assert np.abs(column).max() > 0.01


def test_link_and_fixed_transforms_compose_to_the_frame_poses(kin: NaoKinematics) -> None:
    kin.update(kin.random_configuration(np.random.default_rng(2)))
    local = {child: (parent, pose) for parent, child, pose in
             kin.link_transforms() + kin.fixed_transforms()}
    assert set(local) == set(ALL_FRAMES) - {"base_link"}
    for frame in ALL_FRAMES:
        pose, current = pin.SE3.Identity(), frame
        while PARENTS[current] is not None:
            parent, step = local[current]
            pose, current = step * pose, parent
        assert np.abs(pose.homogeneous - kin.frame_pose(frame).homogeneous).max() < 1e-14


def test_support_polygon_of_both_feet_is_the_hull_of_the_soles(kin: NaoKinematics) -> None:
    _zero(kin)
    both = kin.support_polygon()
    assert both.shape == (4, 2)
    (x0, x1), y_right, y_left = dim.SOLE_X_RANGE, dim.sole_y_range("r"), dim.sole_y_range("l")
    width = (dim.HIP_OFFSET_Y + y_left[1]) - (-dim.HIP_OFFSET_Y + y_right[0])
    assert ConvexHull(both).volume == pytest.approx((x1 - x0) * width, rel=1e-12)
    signed_area = 0.5 * np.sum(both[:, 0] * np.roll(both[:, 1], -1)
                               - np.roll(both[:, 0], -1) * both[:, 1])
    assert signed_area > 0.0  # counter-clockwise
    left = kin.support_polygon(["l"])
    expected = sole_corners("l")[:, :2] + (0.0, dim.HIP_OFFSET_Y)
    assert {tuple(np.round(p, 12)) for p in left} == {tuple(np.round(p, 12)) for p in expected}
    with pytest.raises(ValueError, match="at least one foot"):
        kin.support_polygon([])


def test_support_polygon_follows_a_stepping_foot(kin: NaoKinematics) -> None:
    q = kin.configuration({"LHipPitch": -0.5, "LKneePitch": 0.5, "RElbowRoll": 0.1})
    kin.update(q)
    polygon = kin.support_polygon()
    assert len(polygon) >= 5  # one foot ahead of the other: no longer a rectangle
    assert polygon[:, 0].max() > dim.SOLE_X_RANGE[1] + 0.01


def test_manipulability_vanishes_at_the_stretched_knee(kin: NaoKinematics) -> None:
    leg = [kin.v_index[JOINT_NAMES.index(n)] for n in JOINT_NAMES if n.startswith("L")
           and ("Hip" in n or "Knee" in n or "Ankle" in n)]
    kin.update(kin.configuration({"LKneePitch": 0.0}))
    stretched = manipulability(kin.frame_jacobian("l_sole")[:, leg])
    kin.update(kin.configuration({"LKneePitch": 1.0, "LHipPitch": -0.5, "LAnklePitch": -0.5}))
    bent = manipulability(kin.frame_jacobian("l_sole")[:, leg])
    assert stretched < 1e-12
    assert bent > 1e-4
    assert manipulability(np.eye(3) * 2.0) == pytest.approx(8.0)


def test_configuration_checks_its_input(kin: NaoKinematics) -> None:
    with pytest.raises(KeyError, match="LKnee"):
        kin.configuration({"LKnee": 0.1})
    with pytest.raises(ValueError, match="expected 26 joint angles"):
        kin.configuration([0.0] * 25)
    with pytest.raises(ValueError, match="floating_base=True"):
        kin.configuration({}, pin.SE3.Identity())
    with pytest.raises(KeyError, match="'nose'"):
        kin.frame_pose("nose")
    angles = np.linspace(-0.1, 0.1, 26)
    np.testing.assert_array_equal(kin.joint_positions(kin.configuration(angles)), angles)
    assert kin.joint_dict(kin.configuration({"LHipYawPitch": 0.2}))["RHipYawPitch"] == 0.2


def test_frame_jacobian_after_forward_only_is_refused():
    """forward() moves the placements but not data.J: a Jacobian then mixed two
    configurations (neither J(q1) nor J(q2)); it is refused until the next update()."""
    from nao_description.kinematics import NaoKinematics

    kin = NaoKinematics()
    kin.update(kin.neutral())
    kin.frame_jacobian("l_sole")
    kin.forward(kin.neutral())
    with pytest.raises(RuntimeError, match="needs update"):
        kin.frame_jacobian("l_sole")
    kin.update(kin.neutral())
    assert kin.frame_jacobian("l_sole").shape[0] == 6
