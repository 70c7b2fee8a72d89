"""Courses of a mission -> footstep plans: parsing, geometry, the plan ends where the course
does and respects the walking limits and speeds."""

from __future__ import annotations

import math

import pytest

from nao_bringup.mission_course import (
    CourseError,
    Pose2D,
    Segment,
    course_end,
    course_length,
    course_plan,
    feet_after,
    feet_pose,
    flatten_params_file,
    parse_course,
    parse_waypoints,
    walk_params,
    waypoints_to_course,
)
from nao_bringup.system_file import resolve_package_uri
from nao_walking.footsteps import validate_plan
from nao_walking.gait import nominal_feet
from nao_walking.params import WalkParams

PARAMS = WalkParams()
STEP_TIME = PARAMS.gait.step_duration + PARAMS.gait.transfer_duration
L_COURSE = [Segment("forward", 1.2), Segment("turn", math.pi / 2), Segment("forward", 0.8)]


def plan_end(steps, left=None, right=None) -> Pose2D:
    start_left, start_right = nominal_feet()
    return feet_pose(*feet_after(left or start_left, right or start_right, steps))


def test_parse_course_turns_are_degrees():
    segments = parse_course([{"forward": 1.2}, {"turn": 90}, {"sideways": -0.3}])
    assert segments == [Segment("forward", 1.2), Segment("turn", math.pi / 2),
                        Segment("sideways", -0.3)]
    assert course_length(segments) == pytest.approx(1.5)


@pytest.mark.parametrize("data, reason", [
    ([], "non-empty list"),
    ({"forward": 1.0}, "non-empty list"),
    ([{"forward": 1.0, "turn": 90}], "one of"),
    (["forward"], "one of"),
    ([{"jump": 1.0}], "unknown segment 'jump'"),
    ([{"forward": "far"}], r"course\[0\].forward must be a finite number"),
    ([{"turn": float("nan")}], "finite"),
    ([{"forward": True}], "finite"),
])
def test_malformed_courses(data, reason):
    with pytest.raises(CourseError, match=reason):
        parse_course(data)


@pytest.mark.parametrize("data, reason", [
    ([], "non-empty"),
    ([[1.0]], r"\[x, y\]"),
    ([[1.0, 2.0, 3.0, 4.0]], r"\[x, y\]"),
    ([[1.0, "y"]], "finite"),
])
def test_malformed_waypoints(data, reason):
    with pytest.raises(CourseError, match=reason):
        parse_waypoints(data)


def test_course_end_follows_heading():
    end = course_end(Pose2D(), L_COURSE)
    assert (end.x, end.y, end.yaw) == pytest.approx((1.2, 0.8, math.pi / 2))
    # sideways is to the left of the current heading
    end = course_end(Pose2D(0.0, 0.0, math.pi / 2), [Segment("sideways", 0.5)])
    assert (end.x, end.y) == pytest.approx((-0.5, 0.0))


def test_waypoints_become_turns_and_straight_lines():
    points = parse_waypoints([[1.2, 0.0], [1.2, 0.8, 90]])
    segments = waypoints_to_course(Pose2D(), points)
    # no turn before the first leg (already facing it), the turn at the corner, none at the end
    assert [s.kind for s in segments] == ["forward", "turn", "forward"]
    end = course_end(Pose2D(), segments)
    assert (end.x, end.y, end.yaw) == pytest.approx((1.2, 0.8, math.pi / 2))
    # a final heading of its own, and a waypoint behind the robot
    segments = waypoints_to_course(Pose2D(1.0, 1.0, 0.0), [(0.0, 1.0, 0.0)])
    assert segments[0] == Segment("turn", pytest.approx(-math.pi))
    end = course_end(Pose2D(1.0, 1.0, 0.0), segments)
    assert (end.x, end.y) == pytest.approx((0.0, 1.0))
    assert math.cos(end.yaw) == pytest.approx(1.0)


