"""The joint and frame tables: internal consistency and agreement with the MJCF."""

from __future__ import annotations

import math

import mujoco
import pytest

from nao_description import frames, joints


def test_h25_has_26_joint_names_and_25_motors() -> None:
    assert len(joints.JOINT_NAMES) == 26
    assert len(set(joints.JOINT_NAMES)) == 26
    assert len(joints.ACTUATED_JOINT_NAMES) == 25
    assert [j.name for j in joints.JOINTS if j.mimic] == ["RHipYawPitch"]
    assert joints.joint_facts("RHipYawPitch").mimic == "LHipYawPitch"


def test_chains_follow_naoqi_body_order() -> None:
    assert joints.CHAINS["Head"] == ("HeadYaw", "HeadPitch")
    assert joints.CHAINS["LLeg"][0] == "LHipYawPitch"
    assert joints.CHAINS["RArm"][-1] == "RHand"
    assert sum(len(c) for c in joints.CHAINS.values()) == 26


@pytest.mark.parametrize("name", [n for n in joints.JOINT_NAMES if n.startswith("L")])
def test_right_limits_mirror_the_left(name: str) -> None:
    left, right = joints.joint_facts(name), joints.joint_facts("R" + name[1:])
    assert (left.velocity, left.effort) == (right.velocity, right.effort)
    mirrored = any(k in name for k in ("Roll", "ShoulderRoll"))
    if mirrored:
        assert (right.lower, right.upper) == pytest.approx((-left.upper, -left.lower), abs=2e-4)
    elif "Knee" in name or "Ankle" in name:
        assert (right.lower, right.upper) == pytest.approx((left.lower, left.upper), abs=0.02)
    else:
        assert (right.lower, right.upper) == (left.lower, left.upper)


def test_gain_is_torque_limit_over_saturation_error() -> None:
    knee = joints.joint_facts("LKneePitch")
    # Legs: 2.5 x the URDF effort, 3 x the HULKs-identified 21.1 N m/rad gain.
    assert knee.effort == pytest.approx(2.5 * 3.023)
    assert knee.kp == pytest.approx(3 * 21.1, abs=0.3)
    assert joints.joint_facts("LHipRoll").kp == pytest.approx(3 * 7.0 * 3.348)
    # Below the ALD gearbox stall torques (11.97 N m at 201.3:1, 7.78 N m at 130.85:1).
    assert joints.joint_facts("LHipRoll").effort < 11.97 and knee.effort < 7.78
    # Head and arms: URDF effort, saturation at 1/7 rad.
    assert joints.joint_facts("LShoulderPitch").kp == pytest.approx(7.0 * 1.329)
    assert joints.joint_facts("LHipPitch").lower == pytest.approx(math.radians(-88.0))


def test_unknown_joint_is_named_in_the_error() -> None:
    with pytest.raises(KeyError, match="'LKnee'"):
        joints.joint_facts("LKnee")


def test_frames_table_matches_the_mjcf_body_tree(mj_model: mujoco.MjModel) -> None:
    bodies = [(mj_model.body(b).name, mj_model.body(mj_model.body_parentid[b]).name)
              for b in range(1, mj_model.nbody)]
    expected = [(link.name, link.parent or "world") for link in frames.LINKS]
    assert bodies == expected
    for link in frames.LINKS[1:]:
        body = mj_model.body(link.name)
        assert mj_model.joint(body.jntadr[0]).name == link.joint


def test_every_frame_has_one_parent_and_reaches_the_root() -> None:
    assert len(frames.ALL_FRAMES) == len(set(frames.ALL_FRAMES))
    for name in frames.ALL_FRAMES:
        seen, current = set(), name
        while frames.PARENTS[current] is not None:
            assert current not in seen
            seen.add(current)
            current = frames.PARENTS[current]
        assert current == frames.ROOT_LINK
    assert set(frames.REP120_FRAMES) <= set(frames.ALL_FRAMES)
    assert len(frames.FSR_FRAMES) == 8
