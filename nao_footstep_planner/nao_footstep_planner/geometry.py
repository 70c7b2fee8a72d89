"""Planar geometry of feet: sole rectangles, convex polygons, separation tests, angles.

Sides follow nao_msgs/Footstep: ``LEFT = 0``, ``RIGHT = 1``. Poses are (x [m], y [m], θ [rad]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nao_footstep_planner.params import FootParams

LEFT, RIGHT = 0, 1


def side_sign(side: int) -> int:
    """+1 for the left foot, -1 for the right foot (the sign of its lateral offsets)."""
    return 1 if side == LEFT else -1


def wrap(angle: float | np.ndarray) -> float | np.ndarray:
    """Angle [rad] wrapped to [-π, π)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def relative_pose(stance: tuple[float, float, float],
                  target: tuple[float, float, float]) -> tuple[float, float, float]:
    """``target`` expressed in the frame of ``stance`` (dx, dy, dθ)."""
    c, s = math.cos(stance[2]), math.sin(stance[2])
    ex, ey = target[0] - stance[0], target[1] - stance[1]
    return c * ex + s * ey, -s * ex + c * ey, wrap(target[2] - stance[2])


def compose(pose: tuple[float, float, float],
            step: tuple[float, float, float]) -> tuple[float, float, float]:
    """``step`` (in ``pose``'s frame) applied to ``pose``."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return (pose[0] + c * step[0] - s * step[1], pose[1] + s * step[0] + c * step[1],
            wrap(pose[2] + step[2]))


@dataclass(frozen=True)
class FootShape:
    """The sole rectangle of each foot, optionally grown by ``margin`` [m] on every side."""

    x_back: float
    x_front: float
    y_inner: float
    y_outer: float

    @classmethod
    def from_params(cls, params: FootParams, margin: float = 0.0) -> FootShape:
        return cls(params.x_back - margin, params.x_front + margin, params.y_inner + margin,
                   params.y_outer + margin)

    def y_range(self, side: int) -> tuple[float, float]:
        """Lateral extent [m] in the sole frame of ``side``."""
        return (-self.y_inner, self.y_outer) if side == LEFT else (-self.y_outer, self.y_inner)

    def local_corners(self, side: int) -> np.ndarray:
        """Corners (4, 2) in the sole frame, counter-clockwise."""
        y0, y1 = self.y_range(side)
        return np.array([[self.x_back, y0], [self.x_front, y0], [self.x_front, y1],
                         [self.x_back, y1]])

    def corners(self, pose: tuple[float, float, float], side: int) -> np.ndarray:
        """Corners (4, 2) of the sole at ``pose``, counter-clockwise."""
        c, s = math.cos(pose[2]), math.sin(pose[2])
        local = self.local_corners(side)
        return np.column_stack([pose[0] + c * local[:, 0] - s * local[:, 1],
                                pose[1] + s * local[:, 0] + c * local[:, 1]])

    def centre_offset(self, side: int) -> tuple[float, float]:
        """Rectangle centre in the sole frame [m]."""
        y0, y1 = self.y_range(side)
        return 0.5 * (self.x_back + self.x_front), 0.5 * (y0 + y1)

    @property
    def half_extents(self) -> tuple[float, float]:
        return 0.5 * (self.x_front - self.x_back), 0.5 * (self.y_inner + self.y_outer)

    @property
    def circumradius(self) -> float:
        return math.hypot(*self.half_extents)

    @property
    def inradius(self) -> float:
        return min(self.half_extents)


def convex_signed_distances(polygon: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Per point (M, 2), the minimum over the edges of a counter-clockwise convex polygon
    (N, 2) of the signed distance to the edge line (>= 0 inside) [m]."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.column_stack([-edges[:, 1], edges[:, 0]])
    normals /= np.hypot(normals[:, :1], normals[:, 1:])
    offsets = points[:, None, :] - polygon[None, :, :]
    return np.min(offsets[..., 0] * normals[:, 0] + offsets[..., 1] * normals[:, 1], axis=1)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (monotone chain) of points (M, 2)."""
    return np.array(hull_chain(np.round(points, 12).tolist()))


def hull_chain(points: list[list[float]]) -> list[tuple[float, float]]:
    """Counter-clockwise convex hull vertices of points given as [x, y] lists (collinear and
    repeated points dropped); fewer than three distinct points are returned as they are."""
    pts = sorted(set(map(tuple, points)))
    if len(pts) < 3:
        return pts

    def half(sequence):
        chain: list[tuple[float, float]] = []
        for p in sequence:
            px, py = p
            while len(chain) >= 2:
                (ax, ay), (bx, by) = chain[-2], chain[-1]
                if (bx - ax) * (py - ay) - (by - ay) * (px - ax) > 0:
                    break
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(reversed(pts))
    return lower[:-1] + upper[:-1]


def rectangles_apart(a: np.ndarray, b: np.ndarray, gap: float) -> np.ndarray:
    """Separating-axis test for batches of rectangles: ``a`` and ``b`` are corners (..., 4, 2);
    True where some edge axis separates them by at least ``gap`` [m]."""
    a, b = np.broadcast_arrays(a, b)
    apart = np.zeros(a.shape[:-2], bool)
    for rect in (a, b):
        for k in (0, 1):
            axis = rect[..., k + 1, :] - rect[..., k, :]
            axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
            pa = np.einsum("...ck,...k->...c", a, axis)
            pb = np.einsum("...ck,...k->...c", b, axis)
            separation = np.maximum(pb.min(-1) - pa.max(-1), pa.min(-1) - pb.max(-1))
            apart |= separation >= gap
    return apart
