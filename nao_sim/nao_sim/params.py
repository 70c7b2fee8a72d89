"""Parameters of the simulator, one dataclass per component, with units.

The node declares the same dotted names as ROS parameters (``depth.width``,
``noise.gyro_std``, ...); ``config/sim.yaml`` is the matching params file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from nao_common.dataclass_params import finite_number, to_flat

MODES = ("lockstep", "realtime", "fast")


@dataclass
class NoiseParams:
    """Sensor noise (zero-mean Gaussian, standard deviations), drawn from the sim's seed.

    Defaults are NAO-like: IMU figures from the HULKs NAO MuJoCo environment; FSR noise 0.05 N
    (0.2 % of the 25 N range); joint encoders noise-free unless asked (12-bit magnetic encoders are
    far below the servo error).
    """

    gyro_std: tuple[float, float, float] = (0.0039, 0.0055, 0.0024)  # rad/s
    accel_std: tuple[float, float, float] = (0.063, 0.030, 0.088)  # m/s^2
    orientation_std: float = 0.002  # rad, on each axis of the orientation estimate
    fsr_std: float = 0.05  # N per FSR
    joint_position_std: float = 0.0  # rad
    joint_offset_std: float = 0.0  # rad, per-joint constant encoder offset drawn at reset
    depth_std: float = 0.002  # m at 1 m range, growing with range^2 (structured light)


@dataclass
class DepthParams:
    """Head-mounted depth sensor (ray cast with ``mj_multiRay`` from ``CameraDepth``).

    The node casts a frame only while ``/depth/points`` has a subscriber, in a worker thread:
    frames arrive a few ticks after their tick's proprioception (stamped with their tick)."""

    width: int = 160  # pixels
    height: int = 120  # pixels
    fov_y: float = 45.0  # deg, vertical field of view
    min_range: float = 0.1  # m
    max_range: float = 4.0  # m
    rate: float = 10.0  # Hz of sim time (rounded to 1 / n control periods); 0 disables it


@dataclass
class CameraParams:
    """RGB camera rendered offscreen (``MUJOCO_GL=egl`` works on the CPU)."""

    name: str = "CameraTop"  # MJCF camera
    width: int = 320  # pixels
    height: int = 240  # pixels
    rate: float = 0.0  # Hz of sim time (1 / n control periods); 0 disables it (rendering
    # costs ~60 ms/frame, done only while the image or camera_info topic has a subscriber)


@dataclass
class SimParams:
    """The simulator: world, modes, rates and limits."""

    world: str = "empty"  # world name (nao_sim/worlds/<name>.yaml) or path
    keyframe: str = "stand"  # initial posture (MJCF keyframe)
    seed: int = 0  # seed of every noise source
    mode: str = "lockstep"  # lockstep | realtime | fast
    timestep: float = 0.002  # s, physics step
    control_period: float = 0.01  # s, sensor/command cycle (NAO V6: 0.012)
    status_rate: float = 10.0  # Hz of sim time for /sim/status (1 / n control periods)
    lockstep_resend: float = 1.0  # s of wall time before the sensors of tick k are re-sent
    wait_for_subscribers: int = 1  # lockstep: /joint_states subscribers needed before tick 0
    start_delay: float = 0.5  # s of wall time from then to tick 0 (both sides finish matching)
    fall_tilt: float = 50.0  # deg of torso tilt that counts as fallen
    fall_height: float = 0.2  # m; a torso lower than this counts as fallen
    noise: NoiseParams = field(default_factory=NoiseParams)
    depth: DepthParams = field(default_factory=DepthParams)
    camera: CameraParams = field(default_factory=CameraParams)

    def validate(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got '{self.mode}'")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {self.seed}")
        if not (math.isfinite(self.timestep) and self.timestep > 0):
            raise ValueError(f"timestep must be a positive number of seconds, got {self.timestep}")
        substeps = self.control_period / self.timestep
        if not math.isfinite(substeps) or abs(substeps - round(substeps)) > 1e-9 or substeps < 1:
            raise ValueError("control_period must be a positive multiple of timestep, got "
                             f"{self.control_period}")
        flat = to_flat(self)  # dotted names, as the node declares them
        for name in ("status_rate", "lockstep_resend", "start_delay", "fall_height",
                     "depth.rate", "depth.min_range", "camera.rate", "noise.orientation_std",
                     "noise.fsr_std", "noise.joint_position_std", "noise.joint_offset_std",
                     "noise.depth_std"):
            _at_least(name, flat[name], 0.0)
        for name in ("noise.gyro_std", "noise.accel_std"):
            values = flat[name]
            if len(values) != 3:
                raise ValueError(f"{name} must be 3 values (x, y, z), got {list(values)}")
            for v in values:
                _at_least(name, v, 0.0)
        _at_least("wait_for_subscribers", self.wait_for_subscribers, 0, integer=True)
        for name in ("depth.width", "depth.height", "camera.width", "camera.height"):
            _at_least(name, flat[name], 1, integer=True)
        if not (finite_number(self.fall_tilt) and 0.0 < self.fall_tilt <= 180.0):
            raise ValueError(f"fall_tilt must be in (0, 180] deg, got {self.fall_tilt}")
        if not (finite_number(self.depth.fov_y) and 0.0 < self.depth.fov_y < 180.0):
            raise ValueError(f"depth.fov_y must be in (0, 180) deg, got {self.depth.fov_y}")
        depth = self.depth
        if not (finite_number(depth.max_range) and depth.max_range > depth.min_range):
            raise ValueError(f"depth.max_range must be a number above depth.min_range "
                             f"({self.depth.min_range} m), got {self.depth.max_range}")

    @property
    def substeps(self) -> int:
        return int(round(self.control_period / self.timestep))


def _at_least(name: str, value, low, integer: bool = False) -> None:
    if not finite_number(value) or value < low or (integer and not isinstance(value, int)):
        kind = "an integer" if integer else "a finite number"
        raise ValueError(f"{name} must be {kind} >= {low}, got {value!r}")
