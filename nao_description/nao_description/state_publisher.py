"""Core of the state publisher (no rclpy): joint angles -> transforms of the link tree.

Like ``robot_state_publisher``: a joint state gives the transforms (``/tf``) of the links its
joints move, and only those (a link's transform depends on its own joint alone); the fixed
frames are published once (``/tf_static``). A message may carry a subset of the joints.
``RHipYawPitch`` follows ``LHipYawPitch`` when a message does not name it (the URDF mimic).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import pinocchio as pin

from nao_description.frames import LINKS
from nao_description.joints import JOINT_NAMES
from nao_description.kinematics import COUPLED_JOINTS, NaoKinematics

Transforms = list[tuple[str, str, pin.SE3]]


class StatePublisherCore:
    """Joint-angle cache and link transforms of the NAO."""

    def __init__(self, kin: NaoKinematics | None = None) -> None:
        self.kin = kin or NaoKinematics()
        if self.kin.floating_base:
            raise ValueError("the state publisher needs a fixed-base NaoKinematics")
        self._angles: dict[str, float] = {}
        self._joint_of = {link.name: link.joint for link in LINKS if link.joint}

    @property
    def known_joints(self) -> frozenset[str]:
        """Joints received at least once (``RHipYawPitch`` also via its mimic)."""
        return frozenset(self._angles)

    def update(self, positions: Mapping[str, float]) -> Transforms:
        """Store the given angles [rad] and return the transforms ``(parent, child,
        parentMchild)`` of the links that these joints move (with the mimic). Unknown joint
        names are ignored.

        Raises:
            ValueError: a non-finite angle; nothing is stored then.
        """
        leader, follower = COUPLED_JOINTS
        given = {name: value for name, value in positions.items() if name in JOINT_NAMES}
        if leader in given and follower not in given:
            given[follower] = given[leader]
        bad = sorted(name for name, value in given.items() if not math.isfinite(value))
        if bad:
            raise ValueError(f"non-finite joint angles: {', '.join(bad)}")
        if not given:
            return []
        self._angles.update(given)
        self.kin.forward(self.kin.configuration(self._angles))
        return [t for t in self.kin.link_transforms() if self._joint_of[t[1]] in given]

    def static_transforms(self) -> Transforms:
        """Transforms of all fixed frames (MJCF sites) relative to their links."""
        return self.kin.fixed_transforms()
