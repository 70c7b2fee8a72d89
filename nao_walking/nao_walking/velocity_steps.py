"""Omnidirectional walking from a velocity command: the next footstep, clipped to the limits.

Each step lasts ``T = step_duration + transfer_duration``. The landing of the swing foot is
built from the stance foot: half the nominal width to the body centre, the body motion of the
step, half the width on to the swing side. Forward motion is ``vx T`` per step (each foot
moves ``2 vx T`` per cycle of two steps); sideways and turning motion is put on the foot that
leads in that direction (a left step carries ``2 vy T`` / ``2 wz T``, the following right step
only closes up), so the feet never cross. The landing is then clipped into the step limits
relative to the stance foot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from nao_walking.footsteps import FootPose, Footstep, StepLimits, other, side_sign, wrap_angle

LIMIT_NORM = 1.5
"""Exponent p of the combined velocity limit (see :func:`sanitize_velocity`)."""


@dataclass(frozen=True)
class VelocityCommand:
    """Body velocity [m/s, m/s, rad/s] in the body frame; checked and clipped by
    :func:`sanitize_velocity`."""

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0

    def is_zero(self, tolerance: float = 1e-4) -> bool:
        return max(abs(self.vx), abs(self.vy), abs(self.wz)) < tolerance


def sanitize_velocity(vx: float, vy: float, wz: float, max_forward: float,
                      max_backward: float, max_lateral: float, max_turn: float
                      ) -> tuple[VelocityCommand, str]:
    """Clip a velocity command into the walking limits; non-finite components make it zero.

    Each component is clipped to its own limit, then the command is scaled down onto the
    surface ``|vx / v_x,max|^p + |vy / v_y,max|^p + |wz / ω_max|^p <= 1`` with p = 1.5 (v_x,max
    is ``max_forward`` or ``max_backward`` by the sign of vx): any one component may reach its
    limit alone, combinations may not. Measured (``benchmarks/bench_walking.py``, 50 random
    plans with the components drawn from the box): 12 falls unclipped, all with a command of
    2-norm 1.07-1.51; clipped onto the 2-norm ellipsoid, 1 fall (a command on its surface:
    0.19 m/s with 0.65 rad/s); p = 1.5 also cuts that corner and keeps e.g. 0.2 m/s with
    0.4 rad/s, which walks.

    Returns:
        (command, warning): ``warning`` is empty when nothing was changed.
    """
    if not all(math.isfinite(v) for v in (vx, vy, wz)):
        return VelocityCommand(), "non-finite velocity command: stopping"
    cx = min(max(vx, -max_backward), max_forward)
    cy = min(max(vy, -max_lateral), max_lateral)
    cw = min(max(wz, -max_turn), max_turn)

    def ratio(value: float, limit: float) -> float:  # a zero limit forbids the component
        return abs(value / limit) if limit > 0 else 0.0
    norm = (ratio(cx, max_forward if cx >= 0 else max_backward) ** LIMIT_NORM
            + ratio(cy, max_lateral) ** LIMIT_NORM
            + ratio(cw, max_turn) ** LIMIT_NORM) ** (1.0 / LIMIT_NORM)
    if norm > 1.0:
        cx, cy, cw = cx / norm, cy / norm, cw / norm
    clipped = VelocityCommand(cx, cy, cw)
    changed = (clipped.vx, clipped.vy, clipped.wz) != (vx, vy, wz)
    return clipped, ("velocity command clipped to the walking limits" if changed else "")


def ramp(previous: VelocityCommand, target: VelocityCommand,
         acceleration: tuple[float, float, float] | None, step_time: float) -> VelocityCommand:
    """The command of the next step: ``target`` approached from ``previous`` along the straight
    line between them, by at most ``acceleration * step_time`` in each component ([m/s², m/s²,
    rad/s²]; None: no limit): ``previous + s (target - previous)`` with the largest ``s <= 1``
    that keeps every component's change within its limit.

    Starting at full speed from a standstill is what topples a fast walk: the first steps put
    the ZMP far ahead before the CoM moves (0.28 m/s falls on the second step without a ramp).
    One factor for all components keeps every intermediate command on the segment between two
    commands inside the (convex) combined limit of :func:`sanitize_velocity`; ramping each
    component at its own rate did not (from full forward to full turning it passed through
    0.16 m/s with 0.96 rad/s, 1.19 times the limit).
    """
    if acceleration is None:
        return target
    if not (len(acceleration) == 3 and all(math.isfinite(a) and a > 0 for a in acceleration)):
        # a zero limit would keep the command where it is for ever (velocity_plan's ramp
        # down to a stop would never end)
        raise ValueError(f"acceleration limits must be 3 positive numbers, got {acceleration}")
    if not step_time > 0:
        raise ValueError(f"step_time must be positive, got {step_time}")
    was = (previous.vx, previous.vy, previous.wz)
    goal = (target.vx, target.vy, target.wz)
    scale = 1.0
    for a, b, limit in zip(was, goal, acceleration, strict=True):
        change = abs(b - a)
        if change > limit * step_time:
            scale = min(scale, limit * step_time / change)
    if scale >= 1.0:
        return target
    return VelocityCommand(*(a + scale * (b - a) for a, b in zip(was, goal, strict=True)))


def body_pose(left: FootPose, right: FootPose) -> FootPose:
    """Frame midway between the soles, heading the mean of their yaws."""
    yaw = wrap_angle(right.yaw + 0.5 * wrap_angle(left.yaw - right.yaw))
    return FootPose(0.5 * (left.x + right.x), 0.5 * (left.y + right.y), yaw)


def next_step(swing_side: str, left: FootPose, right: FootPose, command: VelocityCommand,
              step_time: float, width: float, limits: StepLimits) -> tuple[Footstep, bool]:
    """The next footstep of ``swing_side`` for ``command``.

    Returns:
        (step, clipped): ``clipped`` is True when the step limits changed the landing.
    """
    feet = {"l": left, "r": right}
    stance_side = other(swing_side)
    stance = feet[stance_side]
    sign = side_sign(swing_side)
    # Leading foot carries two steps' worth of sideways/turning motion, the other none.
    lateral = 2.0 * command.vy * step_time if command.vy * sign > 0 else 0.0
    turn = 2.0 * command.wz * step_time if command.wz * sign > 0 else 0.0
    # stance foot -> body centre -> moved and turned body centre -> swing foot
    target = stance.compose(0.0, sign * width / 2.0, 0.0).compose(
        command.vx * step_time, lateral, turn).compose(0.0, sign * width / 2.0, 0.0)
    dx, dy, dyaw = stance.relative(target)
    pose, clipped = limits.clip(stance_side, stance, dx, dy, dyaw)
    return Footstep(swing_side, pose), clipped


def closing_step(swing_side: str, left: FootPose, right: FootPose, width: float,
                 limits: StepLimits) -> Footstep:
    """Step that brings ``swing_side`` next to the stance foot, parallel, ``width`` apart."""
    feet = {"l": left, "r": right}
    stance_side = other(swing_side)
    stance = feet[stance_side]
    pose, _ = limits.clip(stance_side, stance, 0.0, side_sign(swing_side) * width, 0.0)
    return Footstep(swing_side, pose)


def feet_aligned(left: FootPose, right: FootPose, width: float, tolerance: float = 0.01
                 ) -> bool:
    """True when the feet stand parallel and side by side at ``width`` (within tolerance)."""
    dx, dy, dyaw = right.relative(left)
    return abs(dx) < tolerance and abs(dy - width) < tolerance and abs(dyaw) < 0.05


def velocity_plan(left: FootPose, right: FootPose, command: VelocityCommand, count: int,
                  step_time: float, width: float, limits: StepLimits,
                  first: str | None = None, close: bool = True,
                  acceleration: tuple[float, float, float] | None = None,
                  start: VelocityCommand | None = None) -> list[Footstep]:
    """``count`` steps walking ``command`` from the feet ``left``/``right``, then (``close``)
    a closing step that puts the feet side by side (if they are not already).

    With ``acceleration`` the steps ramp from ``start`` (default: standing) to ``command``
    (:func:`ramp`) and, when ``close``, back down to zero before the closing step (the ramp
    steps come on top of ``count``)."""
    feet = {"l": left, "r": right}
    lead = command.vy if abs(command.vy) > 1e-6 else command.wz
    side = first or ("r" if lead < 0 else "l")
    current = start or VelocityCommand()
    commands = []
    for _ in range(count):
        current = ramp(current, command, acceleration, step_time)
        commands.append(current)
    if close and acceleration is not None:
        while not current.is_zero():
            current = ramp(current, VelocityCommand(), acceleration, step_time)
            if not current.is_zero():
                commands.append(current)
    steps = []
    for stepped in commands:
        step, _ = next_step(side, feet["l"], feet["r"], stepped, step_time, width, limits)
        steps.append(step)
        feet[side] = step.pose
        side = other(side)
    if close and not feet_aligned(feet["l"], feet["r"], width):
        steps.append(closing_step(side, feet["l"], feet["r"], width, limits))
    return steps


def chain_plans(left: FootPose, right: FootPose, segments: list[tuple[VelocityCommand, int]],
                step_time: float, width: float, limits: StepLimits,
                acceleration: tuple[float, float, float] | None = None) -> list[Footstep]:
    """One plan through several (command, step count) segments, closed at the end; with
    ``acceleration`` each segment ramps from the previous one's command (:func:`ramp`)."""
    feet = {"l": left, "r": right}
    steps: list[Footstep] = []
    previous = VelocityCommand()
    for i, (command, count) in enumerate(segments):
        first = None if not steps else other(steps[-1].side)
        part = velocity_plan(feet["l"], feet["r"], command, count, step_time, width, limits,
                             first, close=i == len(segments) - 1, acceleration=acceleration,
                             start=previous)
        for step in part:
            feet[step.side] = step.pose
        steps += part
        previous = command if acceleration is None or count == 0 else ramp_to(
            previous, command, acceleration, step_time, count)
    return steps


def ramp_to(previous: VelocityCommand, target: VelocityCommand,
            acceleration: tuple[float, float, float], step_time: float,
            count: int) -> VelocityCommand:
    """The command reached after ``count`` ramped steps from ``previous`` towards ``target``."""
    current = previous
    for _ in range(count):
        current = ramp(current, target, acceleration, step_time)
    return current
