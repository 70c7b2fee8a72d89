"""Shared helpers: maps, an independent checker of returned plans, and a brute-force
uniform-cost search over a problem's successors.

The checker does not use the planner's geometry code: it samples each sole rectangle on a 2 mm
grid and looks the samples up in the occupancy grid, and it tests the step-range polygon with
half-planes of its own.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest

from nao_footstep_planner.params import PlannerParams
from nao_footstep_planner.planner import START_KEYS, FootPose, PlanResult
from nao_footstep_planner.search import GOAL

SAMPLE = 0.002  # m between sole samples


def sole_samples(step: FootPose, params: PlannerParams, margin: float = 0.0) -> np.ndarray:
    """Points (N, 2) covering the sole rectangle (grown by margin) of a step, map frame."""
    f = params.foot
    y0, y1 = (-f.y_inner, f.y_outer) if step.side == 0 else (-f.y_outer, f.y_inner)
    u = np.arange(f.x_back - margin, f.x_front + margin + 1e-9, SAMPLE)
    v = np.arange(y0 - margin, y1 + margin + 1e-9, SAMPLE)
    uu, vv = np.meshgrid(u, v)
    c, s = math.cos(step.theta), math.sin(step.theta)
    return np.column_stack([step.x + c * uu.ravel() - s * vv.ravel(),
                            step.y + s * uu.ravel() + c * vv.ravel()])


def occupied_at(grid: np.ndarray, resolution: float, origin: tuple[float, float],
                points: np.ndarray) -> np.ndarray:
    """Per point: True if its cell is occupied (>= 50), unknown or off the grid."""
    cols = np.floor((points[:, 0] - origin[0]) / resolution).astype(int)
    rows = np.floor((points[:, 1] - origin[1]) / resolution).astype(int)
    inside = (rows >= 0) & (rows < grid.shape[0]) & (cols >= 0) & (cols < grid.shape[1])
    out = np.ones(len(points), bool)
    values = grid[rows[inside], cols[inside]]
    out[inside] = (values >= 50) | (values < 0)
    return out


def step_in_range(step: tuple[float, float, float], swing_side: int,
                  params: PlannerParams) -> bool:
    """Half-plane test of (dx, |dy|) against the polygon, and the yaw range (own code)."""
    rp = params.reachability
    sign = 1 if swing_side == 0 else -1
    px, py = list(rp.polygon_x), list(rp.polygon_y)
    x, y, t = step[0], sign * step[1], sign * step[2]
    for i in range(len(px)):
        ax, ay, bx, by = px[i], py[i], px[(i + 1) % len(px)], py[(i + 1) % len(px)]
        if (bx - ax) * (y - ay) - (by - ay) * (x - ax) < -1e-9:
            return False
    return rp.theta_min - 1e-9 <= t <= rp.theta_max + 1e-9


def relative(stance: FootPose, step: FootPose) -> tuple[float, float, float]:
    c, s = math.cos(stance.theta), math.sin(stance.theta)
    ex, ey = step.x - stance.x, step.y - stance.y
    dt = (step.theta - stance.theta + math.pi) % (2 * math.pi) - math.pi
    return c * ex + s * ey, -s * ex + c * ey, dt


def check_plan(result: PlanResult, params: PlannerParams, grid: np.ndarray | None = None,
               resolution: float = 0.01, origin: tuple[float, float] = (0.0, 0.0)) -> None:
    """Assert: feet alternate, every step is in the step range, every sole is collision-free."""
    assert result.success, result.message
    feet = {0: result.start_left, 1: result.start_right}
    previous_side = None
    for i, step in enumerate(result.steps):
        assert step.side != previous_side, f"step {i}: the same foot moves twice"
        previous_side = step.side
        rel = relative(feet[1 - step.side], step)
        assert step_in_range(rel, step.side, params), f"step {i} {rel} is out of range"
        if grid is not None:
            points = sole_samples(step, params)
            hits = occupied_at(grid, resolution, origin, points)
            assert not hits.any(), f"step {i} at {step} touches {hits.sum()} occupied samples"
        feet[step.side] = step


@pytest.fixture
def plan_checker():
    return check_plan


def uniform_cost_search(problem, mask: np.ndarray | None = None) -> tuple[float, list[int]]:
    """(optimal cost, an optimal key path ending in GOAL) by uniform-cost search over the
    problem's successor function, no heuristic. With a ``mask`` (a bool per lattice
    ``key // 2``), beyond the start stances' successors only the states it marks."""
    dist = {k: 0.0 for k in START_KEYS.values()}
    parent: dict[int, int] = {}
    heap = [(0.0, k) for k in START_KEYS.values()]
    done = set()
    while heap:
        d, s = heapq.heappop(heap)
        if s in done:
            continue
        if s == GOAL:
            path = [GOAL]
            while path[-1] in parent:
                path.append(parent[path[-1]])
            return d, path[::-1]
        done.add(s)
        for s2, c in problem.successors(s):
            if mask is not None and s >= 0 and s2 != GOAL and not mask[s2 >> 1]:
                continue
            if d + c < dist.get(s2, math.inf):
                dist[s2] = d + c
                parent[s2] = s
                heapq.heappush(heap, (d + c, s2))
    return math.inf, []


@pytest.fixture(scope="session")
def brute_force():
    return uniform_cost_search
