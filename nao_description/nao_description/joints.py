"""Joint facts of the NAO H25 (V6): names, limits, velocity and torque limits.

The MJCF (``models/nao/nao.xml``) carries the same limits (a test checks that both agree).
MuJoCo has no per-joint velocity limit, so the simulator enforces :attr:`JointFacts.velocity`
from this table.

Conventions:

* Angles in rad, velocities in rad/s, torques in N m. ``LHand``/``RHand`` are the NAOqi
  opening value in [0, 1] (0 = closed, 1 = open), modelled as a hinge of the same numeric range.
* Order is the NAOqi ``Body`` order (head, left arm, left leg, right leg, right arm), which is
  also the joint order of the MJCF and of ``qpos[7:]``. The Pinocchio configuration has its own
  order (the model tree's: head, left leg, left arm, ...): index it through
  ``NaoKinematics.q_index``, ``configuration()`` or ``joint_positions()``.
* The H25 has 26 joint *names* but 25 degrees of freedom: ``LHipYawPitch`` and
  ``RHipYawPitch`` are driven by one motor and always equal. ``RHipYawPitch`` is a mimic joint
  (``mimic="LHipYawPitch"``): it has no actuator and no own command.

Sources (see ``models/nao/README.md``): limits from the Aldebaran joint pages / HULKs MJCF
(degrees); velocity and effort from the ros-naoqi ``nao_robot`` V5 URDF (the leg velocities
equal the no-load output speeds of the Aldebaran motors V3.2 page). The meaning of the URDF
"effort" is not documented; we use it as the actuator torque limit (``forcerange``) of the
head and arms; the leg motors get 2.5 x that (see :data:`LEG_SATURATION_ERROR`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

STIFFNESS_SATURATION_ERROR = 1.0 / 7.0
"""Position error [rad] at which a head or arm joint with stiffness 1.0 reaches its torque limit.

The position-actuator gain is ``kp = effort / saturation_error`` [N m/rad]: NAOqi stiffness
scales the available torque, so a stiffness-like servo is a P controller that saturates at the
torque limit. 1/7 rad (8.2 deg) with the URDF efforts gives the leg pitch joints 21.16 N m/rad,
the value HULKs identified for their NAO MJCF (21.1); the head and arms keep that rule.
"""

LEG_SATURATION_ERROR = 1.0 / 8.4
"""Saturation error [rad] of the six leg motors (6.8 deg), with :data:`LEG_TORQUE_SCALE`.

