r"""Feed-forward for the NAO's position servos: the joint torques a planned motion needs.

The simulated (and real) servos are stiffness-limited P controllers,
:math:`\tau = k_p (q^* - q)` with :math:`k_p = 8.4\,\tau_{max}` for the leg motors and
:math:`7\,\tau_{max}` for the head and arms at stiffness 1 (the MJCF actuators). A joint that
must deliver a torque :math:`\tau` therefore lags its target by :math:`\tau / k_p` (a stance
knee: about 0.08 rad; a swing hip during a 0.25 s swing: more than 0.2 rad, i.e. the leg
arrives ~0.1 s late). Commanding :math:`q^* = q_{des} + \tau_{req} / k_p` removes that error
as long as :math:`|\tau_{req}|` stays below the torque limit.

Required torque of the planned motion :math:`(q, \dot q, \ddot q)` (floating base, Pinocchio
RNEA, plus the motor terms of the MJCF joint class — armature :math:`I_a`, viscous damping
:math:`d`, dry friction :math:`f_c`):

.. math::

    \tau_{req} = \mathrm{RNEA}_j(q, \dot q, \ddot q) - J_{c,j}^T f + I_a \ddot q_j
                 + d\, \dot q_j + f_c\, \mathrm{sign}(\dot q_j),
    \qquad J_{c,b}^T f = \mathrm{RNEA}_b(q, \dot q, \ddot q)

(the 6 base rows fix the contact wrench :math:`f` of one stance foot). Double support is
statically indeterminate; of all wrench pairs whose normal forces split as the weight share
:math:`\alpha` of the left foot asks (:math:`(1-\alpha) f^z_L = \alpha f^z_R`) we take the one
of least servo deflection energy :math:`\sum_i \tau_i^2 / k_{p,i}` (what linear springs
settle to), with a small wrench regulariser that grows as a foot unloads, so the solution
tends to the single-support one as :math:`\alpha \to 0, 1`. The shared HipYawPitch motor
carries the sum of both hinges' torques.
"""

from __future__ import annotations

from functools import lru_cache

import mujoco
import numpy as np
import pinocchio as pin

from nao_description.joints import JOINT_NAMES, JOINTS_BY_NAME
from nao_description.kinematics import NaoKinematics
from nao_description.resources import mjcf_path

MOTOR_NAMES = tuple(n for n in JOINT_NAMES if JOINTS_BY_NAME[n].actuated)


@lru_cache(maxsize=1)
def joint_dynamics() -> dict[str, tuple[float, float, float]]:
    """(armature [kg m^2], damping [N m s/rad], frictionloss [N m]) per joint, from the MJCF."""
    model = mujoco.MjModel.from_xml_path(str(mjcf_path()))
    result = {}
    for name in JOINT_NAMES:
        dof = model.joint(name).dofadr[0]
        result[name] = (float(model.dof_armature[dof]), float(model.dof_damping[dof]),
                        float(model.dof_frictionloss[dof]))
    return result


@lru_cache(maxsize=1)
def actuator_limits() -> dict[str, tuple[float, float]]:
    """(kp [N m/rad], torque limit [N m]) per motor at stiffness 1, from the MJCF actuators."""
    model = mujoco.MjModel.from_xml_path(str(mjcf_path()))
    result = {}
    for name in MOTOR_NAMES:
        actuator = model.actuator(name)
        result[name] = (float(actuator.gainprm[0]), float(actuator.forcerange[1]))
    return result


