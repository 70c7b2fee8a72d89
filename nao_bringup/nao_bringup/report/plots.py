"""PNG plots of a walk with matplotlib's Agg canvas (no display, no pyplot state).

* :func:`plot_path`: x-y view, equal axes: the planned footprints and body path, the
  ground-truth torso path and the leg-odometry torso path (optionally the world's obstacles
  and the goals of gotos);
* :func:`plot_zmp_com`: ZMP reference, measured ZMP (CoP) and CoM against time, x and y,
  single-support phases shaded.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from nao_bringup.report.tracks import PHASE_SINGLE_SUPPORT, Track, WalkingTrace

FOOT_COLORS = {"l": "tab:blue", "r": "tab:red"}
DPI = 100
VIEW_MARGIN = 0.5  # m around the paths when obstacles are drawn (they may reach far beyond)
GOAL_ARROW = 0.15  # m, length of the heading arrow of a goal


def _save(figure: Figure, path: Path) -> Path:
    FigureCanvasAgg(figure)
    figure.savefig(path, dpi=DPI)
    return path


def plot_path(path: str | Path, footprints: Sequence[tuple[str, np.ndarray]],
              planned: np.ndarray, truth: Track, odometry: Track, title: str = "",
              frame: str = "odom", obstacles: Sequence[np.ndarray] = (),
              goals: Sequence[tuple[float, float, float]] = ()) -> Path:
    """Write the x-y plot to ``path``; everything is given in ``frame``.

    Args:
        footprints: (side ``"l"``/``"r"``, (4, 2) sole corners [m]) of each planned step.
        planned: (k, 2) planned body path [m] (between the feet, step by step).
        truth: ground-truth torso path (already in the plan's frame).
        odometry: leg-odometry torso path.
        obstacles: (m, 2) outlines [m] of obstacles, drawn filled; the view then keeps to the
            paths (plus a margin).
        goals: goal poses (x, y [m], yaw [rad]) drawn as arrows.
    """
    figure = Figure(figsize=(7.0, 7.0))
    ax = figure.add_subplot()
    for i, outline in enumerate(obstacles):
        ax.add_patch(Polygon(outline, closed=True, facecolor="0.75", edgecolor="0.45", lw=0.6,
                             label="obstacles" if i == 0 else None))
    for side, corners in footprints:
        ax.add_patch(Polygon(corners, closed=True, fill=False, lw=0.6,
                             edgecolor=FOOT_COLORS.get(side, "grey"), alpha=0.6))
    for side, color in FOOT_COLORS.items():  # legend entries for the footprints
        ax.plot([], [], color=color, lw=0.8, label=f"planned {'left' if side == 'l' else 'right'}"
                " footsteps")
    if len(planned):
        ax.plot(planned[:, 0], planned[:, 1], "k--", lw=1.2, label="planned path")
        ax.plot(*planned[-1], "k*", ms=12, label="plan end")
    if len(truth):
        ax.plot(truth.xy[:, 0], truth.xy[:, 1], color="tab:green", lw=3.0, alpha=0.6,
                label="ground truth (torso)")
    if len(odometry):  # thin, on top: where the two agree, the green shows on both sides
        ax.plot(odometry.xy[:, 0], odometry.xy[:, 1], color="tab:orange", lw=0.9,
                label="leg odometry (torso)")
    if len(truth):
        ax.plot(*truth.xy[0], "o", color="tab:green", ms=6)
    for i, (x, y, yaw) in enumerate(goals):
        ax.annotate("", xy=(x + GOAL_ARROW * np.cos(yaw), y + GOAL_ARROW * np.sin(yaw)),
                    xytext=(x, y), arrowprops={"arrowstyle": "->", "color": "tab:purple",
                                               "lw": 1.5})
        ax.plot(x, y, "o", mfc="none", color="tab:purple", ms=9,
                label="goals" if i == 0 else None)
    if len(obstacles):
        _keep_view_on(ax, [planned, truth.xy, odometry.xy,
                           np.array([g[:2] for g in goals]).reshape(-1, 2),
                           *[c for _, c in footprints]])
    else:
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"x [m] ({frame})")
    ax.set_ylabel(f"y [m] ({frame})")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title or "path walked")
    figure.tight_layout()
    return _save(figure, Path(path))


def _keep_view_on(ax, arrays: Sequence[np.ndarray]) -> None:
    """A square view (equal axes) on the points of ``arrays``, plus a margin."""
    ax.set_aspect("equal", adjustable="box")
    points = np.vstack([np.asarray(a, dtype=float).reshape(-1, 2) for a in arrays])
    if not len(points):
        return
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = (low + high) / 2, float(np.max(high - low)) / 2 + VIEW_MARGIN
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)


def _shade_single_support(ax, walking: WalkingTrace) -> None:
    single = walking.phase == PHASE_SINGLE_SUPPORT
    edges = np.flatnonzero(np.diff(single.astype(int)))
    starts = [0] if len(single) and single[0] else []
    starts += [i + 1 for i in edges if single[i + 1]]
    for start in starts:
        stop = start
        while stop + 1 < len(single) and single[stop + 1]:
            stop += 1
        ax.axvspan(walking.t[start], walking.t[stop], color="0.9", lw=0)


def plot_zmp_com(path: str | Path, walking: WalkingTrace, title: str = "") -> Path:
    """Write ZMP reference / measured ZMP / CoM against time (x above, y below) to ``path``."""
    figure = Figure(figsize=(10.0, 6.0))
    axes = figure.subplots(2, 1, sharex=True)
    for i, (ax, axis) in enumerate(zip(axes, "xy", strict=True)):
        _shade_single_support(ax, walking)
        ax.plot(walking.t, walking.zmp_reference[:, i], color="k", lw=1.0, label="ZMP reference")
        ax.plot(walking.t, walking.zmp_measured[:, i], color="tab:red", lw=0.7, alpha=0.8,
                label="ZMP measured (CoP)")
        ax.plot(walking.t, walking.com[:, i], color="tab:blue", lw=1.2, label="CoM")
        ax.set_ylabel(f"{axis} [m] (odom)")
        ax.grid(True, lw=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("sim time [s] (shaded: single support)")
    axes[0].set_title(title or "ZMP and CoM")
    figure.tight_layout()
    return _save(figure, Path(path))
