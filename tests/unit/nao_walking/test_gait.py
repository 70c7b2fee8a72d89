"""Gait schedule (phases, ZMP reference, feet, support regions) and swing trajectories."""

from __future__ import annotations

import numpy as np
import pytest

from nao_walking.footsteps import FootPose, Footstep
from nao_walking.gait import DOUBLE, SINGLE, GaitParams, GaitSchedule, nominal_feet
from nao_walking.preview_qp import ZmpRegion
from nao_walking.swing import SwingTrajectory, bump, quintic

PARAMS = GaitParams(step_duration=0.3, transfer_duration=0.05, start_duration=0.5,
                    stop_duration=0.5, swing_height=0.02)
LEFT, RIGHT = nominal_feet()
STEPS = [Footstep("l", FootPose(0.04, 0.05, 0.0)), Footstep("r", FootPose(0.08, -0.05, 0.0)),
         Footstep("l", FootPose(0.08, 0.05, 0.0))]


def schedule() -> GaitSchedule:
    return GaitSchedule(PARAMS, 1.0, LEFT, RIGHT, list(STEPS))


def test_phases_alternate_with_the_given_durations():
    s = schedule()
    kinds = [ph.kind for ph in s.phases]
    assert kinds == [DOUBLE, SINGLE] * 3
    assert s.phases[0].duration == pytest.approx(0.5)
    assert s.phases[1].duration == pytest.approx(0.3)
    assert s.phases[2].duration == pytest.approx(0.05)
    assert s.end_time == pytest.approx(1.0 + 0.5 + 0.3 + 2 * 0.35 + 0.5)
    assert [ph.support for ph in s.phases if ph.kind == SINGLE] == ["r", "l", "r"]


def test_zmp_point_is_the_offset_in_the_sole_frame_with_y_inward():
    params = GaitParams(zmp_offset_x=0.02, zmp_offset_inward=0.01)
    s = GaitSchedule(params, 0.0, LEFT, RIGHT, [])
    # left sole turned 90 deg: its x axis is the world's y, its inward side (-y) the world's +x
    assert np.allclose(s.zmp_point("l", FootPose(0.1, 0.05, np.pi / 2)), [0.11, 0.07])
    # right sole: inward is +y
    assert np.allclose(s.zmp_point("r", FootPose(0.0, -0.05, 0.0)), [0.02, -0.04])
    assert np.allclose(s.center(FootPose(0.0, 0.05, 0.0), FootPose(0.0, -0.05, 0.0)),
                       [0.02, 0.0])


def test_zmp_reference_moves_between_the_stance_points():
    s = schedule()
    before, after = s.zmp_reference(np.array([0.5, 10.0]))
    assert np.allclose(before, s.center(LEFT, RIGHT))
    assert np.allclose(after, s.center(*s.end_feet))
    for ph in s.phases:
        mid = s.zmp_reference(np.array([0.5 * (ph.start + ph.end)]))[0]
        if ph.kind == SINGLE:
            stance = ph.left if ph.support == "l" else ph.right
            assert np.allclose(mid, s.zmp_point(ph.support, stance))
        else:
            assert np.allclose(mid, 0.5 * (ph.zmp_from + ph.zmp_to))
    times = np.linspace(0.9, s.end_time + 0.2, 2000)
    zmp = s.zmp_reference(times)
    assert np.abs(np.diff(zmp, axis=0)).max() < 0.01  # continuous (linear ramps)


def test_zmp_reference_of_any_time_order_equals_the_pointwise_values():
    """Ascending windows (sliced per phase), shuffled times (masked) and single times give
    the same values, phase boundaries included."""
    s = schedule()
    times = np.concatenate([np.linspace(0.5, s.end_time + 0.3, 301),
                            [ph.start for ph in s.phases], [s.end_time]])
    times.sort()
    window = s.zmp_reference(times)
    pointwise = np.array([s.zmp_reference(np.array([t]))[0] for t in times])
    assert np.array_equal(window, pointwise)
    order = np.random.default_rng(4).permutation(len(times))
    assert np.array_equal(s.zmp_reference(times[order]), window[order])


def test_feet_follow_the_swing_and_land_on_target():
    s = schedule()
    first_swing = s.phases[1]
    start = s.feet_at(first_swing.start)
    mid = s.feet_at(0.5 * (first_swing.start + first_swing.end))
    end = s.feet_at(first_swing.end - 1e-9)
    assert start.swing_side == "l" and start.left.x == pytest.approx(LEFT.x)
    assert mid.left.z == pytest.approx(PARAMS.swing_height)
    assert end.left.x == pytest.approx(0.04, abs=1e-6) and end.left.z == pytest.approx(0.0,
                                                                                     abs=1e-6)
    assert mid.right == RIGHT  # the stance foot does not move
    assert s.feet_at(100.0).left == STEPS[2].pose


