"""The ``goto`` mission step: a goal pose the footstep planner plans to (no rclpy).

::

    - goto:
        pose: [2.4, 1.6, -90]     # goal of the feet centre in `map`: x [m], y [m], yaw [deg]
        planner: arastar          # astar | weighted_astar | arastar (default: arastar)
        time_limit: 5.0           # s of planning (wall time), optional (default: the planner's)
        initial_epsilon: 3.0      # >= 1, optional (default: the planner's)

The runner asks ``/plan_footsteps`` for a plan from the current feet (``use_current_feet``)
and sends it to ``/execute_footsteps``. The plan comes in the goal's frame (``map``); the
report works in ``odom`` for the walk numbers, so the plan is also expressed in ``odom``
through the static transform between the two (:func:`plan_in_odom`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from nao_bringup.report.walk_analysis import compose, inverse
from nao_footstep_planner.params import PLANNERS
from nao_walking.footsteps import FootPose, Footstep, wrap_angle

GOTO_KEYS = {"pose", "planner", "time_limit", "initial_epsilon"}
GOTO_FRAME = "map"  # the frame of goto poses (the map the planner plans on)
DEFAULT_PLANNER = "arastar"
PLANNER_NODE = "footstep_planner"  # the node a system needs for goto steps


class GotoError(ValueError):
    """A goto step that cannot be read (the text says why, in one line)."""


@dataclass(frozen=True)
class GotoStep:
    """Plan from the current feet to ``goal`` (feet centre x, y [m], yaw [rad] in ``frame``)
    and walk the plan.

    ``time_limit`` [s] and ``initial_epsilon`` (>= 1) are sent to the planner; None leaves the
    planner's defaults. ``source`` is the step as written in the mission file.
    """

    x: float
    y: float
    yaw: float
    planner: str = DEFAULT_PLANNER
    time_limit: float | None = None
    initial_epsilon: float | None = None
    frame: str = GOTO_FRAME
    source: dict[str, Any] = field(default_factory=dict, compare=False)

    def describe(self) -> str:
        return (f"goto ({self.x:g}, {self.y:g}) m, {math.degrees(self.yaw):g} deg "
                f"({self.frame})")

    def to_data(self) -> dict[str, Any]:
        data: dict[str, Any] = {"pose": [self.x, self.y, math.degrees(self.yaw)],
                                "planner": self.planner}
        if self.time_limit is not None:
            data["time_limit"] = self.time_limit
        if self.initial_epsilon is not None:
            data["initial_epsilon"] = self.initial_epsilon
        return {"goto": self.source or data}


@dataclass(frozen=True)
class PlanningInfo:
    """What the planner answered for a goto: the plan's numbers, as in nao_msgs/FootstepPlan.

    ``cost`` in the planner's cost units, ``epsilon``: cost <= epsilon * optimal cost,
    ``planning_time`` [s of wall time], ``frame``: the plan's frame, ``odom_in_frame``: the
    pose (x, y [m], yaw [rad]) of ``odom`` in that frame when the plan was made, ``attempts``:
    requests sent (the first ones may come before the feet are in /tf).
    """

    planner: str
    steps: int
    cost: float
    epsilon: float
    planning_time: float
    expanded_states: int
    frame: str
    odom_in_frame: tuple[float, float, float]
    attempts: int = 1

    def describe(self) -> str:
        return (f"{self.steps} steps from {self.planner or 'the planner'} in "
                f"{self.planning_time:.2f} s: cost {self.cost:.3f}, ε {self.epsilon:.2f}, "
                f"{self.expanded_states} states expanded")


def _finite(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise GotoError(f"{where} must be a finite number")
    return float(value)


def parse_goto(data: Any, where: str = "goto") -> GotoStep:
    """A goto step from YAML (see the module doc); raises :class:`GotoError`."""
    if not isinstance(data, Mapping):
        raise GotoError(f"{where} must be a mapping with 'pose: [x, y, yaw_deg]'")
    unknown = set(data) - GOTO_KEYS
    if unknown:
        raise GotoError(f"{where}: unknown keys {sorted(unknown)} (expected "
                        f"{', '.join(sorted(GOTO_KEYS))})")
    pose = data.get("pose")
    if not isinstance(pose, list) or len(pose) != 3:
        raise GotoError(f"{where}.pose must be [x, y, yaw_deg] (m, m, deg in '{GOTO_FRAME}')")
    x, y, yaw_deg = (_finite(v, f"{where}.pose[{i}]") for i, v in enumerate(pose))
    planner = data.get("planner", DEFAULT_PLANNER)
    if planner not in PLANNERS:
        raise GotoError(f"{where}.planner: unknown planner {planner!r} (expected one of "
                        f"{', '.join(PLANNERS)})")
    time_limit = initial_epsilon = None
    if "time_limit" in data:
        time_limit = _finite(data["time_limit"], f"{where}.time_limit")
        if time_limit <= 0:
            raise GotoError(f"{where}.time_limit must be a positive number [s]")
    if "initial_epsilon" in data:
        initial_epsilon = _finite(data["initial_epsilon"], f"{where}.initial_epsilon")
        if initial_epsilon < 1:
            raise GotoError(f"{where}.initial_epsilon must be >= 1")
    return GotoStep(x, y, wrap_angle(math.radians(yaw_deg)), planner, time_limit,
                    initial_epsilon, source=dict(data))


def transform_foot(pose: FootPose, transform: Sequence[float]) -> FootPose:
    """``pose`` premultiplied by the planar transform ``(x, y, yaw)`` (frame a <- frame b)."""
    x, y, yaw = compose(transform, (pose.x, pose.y, pose.yaw))
    return FootPose(x, y, yaw, pose.z)


def plan_in_odom(start_left: FootPose, start_right: FootPose, steps: Sequence[Footstep],
                 odom_in_frame: Sequence[float]
                 ) -> tuple[FootPose, FootPose, list[Footstep]]:
    """A plan given in a frame where ``odom`` sits at ``odom_in_frame``, expressed in odom."""
    to_odom = inverse(odom_in_frame)
    return (transform_foot(start_left, to_odom), transform_foot(start_right, to_odom),
            [Footstep(s.side, transform_foot(s.pose, to_odom), s.swing_height,
                      s.step_duration, s.transfer_duration) for s in steps])


def body_path_length(start_left: FootPose, start_right: FootPose,
                     steps: Sequence[Footstep]) -> float:
    """Length [m] of the path of the feet centre, step by step."""
    feet = {"l": start_left, "r": start_right}
    previous = ((start_left.x + start_right.x) / 2, (start_left.y + start_right.y) / 2)
    length = 0.0
    for step in steps:
        feet[step.side] = step.pose
        centre = ((feet["l"].x + feet["r"].x) / 2, (feet["l"].y + feet["r"].y) / 2)
        length += math.hypot(centre[0] - previous[0], centre[1] - previous[1])
        previous = centre
    return length
