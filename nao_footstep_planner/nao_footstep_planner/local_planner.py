"""The local planner: aborting A* toward an intermediate goal on a global path (seed:
"only compute an optimal path to an intermediate goal on a global path"; Missura & Bennewitz:
"abort A* search at 50 Hz").

Each cycle takes the current feet and a global path (2D points, e.g. the feet centres of a
global footstep plan), picks the point ``lookahead`` metres further along the path than the
point nearest to the robot as the intermediate goal (yaw: the path direction there, or the
final yaw at the end), and runs one A* pass (inflation ``epsilon``) with a hard time budget.
If the budget runs out first, the plan is the path to the expanded state closest to the goal
(smallest h), so every cycle returns steps within its budget. The default heuristic is the
obstacle-aware 2D Dijkstra one (its coarse graph is built once per map, each cycle only runs
the 2D search to its goal): with it a cycle reaches a goal 0.8 m ahead in tens of expansions,
where the obstacle-blind RTR heuristic needed thousands (``docs/performance.md``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from nao_footstep_planner.planner import (
    START_KEYS,
    FootPose,
    FootstepPlanner,
    PlanRequest,
    RequestError,
)
from nao_footstep_planner.search import GOAL, anytime_search, gc_paused

Pose = tuple[float, float, float]
BACK_OFF = 0.1  # m: how far the intermediate goal moves back when its feet would collide
# expansions before the budget applies: a cycle whose set-up used up its budget still returns
# its first steps (0.2-1.6 ms of Python expansions)
MIN_EXPANSIONS = 16


@dataclass
class LocalPlan:
    success: bool
    message: str = ""
    steps: list[FootPose] = field(default_factory=list)  # map frame
    goal: Pose | None = None  # the intermediate goal (feet centre)
    reached_goal: bool = False  # False: aborted, steps lead toward the goal
    expansions: int = 0
    time: float = 0.0  # s, the whole cycle


def intermediate_goal(path: np.ndarray, position: tuple[float, float], lookahead: float,
                      final_yaw: float | None = None) -> Pose:
    """The point ``lookahead`` [m] along ``path`` (N, 2) beyond the point nearest to
    ``position``; yaw along the path (``final_yaw`` at the end, if given). Raises ValueError
    for a path that is not (N >= 1, 2) finite points."""
    path = np.asarray(path, float)
    if path.ndim != 2 or path.shape[1] != 2 or not len(path) or not np.isfinite(path).all():
        raise ValueError(f"a global path is N >= 1 finite (x, y) points, got shape "
                         f"{path.shape}")
    if len(path) == 1:
        return float(path[0, 0]), float(path[0, 1]), final_yaw or 0.0
    nearest = int(np.argmin(np.hypot(path[:, 0] - position[0], path[:, 1] - position[1])))
    remaining = lookahead
    for i in range(nearest, len(path) - 1):
        segment = path[i + 1] - path[i]
        length = float(np.hypot(*segment))
        yaw = math.atan2(segment[1], segment[0]) if length > 1e-9 else 0.0
        if length >= remaining:
            point = path[i] + segment * (remaining / length)
            return float(point[0]), float(point[1]), yaw
        remaining -= length
    last = path[-1] - path[-2]
    yaw = final_yaw if final_yaw is not None else math.atan2(last[1], last[0])
    return float(path[-1, 0]), float(path[-1, 1]), yaw


class LocalPlanner:
    """Aborting A* cycles on a :class:`FootstepPlanner`'s maps and lattice."""

    def __init__(self, planner: FootstepPlanner) -> None:
        self.planner = planner
        self.params = planner.params.local

    def plan(self, start_left: Pose, start_right: Pose, path: np.ndarray,
             final_yaw: float | None = None, budget: float | None = None) -> LocalPlan:
        """One cycle: steps from the current soles toward the intermediate goal, within
        ``budget`` [s] (default ``local.budget``). If the feet at the intermediate goal would
        collide, the goal moves back along the path in ``BACK_OFF`` steps."""
        with gc_paused():
            return self._plan(start_left, start_right, path, final_yaw, budget)

    def _plan(self, start_left: Pose, start_right: Pose, path: np.ndarray,
              final_yaw: float | None, budget: float | None) -> LocalPlan:
        started = time.perf_counter()
        budget = self.params.budget if budget is None else budget
        centre = (0.5 * (start_left[0] + start_right[0]), 0.5 * (start_left[1] + start_right[1]))
        lookahead = self.params.lookahead
        while True:
            try:
                goal = intermediate_goal(path, centre, lookahead, final_yaw)
            except ValueError as error:
                return LocalPlan(False, str(error), time=time.perf_counter() - started)
            if lookahead >= 2 * BACK_OFF and not self._goal_free(goal):
                lookahead -= BACK_OFF  # only the goal soles' checks, not a whole set-up
                continue
            request = PlanRequest(start_left, start_right, goal, planner="weighted_astar",
                                  initial_epsilon=self.params.epsilon,
                                  heuristic=self.params.heuristic)
            try:
                problem, settings = self.planner.prepare(request)
                break
            except RequestError as error:
                lookahead -= BACK_OFF
                if (not str(error).startswith("goal") or lookahead < BACK_OFF
                        or time.perf_counter() - started > 0.5 * budget):
                    return LocalPlan(False, str(error), goal=goal,
                                     time=time.perf_counter() - started)
        remaining = max(0.0, budget - (time.perf_counter() - started))
        search = anytime_search(problem, list(START_KEYS.values()),
                                initial_epsilon=self.params.epsilon,
                                final_epsilon=self.params.epsilon, time_limit=remaining,
                                keep_best=True, min_expansions=MIN_EXPANSIONS)
        solution = search.solution
        path_keys = solution.path if solution else search.best_path
        if len(path_keys or ()) < 2:  # none, or only a start stance
            message = ("no step possible from the current feet" if search.stop_reason ==
                       "exhausted" else f"no step nearer to the intermediate goal within the "
                       f"budget ({search.expansions} states expanded)")
            return LocalPlan(False, message, goal=goal,
                             expansions=search.expansions, time=time.perf_counter() - started)
        terrain = problem.terrain
        poses = problem.path_poses(path_keys)
        steps = [replace(p, **dict(zip(("x", "y", "theta"), terrain.to_map(p.pose),
                                       strict=True))) for p in poses[1:]]
        return LocalPlan(True, "", steps, goal, reached_goal=path_keys[-1] == GOAL,
                         expansions=search.expansions, time=time.perf_counter() - started)

    def _goal_free(self, goal: Pose) -> bool:
        """Whether both goal soles of the feet-centre pose ``goal`` can be put down (False
        also without a map: the request's set-up then names the reason)."""
        try:
            return self.planner.goal_stance_free(goal)
        except RequestError:
            return False
