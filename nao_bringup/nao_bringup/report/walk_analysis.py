"""Numbers of one walk from its plan and the recorded tracks (pure numpy).

Frames: the plan and the leg odometry are in ``odom``; the ground truth is in the world. The
ground truth is brought into ``odom`` by the planar transform that makes it agree with the leg
odometry when the walk starts (``align``), so drift is what the odometry gained during the
walk. The torso does not sit exactly between the feet: the planned torso pose is the plan's
body pose (between the feet) composed with the torso's offset from the start body pose at the
start of the walk.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from nao_bringup.report.tracks import (
    PHASE_DOUBLE_SUPPORT,
    PHASE_FALLEN,
    PHASE_SINGLE_SUPPORT,
    Track,
    WalkingTrace,
)

DEFAULT_CYCLE = 0.7  # s, gait cycle (two steps) when the walking state does not tell


def wrap(angle: float) -> float:
    """Angle wrapped to [-pi, pi) [rad]."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def compose(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """Planar pose ``a * b`` for poses (x, y, yaw)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap(a[2] + b[2]))


def inverse(a: Sequence[float]) -> tuple[float, float, float]:
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], wrap(-a[2]))


def transform_track(track: Track, pose: Sequence[float]) -> Track:
    """``track`` with every pose premultiplied by the planar transform ``pose``."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rotation = np.array([[c, -s], [s, c]])
    xy = track.xy @ rotation.T + np.asarray(pose[:2], dtype=float)
    yaw = (track.yaw + pose[2] + math.pi) % (2.0 * math.pi) - math.pi
    return Track(track.t, xy, yaw)


def align(truth: Track, odometry: Track, time: float) -> Track:
    """The ground truth expressed in the odometry frame, both agreeing at ``time``."""
    (txy, tyaw), (oxy, oyaw) = truth.at(time), odometry.at(time)
    world_to_odom = compose((*oxy, oyaw), inverse((*txy, tyaw)))
    return transform_track(truth, world_to_odom)


def gait_cycle(walking: WalkingTrace) -> float:
    """Duration of two steps [s]: twice the median time between single-support starts."""
    single = walking.phase == PHASE_SINGLE_SUPPORT
    starts = walking.t[1:][single[1:] & ~single[:-1]]
    if len(starts) < 3:
        return DEFAULT_CYCLE
    return 2.0 * float(np.median(np.diff(starts)))


def smoothed_path_length(track: Track, window: float) -> float:
    """Length [m] of the x-y path after a centred moving average over ``window`` [s] (the
    torso's sideways sway, one period per gait cycle, averages out)."""
    if len(track) < 2:
        return 0.0
    dt = float(np.median(np.diff(track.t)))
    n = max(int(round(window / dt)) if dt > 0 else 1, 1)
    if len(track) <= n:
        n = 1
    kernel = np.ones(n) / n
    smooth = np.column_stack([np.convolve(track.xy[:, i], kernel, mode="valid")
                              for i in range(2)])
    return float(np.linalg.norm(np.diff(smooth, axis=0), axis=1).sum())


def zmp_rms(walking: WalkingTrace) -> float | None:
    """RMS distance [m] of the measured ZMP (CoP) from the reference while stepping."""
    stepping = np.isin(walking.phase, (PHASE_DOUBLE_SUPPORT, PHASE_SINGLE_SUPPORT))
    if not stepping.any():
        return None
    error = walking.zmp_measured[stepping] - walking.zmp_reference[stepping]
    return float(np.sqrt(np.mean(np.sum(error ** 2, axis=1))))


@dataclass(frozen=True)
class WalkMetrics:
    """What a walk achieved; distances [m], angles [rad], times [s of sim time]."""

    distance: float  # along the ground-truth torso path, sway averaged out
    displacement: float  # ground truth, straight line from start to end
    final_error: float  # ground-truth torso at the end vs the planned torso end pose
    final_yaw_error: float  # |heading error| at the end
    odometry_drift: float  # leg odometry vs ground truth at the end
    walking_time: float  # from the first to the last stepping sample
    zmp_rms: float | None  # measured ZMP vs reference while stepping
    fallen: bool  # the controller reported FALLEN in the window

    @property
    def drift_fraction(self) -> float:
        return self.odometry_drift / self.distance if self.distance > 0 else 0.0


def torso_offset(odometry: Track, plan_start: Sequence[float]) -> tuple[float, float, float]:
    """The torso's pose in the body frame (between the feet) at the start of ``odometry``:
    its first pose relative to ``plan_start`` (x, y, yaw in odom)."""
    return compose(inverse(plan_start), (*odometry.xy[0], float(odometry.yaw[0])))


def walk_metrics(truth: Track, odometry: Track, walking: WalkingTrace, start: float,
                 end: float, plan_start: Sequence[float], plan_end: Sequence[float]
                 ) -> WalkMetrics | None:
    """Metrics over the window ``[start, end]`` (sim time) of a walk whose plan leads the body
    (between the feet) from ``plan_start`` to ``plan_end`` (x, y, yaw in odom).

    Returns None when the window has no ground truth or no odometry.
    """
    truth, odometry = truth.between(start, end), odometry.between(start, end)
    walking = walking.between(start, end)
    if len(truth) < 2 or len(odometry) < 2:
        return None
    t0, t1 = float(odometry.t[0]), float(min(truth.t[-1], odometry.t[-1]))
    aligned = align(truth, odometry, t0)
    planned = compose(plan_end, torso_offset(odometry, plan_start))
    end_xy, end_yaw = aligned.at(t1)
    odom_xy, _ = odometry.at(t1)
    stepping = np.isin(walking.phase, (PHASE_DOUBLE_SUPPORT, PHASE_SINGLE_SUPPORT))
    walking_time = float(walking.t[stepping][-1] - walking.t[stepping][0]) if stepping.any() \
        else 0.0
    return WalkMetrics(
        distance=smoothed_path_length(aligned.between(t0, t1), gait_cycle(walking)),
        displacement=float(np.linalg.norm(end_xy - aligned.xy[0])),
        final_error=float(np.linalg.norm(end_xy - np.asarray(planned[:2]))),
        final_yaw_error=abs(wrap(end_yaw - planned[2])),
        odometry_drift=float(np.linalg.norm(odom_xy - end_xy)),
        walking_time=walking_time,
        zmp_rms=zmp_rms(walking),
        fallen=bool(np.any(walking.phase == PHASE_FALLEN)))
