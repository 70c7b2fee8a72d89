r"""Central pattern generator walk: open-loop stepping through the abstract leg interface.

Each leg has a phase :math:`\mu \in [-\pi, \pi)` advancing at :math:`2\pi / T`; the right leg
runs half a cycle behind the left. The seed's patterns drive the abstract leg
(``nao_description.abstract_leg``):

* **leg lifting** (extension added to the stance extension :math:`\eta_0`):
  :math:`\eta(\mu) = a \sin\mu` for :math:`\mu \ge 0` (swing: the leg shortens, the foot lifts),
  :math:`b \sin\mu` for :math:`\mu < 0` (stance: a small push, ``b`` >= 0 lengthens the leg);
* **leg swing** (leg pitch, positive = foot backwards): :math:`\theta(\mu) = c\cos\mu` for
  :math:`\mu \ge 0` (the foot swings forward from ``+c`` to ``-c``),
  :math:`c\,(2(\mu + \pi)/\pi - 1)` for :math:`\mu < 0` (stance: the foot moves back at constant
  speed, pushing the body forward);
* **lateral shift** (added here, both legs): leg roll :math:`d \sin\mu_L`, which moves the
  body over the right foot while the left one swings and back.

The swing amplitude follows the commanded forward speed: during the stance half cycle the
foot sweeps :math:`2 c \ell` (leg length :math:`\ell`), so :math:`c = v T / (4 \ell)`. No
feedback: the walk is what the pattern makes of the dynamics (the comparison the benchmark
draws against the ZMP walk).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nao_description.abstract_leg import AbstractLeg, AbstractLegPose
from nao_description.leg_ik import LegIk
from nao_walking.servo_compensation import MOTOR_NAMES
from nao_walking.whole_body import keyframe_posture


@dataclass
class CpgParams:
    """Shape of the CPG walk."""

    period: float = 0.7  # s per full cycle (two steps)
    lift: float = 0.1  # a: extension added in swing [-]
    push: float = 0.0  # b: extension in stance [-] (sin < 0 there: >0 lengthens the leg)
    lateral: float = 0.12  # d: leg roll amplitude [rad]
    max_swing: float = 0.12  # rad, clip of the swing amplitude c
    ramp: float = 1.0  # s to ramp amplitudes in and out


def lift_pattern(mu: float, a: float, b: float) -> float:
    """Seed leg lifting pattern eta(mu)."""
    return a * math.sin(mu) if mu >= 0.0 else b * math.sin(mu)


def swing_pattern(mu: float, c: float) -> float:
    """Seed leg swing pattern theta(mu) (continuous at mu = 0 and mu = +-pi)."""
    return c * math.cos(mu) if mu >= 0.0 else c * (2.0 * (mu + math.pi) / math.pi - 1.0)


def wrap_phase(mu: float) -> float:
    return (mu + math.pi) % (2.0 * math.pi) - math.pi


class CpgGait:
    """Joint targets of the CPG walk at a time, for a forward speed.

    Args:
        params: Pattern parameters.
        keyframe: Posture giving the stance extension and the arms/head.
    """

    def __init__(self, params: CpgParams | None = None, keyframe: str = "crouch") -> None:
        self.params = params or CpgParams()
        self.leg = AbstractLeg(LegIk().geometry)
        self.base = keyframe_posture(keyframe)
        self.stance = {side: self.leg.from_joints(side, self.base) for side in ("l", "r")}
        # the pattern's extremes must stay legs the abstract leg can make: stance + lift at the
        # swing apex, stance - push at the stance low point (sin = -1)
        for side, stance in self.stance.items():
            extremes = (0.0, self.params.lift, -self.params.push)  # a sin(mu), b sin(mu)
            low, high = stance.extension + min(extremes), stance.extension + max(extremes)
            if not (0.0 <= low and high <= self.leg.max_extension):
                raise ValueError(
                    f"CPG pattern leaves the leg's range on the {side} side: extension "
                    f"{low:.4f} .. {high:.4f} with the '{keyframe}' stance "
                    f"{stance.extension:.4f} (lift {self.params.lift}, push "
                    f"{self.params.push}); the range is [0, {self.leg.max_extension:.4f}]")
        self.leg_length = (1.0 - self.stance["l"].extension) * self.leg.geometry.max_reach
        self._phase = 0.0
        self._amplitude = 0.0  # 0..1 ramp of the whole pattern
        self._time: float | None = None

    def swing_amplitude(self, speed: float) -> float:
        """c [rad] for a forward speed [m/s] (clipped to ``max_swing``)."""
        c = speed * self.params.period / (4.0 * self.leg_length)
        return float(np.clip(c, -self.params.max_swing, self.params.max_swing))

    def targets(self, t: float, speed: float, active: bool) -> dict[str, float]:
        """All joint targets [rad] at time ``t`` [s]; ``active`` False ramps the walk out
        (the phase keeps running until the amplitude is zero, then the robot stands)."""
        p = self.params
        dt = 0.0 if self._time is None else max(t - self._time, 0.0)
        self._time = t
        goal = 1.0 if active else 0.0
        step = dt / p.ramp if p.ramp > 0 else 1.0
        self._amplitude += float(np.clip(goal - self._amplitude, -step, step))
        if self._amplitude > 0.0:
            self._phase = wrap_phase(self._phase + 2.0 * math.pi * dt / p.period)
        else:
            self._phase = 0.0
        k = self._amplitude
        c = self.swing_amplitude(speed) * k
        joints = dict(self.base)
        for side, mu in (("l", self._phase), ("r", wrap_phase(self._phase + math.pi))):
            stance = self.stance[side]
            pose = AbstractLegPose(
                extension=stance.extension + k * lift_pattern(mu, p.lift, p.push),
                leg_roll=stance.leg_roll + k * p.lateral * math.sin(self._phase),
                leg_pitch=stance.leg_pitch + swing_pattern(mu, c),
                leg_yaw=stance.leg_yaw, foot_roll=stance.foot_roll,
                foot_pitch=stance.foot_pitch)
            joints.update(self.leg.to_joints(side, pose))
        return joints

    @property
    def walking(self) -> bool:
        return self._amplitude > 0.0

    def motor_targets(self, joints: dict[str, float]) -> np.ndarray:
        return np.array([joints[n] for n in MOTOR_NAMES])
