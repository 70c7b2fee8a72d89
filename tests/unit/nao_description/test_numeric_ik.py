"""Numeric IK (damped iterative Jacobian): arms, whole body, limits, failures."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from nao_description.joints import CHAINS
from nao_description.kinematics import NaoKinematics
from nao_description.numeric_ik import ComTarget, FrameTarget, NumericIk, NumericIkParams

ARM_TARGETS = 200
START = {"LElbowRoll": -0.5, "RElbowRoll": 0.5, "LShoulderPitch": 0.5, "RShoulderPitch": 0.5}


@pytest.mark.parametrize("side", ["L", "R"])
def test_arm_reaches_random_reachable_hand_poses(kin: NaoKinematics, side: str) -> None:
    joints = CHAINS[f"{side}Arm"][:5]  # without the hand opening
    ik = NumericIk(kin, joints=joints)
    rng = np.random.default_rng(42)
    start = kin.configuration(START)
    frame = f"{side.lower()}_gripper"
    converged = 0
    for _ in range(ARM_TARGETS):
        kin.update(kin.random_configuration(rng))
        target = kin.frame_pose(frame)
        result = ik.solve([FrameTarget(frame, target)], start)
        assert kin.within_limits(result.q)
        np.testing.assert_array_equal(  # joints outside the arm are untouched
            np.delete(result.q, [kin.q_index[kin.joint_names.index(n)] for n in joints]),
            np.delete(start, [kin.q_index[kin.joint_names.index(n)] for n in joints]))
        if result.success:
            kin.update(result.q)
            error = kin.frame_pose(frame).actInv(target)
            assert np.linalg.norm(error.translation) <= 1e-6
            assert np.linalg.norm(pin.log3(error.rotation)) <= 1e-6
            converged += 1
    assert converged >= 0.99 * ARM_TARGETS


def test_whole_body_meets_feet_com_and_hand_with_a_floating_base(
        kin_floating: NaoKinematics) -> None:
    kin = kin_floating
    ik = NumericIk(kin)
    rng = np.random.default_rng(3)
    start = kin.configuration(START | {"LKneePitch": 0.9, "RKneePitch": 0.9},
                              pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.31])))
    for _ in range(10):
        base = pin.SE3(pin.rpy.rpyToMatrix(*rng.uniform(-0.2, 0.2, 3)),
                       rng.uniform(-0.05, 0.05, 3) + (0.0, 0.0, 0.3))
        kin.update(kin.random_configuration(rng, base))
        targets = [FrameTarget("l_sole", kin.frame_pose("l_sole")),
                   FrameTarget("r_sole", kin.frame_pose("r_sole")),
                   ComTarget(kin.com()),
                   FrameTarget("r_gripper", kin.frame_pose("r_gripper"), position_only=True)]
        result = ik.solve(targets, start)
        assert result.success, result.reason
        assert kin.within_limits(result.q)
        angles = kin.joint_dict(result.q)
        assert angles["LHipYawPitch"] == angles["RHipYawPitch"]
        # measured, not the solver's word: forward kinematics of its answer meets the targets
        kin.update(result.q)
        for target in targets:
            if isinstance(target, ComTarget):
                assert np.linalg.norm(kin.com() - target.position) < 1e-5
                continue
            error = pin.log6(target.pose.actInv(kin.frame_pose(target.frame))).vector
            assert np.linalg.norm(error[:3]) < 1e-5, target.frame
            if not target.position_only:
                assert np.linalg.norm(error[3:]) < 1e-5, target.frame


def test_unreachable_target_is_reported(kin: NaoKinematics) -> None:
    ik = NumericIk(kin, joints=CHAINS["LArm"][:5], params=NumericIkParams(restarts=1))
    far = pin.SE3(np.eye(3), np.array([0.5, 0.1, 0.1]))
    result = ik.solve([FrameTarget("l_gripper", far, position_only=True)],
                      kin.configuration(START))
    assert not result.success
    assert result.reason.startswith("no convergence after")
    assert result.position_error > 0.2
    assert kin.within_limits(result.q)


def test_singular_start_does_not_blow_up(kin: NaoKinematics) -> None:
    ik = NumericIk(kin, joints=CHAINS["LArm"][:5], params=NumericIkParams(restarts=0))
    straight = kin.configuration({"LElbowRoll": -0.0349, "RElbowRoll": 0.0349})
    kin.update(kin.configuration(START))
    target = kin.frame_pose("l_gripper")
    result = ik.solve([FrameTarget("l_gripper", target, position_only=True)], straight)
    assert result.success, result.reason
    kin.update(result.q)
    assert np.linalg.norm(kin.frame_pose("l_gripper").translation - target.translation) < 1e-5


def test_parameters_and_joints_are_validated(kin: NaoKinematics) -> None:
    with pytest.raises(ValueError, match="alpha must be in"):
        NumericIkParams(alpha=0.0)
    with pytest.raises(KeyError, match="LElbow"):
        NumericIk(kin, joints=["LElbow"])
    with pytest.raises(ValueError, match="include_base needs"):
        NumericIk(kin, include_base=True)
    with pytest.raises(ValueError, match="at least one target"):
        NumericIk(kin).solve([], kin.neutral())
    with pytest.raises(ValueError, match="at least one joint"):
        NumericIk(kin, joints=[])
    for bad in ({"damping": 0.0}, {"max_step": -0.3}, {"max_step": math.nan},
                {"position_tolerance": 0.0}, {"restarts": -1}, {"max_iterations": 0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            NumericIkParams(**bad)
    with pytest.raises(ValueError, match="3 values"):
        NumericIk(kin).solve([ComTarget(np.array(0.0))], kin.neutral())


@pytest.mark.parametrize("bad", ["translation", "rotation", "com", "q_init", "weight"])
def test_non_finite_input_is_an_error_not_a_converged_nan(kin: NaoKinematics, bad: str) -> None:
    """max(0, nan) is 0: without the check a NaN target 'converged' to an all-NaN q."""
    q = kin.neutral()
    kin.forward(q)
    pose = kin.frame_pose("l_sole")
    weight = np.nan if bad == "weight" else 1.0
    if bad == "translation":
        pose = pin.SE3(pose.rotation, np.array([np.nan, 0.0, -0.3]))
    elif bad == "rotation":
        pose = pin.SE3(np.full((3, 3), np.nan), pose.translation)
    elif bad == "q_init":
        q = q.copy()
        q[-1] = np.inf
    targets = [ComTarget(np.array([0.0, np.nan, 0.2]))] if bad == "com" else [
        FrameTarget("l_sole", pose, weight=weight)]
    with pytest.raises(ValueError, match="not finite"):
        NumericIk(kin).solve(targets, q)
