"""Posture holding: move smoothly from the measured joint angles to a keyframe, then hold it.

The interpolation is a cosine blend, q(t) = q0 + (q_key - q0) * (1 - cos(pi * s)) / 2 with
s = min(t / duration, 1): zero velocity at both ends, peak speed pi / 2 * |q_key - q0| / duration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np

from nao_description.joints import ACTUATED_JOINT_NAMES
from nao_description.resources import mjcf_path


@dataclass
class PostureParams:
    keyframe: str = "stand"  # MJCF keyframe to hold
    duration: float = 1.0  # s of sim time to reach it
    stiffness: float = 1.0  # NAOqi stiffness in [0, 1] for every joint


@lru_cache(maxsize=8)
def keyframe_targets(name: str) -> np.ndarray:
    """Actuator targets [rad] of an MJCF keyframe, in ``ACTUATED_JOINT_NAMES`` order."""
    model = mujoco.MjModel.from_xml_path(str(mjcf_path()))
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, name)
    if key < 0:
        raise ValueError(f"unknown keyframe '{name}'")
    order = [model.actuator(n).id for n in ACTUATED_JOINT_NAMES]
    return model.key_ctrl[key][order].copy()


class PostureInterpolator:
    """Targets over time from a start posture to ``params.keyframe``."""

    def __init__(self, params: PostureParams) -> None:
        if not (math.isfinite(params.duration) and params.duration >= 0):
            raise ValueError(f"duration must be a finite number of seconds >= 0, got "
                             f"{params.duration}")
        if not (math.isfinite(params.stiffness) and 0.0 <= params.stiffness <= 1.0):
            raise ValueError(f"stiffness must be in [0, 1], got {params.stiffness}")
        self.params = params
        self.goal = keyframe_targets(params.keyframe)
        self.start: np.ndarray | None = None
        self.t0 = 0.0

    def begin(self, q_measured: np.ndarray, t: float) -> None:
        """Start a blend from ``q_measured`` (ACTUATED_JOINT_NAMES order, rad) at time t [s]."""
        self.start = np.asarray(q_measured, dtype=float).copy()
        self.t0 = t

    def targets(self, t: float) -> np.ndarray:
        if self.start is None:
            raise RuntimeError("begin() first")
        s = 1.0 if self.params.duration <= 0 else min(max((t - self.t0) / self.params.duration,
                                                           0.0), 1.0)
        return self.start + (self.goal - self.start) * (1.0 - math.cos(math.pi * s)) / 2.0
