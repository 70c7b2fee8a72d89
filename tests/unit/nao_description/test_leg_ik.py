"""Analytic leg IK: round trips, the shared HipYawPitch, unreachable targets."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from nao_description import dimensions as dim
from nao_description.kinematics import NaoKinematics
from nao_description.leg_ik import LegIk

ROUND_TRIPS = 10_000


def _sole_poses(kin: NaoKinematics, q: np.ndarray) -> tuple[pin.SE3, pin.SE3]:
    kin.update(q)
    return kin.frame_pose("l_sole"), kin.frame_pose("r_sole")


def _errors(kin: NaoKinematics, joints: dict[str, float], targets: tuple[pin.SE3, pin.SE3]
            ) -> tuple[float, float]:
    """Largest position [m] and rotation [rad] error of FK(joints) against the targets."""
    kin.update(kin.configuration(joints))
    position = rotation = 0.0
    for frame, target in zip(("l_sole", "r_sole"), targets, strict=True):
        error = kin.frame_pose(frame).actInv(target)
        position = max(position, float(np.linalg.norm(error.translation)))
        rotation = max(rotation, float(np.linalg.norm(pin.log3(error.rotation))))
    return position, rotation


def test_geometry_is_read_from_the_model(leg_ik: LegIk) -> None:
    g = leg_ik.geometry
    assert g.thigh == pytest.approx(dim.THIGH_LENGTH, abs=1e-15)
    assert g.tibia == pytest.approx(dim.TIBIA_LENGTH, abs=1e-15)
    assert g.foot_height == pytest.approx(dim.FOOT_HEIGHT, abs=1e-15)
    np.testing.assert_allclose(g.hip["r"], (0.0, -dim.HIP_OFFSET_Y, -dim.HIP_OFFSET_Z))


def test_round_trip_of_random_reachable_sole_poses(kin: NaoKinematics, leg_ik: LegIk) -> None:
    rng = np.random.default_rng(2024)
    worst_position = worst_rotation = 0.0
    failures = []
    for _ in range(ROUND_TRIPS):
        q = kin.random_configuration(rng)  # coupled HipYawPitch: a reachable pair of poses
        targets = _sole_poses(kin, q)
        result = leg_ik.solve_legs(*targets, hyp_weight_left=rng.uniform())
        if not result.success:
            failures.append(result.reason)
            continue
        assert result.joints["LHipYawPitch"] == result.joints["RHipYawPitch"]
        position, rotation = _errors(kin, kin.joint_dict(q) | result.joints, targets)
        worst_position, worst_rotation = max(worst_position, position), max(worst_rotation,
                                                                            rotation)
        assert kin.within_limits(kin.configuration(kin.joint_dict(q) | result.joints))
    assert not failures, failures[:3]
    assert worst_position <= 1e-6
    assert worst_rotation <= 1e-6


def test_single_leg_six_joint_solution_recovers_the_angles(kin: NaoKinematics,
                                                          leg_ik: LegIk) -> None:
    q = kin.configuration({"LHipYawPitch": -0.3, "LHipRoll": 0.1, "LHipPitch": -0.6,
                           "LKneePitch": 1.1, "LAnklePitch": -0.4, "LAnkleRoll": -0.05})
    left, _ = _sole_poses(kin, q)
    solution = leg_ik.solve_leg("l", left)
    np.testing.assert_allclose(solution.angles, (-0.3, 0.1, -0.6, 1.1, -0.4, -0.05), atol=1e-12)
    assert leg_ik.is_success(solution)


def test_hyperextended_knee_is_solved_on_its_own_branch(kin: NaoKinematics,
                                                         leg_ik: LegIk) -> None:
    joints = {"LHipPitch": -1.5, "LKneePitch": -0.07, "LAnklePitch": 0.2, "LAnkleRoll": 0.45,
              "LHipYawPitch": -0.6}
    left, right = _sole_poses(kin, kin.configuration(joints))
    result = leg_ik.solve_legs(left, right)
    assert result.success, result.reason
    assert result.joints["LKneePitch"] == pytest.approx(-0.07, abs=1e-9)


def test_conflicting_yaws_keep_positions_and_report_the_residual(kin: NaoKinematics,
                                                                 leg_ik: LegIk) -> None:
    left, right = _sole_poses(kin, kin.configuration({"LKneePitch": 0.6, "LHipPitch": -0.3,
                                                      "LAnklePitch": -0.3, "RKneePitch": 0.6,
                                                      "RHipPitch": -0.3, "RAnklePitch": -0.3}))
    turned = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, 0.3), np.zeros(3)) * left
    turned.translation = left.translation
    exact_left = leg_ik.solve_legs(turned, right, hyp_weight_left=1.0)
    assert not exact_left.success
    assert "right" not in exact_left.reason and "r_sole orientation" in exact_left.reason
    assert exact_left.left.rotation_error < 1e-9
    assert exact_left.right.rotation_error > 0.1
    kin.update(kin.configuration(exact_left.joints))
    assert np.linalg.norm(kin.frame_pose("l_sole").actInv(turned).translation) < 1e-9
    assert np.linalg.norm(kin.frame_pose("r_sole").actInv(right).translation) < 1e-9
    normal = kin.frame_pose("r_sole").rotation[:, 2]
    np.testing.assert_allclose(normal, right.rotation[:, 2], atol=1e-9)  # the foot stays flat
    average = leg_ik.solve_legs(turned, right, hyp_weight_left=0.5)
    assert average.left.rotation_error > 0.01 and average.right.rotation_error > 0.01
    tolerant = LegIk(NaoKinematics(), rotation_tolerance=1.0).solve_legs(turned, right)
    assert tolerant.success


def test_out_of_reach_target_is_reported_not_clipped(kin: NaoKinematics, leg_ik: LegIk) -> None:
    left, right = _sole_poses(kin, kin.neutral())
    too_low = pin.SE3(left.rotation, left.translation - np.array([0.0, 0.0, 0.02]))
    result = leg_ik.solve_legs(too_low, right)
    assert not result.success
    assert result.reason.startswith("l_sole out of reach")
    assert result.left.reach_error == pytest.approx(0.02, abs=1e-12)
    assert result.right.reach_error == 0.0
    assert result.joints["LKneePitch"] == pytest.approx(0.0, abs=1e-6)  # best effort: stretched


def test_joint_limit_violations_are_reported(kin: NaoKinematics, leg_ik: LegIk) -> None:
    crouch = {f"{s}{j}": a for s in "LR" for j, a in
              (("HipPitch", -0.4), ("KneePitch", 0.8), ("AnklePitch", -0.4))}
    left, right = _sole_poses(kin, kin.configuration(crouch))
    ankle = left.translation + left.rotation[:, 2] * dim.FOOT_HEIGHT
    toes_up = pin.rpy.rpyToMatrix(0.0, -1.3, 0.0)  # 75 deg about the ankle: beyond the limit
    tilted = pin.SE3(toes_up, ankle - toes_up[:, 2] * dim.FOOT_HEIGHT)
    result = leg_ik.solve_legs(tilted, right)
    assert not result.success
    assert "LAnklePitch=" in result.reason
    assert "LAnklePitch" in result.left.limit_violations


def test_invalid_arguments_raise(leg_ik: LegIk) -> None:
    pose = pin.SE3.Identity()
    with pytest.raises(ValueError, match="hyp_weight_left must be in"):
        leg_ik.solve_legs(pose, pose, hyp_weight_left=1.5)
    with pytest.raises(ValueError, match="side must be"):
        leg_ik.solve_leg("x", pose)
    with pytest.raises(ValueError, match="fixed-base"):
        LegIk(NaoKinematics(floating_base=True))


def test_non_finite_sole_targets_raise(leg_ik: LegIk) -> None:
    pose = pin.SE3(np.eye(3), np.array([0.0, 0.05, -0.3]))
    with pytest.raises(ValueError, match="l sole target is not finite"):
        leg_ik.solve_leg("l", pin.SE3(np.eye(3), np.array([np.nan, 0.05, -0.3])))
    rotation = np.eye(3)
    rotation[0, 0] = np.inf
    with pytest.raises(ValueError, match="r sole target is not finite"):
        leg_ik.solve_legs(pose, pin.SE3(rotation, np.array([0.0, -0.05, -0.3])))
