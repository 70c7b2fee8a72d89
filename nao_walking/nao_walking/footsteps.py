"""Footsteps: sole poses on flat ground, step limits, reachability and foot-overlap checks.

A footstep is the landing pose of one sole frame (``l_sole`` / ``r_sole``) in the walking
frame (odom): position [m] and yaw [rad]; the soles stay parallel to the ground. Step limits
are expressed in the frame of the *stance* foot (the one that stays on the ground), mirrored
for the right foot so that "outward" is always away from the stance foot:

* ``dx`` forward / backward [m],
* ``dy`` the lateral distance towards the swing side [m], between ``min_width`` and
  ``max_width`` (nominal: the hip width 0.1 m),
* ``dyaw`` the yaw of the swing foot relative to the stance foot [rad], outward (toes away from
  the stance foot) up to ``max_turn_out``, inward up to ``max_turn_in``.

Limits default to what the NAO can do in simulation (NAOqi clips at 8 cm forward, 16 cm
lateral and 0.5 rad; see docs/walking.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from nao_description.dimensions import SOLE_X_RANGE, sole_y_range

SIDES = ("l", "r")


def other(side: str) -> str:
    """The other foot: ``"l"`` <-> ``"r"``."""
    return "r" if side == "l" else "l"


def side_sign(side: str) -> float:
    """+1 for the left foot, -1 for the right foot."""
    if side not in SIDES:
        raise ValueError(f"side must be 'l' or 'r', got {side!r}")
    return 1.0 if side == "l" else -1.0


def wrap_angle(angle: float) -> float:
    """Angle wrapped to [-pi, pi) [rad]."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class FootPose:
    """Pose of a sole frame on the ground: position [m] and yaw [rad] in the walking frame."""

    x: float
    y: float
    yaw: float
    z: float = 0.0

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in (self.x, self.y, self.yaw, self.z))

    def transform(self, local: np.ndarray) -> np.ndarray:
        """Points (k, 2) or (2,) in this sole frame -> walking frame [m]."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        local = np.asarray(local, dtype=float)
        return local @ np.array([[c, s], [-s, c]]) + self.xy

    def relative(self, other_pose: FootPose) -> tuple[float, float, float]:
        """(dx, dy, dyaw) of ``other_pose`` in this foot's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        ex, ey = other_pose.x - self.x, other_pose.y - self.y
        return c * ex + s * ey, -s * ex + c * ey, wrap_angle(other_pose.yaw - self.yaw)

    def compose(self, dx: float, dy: float, dyaw: float) -> FootPose:
        """The pose at (dx, dy, dyaw) in this foot's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return FootPose(self.x + c * dx - s * dy, self.y + s * dx + c * dy,
                        wrap_angle(self.yaw + dyaw), self.z)


@dataclass(frozen=True)
class Footstep:
    """One step: the swing foot and where its sole lands.

    Attributes:
        side: Swing foot, ``"l"`` or ``"r"``.
        pose: Landing pose of the sole.
        swing_height: Apex above the higher of lift-off and landing [m]; <= 0: default.
        step_duration: Single-support (swing) time [s]; <= 0: default.
        transfer_duration: Double-support time before the swing [s]; <= 0: default.
    """

    side: str
    pose: FootPose
    swing_height: float = 0.0
    step_duration: float = 0.0
    transfer_duration: float = 0.0


@dataclass(frozen=True)
class StepLimits:
    """Reachable landing poses of the swing foot in the stance-foot frame (see module doc)."""

    max_forward: float = 0.10  # m
    max_backward: float = 0.06  # m
    min_width: float = 0.088  # m, sole origins; the soles' inner edges are 38.8 mm
    max_width: float = 0.20  # m
    max_turn_out: float = 0.7  # rad
    max_turn_in: float = 0.15  # rad
    max_step_height: float = 0.05  # m, |dz| between the feet
    max_swing_height: float = 0.06  # m
    foot_clearance: float = 0.008  # m, smallest gap between the two sole rectangles

    def check(self, stance_side: str, stance: FootPose, swing: FootPose) -> str:
        """Why ``swing`` is not a reachable landing pose next to ``stance`` ("" if it is)."""
        if not (stance.is_finite() and swing.is_finite()):
            return "non-finite foot pose"
        dx, dy, dyaw = stance.relative(swing)
        sign = -side_sign(stance_side)  # the swing foot lies on this side of the stance foot
        lateral, turn = sign * dy, sign * dyaw
        problems = []
        if dx > self.max_forward + 1e-9:
            problems.append(f"forward {dx:.3f} m > {self.max_forward:.3f} m")
        if dx < -self.max_backward - 1e-9:
            problems.append(f"backward {-dx:.3f} m > {self.max_backward:.3f} m")
        if lateral < self.min_width - 1e-9:
            problems.append(f"feet too close or crossed: width {lateral:.3f} m < "
                            f"{self.min_width:.3f} m")
        if lateral > self.max_width + 1e-9:
            problems.append(f"width {lateral:.3f} m > {self.max_width:.3f} m")
        if turn > self.max_turn_out + 1e-9:
            problems.append(f"turn {turn:.3f} rad > {self.max_turn_out:.3f} rad")
        if turn < -self.max_turn_in - 1e-9:
            problems.append(f"inward turn {-turn:.3f} rad > {self.max_turn_in:.3f} rad")
        if abs(swing.z - stance.z) > self.max_step_height + 1e-9:
            problems.append(f"height change {swing.z - stance.z:.3f} m")
        if not problems and soles_overlap(stance_side, stance, other(stance_side), swing,
                                          self.foot_clearance):
            problems.append("the soles would collide")
        return "; ".join(problems)

    def clip(self, stance_side: str, stance: FootPose, dx: float, dy: float,
             dyaw: float) -> tuple[FootPose, bool]:
        """Landing pose at (dx, dy, dyaw) from the stance foot, clipped into the limits.

        Returns:
            (pose, clipped): ``clipped`` is True when any component was changed.
        """
        sign = -side_sign(stance_side)
        cx = min(max(dx, -self.max_backward), self.max_forward)
        lateral = min(max(sign * dy, self.min_width), self.max_width)
        turn = min(max(sign * dyaw, -self.max_turn_in), self.max_turn_out)
        pose = stance.compose(cx, sign * lateral, sign * turn)
        clipped = cx != dx or lateral != sign * dy or turn != sign * dyaw
        # Inward-turned toes may still touch: widen until the soles are clear.
        widened = lateral
        while soles_overlap(stance_side, stance, other(stance_side), pose,
                            self.foot_clearance) and widened < self.max_width:
            widened = min(widened + 0.005, self.max_width)
            pose = stance.compose(cx, sign * widened, sign * turn)
            clipped = True
        return pose, clipped


def sole_rectangle(side: str, pose: FootPose) -> np.ndarray:
    """(4, 2) corners [m] of the sole outline of ``side`` at ``pose`` (counter-clockwise)."""
    (x0, x1), (y0, y1) = SOLE_X_RANGE, sole_y_range(side)
    local = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    return pose.transform(local)


def sole_center(side: str) -> np.ndarray:
    """Centre of the sole rectangle in its sole frame [m] (x 0.025, y +-0.0056 outward)."""
    (x0, x1), (y0, y1) = SOLE_X_RANGE, sole_y_range(side)
    return np.array([(x0 + x1) / 2.0, (y0 + y1) / 2.0])


def sole_half_extent() -> np.ndarray:
    """Half-length and half-width of the sole rectangle [m]."""
    (x0, x1), (y0, y1) = SOLE_X_RANGE, sole_y_range("l")
    return np.array([(x1 - x0) / 2.0, (y1 - y0) / 2.0])


def soles_overlap(side_a: str, pose_a: FootPose, side_b: str, pose_b: FootPose,
                  clearance: float = 0.0) -> bool:
    """True when the two sole rectangles are closer than ``clearance`` [m] (separating axes)."""
    a, b = sole_rectangle(side_a, pose_a), sole_rectangle(side_b, pose_b)
    for poly in (a, b):
        for i in range(4):
            edge = poly[(i + 1) % 4] - poly[i]
            normal = np.array([-edge[1], edge[0]]) / np.linalg.norm(edge)
            pa, pb = a @ normal, b @ normal
            if pa.max() + clearance <= pb.min() or pb.max() + clearance <= pa.min():
                return False
    return True


def with_defaults(step: Footstep, swing_height: float, step_duration: float,
                  transfer_duration: float) -> Footstep:
    """``step`` with its non-positive fields replaced by the defaults."""
    return replace(step, swing_height=step.swing_height if step.swing_height > 0 else swing_height,
                   step_duration=step.step_duration if step.step_duration > 0 else step_duration,
                   transfer_duration=step.transfer_duration if step.transfer_duration > 0
                   else transfer_duration)


def validate_plan(steps: list[Footstep], left: FootPose, right: FootPose,
                  limits: StepLimits) -> str:
    """Check a plan against the current feet: "" if fine, else why (with the step index).

    Every step must be finite, alternate feet is not required (the stance foot is always the
    other foot's latest pose), each landing must be reachable from the stance foot, and the
    swing height and durations must be sane.
    """
    feet = {"l": left, "r": right}
    for i, step in enumerate(steps):
        if step.side not in SIDES:
            return f"step {i}: unknown foot {step.side!r}"
        numbers = (step.swing_height, step.step_duration, step.transfer_duration)
        if not step.pose.is_finite() or not all(math.isfinite(v) for v in numbers):
            return f"step {i}: non-finite value"
        if step.swing_height > limits.max_swing_height:
            return (f"step {i}: swing height {step.swing_height:.3f} m > "
                    f"{limits.max_swing_height:.3f} m")
        if step.step_duration > 5.0 or step.transfer_duration > 5.0:
            return f"step {i}: durations above 5 s"
        if 0.0 < step.step_duration < 0.15:
            return f"step {i}: step duration {step.step_duration:.3f} s < 0.15 s"
        stance_side = other(step.side)
        reason = limits.check(stance_side, feet[stance_side], step.pose)
        if reason:
            return f"step {i} ({'left' if step.side == 'l' else 'right'} foot): {reason}"
        feet[step.side] = step.pose
    return ""