class ServoFeedforward:
    """Required joint torques [N m] of a planned whole-body motion.

    Args:
        kin: Floating-base kinematics (created if None).
        friction_speed: Joint speed [rad/s] over which the dry-friction term ramps to its
            full value (a smooth sign function).
    """

    def __init__(self, kin: NaoKinematics | None = None, friction_speed: float = 0.05) -> None:
        self.kin = kin or NaoKinematics(floating_base=True)
        if not self.kin.floating_base:
            raise ValueError("ServoFeedforward needs a floating-base NaoKinematics")
        kin = self.kin
        self._sole_ids = {s: kin.frame_id(f"{s}_sole") for s in ("l", "r")}
        if not np.array_equal(np.sort(kin.v_index), np.arange(6, kin.nv)):
            raise ValueError("unexpected Pinocchio velocity layout")
        # Pinocchio joint column order (v[6:]) -> names; the fold to motor torques.
        order = np.argsort(kin.v_index)
        self._v_names = [JOINT_NAMES[i] for i in order]
        self._fold = np.zeros((len(MOTOR_NAMES), len(self._v_names)))
        for j, name in enumerate(self._v_names):
            motor = "LHipYawPitch" if name == "RHipYawPitch" else name
            self._fold[MOTOR_NAMES.index(motor), j] = 1.0
        self._motor_weights = np.array([1.0 / JOINTS_BY_NAME[n].kp for n in MOTOR_NAMES])
        dynamics = joint_dynamics()
        self._armature = np.array([dynamics[n][0] for n in self._v_names])
        self._damping = np.array([dynamics[n][1] for n in self._v_names])
        self._friction = np.array([dynamics[n][2] for n in self._v_names])
        self.friction_speed = friction_speed

    def joint_vector(self, values: dict[str, float]) -> np.ndarray:
        """Joint values by name -> Pinocchio joint order (v[6:]); missing names are 0."""
        return np.array([values.get(n, 0.0) for n in self._v_names])

    def torques(self, joints: dict[str, float], torso: pin.SE3, weight_left: float,
                joint_velocity: dict[str, float] | None = None,
                joint_acceleration: dict[str, float] | None = None,
                base_velocity: np.ndarray | None = None,
                base_acceleration: np.ndarray | None = None) -> dict[str, float]:
        """Motor torques [N m] by motor name (``RHipYawPitch`` folded into ``LHipYawPitch``).

        Args:
            joints: All joint angles [rad].
            torso: Pose of ``base_link`` in a gravity-aligned world frame.
            weight_left: Share of the weight on the left foot in [0, 1].
            joint_velocity, joint_acceleration: [rad/s], [rad/s^2] by name (None: static).
            base_velocity, base_acceleration: (6,) spatial velocity / acceleration of
                ``base_link`` in its own frame (linear first) [m/s, rad/s, m/s^2, rad/s^2].
        """
        model, data, kin = self.kin.model, self.kin.data, self.kin
        q = kin.configuration(joints, torso)
        v = np.zeros(model.nv)
        a = np.zeros(model.nv)
        if joint_velocity is not None:
            v[6:] = self.joint_vector(joint_velocity)
        if joint_acceleration is not None:
            a[6:] = self.joint_vector(joint_acceleration)
        if base_velocity is not None:
            v[:6] = base_velocity
        if base_acceleration is not None:
            a[:6] = base_acceleration
        dynamic = joint_velocity is not None or joint_acceleration is not None or (
            base_velocity is not None or base_acceleration is not None)
        if dynamic:
            generalized = pin.rnea(model, data, q, v, a)
        else:
            generalized = pin.computeGeneralizedGravity(model, data, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        alpha = min(max(float(weight_left), 0.0), 1.0)
        jacobians = {s: pin.getFrameJacobian(model, data, i, pin.LOCAL)
                     for s, i in self._sole_ids.items()}
        if alpha >= 1.0 - 1e-6 or alpha <= 1e-6:
            jac = jacobians["l" if alpha > 0.5 else "r"]
            wrench = np.linalg.solve(jac[:, :6].T, generalized[:6])
            tau = generalized[6:] - jac[:, 6:].T @ wrench
        else:
            tau = self._double_support(generalized, jacobians["l"], jacobians["r"], alpha)
        joint_v, joint_a = v[6:], a[6:]
        tau = tau + self._armature * joint_a + self._damping * joint_v + self._friction * (
            np.tanh(joint_v / self.friction_speed) if dynamic else 0.0)
        motor = self._fold @ tau
        return dict(zip(MOTOR_NAMES, motor.tolist(), strict=True))

    def _double_support(self, generalized: np.ndarray, jac_l: np.ndarray, jac_r: np.ndarray,
                        alpha: float) -> np.ndarray:
        """Least-deflection joint torques with the normal-force split alpha (module doc)."""
        contact = np.vstack([jac_l, jac_r])  # (12, nv): v -> sole twists (LOCAL)
        mapped = self._fold @ contact[:, 6:].T  # (motors, 12): motor torque per unit wrench
        tau0 = generalized[6:]
        weights = self._motor_weights
        hessian = mapped.T @ (weights[:, None] * mapped)
        regulariser = np.concatenate([np.full(6, 1e-6 / (alpha + 0.02)),
                                      np.full(6, 1e-6 / (1.0 - alpha + 0.02))])
        hessian = hessian + np.diag(regulariser)
        linear = mapped.T @ (weights * (self._fold @ tau0))
        constraints = np.vstack([contact[:, :6].T, np.zeros((1, 12))])
        constraints[6, 2], constraints[6, 8] = 1.0 - alpha, -alpha
        rhs = np.concatenate([generalized[:6], [0.0]])
        kkt = np.block([[hessian, constraints.T], [constraints, np.zeros((7, 7))]])
        solution = np.linalg.solve(kkt, np.concatenate([linear, rhs]))
        return tau0 - contact[:, 6:].T @ solution[:12]


def sag_compensation(torques: dict[str, float], stiffness: float = 1.0,
                     margin: float = 1.0) -> dict[str, float]:
    """Target offsets ``tau / (stiffness kp)`` [rad] by motor name, with each torque first
    clipped to ``margin * stiffness`` times the motor's torque limit (the MJCF actuators)."""
    scale = max(stiffness, 1e-3)
    limits = actuator_limits()
    offsets = {}
    for name, tau in torques.items():
        kp, limit = limits[name]
        bound = margin * scale * limit
        offsets[name] = max(-bound, min(bound, tau)) / (scale * kp)
    return offsets
