"""Footstep poses, step limits (reach, crossing, overlap), plan validation, velocity steps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walking.footsteps import (
    FootPose,
    Footstep,
    StepLimits,
    soles_overlap,
    validate_plan,
    wrap_angle,
)
from nao_walking.gait import nominal_feet
from nao_walking.velocity_steps import (
    VelocityCommand,
    chain_plans,
    feet_aligned,
    next_step,
    ramp,
    sanitize_velocity,
    velocity_plan,
)

LIMITS = StepLimits()
LEFT, RIGHT = nominal_feet()


def test_compose_and_relative_are_inverse():
    rng = np.random.default_rng(0)
    for _ in range(20):
        base = FootPose(*rng.uniform(-1, 1, 2), rng.uniform(-3, 3))
        dx, dy, dyaw = rng.uniform(-0.2, 0.2, 2).tolist() + [rng.uniform(-1, 1)]
        other = base.compose(dx, dy, dyaw)
        assert np.allclose(base.relative(other), (dx, dy, dyaw), atol=1e-12)
    assert wrap_angle(3 * math.pi) == pytest.approx(-math.pi)


def test_reachable_step_passes_and_limits_are_named():
    assert LIMITS.check("r", RIGHT, FootPose(0.08, 0.05, 0.0)) == ""
    assert "forward" in LIMITS.check("r", RIGHT, FootPose(0.15, 0.05, 0.0))
    assert "backward" in LIMITS.check("r", RIGHT, FootPose(-0.1, 0.05, 0.0))
    assert "width" in LIMITS.check("r", RIGHT, FootPose(0.0, 0.25, 0.0))
    assert "turn" in LIMITS.check("r", RIGHT, FootPose(0.0, 0.05, 0.8))
    assert "inward" in LIMITS.check("r", RIGHT, FootPose(0.0, 0.05, -0.3))
    assert "non-finite" in LIMITS.check("r", RIGHT, FootPose(math.nan, 0.05, 0.0))


def test_crossing_feet_are_rejected():
    # The left foot placed on the right side of the right (stance) foot.
    assert "crossed" in LIMITS.check("r", RIGHT, FootPose(0.0, -0.15, 0.0))
    # Right stance, mirrored limits: a right step must stay right of the left foot.
    assert "crossed" in LIMITS.check("l", LEFT, FootPose(0.0, 0.1, 0.0))
    assert LIMITS.check("l", LEFT, FootPose(0.05, -0.05, 0.0)) == ""


def test_sole_overlap_by_separating_axes():
    assert not soles_overlap("l", LEFT, "r", RIGHT)
    assert soles_overlap("l", FootPose(0.0, -0.03, 0.0), "r", RIGHT)
    # Toes turned in far enough to touch although the origins are 10 cm apart.
    assert soles_overlap("l", FootPose(0.0, 0.05, -0.9), "r", FootPose(0.0, -0.05, 0.9))


def test_clip_brings_any_request_into_the_limits():
    rng = np.random.default_rng(2)
    for _ in range(50):
        dx, dy, dyaw = rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-1.5, 1.5)
        pose, clipped = LIMITS.clip("r", RIGHT, dx, dy, dyaw)
        assert LIMITS.check("r", RIGHT, pose) == ""
        assert clipped or np.allclose(RIGHT.relative(pose), (dx, dy, dyaw))


def test_validate_plan_reports_the_bad_step():
    good = [Footstep("l", FootPose(0.05, 0.05, 0.0)), Footstep("r", FootPose(0.1, -0.05, 0.0))]
    assert validate_plan(good, LEFT, RIGHT, LIMITS) == ""
    far = good + [Footstep("l", FootPose(0.4, 0.05, 0.0))]
    assert validate_plan(far, LEFT, RIGHT, LIMITS).startswith("step 2 (left foot): forward")
    crossing = [Footstep("l", FootPose(0.0, -0.2, 0.0))]
    assert "crossed" in validate_plan(crossing, LEFT, RIGHT, LIMITS)
    nan = [Footstep("r", FootPose(0.0, -0.05, 0.0), swing_height=math.nan)]
    assert "non-finite" in validate_plan(nan, LEFT, RIGHT, LIMITS)
    assert "unknown foot" in validate_plan([Footstep("x", LEFT)], LEFT, RIGHT, LIMITS)
    high = [Footstep("l", FootPose(0.0, 0.05, 0.0), swing_height=0.2)]
    assert "swing height" in validate_plan(high, LEFT, RIGHT, LIMITS)


def test_sanitize_velocity():
    command, warning = sanitize_velocity(math.nan, 0.0, 0.0, 0.1, 0.05, 0.05, 0.4)
    assert command.is_zero() and "non-finite" in warning
    # each component alone reaches its limit
    command, warning = sanitize_velocity(1.0, 0.0, 0.0, 0.1, 0.05, 0.05, 0.4)
    assert (command.vx, command.vy, command.wz) == (0.1, 0.0, 0.0) and "clipped" in warning
    command, _ = sanitize_velocity(-1.0, 0.0, 0.0, 0.1, 0.05, 0.05, 0.4)
    assert command.vx == -0.05
    # combinations are scaled onto the 1.5-norm surface, keeping their direction
    command, warning = sanitize_velocity(1.0, -1.0, 2.0, 0.1, 0.05, 0.05, 0.4)
    scale = 3 ** (-1 / 1.5)
    assert (command.vx, command.vy, command.wz) == pytest.approx(
        (0.1 * scale, -0.05 * scale, 0.4 * scale)) and "clipped" in warning
    command, _ = sanitize_velocity(0.08, 0.0, 0.3, 0.1, 0.05, 0.05, 0.4)
    assert (command.vx / 0.1) ** 1.5 + (command.wz / 0.4) ** 1.5 == pytest.approx(1.0)
    assert command.wz / command.vx == pytest.approx(0.3 / 0.08)
    command, warning = sanitize_velocity(0.05, 0.0, 0.1, 0.1, 0.05, 0.05, 0.4)
    assert warning == "" and command == VelocityCommand(0.05, 0.0, 0.1)


def test_forward_velocity_steps_advance_by_v_t():
    step, clipped = next_step("l", LEFT, RIGHT, VelocityCommand(0.1), 0.35, 0.1, LIMITS)
    assert not clipped
    assert RIGHT.relative(step.pose) == pytest.approx((0.035, 0.1, 0.0), abs=1e-12)


def test_sideways_motion_is_carried_by_the_leading_foot():
    command = VelocityCommand(0.0, 0.04)
    lead, _ = next_step("l", LEFT, RIGHT, command, 0.35, 0.1, LIMITS)
    follow, _ = next_step("r", lead.pose, RIGHT, command, 0.35, 0.1, LIMITS)
    assert lead.pose.y - LEFT.y == pytest.approx(2 * 0.04 * 0.35)
    assert follow.pose.y - lead.pose.y == pytest.approx(-0.1)  # closes up, never crosses


def test_velocity_plans_respect_the_limits_and_end_aligned():
    for command in (VelocityCommand(0.1), VelocityCommand(0.0, -0.05),
                    VelocityCommand(0.0, 0.0, 0.4), VelocityCommand(0.07, 0.02, -0.2),
                    VelocityCommand(-0.06)):
        steps = velocity_plan(LEFT, RIGHT, command, 12, 0.35, 0.1, LIMITS)
        assert validate_plan(steps, LEFT, RIGHT, LIMITS) == ""
        feet = {"l": LEFT, "r": RIGHT}
        for step in steps:
            feet[step.side] = step.pose
        assert feet_aligned(feet["l"], feet["r"], 0.1)


def test_ramp_limits_the_change_per_step_in_each_component():
    previous, target = VelocityCommand(0.1, 0.0, 0.5), VelocityCommand(0.3, -0.2, 0.5)
    stepped = ramp(previous, target, (0.2, 0.1, 1.0), 0.35)
    # vy may change by 0.035 (of 0.2): every component moves 17.5 % of the way
    assert (stepped.vx, stepped.vy, stepped.wz) == pytest.approx((0.135, -0.035, 0.5))
    assert ramp(previous, target, None, 0.35) == target
    near = VelocityCommand(0.29, -0.19, 0.5)
    assert ramp(near, target, (0.2, 0.1, 1.0), 0.35) == pytest.approx(target)


def test_ramped_plan_speeds_up_and_slows_down_before_closing():
    accel = (0.25, 0.25, 1.5)
    steps = velocity_plan(LEFT, RIGHT, VelocityCommand(0.25), 10, 0.35, 0.1, LIMITS,
                          acceleration=accel)
    assert validate_plan(steps, LEFT, RIGHT, LIMITS) == ""
    advance = np.diff([LEFT.x] + [s.pose.x for s in steps])
    # stance-relative advance of each step: 0.0875 m per step at 0.25 m/s, reached in 3 steps
    relative = [steps[0].pose.x - RIGHT.x] + [b.pose.x - a.pose.x
                                              for a, b in zip(steps, steps[1:], strict=False)]
    assert relative[0] == pytest.approx(0.25 * 0.35 * 0.35)
    assert relative[0] < relative[1] < relative[2] == pytest.approx(0.0875)
    assert relative[-2] < 0.0875 and len(steps) > 10  # the slow-down steps come on top
    assert advance.sum() > 0
    # chained segments ramp from one command to the next, not from standstill
    chained = chain_plans(LEFT, RIGHT, [(VelocityCommand(0.25), 6), (VelocityCommand(0.1), 4)],
                          0.35, 0.1, LIMITS, acceleration=accel)
    assert validate_plan(chained, LEFT, RIGHT, LIMITS) == ""
    sixth = chained[6].pose.x - chained[5].pose.x
    assert sixth == pytest.approx(0.25 * 0.35 - 0.25 * 0.35 * 0.35, abs=1e-9)


@pytest.mark.parametrize(("start", "end"), [
    ((0.32, 0.0, 0.0), (0.0, 0.0, 1.0)),  # full forward to full turning
    ((0.32, 0.0, 0.0), (0.0, 0.15, 0.0)),  # full forward to full sideways
    ((0.0, -0.15, 0.0), (0.0, 0.0, -1.0)),
    ((-0.15, 0.0, 0.0), (0.32, 0.0, 0.0)),
])
def test_ramped_commands_stay_inside_the_combined_limit(start, end):
    """Every command between two allowed ones is allowed (the limit is convex) as long as the
    ramp moves along the segment between them."""
    def norm(c: VelocityCommand) -> float:  # sanitize_velocity's, with its limits
        return ((abs(c.vx) / (0.32 if c.vx >= 0 else 0.15)) ** 1.5 + (abs(c.vy) / 0.15) ** 1.5
                + abs(c.wz) ** 1.5) ** (1 / 1.5)

    current, target = VelocityCommand(*start), VelocityCommand(*end)
    assert norm(current) <= 1 + 1e-9 and norm(target) <= 1 + 1e-9
    for _ in range(40):
        current = ramp(current, target, (0.25, 0.25, 1.5), 0.32)
        assert norm(current) <= 1 + 1e-9, current
    assert current == target


def test_a_zero_velocity_limit_forbids_that_component():
    command, warning = sanitize_velocity(0.1, 0.1, 0.2, 0.32, 0.15, 0.0, 1.0)
    assert command.vy == 0.0 and warning  # sidestepping forbidden, not a ZeroDivisionError
    assert (command.vx, command.wz) == pytest.approx((0.1, 0.2))


@pytest.mark.parametrize(("field", "value", "reason"), [
    ("max_lateral", -0.1, "velocity limits must be finite and >= 0"),
    ("max_turn", float("nan"), "velocity limits must be finite and >= 0"),
    ("acceleration", (0.25, 0.0, 1.5), "velocity.acceleration must be finite and > 0"),
])
def test_bad_velocity_parameters_are_refused_by_name(field, value, reason):
    import dataclasses

    from nao_walking.params import VelocityParams, WalkParams

    params = WalkParams(velocity=dataclasses.replace(VelocityParams(), **{field: value}))
    with pytest.raises(ValueError, match=reason):
        params.validate()