With the URDF efforts and 1/7 rad, a leg servo is too weak to walk: single support needs
92 % of the hip-roll limit and the swing saturates hip and knee pitch (``docs/walking.md``).
The leg motors are modelled instead with 2.5 x the URDF effort (8.37 N m for the 201.3:1
joints, 7.56 N m for the 130.85:1 joints; below the ALD gearbox stall torques 11.97 and
7.78 N m) and kp = 3 x the 1/7-rad gain (70.3 and 63.5 N m/rad), i.e. saturation at
2.5 / 21 rad. Chosen by walking experiments in simulation, inside those physical bounds.
"""

LEG_TORQUE_SCALE = 2.5
"""Leg torque limit as a multiple of the URDF V5 effort (see :data:`LEG_SATURATION_ERROR`)."""


@dataclass(frozen=True)
class JointFacts:
    """Facts of one joint.

    Attributes:
        name: NAOqi joint name.
        chain: NAOqi chain name: ``Head``, ``LArm``, ``RArm``, ``LLeg`` or ``RLeg``.
        lower: Lower position limit [rad].
        upper: Upper position limit [rad].
        velocity: Maximum speed [rad/s] (for ``*Hand``: opening units per second).
        effort: Torque limit [N m] (the MJCF ``forcerange``).
        mimic: Name of the joint this one always equals, or ``None`` for a motor joint.
    """

    name: str
    chain: str
    lower: float
    upper: float
    velocity: float
    effort: float
    mimic: str | None = None
    saturation_error: float = STIFFNESS_SATURATION_ERROR

    @property
    def actuated(self) -> bool:
        """True when the joint has its own motor (and MJCF actuator)."""
        return self.mimic is None

    @property
    def kp(self) -> float:
        """Stiffness-1.0 position gain [N m/rad]: ``effort / saturation_error``."""
        return self.effort / self.saturation_error

    def contains(self, q: float, tolerance: float = 0.0) -> bool:
        """True when ``lower - tolerance <= q <= upper + tolerance``."""
        return self.lower - tolerance <= q <= self.upper + tolerance


def _deg(value: float) -> float:
    return math.radians(value)


# Velocity [rad/s] and effort [N m] per joint kind (ros-naoqi V5 URDF).
_HEAD_YAW = (8.26797, 1.547)
_HEAD_PITCH = (7.19407, 1.532)
_SHOULDER_PITCH = (8.26797, 1.329)
_SHOULDER_ROLL = (7.19407, 1.7835)
_ELBOW_YAW = (8.26797, 1.547)
_ELBOW_ROLL = (7.19407, 1.532)
_WRIST_YAW = (24.6229, 0.4075)
_HAND = (8.33, 0.292)
# Legs: URDF velocity, LEG_TORQUE_SCALE x URDF effort (3.348 and 3.023 N m).
_LEG_ROLL_YAW = (4.16174, 3.348 * LEG_TORQUE_SCALE)  # HipYawPitch, HipRoll, AnkleRoll (201.3:1)
_LEG_PITCH = (6.40239, 3.023 * LEG_TORQUE_SCALE)  # HipPitch, KneePitch, AnklePitch (130.85:1)


def _joint(name: str, chain: str, lo_deg: float, hi_deg: float, kind: tuple[float, float],
           mimic: str | None = None) -> JointFacts:
    leg = chain in ("LLeg", "RLeg")
    return JointFacts(name, chain, _deg(lo_deg), _deg(hi_deg), kind[0], kind[1], mimic,
                      LEG_SATURATION_ERROR if leg else STIFFNESS_SATURATION_ERROR)


def _hand(name: str, chain: str) -> JointFacts:
    return JointFacts(name, chain, 0.0, 1.0, _HAND[0], _HAND[1])


JOINTS: tuple[JointFacts, ...] = (
    _joint("HeadYaw", "Head", -119.5, 119.5, _HEAD_YAW),
    _joint("HeadPitch", "Head", -38.5, 29.5, _HEAD_PITCH),
    _joint("LShoulderPitch", "LArm", -119.5, 119.5, _SHOULDER_PITCH),
    _joint("LShoulderRoll", "LArm", -18.0, 76.0, _SHOULDER_ROLL),
    _joint("LElbowYaw", "LArm", -119.5, 119.5, _ELBOW_YAW),
    _joint("LElbowRoll", "LArm", -88.5, -2.0, _ELBOW_ROLL),
    _joint("LWristYaw", "LArm", -104.5, 104.5, _WRIST_YAW),
    _hand("LHand", "LArm"),
    _joint("LHipYawPitch", "LLeg", -65.62, 42.44, _LEG_ROLL_YAW),
    _joint("LHipRoll", "LLeg", -21.74, 45.29, _LEG_ROLL_YAW),
    _joint("LHipPitch", "LLeg", -88.00, 27.73, _LEG_PITCH),
    _joint("LKneePitch", "LLeg", -5.29, 121.04, _LEG_PITCH),
    _joint("LAnklePitch", "LLeg", -68.15, 52.86, _LEG_PITCH),
    _joint("LAnkleRoll", "LLeg", -22.79, 44.06, _LEG_ROLL_YAW),
    _joint("RHipYawPitch", "RLeg", -65.62, 42.44, _LEG_ROLL_YAW, mimic="LHipYawPitch"),
    _joint("RHipRoll", "RLeg", -45.29, 21.74, _LEG_ROLL_YAW),
    _joint("RHipPitch", "RLeg", -88.00, 27.73, _LEG_PITCH),
    _joint("RKneePitch", "RLeg", -5.90, 121.47, _LEG_PITCH),
    _joint("RAnklePitch", "RLeg", -67.97, 53.40, _LEG_PITCH),
    _joint("RAnkleRoll", "RLeg", -44.06, 22.80, _LEG_ROLL_YAW),
    _joint("RShoulderPitch", "RArm", -119.5, 119.5, _SHOULDER_PITCH),
    _joint("RShoulderRoll", "RArm", -76.0, 18.0, _SHOULDER_ROLL),
    _joint("RElbowYaw", "RArm", -119.5, 119.5, _ELBOW_YAW),
    _joint("RElbowRoll", "RArm", 2.0, 88.5, _ELBOW_ROLL),
    _joint("RWristYaw", "RArm", -104.5, 104.5, _WRIST_YAW),
    _hand("RHand", "RArm"),
)
"""All 26 joints in NAOqi ``Body`` order."""

JOINT_NAMES: tuple[str, ...] = tuple(j.name for j in JOINTS)
"""The 26 joint names (``sensor_msgs/JointState`` and MJCF order)."""

ACTUATED_JOINT_NAMES: tuple[str, ...] = tuple(j.name for j in JOINTS if j.actuated)
"""The 25 motor joints (MJCF actuator order): all joints except ``RHipYawPitch``."""

JOINTS_BY_NAME: dict[str, JointFacts] = {j.name: j for j in JOINTS}

CHAINS: dict[str, tuple[str, ...]] = {
    chain: tuple(j.name for j in JOINTS if j.chain == chain)
    for chain in ("Head", "LArm", "LLeg", "RLeg", "RArm")
}
"""Joint names per NAOqi chain, proximal to distal."""


def joint_facts(name: str) -> JointFacts:
    """Return the facts of joint ``name``; raise ``KeyError`` naming the unknown joint."""
    try:
        return JOINTS_BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown NAO joint {name!r}") from None