def test_support_weight_follows_the_zmp_reference():
    s = schedule()
    assert s.support_weight_left(0.5) == pytest.approx(0.5)
    assert s.support_weight_left(s.phases[1].start + 0.1) == 0.0  # right stance
    assert s.support_weight_left(s.phases[3].start + 0.1) == 1.0
    transfer = s.phases[2]
    w = [s.support_weight_left(t) for t in np.linspace(transfer.start, transfer.end, 5)]
    assert w == sorted(w) and w[0] < 0.2 and w[-1] > 0.8


def test_truncate_and_replaceable_steps():
    s = schedule()
    assert s.first_replaceable_step(1.2) == 1  # the first transfer has begun
    s.truncate(1)
    assert len(s.steps) == 1 and s.end_feet[0] == STEPS[0].pose
    assert s.end_feet[1] == RIGHT


def test_relocate_keeps_the_targets_and_moves_the_stance_point():
    s = schedule()
    landed = FootPose(0.05, 0.055, 0.01)
    now = s.phases[2].start + 0.01  # transfer after the first swing
    s.relocate("l", landed, now)
    assert [st.pose for st in s.steps[1:]] == [st.pose for st in STEPS[1:]]
    assert s.steps[0].pose == landed
    single = s.phases[3]
    zmp = s.zmp_reference(np.array([single.start + 0.1]))[0]
    assert np.allclose(zmp, s.zmp_point("l", landed))
    assert s.phases[2].start == pytest.approx(1.8)  # timing unchanged


def test_support_regions_contain_the_zmp_reference():
    s = schedule()
    times = np.linspace(1.0, s.end_time + 0.3, 400)
    center, yaw, half = s.support_regions(times, 0.005)
    region = ZmpRegion(center, yaw, half)
    assert region.contains(s.zmp_reference(times), tolerance=1e-9).all()


def test_quintic_and_bump_shapes():
    assert quintic(0.0) == (0.0, 0.0) and quintic(1.0) == (1.0, 0.0)
    assert quintic(0.5)[0] == pytest.approx(0.5)
    assert bump(0.5)[0] == pytest.approx(1.0) and bump(0.0) == (0.0, 0.0)


def test_swing_velocity_is_the_derivative_and_zero_at_the_ends():
    swing = SwingTrajectory(FootPose(0.0, 0.05, 0.0), FootPose(0.1, 0.07, 0.3, 0.02), 0.3,
                            0.015, 0.1)
    for t in (0.0, 0.3):
        sample = swing.sample(t)
        assert np.allclose(sample.velocity, 0.0, atol=1e-12) and sample.yaw_rate == 0.0
    h = 1e-6
    for t in np.linspace(0.02, 0.28, 9):
        a, b = swing.sample(t - h), swing.sample(t + h)
        assert np.allclose((b.position - a.position) / (2 * h), swing.sample(t).velocity,
                           atol=1e-5)
        assert (b.yaw - a.yaw) / (2 * h) == pytest.approx(swing.sample(t).yaw_rate, abs=1e-5)
    # Mid-swing is 1.5 cm above the higher end (the landing at 2 cm); never below the ends.
    assert swing.sample(0.15).position[2] == pytest.approx(0.02 + 0.015)
    heights = [swing.sample(t).position[2] for t in np.linspace(0, 0.3, 301)]
    assert min(heights) >= 0.0 and max(heights) < 0.02 + 0.015 + 0.01
    assert swing.sample(0.3).position == pytest.approx([0.1, 0.07, 0.02])


def test_cpg_patterns_follow_the_seed_and_are_continuous():
    import math

    from nao_walking.cpg import CpgGait, lift_pattern, swing_pattern

    assert lift_pattern(math.pi / 2, 0.1, 0.02) == pytest.approx(0.1)
    assert lift_pattern(-math.pi / 2, 0.1, 0.02) == pytest.approx(-0.02)
    assert swing_pattern(0.0, 0.2) == pytest.approx(0.2)
    assert swing_pattern(-1e-12, 0.2) == pytest.approx(0.2)  # continuous at 0
    assert swing_pattern(math.pi, 0.2) == pytest.approx(-0.2)
    assert swing_pattern(-math.pi, 0.2) == pytest.approx(-0.2)  # continuous at +-pi
    gait = CpgGait()
    previous = None
    for k in range(300):
        joints = gait.targets(0.01 * k, 0.1, True)
        current = np.array([joints[n] for n in ("LHipPitch", "LKneePitch", "RKneePitch")])
        if previous is not None:
            assert np.abs(current - previous).max() < 0.05  # smooth targets
        previous = current
    assert gait.walking
    # Stopping ramps the pattern out and returns to the stance posture.
    for k in range(300, 500):
        joints = gait.targets(0.01 * k, 0.1, False)
    assert not gait.walking
    assert joints["LKneePitch"] == pytest.approx(gait.base["LKneePitch"], abs=1e-6)
