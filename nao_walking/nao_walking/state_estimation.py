r"""CoM state estimation and leg odometry from joint encoders, the IMU and the FSRs.

**CoM state** (seed chapter 6):

1. forward kinematics of the measured joints gives the stance sole :math:`T_{bs}` and the CoM
   :math:`c_b` in ``base_link``;
2. the torso is tilted by the IMU's roll and pitch: :math:`R_{wb} = R_z(\psi) R_{tilt}`, with
   the yaw :math:`\psi` chosen so the stance sole has its known yaw (the sole is flat);
3. the CoM in the walking frame is :math:`c_w = p_{ws} + R_{wb}(c_b - p_{bs})` — in double
   support the estimates from both feet are blended by the weight on each foot;
4. its velocity is the numerical derivative, low-pass filtered (time constant ``tau``).

**Leg odometry** (seed chapter 4, odometry estimation): the stance foot is assumed fixed on
the ground; the torso pose follows from it as in step 2. When the other foot takes over the
weight (FSR total above the stance foot's, with hysteresis), that foot's pose is computed from
the current torso pose and becomes the new fixed stance foot ("support exchange"). With
``use_imu_yaw`` the torso heading is the IMU's (relative to its heading at the first update),
not the stance foot's: a foot that turns on the ground (torsional slip, invisible to the
kinematics) then does not turn the odometry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from nao_description.kinematics import NaoKinematics
from nao_walking.footsteps import FootPose


def tilt_from_quaternion(quaternion_wxyz: np.ndarray) -> np.ndarray:
    """Rotation with the roll and pitch of ``quaternion_wxyz`` and zero yaw."""
    w, x, y, z = (float(v) for v in quaternion_wxyz)
    rotation = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
    roll, pitch, _ = roll_pitch_yaw(rotation)
    return pin.utils.rotate("y", pitch) @ pin.utils.rotate("x", roll)


def roll_pitch_yaw(rotation: np.ndarray) -> tuple[float, float, float]:
    """Z-Y-X Euler angles (roll, pitch, yaw) [rad] of a rotation matrix."""
    roll = math.atan2(rotation[2, 1], rotation[2, 2])
    pitch = -math.asin(max(-1.0, min(1.0, rotation[2, 0])))
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    return roll, pitch, yaw


def _heading(quaternion_wxyz: np.ndarray) -> float:
    w, x, y, z = (float(v) for v in quaternion_wxyz)
    return yaw_of(pin.Quaternion(w, x, y, z).normalized().toRotationMatrix())


def yaw_of(rotation: np.ndarray) -> float:
    """Heading [rad] of a rotation (angle of its x axis in the xy plane)."""
    return math.atan2(rotation[1, 0], rotation[0, 0])


def torso_from_sole(T_base_sole: pin.SE3, tilt: np.ndarray, sole: FootPose) -> pin.SE3:
    """Torso pose in the walking frame from a flat sole at ``sole`` and the IMU tilt."""
    rotation_tilted = tilt @ T_base_sole.rotation
    yaw = sole.yaw - yaw_of(rotation_tilted)
    r_wb = pin.utils.rotate("z", yaw) @ tilt
    p_ws = np.array([sole.x, sole.y, sole.z])
    return pin.SE3(r_wb, p_ws - r_wb @ T_base_sole.translation)


def base_footprint(T_odom_base: pin.SE3, T_base_left: pin.SE3, T_base_right: pin.SE3
                   ) -> pin.SE3:
    """T_base_footprint: REP-120's ``base_footprint`` as seen from ``base_link``.

    In odom it lies at the barycentre of the two soles' projections on the floor, at
    ``z = min(z_left, z_right)`` (the soles through ``T_odom_base``), with zero roll and pitch
    and the yaw of ``base_link``.
    """
    left, right = T_odom_base * T_base_left, T_odom_base * T_base_right
    position = np.array([0.5 * (left.translation[0] + right.translation[0]),
                         0.5 * (left.translation[1] + right.translation[1]),
                         min(left.translation[2], right.translation[2])])
    T_odom_footprint = pin.SE3(pin.utils.rotate("z", yaw_of(T_odom_base.rotation)), position)
    return T_odom_base.actInv(T_odom_footprint)


@dataclass(frozen=True)
class ComEstimate:
    """Estimated CoM state in the walking frame."""

    position: np.ndarray  # (3,) m
    velocity: np.ndarray  # (3,) m/s
    torso: pin.SE3  # base_link in the walking frame
    roll: float  # rad, torso (IMU)
    pitch: float  # rad, torso (IMU)


class ComEstimator:
    """CoM position and velocity from encoders + IMU (see the module docstring).

    Args:
        kin: Fixed-base kinematics (created if None); used only by this estimator.
        period: Control period [s].
        tau: Velocity low-pass time constant [s].
    """

    def __init__(self, kin: NaoKinematics | None = None, period: float = 0.01,
                 tau: float = 0.03) -> None:
        self.kin = kin or NaoKinematics()
        self.period = period
        self.tau = tau
        self._previous: np.ndarray | None = None
        self._velocity = np.zeros(3)
        self._support_key: object = None

    def reset(self) -> None:
        self._previous = None
        self._velocity = np.zeros(3)
        self._support_key = None

    def update(self, joints: dict[str, float], imu_quaternion_wxyz: np.ndarray,
               left: FootPose, right: FootPose, weight_left: float) -> ComEstimate:
        """One estimate.

        Args:
            joints: Measured joint angles [rad] by name.
            imu_quaternion_wxyz: IMU orientation (its frame is parallel to ``base_link``).
            left, right: Where the soles are on the ground (walking frame).
            weight_left: Share of the weight on the left foot in [0, 1] (which sole(s) the
                estimate trusts).
        """
        kin = self.kin
        kin.forward(kin.configuration(joints))
        c_b = kin.com()
        tilt = tilt_from_quaternion(imu_quaternion_wxyz)
        roll, pitch, _ = roll_pitch_yaw(tilt)
        alpha = min(max(weight_left, 0.0), 1.0)
        estimates, weights, torsos = [], [], []
        for side, pose, share in (("l", left, alpha), ("r", right, 1.0 - alpha)):
            if share <= 0.0:
                continue
            torso = torso_from_sole(kin.frame_pose(f"{side}_sole"), tilt, pose)
            estimates.append(torso.translation + torso.rotation @ c_b)
            weights.append(share)
            torsos.append(torso)
        position = sum(w * e for w, e in zip(weights, estimates, strict=True)) / sum(weights)
        torso = torsos[int(np.argmax(weights))]
        # Velocity only from consecutive estimates on the same stance sole(s).
        key = (alpha >= 1.0 - 1e-6, alpha <= 1e-6, left if alpha > 1e-6 else None,
               right if alpha < 1.0 - 1e-6 else None)
        if self._previous is not None and key == self._support_key:
            raw = (position - self._previous) / self.period
            gain = self.period / (self.tau + self.period)
            self._velocity = self._velocity + gain * (raw - self._velocity)
        self._previous = position
        self._support_key = key
        return ComEstimate(position, self._velocity.copy(), torso, roll, pitch)


class LegOdometry:
    """Torso pose in ``odom`` from the stance foot, with support exchange (module doc).

    Flat ground: a foot that takes over the support is put at z = 0 (its FK height would add
    the encoders' error at every exchange, a random walk of the odometry's z); the torso's
    height comes from the stance leg's kinematics. Walking onto a step would need the landing
    height (the plan's or the measured one) here.

    Args:
        kin: Fixed-base kinematics (created if None).
        hysteresis: Load [N] by which the other foot must exceed the stance foot to take over.
    """

    def __init__(self, kin: NaoKinematics | None = None, hysteresis: float = 5.0,
                 use_imu_yaw: bool = True) -> None:
        self.kin = kin or NaoKinematics()
        self.hysteresis = hysteresis
        self.use_imu_yaw = use_imu_yaw
        self._imu_yaw_offset: float | None = None
        self.stance = "l"
        self.feet: dict[str, FootPose] = {}
        self.torso = pin.SE3.Identity()
        self.exchanges = 0

    def reset(self, left: FootPose, right: FootPose, stance: str = "l") -> None:
        """Start with the feet at known poses (the odom frame is defined by them; their z is
        kept until the foot next takes over the support, then it is 0, see the class doc)."""
        self.feet = {"l": left, "r": right}
        self.stance = stance
        self.exchanges = 0
        self._imu_yaw_offset = None

    def update(self, joints: dict[str, float], imu_quaternion_wxyz: np.ndarray,
               load_left: float, load_right: float) -> pin.SE3:
        """Torso pose in odom after this tick's measurements."""
        if not self.feet:
            raise RuntimeError("reset() the odometry first")
        kin = self.kin
        kin.forward(kin.configuration(joints))
        tilt = tilt_from_quaternion(imu_quaternion_wxyz)
        loads = {"l": load_left, "r": load_right}
        other_side = "r" if self.stance == "l" else "l"
        if loads[other_side] > loads[self.stance] + self.hysteresis:
            # Support exchange: the new stance foot is where the old one's kinematics put it.
            torso = torso_from_sole(kin.frame_pose(f"{self.stance}_sole"), tilt,
                                    self.feet[self.stance])
            sole = torso * kin.frame_pose(f"{other_side}_sole")
            self.feet[other_side] = FootPose(float(sole.translation[0]),
                                             float(sole.translation[1]),
                                             yaw_of(sole.rotation), 0.0)
            self.stance = other_side
            self.exchanges += 1
        self.torso = torso_from_sole(kin.frame_pose(f"{self.stance}_sole"), tilt,
                                     self.feet[self.stance])
        if self.use_imu_yaw:
            imu_yaw = _heading(imu_quaternion_wxyz)
            if self._imu_yaw_offset is None:
                self._imu_yaw_offset = imu_yaw - yaw_of(self.torso.rotation)
            # Turn the torso (about the stance sole) to the IMU heading; the stance foot's
            # heading follows.
            correction = math.remainder(imu_yaw - self._imu_yaw_offset
                                        - yaw_of(self.torso.rotation), 2.0 * math.pi)
            if correction != 0.0:
                stance = self.feet[self.stance]
                turned = FootPose(stance.x, stance.y, stance.yaw + correction, stance.z)
                self.feet[self.stance] = turned
                self.torso = torso_from_sole(kin.frame_pose(f"{self.stance}_sole"), tilt,
                                             turned)
        # Keep the swing foot's pose current (used if it becomes the stance foot).
        swing = "r" if self.stance == "l" else "l"
        sole = self.torso * kin.frame_pose(f"{swing}_sole")
        self.feet[swing] = FootPose(float(sole.translation[0]), float(sole.translation[1]),
                                    yaw_of(sole.rotation), 0.0)
        return self.torso
