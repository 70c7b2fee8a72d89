"""The reachability map: which steps (dx, dy, dθ) of the swing sole relative to the stance
sole are feasible.

A step is feasible when (dx, |dy|) lies in the convex step-range polygon (the maximal
displacement of the swing foot), the yaw change lies in [theta_min, theta_max] (signs for the
left foot; the right foot mirrors), and the two sole rectangles stay ``foot_clearance`` apart
(no crossing or touching feet). :mod:`nao_footstep_planner.lattice` discretizes this set for
every stance orientation.
"""

from __future__ import annotations

import math

import numpy as np

from nao_footstep_planner.geometry import (
    RIGHT,
    FootShape,
    convex_signed_distances,
    rectangles_apart,
    side_sign,
)
from nao_footstep_planner.params import FootParams, ReachabilityParams

EPS = 1e-9


def batch_corners(shape: FootShape, x: np.ndarray, y: np.ndarray, theta: np.ndarray,
                  side: int) -> np.ndarray:
    """Sole corners (N, 4, 2) for N poses."""
    local = shape.local_corners(side)
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    return np.stack([x[:, None] + c * local[:, 0] - s * local[:, 1],
                     y[:, None] + s * local[:, 0] + c * local[:, 1]], axis=-1)


class Reachability:
    """Feasibility of single steps, in continuous coordinates."""

    def __init__(self, params: ReachabilityParams, foot: FootParams) -> None:
        polygon = np.column_stack([params.polygon_x, params.polygon_y]).astype(float)
        area = 0.5 * np.sum(polygon[:, 0] * np.roll(polygon[:, 1], -1)
                            - np.roll(polygon[:, 0], -1) * polygon[:, 1])
        self.polygon = polygon if area > 0 else polygon[::-1]
        self.theta_min, self.theta_max = params.theta_min, params.theta_max
        self.clearance = params.foot_clearance
        self.shape = FootShape.from_params(foot)
        self.max_reach = float(np.max(np.linalg.norm(self.polygon, axis=1)))
        self._stance = self.shape.corners((0.0, 0.0, 0.0), RIGHT)[None]
        edges = np.roll(self.polygon, -1, axis=0) - self.polygon
        normals = np.column_stack([-edges[:, 1], edges[:, 0]])
        normals /= np.hypot(normals[:, :1], normals[:, 1:])
        self._edges = [tuple(v) + tuple(n) for v, n in zip(self.polygon.tolist(),
                                                            normals.tolist(), strict=True)]

    def feasible(self, dx: np.ndarray, dy: np.ndarray, dtheta: np.ndarray,
                 swing_side: int) -> np.ndarray:
        """Mask of the feasible steps among arrays of (dx, dy, dθ) of the ``swing_side`` foot."""
        dx, dy, dtheta = (np.atleast_1d(np.asarray(v, float)) for v in (dx, dy, dtheta))
        sign = side_sign(swing_side)
        cy, ct = sign * dy, sign * dtheta
        inside = convex_signed_distances(self.polygon, np.column_stack([dx, cy])) >= -EPS
        inside &= (ct >= self.theta_min - EPS) & (ct <= self.theta_max + EPS)
        if inside.any():
            idx = np.flatnonzero(inside)
            swing = batch_corners(self.shape, dx[idx], cy[idx], ct[idx], 1 - RIGHT)
            inside[idx] = rectangles_apart(swing, self._stance, self.clearance - EPS)
        return inside

    def is_feasible(self, step: tuple[float, float, float], swing_side: int) -> bool:
        """One step (dx, dy, dθ) of the ``swing_side`` foot (the polygon and yaw tests of
        :meth:`feasible` in plain Python first: most single queries fail them)."""
        sign = side_sign(swing_side)
        x, y, t = step[0], sign * step[1], sign * step[2]
        for vx, vy, nx, ny in self._edges:
            if (x - vx) * nx + (y - vy) * ny < -EPS:
                return False
        if not self.theta_min - EPS <= t <= self.theta_max + EPS:
            return False
        return bool(self.feasible(step[0], step[1], step[2], swing_side)[0])

    def excess(self, step: tuple[float, float, float], swing_side: int) -> tuple[float, float]:
        """How far a step (dx, dy, dθ) of the ``swing_side`` foot lies outside the step range:
        (metres beyond the polygon's edge lines, the largest violation: at most the distance to
        the polygon, less near its vertices; radians outside [theta_min, theta_max]); (0, 0)
        inside."""
        sign = side_sign(swing_side)
        point = np.array([[step[0], sign * step[1]]])
        outside = max(0.0, -float(convex_signed_distances(self.polygon, point)[0]))
        t = sign * step[2]
        return outside, max(0.0, self.theta_min - t, t - self.theta_max)

    def step_cost(self, step: tuple[float, float, float], step_cost: float) -> float:
        return math.hypot(step[0], step[1]) + step_cost
