"""Walking courses of a mission -> footstep plans (no rclpy).

A *course* is a list of segments walked one after the other from the robot's pose:

* ``forward`` [m] straight ahead (negative: backward),
* ``sideways`` [m] to the left (negative: to the right),
* ``turn`` [rad] on the spot, counter-clockwise positive (mission files give degrees).

*Waypoints* ``(x, y[, yaw])`` in the odometry frame [m, rad] become a course: turn towards the
point, walk straight to it, then (with a yaw) turn to that heading.

A course becomes an ``ExecuteFootsteps`` plan with nao_walking's velocity stepping
(:func:`nao_walking.velocity_steps.velocity_plan`, with the controller's acceleration ramp):
each segment starts and ends with the feet side by side and is walked in the fewest steps at
no more than the requested speed, the speed then lowered so that the plan covers the segment's
length exactly (the plan is measured, so ramps and step limits are whatever nao_walking makes
of them). A segment whose steps move the body off its axis (fast turns: the step limits
widen the stance) is planned slower until they do not. The feet alternate across segments;
the whole plan is checked against the step limits of the walking controller.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import yaml

from nao_bringup.yaml_errors import yaml_problem
from nao_common.dataclass_params import flatten_parameters, from_flat
from nao_walking.footsteps import FootPose, Footstep, other, validate_plan, wrap_angle
from nao_walking.params import WalkParams
from nao_walking.velocity_steps import (
    VelocityCommand,
    body_pose,
    closing_step,
    feet_aligned,
    velocity_plan,
)

SEGMENT_KINDS = ("forward", "sideways", "turn")
MIN_AMOUNT = 1e-6  # m or rad: shorter segments are dropped
FIT_TOLERANCE = 1e-6  # m or rad a segment's plan may miss its length by
MAX_SEGMENT_STEPS = 4096
OFF_AXIS_TOLERANCE = 1e-3  # m (rad) a segment may move the body off its axis
SLOWDOWN = 0.8  # speed factor per retry of a segment that moves off its axis
MAX_SLOWDOWNS = 12


class CourseError(ValueError):
    """A course that cannot be read or walked (the text says why, in one line)."""


@dataclass(frozen=True)
class Segment:
    """One straight or turning part of a course: ``amount`` in m (forward, sideways) or rad."""

    kind: str
    amount: float

    def describe(self) -> str:
        if self.kind == "turn":
            return f"turn {math.degrees(self.amount):+g} deg"
        return f"{self.kind} {self.amount:+g} m"


@dataclass(frozen=True)
class Pose2D:
    """A body pose on the ground: x, y [m], yaw [rad]."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    def moved(self, segment: Segment) -> Pose2D:
        """The pose after walking ``segment`` from this one."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        if segment.kind == "forward":
            return Pose2D(self.x + c * segment.amount, self.y + s * segment.amount, self.yaw)
        if segment.kind == "sideways":
            return Pose2D(self.x - s * segment.amount, self.y + c * segment.amount, self.yaw)
        return Pose2D(self.x, self.y, wrap_angle(self.yaw + segment.amount))


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CourseError(f"{where} must be a finite number")
    return float(value)


def parse_course(data: Any, where: str = "course") -> list[Segment]:
    """A course from YAML: a list of ``{forward: m}``, ``{sideways: m}``, ``{turn: deg}``."""
    if not isinstance(data, list) or not data:
        raise CourseError(f"{where} must be a non-empty list of segments")
    segments = []
    for i, item in enumerate(data):
        if not isinstance(item, Mapping) or len(item) != 1:
            raise CourseError(f"{where}[{i}] must be one of {{forward: m}}, {{sideways: m}}, "
                              "{turn: deg}")
        ((kind, value),) = item.items()
        if kind not in SEGMENT_KINDS:
            raise CourseError(f"{where}[{i}]: unknown segment '{kind}' (expected one of "
                              f"{', '.join(SEGMENT_KINDS)})")
        amount = _number(value, f"{where}[{i}].{kind}")
        segments.append(Segment(kind, math.radians(amount) if kind == "turn" else amount))
    return segments


def parse_waypoints(data: Any, where: str = "waypoints") -> list[tuple[float, float, float | None]]:
    """Waypoints from YAML: a list of ``[x, y]`` or ``[x, y, yaw_deg]`` -> (x, y, yaw [rad])."""
    if not isinstance(data, list) or not data:
        raise CourseError(f"{where} must be a non-empty list of [x, y] or [x, y, yaw_deg]")
    points: list[tuple[float, float, float | None]] = []
    for i, item in enumerate(data):
        if not isinstance(item, list) or len(item) not in (2, 3):
            raise CourseError(f"{where}[{i}] must be [x, y] or [x, y, yaw_deg]")
        x, y = (_number(v, f"{where}[{i}]") for v in item[:2])
        yaw = math.radians(_number(item[2], f"{where}[{i}]")) if len(item) == 3 else None
        points.append((x, y, yaw))
    return points


def waypoints_to_course(start: Pose2D, waypoints: Sequence[tuple[float, float, float | None]]
                        ) -> list[Segment]:
    """Turn-then-walk segments from ``start`` through every waypoint (odom frame)."""
    segments: list[Segment] = []
    pose = start
    for x, y, yaw in waypoints:
        dx, dy = x - pose.x, y - pose.y
        distance = math.hypot(dx, dy)
        parts = []
        if distance > MIN_AMOUNT:
            parts += [Segment("turn", wrap_angle(math.atan2(dy, dx) - pose.yaw)),
                      Segment("forward", distance)]
        for part in parts:
            pose = pose.moved(part)
        if yaw is not None:
            parts.append(Segment("turn", wrap_angle(yaw - pose.yaw)))
            pose = pose.moved(parts[-1])
        segments += parts
        pose = Pose2D(x, y, pose.yaw)  # no rounding drift from one waypoint to the next
    return [s for s in segments if abs(s.amount) > MIN_AMOUNT]


def course_end(start: Pose2D, segments: Sequence[Segment]) -> Pose2D:
    """Where the course leads from ``start``."""
    pose = start
    for segment in segments:
        pose = pose.moved(segment)
    return pose


def course_length(segments: Sequence[Segment]) -> float:
    """Distance the course walks [m] (turns on the spot add nothing)."""
    return sum(abs(s.amount) for s in segments if s.kind != "turn")


def walk_params(flat: Mapping[str, Any]) -> WalkParams:
    """Walking parameters from flat (dotted) ROS parameter values; others keep defaults."""
    known = {k: v for k, v in flat.items() if not k.startswith(("odom_frame", "base_frame",
                                                                 "feedback_period"))}
    try:
        return from_flat(WalkParams, known)
    except (TypeError, ValueError) as error:
        raise CourseError(f"walking parameters: {error}") from None


def flatten_params_file(text: str, node_name: str) -> dict[str, Any]:
    """The dotted parameters a ROS params file gives node ``node_name`` (``/**`` included)."""
    try:
        data = yaml.safe_load(text) or {}
    except yaml.YAMLError as error:
        where, problem = yaml_problem(error)
        at = f" at line:column {where[1:]}" if where else ""
        raise CourseError(f"parameters of {node_name}: invalid YAML{at}: {problem}") from None
    flat: dict[str, Any] = {}
    if not isinstance(data, Mapping):
        return flat
    for key in ("/**", node_name, f"/{node_name}"):
        section = data.get(key)
        if isinstance(section, Mapping) and isinstance(section.get("ros__parameters"), Mapping):
            flat.update(flatten_parameters(section["ros__parameters"]))
    return flat


def _command(segment: Segment, magnitude: float) -> VelocityCommand:
    value = math.copysign(magnitude, segment.amount)
    if segment.kind == "forward":
        return VelocityCommand(value)
    if segment.kind == "sideways":
        return VelocityCommand(0.0, value)
    return VelocityCommand(0.0, 0.0, value)


def _cap(segment: Segment, speed: float, turn_speed: float, params: WalkParams) -> float:
    v = params.velocity
    if segment.kind == "forward":
        return min(speed, v.max_forward if segment.amount > 0 else v.max_backward)
    if segment.kind == "sideways":
        return min(speed, v.max_lateral)
    return min(turn_speed, v.max_turn)


def _motion(left: FootPose, right: FootPose, steps: Sequence[Footstep]
            ) -> tuple[float, float, float]:
    """Body motion (dx, dy [m] in the start body frame, turn [rad], unwrapped) of ``steps``."""
    feet = {"l": left, "r": right}
    start = previous = body_pose(left, right)
    turned = 0.0
    for step in steps:
        feet[step.side] = step.pose
        body = body_pose(feet["l"], feet["r"])
        turned += wrap_angle(body.yaw - previous.yaw)  # unwrapped: turns beyond pi add up
        previous = body
    dx, dy, _ = start.relative(previous)
    return dx, dy, turned


def _progress(segment: Segment, left: FootPose, right: FootPose, steps: Sequence[Footstep]
              ) -> float:
    """How far ``steps`` take the body along the segment's own axis (m or rad, signed)."""
    return _motion(left, right, steps)[SEGMENT_KINDS.index(segment.kind)]


def _off_axis(segment: Segment, left: FootPose, right: FootPose,
              steps: Sequence[Footstep]) -> float:
    """The largest body motion of ``steps`` off the segment's axis (m, or rad for the yaw)."""
    motion = list(_motion(left, right, steps))
    motion[SEGMENT_KINDS.index(segment.kind)] = 0.0
    return max(abs(v) for v in motion)


def segment_steps(left: FootPose, right: FootPose, segment: Segment, magnitude: float,
                  count: int, first: str | None, params: WalkParams) -> list[Footstep]:
    """``count`` steps at ``magnitude`` (m/s or rad/s) along the segment, with the controller's
    acceleration ramp up and down, ending with the feet side by side."""
    step_time = params.gait.step_duration + params.gait.transfer_duration
    width = float(math.hypot(left.x - right.x, left.y - right.y))
    steps = velocity_plan(left, right, _command(segment, magnitude), count, step_time, width,
                          params.limits, first, close=True,
                          acceleration=params.velocity.acceleration)
    end_left, end_right = feet_after(left, right, steps)
    if not feet_aligned(end_left, end_right, width, tolerance=1e-9):
        # velocity_plan leaves feet within 1 cm as they are: close exactly
        side = other(steps[-1].side) if steps else (first or "l")
        steps.append(closing_step(side, end_left, end_right, width, params.limits))
    return steps


def fit_segment(left: FootPose, right: FootPose, segment: Segment, cap: float,
                first: str | None, params: WalkParams) -> list[Footstep]:
    """The fewest steps that walk ``segment`` exactly at a speed of at most ``cap``.

    The step count is the smallest whose plan at ``cap`` covers the segment; the speed is then
    lowered (bisection) until the plan's progress matches the segment's length. The ramps and
    limits of :func:`segment_steps` are taken as they come: the plan is measured, not
    predicted.
    """
    goal = abs(segment.amount)

    def reach(count: int, magnitude: float) -> float:
        steps = segment_steps(left, right, segment, magnitude, count, first, params)
        return math.copysign(1.0, segment.amount) * _progress(segment, left, right, steps)

    low, high = 0, 1
    while reach(high, cap) < goal - FIT_TOLERANCE:
        low, high = high, 2 * high
        if high > MAX_SEGMENT_STEPS:
            raise CourseError(f"{segment.describe()} needs more than {MAX_SEGMENT_STEPS} steps")
    while high - low > 1:
        middle = (low + high) // 2
        low, high = (middle, high) if reach(middle, cap) < goal - FIT_TOLERANCE else (low, middle)
    slow, fast = 0.0, cap
    error = reach(high, fast) - goal
    for _ in range(60):
        if abs(error) < 1e-3 * FIT_TOLERANCE:
            break
        middle = 0.5 * (slow + fast)
        progress = reach(high, middle) - goal
        if progress < 0:
            slow = middle
        else:
            fast, error = middle, progress
    steps = segment_steps(left, right, segment, fast, high, first, params)
    error = abs(reach(high, fast) - goal)
    if error > FIT_TOLERANCE:
        raise CourseError(f"{segment.describe()} cannot be walked exactly (off by {error:.4f})")
    return steps


def course_plan(left: FootPose, right: FootPose, segments: Sequence[Segment], speed: float,
                turn_speed: float, params: WalkParams) -> list[Footstep]:
    """Footsteps (odom frame) that walk ``segments`` from the feet ``left`` / ``right``.

    Each segment starts and ends with the feet side by side, ramps its speed up and down with
    the controller's acceleration limits, and the feet alternate across segments.

    Raises:
        CourseError: non-positive speeds, or a step the controller would refuse.
    """
    if not (speed > 0 and turn_speed > 0):
        raise CourseError("speed and turn_speed must be positive")
    moving = [s for s in segments if abs(s.amount) > MIN_AMOUNT]
    if not moving:
        raise CourseError("the course does not move the robot")
    steps: list[Footstep] = []
    feet = (left, right)
    for segment in moving:
        first = other(steps[-1].side) if steps else None
        cap = _cap(segment, speed, turn_speed, params)
        part = fit_segment(*feet, segment, cap, first, params)
        for _ in range(MAX_SLOWDOWNS):
            # Fast turns have the step limits widen the stance, which moves the body: slow
            # down until the segment moves only along its own axis.
            if _off_axis(segment, *feet, part) <= OFF_AXIS_TOLERANCE:
                break
            cap *= SLOWDOWN
            part = fit_segment(*feet, segment, cap, first, params)
        feet = feet_after(*feet, part)
        steps += part
    reason = validate_plan(steps, left, right, params.limits)
    if reason:
        raise CourseError(f"the course cannot be walked: {reason}")
    return steps


def feet_after(left: FootPose, right: FootPose, steps: Sequence[Footstep]
               ) -> tuple[FootPose, FootPose]:
    """The feet (left, right) once ``steps`` have been walked."""
    feet = {"l": left, "r": right}
    for step in steps:
        feet[step.side] = step.pose
    return feet["l"], feet["r"]


def feet_pose(left: FootPose, right: FootPose) -> Pose2D:
    """The body pose midway between the feet."""
    body = body_pose(left, right)
    return Pose2D(body.x, body.y, body.yaw)
