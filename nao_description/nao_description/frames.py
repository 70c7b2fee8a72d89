"""Every named frame of the NAO model: links (moved by joints) and fixed frames (sites).

One table for TF, the kinematics and the simulator. All frames follow the ROS conventions
(REP-103: x forward, y left, z up; REP-120 names for the humanoid frames) except the camera
``*_optical_frame`` frames (z forward along the optical axis, x right, y down, REP-103 optical
convention). At the zero pose every link frame is parallel to ``base_link``; each link frame
sits on the axis of the joint that moves it (``joint`` in :data:`LINKS`).

``base_link`` is the free-floating root (the torso body); its origin is the Aldebaran torso
frame: midway between the hips in y, 85 mm above the hip joints. The TF tree is
``base_link`` -> links (``/tf``, from ``/joint_states``) and links -> fixed frames
(``/tf_static``). A test checks this table against the MJCF.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Link:
    """A rigid body: ``joint`` (a NAOqi joint name) moves it relative to ``parent``."""

    name: str
    parent: str | None
    joint: str | None


@dataclass(frozen=True)
class FixedFrame:
    """A frame rigidly attached to link ``parent`` (an MJCF site)."""

    name: str
    parent: str
    description: str


ROOT_LINK = "base_link"

LINKS: tuple[Link, ...] = (
    Link("base_link", None, None),
    Link("Neck", "base_link", "HeadYaw"),
    Link("Head", "Neck", "HeadPitch"),
    Link("LShoulder", "base_link", "LShoulderPitch"),
    Link("LBicep", "LShoulder", "LShoulderRoll"),
    Link("LElbow", "LBicep", "LElbowYaw"),
    Link("LForeArm", "LElbow", "LElbowRoll"),
    Link("LWrist", "LForeArm", "LWristYaw"),
    Link("LFinger", "LWrist", "LHand"),
    Link("LPelvis", "base_link", "LHipYawPitch"),
    Link("LHip", "LPelvis", "LHipRoll"),
    Link("LThigh", "LHip", "LHipPitch"),
    Link("LTibia", "LThigh", "LKneePitch"),
    Link("LAnkle", "LTibia", "LAnklePitch"),
    Link("LFoot", "LAnkle", "LAnkleRoll"),
    Link("RPelvis", "base_link", "RHipYawPitch"),
    Link("RHip", "RPelvis", "RHipRoll"),
    Link("RThigh", "RHip", "RHipPitch"),
    Link("RTibia", "RThigh", "RKneePitch"),
    Link("RAnkle", "RTibia", "RAnklePitch"),
    Link("RFoot", "RAnkle", "RAnkleRoll"),
    Link("RShoulder", "base_link", "RShoulderPitch"),
    Link("RBicep", "RShoulder", "RShoulderRoll"),
    Link("RElbow", "RBicep", "RElbowYaw"),
    Link("RForeArm", "RElbow", "RElbowRoll"),
    Link("RWrist", "RForeArm", "RWristYaw"),
    Link("RFinger", "RWrist", "RHand"),
)
"""All links in MJCF (NAOqi) order; ``parent`` is ``None`` only for the root."""


def _fsr(side: str, corner: str) -> FixedFrame:
    words = {"FL": "front left", "FR": "front right", "RL": "rear left", "RR": "rear right"}
    foot = "left" if side == "L" else "right"
    return FixedFrame(f"{side}Fsr{corner}_frame", f"{side}Foot",
                      f"{words[corner]} force sensor of the {foot} foot, on the sole plane")


FIXED_FRAMES: tuple[FixedFrame, ...] = (
    FixedFrame("torso", "base_link", "REP-120 torso: identical to base_link"),
    FixedFrame("imu", "base_link", "IMU accelerometer (ALD position); orientation of base_link"),
    FixedFrame("imu_gyro", "base_link", "IMU gyrometer (ALD position)"),
    FixedFrame("gaze", "Head", "REP-120 gaze: at the top camera, parallel to Head (no tilt)"),
    FixedFrame("CameraTop_frame", "Head", "top camera, pitched down 1.2 deg"),
    FixedFrame("CameraTop_optical_frame", "Head", "top camera, optical convention"),
    FixedFrame("CameraBottom_frame", "Head", "bottom camera, pitched down 39.7 deg"),
    FixedFrame("CameraBottom_optical_frame", "Head", "bottom camera, optical convention"),
    FixedFrame("CameraDepth_frame", "Head",
               "head depth sensor on the forehead, pitched down 20 deg (our addition)"),
    FixedFrame("CameraDepth_optical_frame", "Head", "head depth sensor, optical convention"),
    FixedFrame("l_wrist", "LWrist", "REP-120 wrist: on the LWristYaw axis"),
    FixedFrame("l_gripper", "LWrist", "REP-120 gripper: the NAOqi LArm effector"),
    FixedFrame("l_ankle", "LFoot", "REP-120 ankle: intersection of the ankle axes"),
    FixedFrame("l_sole", "LFoot", "REP-120 sole: FootHeight below l_ankle, on the sole plane"),
    _fsr("L", "FL"), _fsr("L", "FR"), _fsr("L", "RL"), _fsr("L", "RR"),
    FixedFrame("r_ankle", "RFoot", "REP-120 ankle: intersection of the ankle axes"),
    FixedFrame("r_sole", "RFoot", "REP-120 sole: FootHeight below r_ankle, on the sole plane"),
    _fsr("R", "FL"), _fsr("R", "FR"), _fsr("R", "RL"), _fsr("R", "RR"),
    FixedFrame("r_wrist", "RWrist", "REP-120 wrist: on the RWristYaw axis"),
    FixedFrame("r_gripper", "RWrist", "REP-120 gripper: the NAOqi RArm effector"),
)
"""All fixed frames (MJCF sites) in MJCF order."""

REP120_FRAMES: tuple[str, ...] = (
    "base_link", "torso", "gaze", "l_sole", "r_sole", "l_ankle", "r_ankle",
    "l_wrist", "r_wrist", "l_gripper", "r_gripper",
)
"""The REP-120 humanoid frames this model provides. ``odom`` comes from the walking node
(``odom -> base_link``, leg odometry), and so does REP-120's ``base_footprint`` (not rigid:
``base_link -> base_footprint`` from the measured feet, every tick)."""

FSR_FRAMES: tuple[str, ...] = tuple(f.name for f in FIXED_FRAMES if "Fsr" in f.name)
"""The 8 foot force sensor frames; the MJCF ``touch`` sensor of ``XFsrYY_frame`` is ``XFsrYY``."""

CAMERA_FRAMES: tuple[str, ...] = tuple(f.name for f in FIXED_FRAMES if f.name.startswith("Camera"))

ALL_FRAMES: tuple[str, ...] = tuple(link.name for link in LINKS) + tuple(
    f.name for f in FIXED_FRAMES)
"""Every frame name (links then fixed frames)."""

PARENTS: dict[str, str | None] = {link.name: link.parent for link in LINKS} | {
    f.name: f.parent for f in FIXED_FRAMES}
"""Parent of every frame (``None`` for ``base_link``)."""
