"""Kinematics of the NAO on Pinocchio: FK, frame Jacobians, CoM, support polygon.

The Pinocchio model is built from the URDF generated from the MJCF
(:func:`nao_description.urdf.nao_urdf`), so MuJoCo and Pinocchio describe the same body.

Configuration vectors ``q`` are Pinocchio's: with ``floating_base=True``
``q = [x, y, z, qx, qy, qz, qw, joints...]`` (base position [m] and unit quaternion of
``base_link`` in the world; note the (x, y, z, w) order, MuJoCo uses (w, x, y, z)) and
``v = [v_base (6, in the base frame), joint rates]``; with ``floating_base=False`` the world
*is* ``base_link`` and ``q`` holds only the 26 joint angles [rad]. Pinocchio orders joints
depth first through the URDF tree, the children of a link sorted by name (head, left leg,
left arm, right leg, right arm), which is neither NAOqi's order nor MuJoCo's (head, left arm,
left leg, right leg, right arm), so never index ``q`` by either: use
:meth:`NaoKinematics.configuration` and :meth:`NaoKinematics.joint_positions`.

Usage::

    kin = NaoKinematics()
    q = kin.configuration({"LKneePitch": 0.5})
    kin.update(q)
    T_base_lsole = kin.frame_pose("l_sole")        # pin.SE3
    J = kin.frame_jacobian("l_sole")                # (6, nv), LOCAL_WORLD_ALIGNED
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np
import pinocchio as pin
from scipy.spatial import ConvexHull

from nao_description.dimensions import SOLE_X_RANGE, sole_y_range
from nao_description.frames import ALL_FRAMES, FIXED_FRAMES, LINKS
from nao_description.joints import JOINT_NAMES, JOINTS_BY_NAME
from nao_description.urdf import nao_urdf

COUPLED_JOINTS = ("LHipYawPitch", "RHipYawPitch")
"""(leader, follower): one motor, ``RHipYawPitch == LHipYawPitch``."""

WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def manipulability(jacobian: np.ndarray) -> float:
    """Yoshikawa manipulability ``w = sqrt(det(J J^T))`` of a (m, n) Jacobian, m <= n.

    ``w`` is the volume of the velocity ellipsoid (units: product of the task units per rad);
    it is 0 at a singularity. For m > n (more task rows than joints) ``J J^T`` is always
    singular, so use a task subset (e.g. the 3 position rows).
    """
    jjt = jacobian @ jacobian.T
    return float(np.sqrt(max(np.linalg.det(jjt), 0.0)))


def sole_corners(side: str) -> np.ndarray:
    """The 4 sole rectangle corners [m] in the ``<side>_sole`` frame, shape (4, 3), z = 0."""
    (x0, x1), (y0, y1) = SOLE_X_RANGE, sole_y_range(side)
    return np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])


class NaoKinematics:
    """Pinocchio model and data of the NAO plus named access to frames and joints.

    Call :meth:`update` with a configuration, then query poses, Jacobians and the CoM of that
    configuration. Poses are in the world frame (floating base) or in ``base_link`` (fixed base).
    """

    def __init__(self, floating_base: bool = False, urdf: str | None = None) -> None:
        text = nao_urdf() if urdf is None else urdf
        if floating_base:
            self.model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
        else:
            self.model = pin.buildModelFromXML(text)
        self.data = self.model.createData()
        self.floating_base = floating_base
        self.joint_names: tuple[str, ...] = JOINT_NAMES
        self.frame_names: tuple[str, ...] = ALL_FRAMES
        self._joint_ids = {name: self.model.getJointId(name) for name in JOINT_NAMES}
        self.q_index = np.array([self.model.joints[i].idx_q for i in self._joint_ids.values()])
        """Index in ``q`` of each joint, in NAOqi order (``q[q_index] = angles``)."""
        self.v_index = np.array([self.model.joints[i].idx_v for i in self._joint_ids.values()])
        """Index in ``v`` (and Jacobian column) of each joint, in NAOqi order."""
        # name -> index in q (reading model.joints[i] builds a Python object: 2 µs a joint)
        self._q_of = dict(zip(JOINT_NAMES, self.q_index.tolist(), strict=True))
        self._frame_ids = {name: self.model.getFrameId(name, pin.BODY) for name in ALL_FRAMES}
        # Pinocchio's CoM functions skip the inertia attached to the universe, which in the
        # fixed-base model is base_link itself; com() and com_jacobian() add it back.
        self._root_inertia = self.model.inertias[0]
        self.total_mass = float(sum(inertia.mass for inertia in self.model.inertias))
        """Total mass [kg] (all links, also for a fixed base)."""
        self.coupling = self._coupling_matrix()
        """``C`` (nv, nv - 1): ``v = C v_reduced`` keeps RHipYawPitch equal to LHipYawPitch."""
        self._q = pin.neutral(self.model)
        self.update(self._q)

    # ----- configurations -------------------------------------------------------------------

    @property
    def nq(self) -> int:
        """Size of ``q``."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Size of ``v`` (number of Jacobian columns)."""
        return self.model.nv

    def neutral(self) -> np.ndarray:
        """All joints at 0, base at the origin (note: 0 is outside the ElbowRoll limits)."""
        return pin.neutral(self.model)

    def configuration(self, joints: Mapping[str, float] | Sequence[float] | np.ndarray,
                      base: pin.SE3 | None = None) -> np.ndarray:
        """Build ``q`` from joint angles [rad] and, for a floating base, the base pose.

        Args:
            joints: Either a mapping ``name -> angle`` (missing joints are 0, a missing
                ``RHipYawPitch`` copies ``LHipYawPitch``) or 26 angles in NAOqi order.
            base: Pose of ``base_link`` in the world (floating base only; identity if None).
        """
        q = pin.neutral(self.model)
        if isinstance(joints, Mapping):
            q_of = self._q_of
            unknown = joints.keys() - q_of.keys()
            if unknown:
                raise KeyError(f"unknown NAO joints: {sorted(unknown)}")
            for name, value in joints.items():
                if not math.isfinite(value):
                    raise ValueError(f"joint {name} has a non-finite angle ({value})")
                q[q_of[name]] = value
            if "RHipYawPitch" not in joints and "LHipYawPitch" in joints:
                q[q_of["RHipYawPitch"]] = joints["LHipYawPitch"]
        else:
            angles = np.asarray(joints, dtype=float)
            if angles.shape != (len(JOINT_NAMES),):
                raise ValueError(f"expected {len(JOINT_NAMES)} joint angles, got {angles.shape}")
            if not np.isfinite(angles).all():
                raise ValueError("joint angles with non-finite values")
            q[self.q_index] = angles
        if base is not None:
            if not self.floating_base:
                raise ValueError("a base pose needs NaoKinematics(floating_base=True)")
            q[:7] = pin.SE3ToXYZQUAT(base)
        return q

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """The 26 joint angles [rad] of ``q`` in NAOqi order."""
        return np.asarray(q)[self.q_index]

    def joint_dict(self, q: np.ndarray) -> dict[str, float]:
        """The joint angles [rad] of ``q`` as ``{name: angle}``."""
        return dict(zip(JOINT_NAMES, (float(x) for x in self.joint_positions(q)), strict=True))

    def random_configuration(self, rng: np.random.Generator,
                             base: pin.SE3 | None = None) -> np.ndarray:
        """Uniformly random joint angles within limits, with the HipYawPitch coupling."""
        angles = {j.name: rng.uniform(j.lower, j.upper) for j in JOINTS_BY_NAME.values()
                  if j.actuated}
        return self.configuration(angles, base)

    def within_limits(self, q: np.ndarray, tolerance: float = 1e-9) -> bool:
        """True when every joint is within its limits (± ``tolerance`` rad) and HYP are equal."""
        angles = self.joint_dict(q)
        if abs(angles["LHipYawPitch"] - angles["RHipYawPitch"]) > tolerance:
            return False
        return all(JOINTS_BY_NAME[n].contains(a, tolerance) for n, a in angles.items())

    # ----- kinematics -----------------------------------------------------------------------

    def update(self, q: np.ndarray) -> None:
        """Compute FK and all joint Jacobians of ``q`` (``pin.computeJointJacobians``)."""
        self._q = np.asarray(q, dtype=float)
        pin.computeJointJacobians(self.model, self.data, self._q)
        pin.updateFramePlacements(self.model, self.data)
        self._jacobians_of_q = True

    def forward(self, q: np.ndarray) -> None:
        """Compute only the placements of ``q`` (FK of joints and frames, no Jacobians: a
        :meth:`frame_jacobian` after it raises until the next :meth:`update`)."""
        self._q = np.asarray(q, dtype=float)
        pin.forwardKinematics(self.model, self.data, self._q)
        pin.updateFramePlacements(self.model, self.data)
        self._jacobians_of_q = False

    @property
    def q(self) -> np.ndarray:
        """The configuration of the last :meth:`update` or :meth:`forward`."""
        return self._q

    def frame_id(self, name: str) -> int:
        """Pinocchio frame index of a link or fixed frame."""
        try:
            return self._frame_ids[name]
        except KeyError:
            raise KeyError(f"unknown NAO frame {name!r}") from None

    def frame_pose(self, name: str) -> pin.SE3:
        """Pose ``oMf`` of frame ``name`` (world, or base_link for a fixed base)."""
        return pin.SE3(self.data.oMf[self.frame_id(name)])

    def frame_poses(self, names: Iterable[str] | None = None) -> dict[str, pin.SE3]:
        """Poses of several frames (all frames if ``names`` is None)."""
        return {n: self.frame_pose(n) for n in (self.frame_names if names is None else names)}

    def relative_pose(self, parent: str, child: str) -> pin.SE3:
        """Pose of ``child`` in ``parent`` (``parentMchild``)."""
        return self.frame_pose(parent).actInv(self.frame_pose(child))

    def frame_jacobian(self, name: str) -> np.ndarray:
        """Frame Jacobian (6, nv), LOCAL_WORLD_ALIGNED.

        Rows: linear velocity [m/s] of the frame origin and angular velocity [rad/s], both in
        world axes, per unit of ``v``. For the coupled HipYawPitch use ``J @ coupling``.
        """
        if not self._jacobians_of_q:  # data.J would be of an older q than data.oMf
            raise RuntimeError("frame_jacobian needs update(q): forward(q) computes no "
                               "Jacobians")
        return pin.getFrameJacobian(self.model, self.data, self.frame_id(name), WORLD)

    def com(self) -> np.ndarray:
        """Centre of mass [m] of the whole robot (world, or base_link for a fixed base).

        ``c = (M_moving c_moving + m_root c_root) / M`` where ``m_root`` is the mass fixed to the
        universe (base_link for a fixed base, none for a floating base).
        """
        moving = pin.centerOfMass(self.model, self.data, self._q, False)
        root = self._root_inertia
        return (self.data.mass[0] * moving + root.mass * root.lever) / self.total_mass

    def com_jacobian(self) -> np.ndarray:
        """CoM Jacobian (3, nv): CoM velocity [m/s] per unit of ``v``."""
        moving = pin.jacobianCenterOfMass(self.model, self.data, self._q, False)
        return (self.data.mass[0] / self.total_mass) * moving

    def support_polygon(self, feet: Iterable[str] = ("l", "r")) -> np.ndarray:
        """Convex hull of the soles in contact, projected on the xy plane.

        Args:
            feet: Sides in contact, ``"l"`` and/or ``"r"``.

        Returns:
            Vertices [m] in counter-clockwise order, shape (k, 2), in world (or base_link) xy.
        """
        corners = []
        for side in feet:
            pose = self.frame_pose(f"{side}_sole")
            world = sole_corners(side) @ pose.rotation.T + pose.translation
            corners.append(world[:, :2])
        if not corners:
            raise ValueError("the support polygon needs at least one foot in contact")
        points = np.vstack(corners)
        return points[ConvexHull(points).vertices]

    # ----- tree for TF ----------------------------------------------------------------------

    def link_transforms(self) -> list[tuple[str, str, pin.SE3]]:
        """``(parent, child, parentMchild)`` of every joint-moved link (from the last update)."""
        result = []
        for link in LINKS:
            if link.joint is None:
                continue
            placement = self.data.liMi[self._joint_ids[link.joint]]
            result.append((link.parent, link.name, pin.SE3(placement)))
        return result

    def fixed_transforms(self) -> list[tuple[str, str, pin.SE3]]:
        """``(parent, child, parentMchild)`` of every fixed frame (independent of ``q``)."""
        return [(f.parent, f.name, pin.SE3(self.model.frames[self.frame_id(f.name)].placement))
                for f in FIXED_FRAMES]

    # ----- helpers --------------------------------------------------------------------------

    def _coupling_matrix(self) -> np.ndarray:
        leader, follower = (self.model.joints[self._joint_ids[n]].idx_v for n in COUPLED_JOINTS)
        columns = [i for i in range(self.model.nv) if i != follower]
        coupling = np.zeros((self.model.nv, len(columns)))
        for k, i in enumerate(columns):
            coupling[i, k] = 1.0
        coupling[follower, columns.index(leader)] = 1.0
        return coupling
