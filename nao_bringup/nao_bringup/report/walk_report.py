"""The walk part of a mission report: numbers and plots from the plans and the bag data."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from nao_bringup.mission_course import feet_pose
from nao_bringup.mission_file import WalkPlan, WalkResult
from nao_bringup.report.plots import plot_path, plot_zmp_com
from nao_bringup.report.tracks import RunData
from nao_bringup.report.walk_analysis import align, walk_metrics
from nao_walking.footsteps import sole_rectangle

PATH_PLOT = "path.png"
ZMP_PLOT = "zmp_com.png"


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


def write_walk_plots(run_dir: Path, walks: Sequence[WalkResult], data: RunData,
                     title: str = "") -> list[str]:
    """``path.png`` and ``zmp_com.png`` in ``run_dir``; returns the names written."""
    if not walks:
        return []
    footprints: list[tuple[str, np.ndarray]] = []
    paths = []
    for walk in walks:
        marks, path = planned_geometry(walk.plan)
        footprints += marks
        paths.append(path)
    truth = data.truth
    if len(truth) and len(data.odometry):
        truth = align(truth, data.odometry, walks[0].start_time)
    written = []
    start = walks[0].start_time
    plot_path(run_dir / PATH_PLOT, footprints, np.vstack(paths), truth.between(start),
              data.odometry.between(start), title)
    written.append(PATH_PLOT)
    if len(data.walking):
        plot_zmp_com(run_dir / ZMP_PLOT, data.walking, title)
        written.append(ZMP_PLOT)
    return written

