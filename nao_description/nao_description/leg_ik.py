r"""Closed-form inverse kinematics of the NAO legs (sole poses relative to ``base_link``).

Leg chain (side sign :math:`\sigma = +1` left, :math:`-1` right), all joints at one hip origin
:math:`h` and one ankle origin:

.. math::

    R_{foot} = R_{hyp}(q_0) R_x(q_1) R_y(q_2 + q_3 + q_4) R_x(q_5), \qquad
    p_{ankle} = h + R_{hyp}(q_0) R_x(q_1) R_y(q_2) \left(a + R_y(q_3) b\right)

with thigh :math:`a = (0, 0, -L_1)`, tibia :math:`b = (0, 0, -L_2)`, and the HipYawPitch axis
:math:`(0, 1/\sqrt2, -\sigma/\sqrt2)`, i.e.
:math:`R_{hyp}(q_0) = R_x(-\sigma\pi/4) R_y(q_0) R_x(\sigma\pi/4)`. The sole is FootHeight below
the ankle, so :math:`p_{ankle} = p_{sole} + R_{foot} (0, 0, h_{foot})`.

**Six joints (one leg alone).** With :math:`d = p_{ankle} - h` and :math:`v = R_{foot}^T d`:
the knee from the law of cosines :math:`|d|^2 = L_1^2 + L_2^2 + 2 L_1 L_2 \cos q_3`; the ankle
roll from :math:`v = R_x(-q_5) w` with :math:`w_y = 0`; the ankle pitch from
:math:`w = R_y(-q_4) u`, :math:`u = R_y(-q_3) a + b`; and :math:`q_0, q_1, q_2` from the Y-X-Y
Euler angles of :math:`R_x(\sigma\pi/4) R_{foot} R_x(-q_5) R_y(-q_3-q_4) =
R_y(q_0) R_x(q_1 + \sigma\pi/4) R_y(q_2)`. Within the hip-roll limits the middle angle is never
0, so the decomposition has no singularity.

**Five joints (HipYawPitch given).** The legs share one HipYawPitch motor. With :math:`q_0`
fixed, :math:`d' = R_{hyp}^T d = R_x(q_1) p` fixes the hip roll, the knee follows from
:math:`|d|`, the hip pitch from the direction of :math:`p` in the sagittal plane, and the sole
normal :math:`n = R_x(-q_1) R_{hyp}^T R_{foot} e_z = R_y(\Sigma) R_x(q_5) e_z` gives the ankle
roll and the pitch sum :math:`\Sigma = q_2 + q_3 + q_4`. Position and sole normal (foot
flatness) are met exactly; the foot yaw about the sole normal is what remains, reported as the
rotation residual.

**The split (documented choice).** :func:`LegIk.solve_legs` computes each leg's own
six-joint HipYawPitch, commands ``w * q0_left + (1 - w) * q0_right`` (``w =
hyp_weight_left``; 1: the left leg is exact, as the hardware gives LHipYawPitch priority;
0.5: B-Human's average; a walking controller may pass 1 or 0 to keep the support foot
exact), and solves both legs with it (five joints each). Targets from a real configuration
(consistent yaw) are met exactly by any ``w``.

Nothing is clipped silently: out-of-reach targets, joint-limit violations and yaw residuals
above tolerance give ``success=False`` with a ``reason``; the joints returned are then the best
effort (stretched leg towards the target, unclipped angles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from nao_description.joints import JOINTS_BY_NAME
from nao_description.kinematics import NaoKinematics

LEG_JOINTS = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
"""Leg joint suffixes, proximal to distal (prefix ``L`` or ``R``)."""

SIDES = ("l", "r")
_QUARTER = math.pi / 4.0


def _rot_x(angle: float) -> np.ndarray:
    return pin.utils.rotate("x", angle)


def _rot_y(angle: float) -> np.ndarray:
    return pin.utils.rotate("y", angle)


def _wrap(angle: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def _half_turn_atan(numerator: float, denominator: float) -> float:
    """``atan(numerator / denominator)`` in (-pi/2, pi/2], defined for denominator = 0."""
    angle = math.atan2(numerator, denominator)
    if angle > math.pi / 2.0:
        return angle - math.pi
    if angle <= -math.pi / 2.0:
        return angle + math.pi
    return angle


@dataclass(frozen=True)
class LegGeometry:
    """Leg dimensions read from the model [m].

    Attributes:
        hip: Hip joint origin of each side in ``base_link``, {side: (3,)}.
        thigh: HipPitch -> KneePitch distance.
        tibia: KneePitch -> AnklePitch distance.
        foot_height: AnkleRoll -> sole distance.
    """

    hip: dict[str, np.ndarray]
    thigh: float
    tibia: float
    foot_height: float

    @property
    def max_reach(self) -> float:
        """Largest hip -> ankle distance (stretched knee) [m]."""
        return self.thigh + self.tibia

    @property
    def min_reach(self) -> float:
        """Smallest hip -> ankle distance (knee folded flat) [m]."""
        return abs(self.thigh - self.tibia)

    @classmethod
    def from_kinematics(cls, kin: NaoKinematics) -> LegGeometry:
        """Read the dimensions from a fixed-base model at the zero pose and check the layout."""
        if kin.floating_base:
            raise ValueError("LegGeometry needs a fixed-base NaoKinematics")
        kin.update(kin.neutral())
        hips, thighs, tibias, feet = {}, [], [], []
        for side in SIDES:
            prefix = side.upper()
            hip = kin.frame_pose(f"{prefix}Pelvis").translation
            knee = kin.frame_pose(f"{prefix}Tibia").translation
            ankle = kin.frame_pose(f"{prefix}Ankle").translation
            sole = kin.frame_pose(f"{side}_sole").translation
            for upper, lower in ((hip, knee), (knee, ankle), (ankle, sole)):
                if not np.allclose(upper[:2], lower[:2], atol=1e-12):
                    raise ValueError(f"{prefix} leg: hip, knee, ankle and sole must be aligned")
            hips[side] = hip.copy()
            thighs.append(hip[2] - knee[2])
            tibias.append(knee[2] - ankle[2])
            feet.append(ankle[2] - sole[2])
        for values in (thighs, tibias, feet):
            if abs(values[0] - values[1]) > 1e-12:
                raise ValueError("left and right legs differ")
        return cls(hips, float(thighs[0]), float(tibias[0]), float(feet[0]))


@dataclass(frozen=True)
class LegSolution:
    """One leg's six angles [rad] (proximal to distal) and how well they meet the target.

    Attributes:
        side: ``"l"`` or ``"r"``.
        angles: HipYawPitch, HipRoll, HipPitch, KneePitch, AnklePitch, AnkleRoll.
        reach_error: Hip -> ankle distance beyond the reachable range [m] (0 when reachable).
        rotation_error: Angle of the residual sole rotation [rad] (the unmet foot yaw).
        limit_violations: Names of joints outside their limits.
    """

    side: str
    angles: tuple[float, float, float, float, float, float]
    reach_error: float
    rotation_error: float
    limit_violations: tuple[str, ...]

    def joints(self) -> dict[str, float]:
        """The angles as ``{NAOqi name: angle}``."""
        prefix = self.side.upper()
        return {prefix + suffix: a for suffix, a in zip(LEG_JOINTS, self.angles, strict=True)}


@dataclass(frozen=True)
class LegIkResult:
    """Result of :meth:`LegIk.solve_legs`.

    Attributes:
        joints: The 12 leg joint angles [rad] by NAOqi name (LHipYawPitch == RHipYawPitch).
        success: Both targets reachable, within limits and met within tolerance.
        reason: Why not (empty on success).
        left: Left-leg details.
        right: Right-leg details.
    """

    joints: dict[str, float]
    success: bool
    reason: str
    left: LegSolution
    right: LegSolution


class LegIk:
    """Analytic leg IK on the geometry of a :class:`NaoKinematics` model.

    Args:
        kin: A fixed-base model (``NaoKinematics()``), used only to read the leg geometry.
        rotation_tolerance: Largest accepted sole rotation residual [rad] for ``success``.
        limit_tolerance: Slack on joint limits [rad] for ``success`` (round-off only).
        reach_tolerance: Slack on the hip-ankle distance range [m] (round-off only).
    """

    def __init__(self, kin: NaoKinematics | None = None, rotation_tolerance: float = 1e-6,
                 limit_tolerance: float = 1e-9, reach_tolerance: float = 1e-9) -> None:
        self.geometry = LegGeometry.from_kinematics(kin or NaoKinematics())
        self.rotation_tolerance = rotation_tolerance
        self.limit_tolerance = limit_tolerance
        self.reach_tolerance = reach_tolerance
        self._tilt = {side: _rot_x(sign * _QUARTER) for side, sign in (("l", 1.0), ("r", -1.0))}
        self._bounds = {side: [(j.lower - limit_tolerance, j.upper + limit_tolerance, j.name)
                               for j in (JOINTS_BY_NAME[side.upper() + s] for s in LEG_JOINTS)]
                        for side in SIDES}

    # ----- public API -----------------------------------------------------------------------

    def solve_legs(self, T_base_lsole: pin.SE3, T_base_rsole: pin.SE3,
                   hyp_weight_left: float = 0.5) -> LegIkResult:
        """Joint angles putting both soles at their poses (in ``base_link``).

        Args:
            T_base_lsole: Target pose of ``l_sole``.
            T_base_rsole: Target pose of ``r_sole``.
            hyp_weight_left: Weight ``w`` in [0, 1] of the left leg's own HipYawPitch in the
                shared one (1: left exact, 0: right exact, 0.5: average).
        """
        if not 0.0 <= hyp_weight_left <= 1.0:
            raise ValueError(f"hyp_weight_left must be in [0, 1], got {hyp_weight_left}")
        left_target = self._target("l", T_base_lsole)
        right_target = self._target("r", T_base_rsole)
        q0_left, knee_left = self._hip_yaw_pitch(left_target)
        q0_right, knee_right = self._hip_yaw_pitch(right_target)
        q0 = hyp_weight_left * q0_left + (1.0 - hyp_weight_left) * q0_right
        left = self._solve_five(left_target, q0, knee_left)
        right = self._solve_five(right_target, q0, knee_right)
        reason = "; ".join(r for r in (self._reason(left), self._reason(right)) if r)
        return LegIkResult(left.joints() | right.joints(), not reason, reason, left, right)

    def solve_leg(self, side: str, T_base_sole: pin.SE3,
                  hip_yaw_pitch: float | None = None) -> LegSolution:
        """One leg: six-joint solution, or five joints when ``hip_yaw_pitch`` [rad] is given."""
        if side not in SIDES:
            raise ValueError(f"side must be 'l' or 'r', got {side!r}")
        target = self._target(side, T_base_sole)
        own, knee_sign = self._hip_yaw_pitch(target)
        return self._solve_five(target, own if hip_yaw_pitch is None else hip_yaw_pitch,
                                knee_sign)

    def is_success(self, leg: LegSolution) -> bool:
        """True when ``leg`` is reachable, within limits and within the rotation tolerance."""
        return not self._reason(leg)

    # ----- math -----------------------------------------------------------------------------

    def _target(self, side: str, T_base_sole: pin.SE3) -> _Target:
        """Hip -> ankle vector, foot rotation and knee magnitude of one sole target (raises
        ValueError for a non-finite pose: NaN would skip the reach test and spread to the
        other leg through the shared HipYawPitch)."""
        if not np.isfinite(T_base_sole.homogeneous).all():
            raise ValueError(f"{side} sole target is not finite")
        rotation = T_base_sole.rotation
        d = T_base_sole.translation + rotation[:, 2] * self.geometry.foot_height - (
            self.geometry.hip[side])
        distance = math.sqrt(float(d @ d))
        g = self.geometry
        reach_error = max(distance - g.max_reach, g.min_reach - distance, 0.0)
        cosine = (distance * distance - g.thigh ** 2 - g.tibia ** 2) / (2.0 * g.thigh * g.tibia)
        knee = math.acos(min(1.0, max(-1.0, cosine)))
        return _Target(side, d, rotation, knee, reach_error)

    def _six(self, target: _Target, knee_sign: float) -> tuple[float, ...]:
        """Six-joint solution of one leg alone (knee branch ``knee_sign``), angles [rad]."""
        v_x, v_y, v_z = (target.rotation.T @ target.d).tolist()
        knee = knee_sign * target.knee
        roll = _half_turn_atan(v_y, v_z)
        w_z = math.sin(roll) * v_y + math.cos(roll) * v_z
        g = self.geometry
        u_x, u_z = g.thigh * math.sin(knee), -g.thigh * math.cos(knee) - g.tibia
        pitch = _wrap(math.atan2(u_x, u_z) - math.atan2(v_x, w_z))
        n = (self._tilt[target.side] @ target.rotation @ _rot_x(-roll)
             @ _rot_y(-knee - pitch)).tolist()
        sign = 1.0 if target.side == "l" else -1.0
        q0 = math.atan2(sign * n[0][1], sign * n[2][1])
        middle = math.atan2(sign * math.hypot(n[0][1], n[2][1]), n[1][1])
        q2 = math.atan2(sign * n[1][0], -sign * n[1][2])
        return (q0, middle - sign * _QUARTER, q2, knee, pitch, roll)

    def _hip_yaw_pitch(self, target: _Target) -> tuple[float, float]:
        """(HipYawPitch [rad], knee branch) of the six-joint solution of one leg.

        The knee branch is +1 (bent forward) unless only the hyperextended branch (-1, the
        knee allows about -5 deg) keeps all six joints within their limits.
        """
        angles = self._six(target, 1.0)
        if self._violations(target.side, angles):
            negative = self._six(target, -1.0)
            if not self._violations(target.side, negative):
                return negative[0], -1.0
        return angles[0], 1.0

    def _violations(self, side: str, angles: tuple[float, ...]) -> tuple[str, ...]:
        """Names of the joints outside their limits (with the round-off slack)."""
        bounds = self._bounds[side]
        if all(lo <= a <= hi for (lo, hi, _), a in zip(bounds, angles, strict=True)):
            return ()
        return tuple(name for (lo, hi, name), a in zip(bounds, angles, strict=True)
                     if not lo <= a <= hi)

    def _solve_five(self, target: _Target, q0: float, knee_sign: float) -> LegSolution:
        """Five-joint solution with HipYawPitch ``q0`` given (see the module docstring)."""
        tilt = self._tilt[target.side]
        hyp_t = tilt.T @ _rot_y(-q0) @ tilt  # R_hyp(q0)^T
        d_x, d_y, d_z = (hyp_t @ target.d).tolist()
        q1 = _half_turn_atan(-d_y, d_z)
        c1, s1 = math.cos(q1), math.sin(q1)
        q3 = knee_sign * target.knee
        g = self.geometry
        leg_x, leg_z = -g.tibia * math.sin(q3), -g.thigh - g.tibia * math.cos(q3)
        q2 = _wrap(math.atan2(d_x, c1 * d_z - s1 * d_y) - math.atan2(leg_x, leg_z))
        foot = (_rot_x(-q1) @ hyp_t @ target.rotation).tolist()
        n_x, n_y, n_z = foot[0][2], foot[1][2], foot[2][2]
        q5 = math.atan2(-n_y, math.hypot(n_x, n_z))
        pitch_sum = math.atan2(n_x, n_z)
        q4 = _wrap(pitch_sum - q2 - q3)
        # The residual rotation (R_y(S) R_x(q5))^T foot is a yaw about the sole normal: its
        # angle follows from the achieved x and y axes against the wanted x axis.
        c_sum, s_sum, c5, s5 = math.cos(pitch_sum), math.sin(pitch_sum), math.cos(q5), math.sin(q5)
        f_x, f_y, f_z = foot[0][0], foot[1][0], foot[2][0]
        along_x = c_sum * f_x - s_sum * f_z
        along_y = s_sum * s5 * f_x + c5 * f_y + c_sum * s5 * f_z
        angles = (q0, q1, q2, q3, q4, q5)
        return LegSolution(target.side, angles, target.reach_error,
                           abs(math.atan2(along_y, along_x)), self._violations(target.side, angles))

    def _reason(self, leg: LegSolution) -> str:
        g = self.geometry
        if leg.reach_error > self.reach_tolerance:
            return (f"{leg.side}_sole out of reach: hip-ankle distance outside "
                    f"[{g.min_reach:.4f}, {g.max_reach:.4f}] m by {leg.reach_error:.6f} m")
        if leg.limit_violations:
            named = ", ".join(f"{n}={a:.4f}" for n, a in leg.joints().items()
                              if n in leg.limit_violations)
            return f"{leg.side}_sole needs joints outside their limits: {named}"
        if leg.rotation_error > self.rotation_tolerance:
            return (f"{leg.side}_sole orientation not reachable with the shared HipYawPitch: "
                    f"residual yaw {leg.rotation_error:.6f} rad")
        return ""


class _Target(NamedTuple):
    """Per-leg quantities of a sole target: side, hip -> ankle vector d [m] (base_link),
    foot rotation, knee magnitude [rad] from |d|, and reach error [m]."""

    side: str
    d: np.ndarray
    rotation: np.ndarray
    knee: float
    reach_error: float