@pytest.mark.parametrize("speed, turn_speed", [(0.1, 0.4), (10.0, 10.0)])
@pytest.mark.parametrize("course", [
    L_COURSE,
    [Segment("turn", -math.pi / 2), Segment("forward", 0.5)],
    [Segment("forward", 0.5), Segment("sideways", 0.3), Segment("turn", 1.0)],
    [Segment("forward", -0.4), Segment("sideways", -0.2)],
    [Segment("turn", 2 * math.pi)],
])
def test_plan_ends_where_the_course_does(course, speed, turn_speed):
    left, right = nominal_feet()
    steps = course_plan(left, right, course, speed, turn_speed, PARAMS)
    end, target = plan_end(steps), course_end(feet_pose(left, right), course)
    assert (end.x, end.y) == pytest.approx((target.x, target.y), abs=2e-3)
    assert math.remainder(end.yaw - target.yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-5)
    assert validate_plan(steps, left, right, PARAMS.limits) == ""
    assert all(a.side != b.side for a, b in zip(steps, steps[1:], strict=False))  # alternate
    # the feet end side by side
    last_left, last_right = feet_after(left, right, steps)
    dx, dy, dyaw = last_right.relative(last_left)
    assert (dx, dy, dyaw) == pytest.approx((0.0, 0.1, 0.0), abs=1e-6)


def lead_steps(steps):
    """(dx, dy, dyaw) of each landing relative to the stance foot."""
    left, right = nominal_feet()
    feet = {"l": left, "r": right}
    for step in steps:
        yield feet["r" if step.side == "l" else "l"].relative(step.pose)
        feet[step.side] = step.pose


def test_speeds_cap_the_steps():
    left, right = nominal_feet()
    forward = [Segment("forward", 1.2)]
    fast = course_plan(left, right, forward, 0.2, 0.4, PARAMS)
    slow = course_plan(left, right, forward, 0.05, 0.4, PARAMS)
    assert len(slow) > len(fast)
    # 1.2 m at 0.05 m/s is at least 1.2 / (0.05 * 0.35) steps, each no longer than that pace
    assert len(slow) >= 1.2 / (0.05 * STEP_TIME)
    assert max(dx for dx, _, _ in lead_steps(slow)) <= 0.05 * STEP_TIME + 1e-9
    assert max(dx for dx, _, _ in lead_steps(fast)) <= 0.2 * STEP_TIME + 1e-9
    # a speed above the walking limit is capped at the limit
    limit = PARAMS.velocity.max_forward
    assert course_plan(left, right, forward, 50.0, 0.4, PARAMS) == course_plan(
        left, right, forward, limit, 0.4, PARAMS)
    turn = [Segment("turn", math.pi / 2)]
    quick, gentle = (course_plan(left, right, turn, 0.1, w, PARAMS) for w in (0.4, 0.2))
    assert len(gentle) > len(quick)
    # the leading foot carries two steps' worth of turn at that rate, at most
    assert max(abs(dyaw) for _, _, dyaw in lead_steps(gentle)) <= 2 * 0.2 * STEP_TIME + 1e-9


def test_bad_speeds_and_empty_courses_are_refused():
    left, right = nominal_feet()
    with pytest.raises(CourseError, match="positive"):
        course_plan(left, right, L_COURSE, 0.0, 0.4, PARAMS)
    with pytest.raises(CourseError, match="does not move"):
        course_plan(left, right, [Segment("turn", 0.0)], 0.1, 0.4, PARAMS)


def test_walking_parameters_come_from_the_params_file():
    text = resolve_package_uri("package://nao_walking/config/walking.yaml").read_text()
    flat = flatten_params_file(text, "walking")
    assert "gait.step_duration" in flat and "limits.max_forward" in flat
    params = walk_params(flat)
    assert params.gait.step_duration == flat["gait.step_duration"]
    assert params.velocity.max_turn == flat["velocity.max_turn"]
    # another node name and a wildcard section
    other = flatten_params_file("/**:\n  ros__parameters:\n    gait: {step_duration: 0.4}\n"
                                "other:\n  ros__parameters: {mode: cpg}\n", "walking")
    assert other == {"gait.step_duration": 0.4}
    with pytest.raises(CourseError, match="walking parameters"):
        walk_params({"gait.step_duration": "slow"})
    with pytest.raises(CourseError, match="parameters of sim: invalid YAML"):
        flatten_params_file("walking: [", "sim")
