"""Time series of a run as numpy arrays: body poses on the ground and walking-controller state.

Times are sim time [s]; poses are x, y [m] and yaw [rad] of the torso (``base_link``) in the
frame of the source topic (``/ground_truth/odom``: the world, ``/odom``: leg odometry).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PHASE_STANDING = 0  # nao_msgs/WalkingState phases
PHASE_DOUBLE_SUPPORT = 1
PHASE_SINGLE_SUPPORT = 2
PHASE_STOPPING = 3
PHASE_FALLEN = 4


@dataclass(frozen=True)
class Track:
    """Planar poses against time: ``t`` (n,), ``xy`` (n, 2), ``yaw`` (n,)."""

    t: np.ndarray
    xy: np.ndarray
    yaw: np.ndarray

    @staticmethod
    def empty() -> Track:
        return Track(np.zeros(0), np.zeros((0, 2)), np.zeros(0))

    def __len__(self) -> int:
        return len(self.t)

    def between(self, start: float, end: float = math.inf) -> Track:
        """The samples with ``start <= t <= end``."""
        keep = (self.t >= start) & (self.t <= end)
        return Track(self.t[keep], self.xy[keep], self.yaw[keep])

    def at(self, time: float) -> tuple[np.ndarray, float]:
        """(xy, yaw) of the last sample at or before ``time`` (the first one if none)."""
        i = max(int(np.searchsorted(self.t, time, side="right")) - 1, 0)
        return self.xy[i], float(self.yaw[i])


@dataclass(frozen=True)
class WalkingTrace:
    """``/walking/state`` against time: ``phase`` and ``support`` (n,) as in
    ``nao_msgs/WalkingState``; ``zmp_reference``, ``zmp_measured`` (n, 2) and ``com`` (n, 3)
    in the walking (odom) frame [m]."""

    t: np.ndarray
    phase: np.ndarray
    support: np.ndarray
    zmp_reference: np.ndarray
    zmp_measured: np.ndarray
    com: np.ndarray

    @staticmethod
    def empty() -> WalkingTrace:
        return WalkingTrace(np.zeros(0), np.zeros(0, int), np.zeros(0, int), np.zeros((0, 2)),
                            np.zeros((0, 2)), np.zeros((0, 3)))

    def __len__(self) -> int:
        return len(self.t)

    def between(self, start: float, end: float = math.inf) -> WalkingTrace:
        keep = (self.t >= start) & (self.t <= end)
        return WalkingTrace(self.t[keep], self.phase[keep], self.support[keep],
                            self.zmp_reference[keep], self.zmp_measured[keep], self.com[keep])


@dataclass(frozen=True)
class RunData:
    """What the walk report needs from a run."""

    truth: Track  # /ground_truth/odom
    odometry: Track  # /odom (leg odometry)
    walking: WalkingTrace  # /walking/state


def yaw_from_quaternion(w: float, x: float, y: float, z: float) -> float:
    """Heading [rad] of a rotation (z-y-x Euler yaw)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
