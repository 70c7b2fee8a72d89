"""Parameters of the walking controller, one dataclass per component, with units.

The walking node declares the same dotted names as ROS parameters (``gait.step_duration``,
``stabilizer.ankle_gyro_gain``, ...) via ``nao_common.dataclass_params``; ``config/walking.yaml``
holds the values used in simulation. Defaults are tuned for the simulated NAO (see
``docs/walking.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from nao_walking.cpg import CpgParams
from nao_walking.footsteps import StepLimits
from nao_walking.gait import GaitParams

SOLVERS = ("lqr", "qp")
MODES = ("zmp_preview", "cpg")


@dataclass
class PreviewParams:
    """ZMP preview control (cart-table model at the control period)."""

    solver: str = "lqr"  # "lqr" (Kajita's gains) or "qp" (OSQP over the horizon)
    horizon: float = 1.0  # s of preview (N = horizon / control period)
    zmp_weight: float = 1.0  # Q
    jerk_weight: float = 1e-6  # R
    constrain_zmp: bool = False  # QP only: keep the predicted ZMP in the support region
    zmp_margin: float = 0.015  # m the support rectangles are shrunk by for the constraints


@dataclass
class PostureParams:
    """Body posture of the walk."""

    keyframe: str = "crouch"  # MJCF keyframe of the arms/head (and the start posture)
    com_height: float = 0.0  # m of the CoM above the soles; 0: that of the keyframe
    torso_pitch: float = 0.0  # rad, forward lean of the torso
    lateral_lean: float = 0.0  # rad of torso roll towards the stance side per m of CoM sway
    max_lean: float = 0.15  # rad, clip of the lateral lean
    arm_abduction: float = 0.0  # rad of shoulder roll on the stance side per m of CoM sway


@dataclass
class FeedforwardParams:
    """Servo feed-forward (``servo_compensation``)."""

    enabled: bool = True
    dynamic_scale: float = 1.0  # share of the inertial/damping terms (0: static only)
    torque_margin: float = 0.9  # feed-forward torques are clipped to this share of the limit
    velocity_feedback: float = 0.0  # N m s/rad of extra leg damping, via the targets


@dataclass
class StabilizerParams:
    """Feedback on the measured state (see ``stabilizer``). Gains in rad per unit."""

    enabled: bool = True
    ankle_gyro_gain: tuple[float, float] = (0.05, 0.05)  # rad per rad/s on ankle (roll, pitch)
    attitude_gain: tuple[float, float] = (0.0, 0.0)  # rad per rad torso tilt on stance hip
    attitude_damping: tuple[float, float] = (0.0, 0.0)  # rad per rad/s on stance hip
    com_gain: float = 0.0  # m CoM command shift per m of capture-point error
    relocate: bool = True  # re-anchor the remaining steps on each measured landing
    relocate_limit: float = 0.04  # m, largest re-anchoring shift
    touchdown_wait: float = 0.0  # s a swing may be extended until its foot touches down
    touchdown_force: float = 5.0  # N on the swing foot's FSRs that counts as touchdown
    gyro_filter: float = 0.02  # s, low-pass time constant of the gyro
    max_correction: float = 0.15  # rad, clip of each joint correction


@dataclass
class EstimatorParams:
    """CoM state estimation."""

    velocity_filter: float = 0.03  # s, low-pass time constant of the differentiated CoM


@dataclass
class FallParams:
    """Fall detection: the torso tilt or height beyond these means FALLEN."""

    max_tilt: float = 0.6  # rad (about 34 deg)
    min_height: float = 0.2  # m of the torso above the stance sole
    fallen_stiffness: float = 0.2  # stiffness while fallen (limp, but not floppy)


@dataclass
class VelocityParams:
    """``/cmd_vel`` walking: steps generated on the fly."""

    # m/s. The 10 cm step limit allows 0.3125 m/s, but /cmd_vel walking from standing at
    # 0.32 m/s fell from 3 of 30 start times (stance-foot slip at push-off), at 0.30 from
    # none of 30 (docs/performance.md, 2026-12-17)
    max_forward: float = 0.30
    max_backward: float = 0.15  # m/s
    max_lateral: float = 0.15  # m/s
    max_turn: float = 1.0  # rad/s (0.7 rad turn-out steps)
    steps_ahead: int = 3  # steps kept planned beyond the current one
    timeout: float = 0.5  # s without /cmd_vel -> stop
    acceleration: tuple[float, float, float] = (0.25, 0.25, 1.5)  # m/s², m/s², rad/s² per step


@dataclass
class WalkParams:
    """The whole walking controller."""

    control_period: float = 0.01  # s
    mode: str = "zmp_preview"  # "zmp_preview" or "cpg"
    stiffness: float = 1.0  # servo stiffness while walking
    gait: GaitParams = field(default_factory=GaitParams)
    limits: StepLimits = field(default_factory=StepLimits)
    preview: PreviewParams = field(default_factory=PreviewParams)
    posture: PostureParams = field(default_factory=PostureParams)
    feedforward: FeedforwardParams = field(default_factory=FeedforwardParams)
    stabilizer: StabilizerParams = field(default_factory=StabilizerParams)
    estimator: EstimatorParams = field(default_factory=EstimatorParams)
    fall: FallParams = field(default_factory=FallParams)
    velocity: VelocityParams = field(default_factory=VelocityParams)
    cpg: CpgParams = field(default_factory=CpgParams)

    def validate(self) -> None:
        """Raise ValueError on inconsistent values."""
        if not self.control_period > 0:
            raise ValueError("control_period must be > 0")
        if self.preview.solver not in SOLVERS:
            raise ValueError(f"preview.solver must be one of {SOLVERS}")
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}")
        if self.preview.horizon < 5 * self.control_period:
            raise ValueError("preview.horizon must cover at least 5 control periods")
        g = self.gait
        if min(g.step_duration, g.transfer_duration, g.start_duration, g.stop_duration) <= 0:
            raise ValueError("gait durations must be > 0")
        if not 0.0 < self.stiffness <= 1.0:
            raise ValueError("stiffness must be in (0, 1]")
        v = self.velocity
        speeds = (v.max_forward, v.max_backward, v.max_lateral, v.max_turn)
        if not all(math.isfinite(x) and x >= 0 for x in speeds):
            raise ValueError("velocity limits must be finite and >= 0 (0 forbids that motion)")
        if not all(math.isfinite(x) and x > 0 for x in v.acceleration):
            raise ValueError("velocity.acceleration must be finite and > 0")
        if not (math.isfinite(v.timeout) and v.timeout > 0) or v.steps_ahead < 1:
            raise ValueError("velocity.timeout must be finite and > 0 s, velocity.steps_ahead "
                             ">= 1 (with 0, /cmd_vel would never start a step)")
