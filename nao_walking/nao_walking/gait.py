"""Gait schedule: footsteps -> timed support phases -> ZMP reference and foot trajectories.

A walk from standing is the phase sequence::

    DS(start) SS(0) DS(1) SS(1) ... DS(n-1) SS(n-1) DS(stop) | standing

* ``DS`` (double support): both feet on the ground; the ZMP reference moves linearly from the
  previous support point to the next stance foot's ZMP point (``start``: from the point between
  the feet; ``stop``: back to the point between the feet, where it stays).
* ``SS(i)`` (single support of step i): the stance foot (the one not named by step i) carries
  the robot, the ZMP reference rests on its ZMP point, the swing foot follows a
  :class:`~nao_walking.swing.SwingTrajectory` to the step's landing pose.

The ZMP point of a foot is ``zmp_offset`` in its sole frame, with y measured inward (towards
the other foot) so both feet use the same parameter. Steps can be appended while walking
(velocity mode), and steps whose double support has not begun can be replaced.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from nao_walking.footsteps import (
    FootPose,
    Footstep,
    other,
    side_sign,
    sole_center,
    sole_half_extent,
    with_defaults,
    wrap_angle,
)
from nao_walking.support_region import double_support_region
from nao_walking.swing import SwingSample, SwingTrajectory

DOUBLE, SINGLE = "double", "single"


@dataclass
class GaitParams:
    """Timing and shape of the gait (defaults for the simulated NAO)."""

    step_duration: float = 0.3  # s, single support
    transfer_duration: float = 0.02  # s, double support between steps
    start_duration: float = 0.5  # s, first double support (CoM onto the first stance foot)
    stop_duration: float = 0.5  # s, last double support (CoM back between the feet)
    swing_height: float = 0.012  # m, apex of the swing above the higher support
    travel_delay: float = 0.0  # fraction of the swing at each end without travel
    zmp_offset_x: float = 0.015  # m, ZMP point ahead of the sole origin
    zmp_offset_inward: float = 0.0  # m, ZMP point towards the other foot


@dataclass(frozen=True)
class Phase:
    """One support phase.

    Attributes:
        kind: ``"double"`` or ``"single"``.
        start, end: Times [s].
        step_index: The step this phase belongs to (its swing, or the transfer before it);
            -1 for the stop phase.
        support: Stance foot ``"l"``/``"r"`` in single support, ``"both"`` in double support.
        zmp_from, zmp_to: ZMP reference at ``start`` and ``end`` [m].
        left, right: Feet poses at the phase start.
        swing: The swing trajectory (single support only).
    """

    kind: str
    start: float
    end: float
    step_index: int
    support: str
    zmp_from: np.ndarray
    zmp_to: np.ndarray
    left: FootPose
    right: FootPose
    swing: SwingTrajectory | None = None
    swing_side: str = ""

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass(frozen=True)
class FeetSample:
    """Both sole targets at one instant."""

    left: FootPose
    right: FootPose
    swing_side: str  # "" when both feet are down
    swing: SwingSample | None
    phase: Phase | None


@dataclass
class GaitSchedule:
    """Phases of a walk starting at ``start_time`` from feet ``left``/``right``."""

    params: GaitParams
    start_time: float
    left: FootPose
    right: FootPose
    steps: list[Footstep] = field(default_factory=list)
    phases: list[Phase] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._feet_end = {"l": self.left, "r": self.right}
        self._zmp_end = self.center(self.left, self.right)
        self._time_end = self.start_time
        self._boundaries = np.zeros(0)
        initial = list(self.steps)
        self.steps = []
        for step in initial:
            self.append(step)

    # ----- building -------------------------------------------------------------------------

    def zmp_point(self, side: str, pose: FootPose) -> np.ndarray:
        """ZMP reference point [m] of foot ``side`` at ``pose`` (walking frame)."""
        p = self.params
        return pose.transform(np.array([p.zmp_offset_x, -side_sign(side) * p.zmp_offset_inward]))

    def center(self, left: FootPose, right: FootPose) -> np.ndarray:
        """Point between both ZMP points [m]."""
        return 0.5 * (self.zmp_point("l", left) + self.zmp_point("r", right))

    def append(self, step: Footstep) -> None:
        """Add the transfer and the swing of one more step at the end."""
        p = self.params
        step = with_defaults(step, p.swing_height, p.step_duration, p.transfer_duration)
        index = len(self.steps)
        transfer = p.start_duration if index == 0 else step.transfer_duration
        stance = other(step.side)
        feet = dict(self._feet_end)
        target = self.zmp_point(stance, feet[stance])
        t0 = self._time_end
        t1 = t0 + transfer
        t2 = t1 + step.step_duration
        self.phases.append(Phase(DOUBLE, t0, t1, index, "both", self._zmp_end, target,
                                 feet["l"], feet["r"]))
        swing = SwingTrajectory(feet[step.side], step.pose, step.step_duration,
                                step.swing_height, p.travel_delay)
        self.phases.append(Phase(SINGLE, t1, t2, index, stance, target, target, feet["l"],
                                 feet["r"], swing, step.side))
        self.steps.append(step)
        self._feet_end[step.side] = step.pose
        self._zmp_end, self._time_end = target, t2
        self._boundaries = np.array([ph.start for ph in self.phases])

    def truncate(self, keep_steps: int) -> None:
        """Drop steps from index ``keep_steps`` on (only those whose transfer has not begun;
        the caller checks with :meth:`first_replaceable_step`)."""
        if keep_steps >= len(self.steps):
            return
        self.steps = self.steps[:keep_steps]
        self.phases = [ph for ph in self.phases if ph.step_index < keep_steps]
        self._feet_end = self._feet_after(keep_steps)
        if self.phases:
            self._zmp_end, self._time_end = self.phases[-1].zmp_to, self.phases[-1].end
        else:
            self._zmp_end, self._time_end = self.center(self.left, self.right), self.start_time
        self._boundaries = np.array([ph.start for ph in self.phases])

    def delay(self, now: float, seconds: float) -> None:
        """Hold the current phase ``seconds`` longer and shift everything after it (the swing
        foot waits on its landing pose; the ZMP reference waits on the stance foot)."""
        if seconds <= 0.0:
            return
        shifted = []
        for ph in self.phases:
            if ph.start > now:
                ph = replace(ph, start=ph.start + seconds, end=ph.end + seconds)
            elif ph.end > now:
                ph = replace(ph, end=ph.end + seconds)
            shifted.append(ph)
        self.phases = shifted
        self._time_end += seconds
        self._boundaries = np.array([ph.start for ph in self.phases])

    def relocate(self, side: str, pose: FootPose, now: float) -> None:
        """Re-anchor the schedule on where foot ``side`` really stands (measured at ``now``).

        The foot's last landing (or its start pose) is replaced by ``pose`` and every step
        whose swing has not begun by ``now`` is rebuilt from it with the same timing (a
        transfer in progress keeps its start and only changes its end point). The landing
        targets of the rebuilt steps stay where they were planned, so a landing error is
        corrected by the next steps instead of accumulating.
        """
        keep = len(self.steps)
        for ph in self.phases:
            if ph.kind == SINGLE and ph.start > now:
                keep = ph.step_index
                break
        rest = self.steps[keep:]
        for j in range(keep - 1, -1, -1):
            if self.steps[j].side == side:
                self.steps[j] = replace(self.steps[j], pose=pose)
                break
        else:
            if side == "l":
                self.left = pose
            else:
                self.right = pose
        self._feet_end[side] = pose
        if rest:
            self.truncate(keep)
            for step in rest:
                self.append(step)
        elif self.phases:
            self._feet_end = self._feet_after(len(self.steps))

    def _feet_after(self, count: int) -> dict[str, FootPose]:
        feet = {"l": self.left, "r": self.right}
        for step in self.steps[:count]:
            feet[step.side] = step.pose
        return feet

    def first_replaceable_step(self, t: float) -> int:
        """Index of the first step whose transfer starts after ``t`` (len(steps) if none)."""
        for ph in self.phases:
            if ph.kind == DOUBLE and ph.start > t:
                return ph.step_index
        return len(self.steps)

    # ----- queries --------------------------------------------------------------------------

    @property
    def end_feet(self) -> tuple[FootPose, FootPose]:
        """Feet poses after the last step."""
        return self._feet_end["l"], self._feet_end["r"]

    @property
    def steps_end_time(self) -> float:
        """End of the last swing [s] (the stop transfer follows)."""
        return self._time_end

    @property
    def end_time(self) -> float:
        """When the stop transfer is over and the robot stands [s]."""
        return self._time_end + (self.params.stop_duration if self.steps else 0.0)

    def phase_at(self, t: float) -> Phase | None:
        """The phase at ``t``; None before the start, and in or after the stop transfer."""
        if not self.phases or t < self.start_time or t >= self._time_end:
            return None
        i = int(np.searchsorted(self._boundaries, t, side="right")) - 1
        return self.phases[max(i, 0)]

    def stopping(self, t: float) -> bool:
        """True during the stop transfer."""
        return bool(self.steps) and self._time_end <= t < self.end_time

    def zmp_reference(self, times: np.ndarray) -> np.ndarray:
        """(len(times), 2) reference ZMP [m] at ``times`` [s] (vectorised)."""
        times = np.asarray(times, dtype=float)
        out = np.empty((len(times), 2))
        if not len(times):
            return out
        first, last = float(times.min()), float(times.max())
        if first < self.start_time:
            out[times < self.start_time] = self.center(self.left, self.right)
        ascending = len(times) < 2 or bool(np.all(times[1:] >= times[:-1]))
        for ph in self._phases_between(first, last):
            if ascending:  # the phase's times are one slice (the controller's windows)
                at = slice(int(np.searchsorted(times, ph.start, side="left")),
                           int(np.searchsorted(times, ph.end, side="left")))
            else:
                at = (times >= ph.start) & (times < ph.end)
            selected = times[at]
            if not len(selected):
                continue
            s = ((selected - ph.start) / ph.duration)[:, None]
            out[at] = ph.zmp_from + s * (ph.zmp_to - ph.zmp_from)
        after = times >= self._time_end
        if after.any():
            final = self.center(*self.end_feet)
            if self.steps and self.params.stop_duration > 0:
                s = np.clip((times[after] - self._time_end) / self.params.stop_duration,
                            0.0, 1.0)[:, None]
                out[after] = self._zmp_end + s * (final - self._zmp_end)
            else:
                out[after] = final
        return out

    def support_regions(self, times: np.ndarray, margin: float
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Support rectangles (centre (n, 2), yaw (n,), half extent (n, 2)) at ``times``.

        Single support: the stance sole rectangle shrunk by ``margin`` [m]. Double support
        (and standing): the largest rectangle along the line between the two sole centres
        inside the convex hull of the two shrunk soles
        (:func:`~nao_walking.support_region.double_support_region`).
        """
        times = np.asarray(times, dtype=float)
        n = len(times)
        center, yaw, half = np.empty((n, 2)), np.empty(n), np.empty((n, 2))
        if not n:
            return center, yaw, half
        sole_half = sole_half_extent()

        def both(left: FootPose, right: FootPose):
            return double_support_region(left, right, margin)

        filled = np.zeros(n, dtype=bool)
        for ph in self._phases_between(float(times.min()), float(times.max())):
            mask = (times >= ph.start) & (times < ph.end)
            if not mask.any():
                continue
            if ph.kind == SINGLE:
                side = ph.support
                pose = ph.left if side == "l" else ph.right
                center[mask] = pose.transform(sole_center(side))
                yaw[mask] = pose.yaw
                half[mask] = np.maximum(sole_half - margin, 1e-3)
            else:
                c, a, e = both(ph.left, ph.right)
                center[mask], yaw[mask], half[mask] = c, a, e
            filled |= mask
        if not filled.all():
            before = ~filled & (times < self.start_time)
            after = ~filled & ~before
            for mask, feet in ((before, (self.left, self.right)), (after, self.end_feet)):
                if mask.any():
                    c, a, e = both(*feet)
                    center[mask], yaw[mask], half[mask] = c, a, e
        return center, yaw, half

    def _phases_between(self, first: float, last: float) -> list[Phase]:
        """Phases overlapping [first, last] (by the sorted phase starts)."""
        if not self.phases or last < self.start_time:
            return []
        lo = max(int(np.searchsorted(self._boundaries, first, side="right")) - 1, 0)
        hi = int(np.searchsorted(self._boundaries, last, side="right"))
        return self.phases[lo:hi]

    def feet_at(self, t: float) -> FeetSample:
        """Sole targets at ``t``: stance feet fixed, the swing foot on its trajectory."""
        phase = self.phase_at(t)
        if phase is None:
            if t < self.start_time or not self.steps:
                return FeetSample(self.left, self.right, "", None, None)
            left, right = self.end_feet
            return FeetSample(left, right, "", None, None)
        if phase.kind == DOUBLE:
            return FeetSample(phase.left, phase.right, "", None, phase)
        sample = phase.swing.sample(t - phase.start)
        pose = FootPose(float(sample.position[0]), float(sample.position[1]), sample.yaw,
                        float(sample.position[2]))
        feet = {"l": phase.left, "r": phase.right, phase.swing_side: pose}
        return FeetSample(feet["l"], feet["r"], phase.swing_side, sample, phase)

    def support_weight_left(self, t: float) -> float:
        """Share of the weight on the left foot [0, 1] implied by the ZMP reference at ``t``.

        Single support: 1 or 0. Double support: the ZMP reference's position along the line
        between the two feet's ZMP points (clipped to [0, 1]).
        """
        phase = self.phase_at(t)
        if phase is not None and phase.kind == SINGLE:
            return 1.0 if phase.support == "l" else 0.0
        feet = self.feet_at(t)
        zl, zr = self.zmp_point("l", feet.left), self.zmp_point("r", feet.right)
        z = self.zmp_reference(np.array([t]))[0]
        axis = zl - zr
        length2 = float(axis @ axis)
        if length2 < 1e-12:
            return 0.5
        return float(min(max((z - zr) @ axis / length2, 0.0), 1.0))


def torso_yaw(left: FootPose, right: FootPose) -> float:
    """Torso yaw [rad] between the feet (mean of the two yaws, wrap-safe)."""
    return wrap_angle(right.yaw + 0.5 * wrap_angle(left.yaw - right.yaw))


def nominal_feet(x: float = 0.0, y: float = 0.0, yaw: float = 0.0,
                 width: float = 0.1) -> tuple[FootPose, FootPose]:
    """Left and right sole poses standing at (x, y, yaw) with ``width`` between them."""
    c, s = math.cos(yaw), math.sin(yaw)
    half = width / 2.0
    return (FootPose(x - s * half, y + c * half, yaw), FootPose(x + s * half, y - c * half, yaw))
