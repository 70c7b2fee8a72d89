"""The walk part of a mission report: numbers and plots from the plans and the bag data.

Plans (walks and gotos alike) are kept in ``odom``. A mission with gotos is plotted in the
gotos' frame (``map``): the plans and the leg odometry are moved there by the static pose of
``odom`` in it, the ground truth is drawn as it is (the world frame is the map frame: the
shipped maps are made from the worlds), with the world's obstacles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from nao_bringup.mission_course import feet_pose
from nao_bringup.mission_file import WalkPlan, WalkResult
from nao_bringup.report.plots import plot_path, plot_zmp_com
from nao_bringup.report.tracks import RunData, Track
from nao_bringup.report.walk_analysis import (
    align,
    compose,
    inverse,
    torso_offset,
    transform_track,
    walk_metrics,
    wrap,
)
from nao_walking.footsteps import sole_rectangle

PATH_PLOT = "path.png"
ZMP_PLOT = "zmp_com.png"
CYLINDER_SIDES = 32  # polygon sides of a cylinder's outline


def planned_geometry(plan: WalkPlan) -> tuple[list[tuple[str, np.ndarray]], np.ndarray]:
    """(footprints, body path): the sole outline of every planned landing, and the body pose
    between the feet at the start and after each step, (k, 2) [m]."""
    feet = {"l": plan.start_left, "r": plan.start_right}
    footprints = [(side, sole_rectangle(side, pose)) for side, pose in feet.items()]
    path = [(plan.start.x, plan.start.y)]
    for step in plan.footsteps:
        feet[step.side] = step.pose
        footprints.append((step.side, sole_rectangle(step.side, step.pose)))
        body = feet_pose(feet["l"], feet["r"])
        path.append((body.x, body.y))
    return footprints, np.array(path)


def measure_walks(walks: Sequence[WalkResult], data: RunData) -> None:
    """Fill in each walk's metrics over its window: from the goal to the next walk's goal (or
    the end of the run, so the final stand settles the end pose)."""
    for i, walk in enumerate(walks):
        end = walks[i + 1].start_time if i + 1 < len(walks) else math.inf
        plan = walk.plan
        walk.metrics = walk_metrics(data.truth, data.odometry, data.walking, walk.start_time,
                                    end, (plan.start.x, plan.start.y, plan.start.yaw),
                                    (plan.end.x, plan.end.y, plan.end.yaw))
        if walk.planning is not None:
            walk.goal_error = goal_error(data.truth, data.odometry, walk.start_time, end,
                                         (plan.step.x, plan.step.y, plan.step.yaw),
                                         (plan.start.x, plan.start.y, plan.start.yaw))


def goal_error(truth: Track, odometry: Track, start: float, end: float, goal: Sequence[float],
               plan_start: Sequence[float]) -> tuple[float, float] | None:
    """(distance [m], |heading error| [rad]) of the feet centre at the end of the window
    ``[start, end]`` from ``goal`` (x, y, yaw in the world = map frame); None without data.

    The goal is a feet centre; ground truth is the torso. The torso's offset from the feet
    centre is taken at the window's start (odometry torso vs the plan's start, ``plan_start``
    in odom, as :func:`~nao_bringup.report.walk_analysis.walk_metrics` does) and removed from
    the final ground-truth torso."""
    window, odom = truth.between(start, end), odometry.between(start, end)
    if not len(window) or not len(odom):
        return None
    xy, yaw = window.at(math.inf)
    feet = compose((float(xy[0]), float(xy[1]), float(yaw)),
                   inverse(torso_offset(odom, plan_start)))
    return float(math.hypot(feet[0] - goal[0], feet[1] - goal[1])), abs(wrap(feet[2] - goal[2]))


def obstacle_outlines(world: str) -> list[np.ndarray]:
    """(m, 2) x-y outlines [m] of the world's geoms (boxes: 4 corners, cylinders: polygons)."""
    from nao_sim.world import WorldError, load_world

    try:
        geoms = load_world(world).geoms
    except WorldError:
        return []
    outlines = []
    for g in geoms:
        if g.type == "cylinder":
            angles = np.linspace(0.0, 2.0 * math.pi, CYLINDER_SIDES, endpoint=False)
            local = g.size[0] * np.column_stack([np.cos(angles), np.sin(angles)])
        else:
            hx, hy = g.size[0], g.size[1]
            local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
        c, s = math.cos(g.yaw), math.sin(g.yaw)
        outlines.append(local @ np.array([[c, s], [-s, c]]) + np.array(g.pos[:2]))
    return outlines


def _moved(points: np.ndarray, pose: Sequence[float]) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.asarray(points, dtype=float) @ np.array([[c, s], [-s, c]]) + np.array(pose[:2])


def write_walk_plots(run_dir: Path, walks: Sequence[WalkResult], data: RunData,
                     title: str = "", world: str | None = None) -> list[str]:
    """``path.png`` and ``zmp_com.png`` in ``run_dir``; returns the names written.

    Without gotos the path is drawn in odom (the ground truth aligned to the leg odometry when
    the first walk starts); with gotos in their frame (map), with the obstacles of ``world``.
    """
    if not walks:
        return []
    gotos = [w for w in walks if w.planning is not None]
    odom_pose = gotos[0].planning.odom_in_frame if gotos else (0.0, 0.0, 0.0)
    footprints: list[tuple[str, np.ndarray]] = []
    paths = []
    for walk in walks:
        marks, path = planned_geometry(walk.plan)
        footprints += [(side, _moved(corners, odom_pose)) for side, corners in marks]
        paths.append(_moved(path, odom_pose))
    truth, odometry = data.truth, data.odometry
    if gotos:
        odometry = transform_track(odometry, odom_pose)
    elif len(truth) and len(odometry):
        truth = align(truth, odometry, walks[0].start_time)
    goals = [compose(odom_pose, (w.plan.target.x, w.plan.target.y, w.plan.target.yaw))
             for w in gotos]
    written = []
    start = walks[0].start_time
    plot_path(run_dir / PATH_PLOT, footprints, np.vstack(paths), truth.between(start),
              odometry.between(start), title,
              frame=gotos[0].planning.frame if gotos else "odom",
              obstacles=obstacle_outlines(world) if gotos and world else (), goals=goals)
    written.append(PATH_PLOT)
    if len(data.walking):
        plot_zmp_com(run_dir / ZMP_PLOT, data.walking, title)
        written.append(ZMP_PLOT)
    return written

