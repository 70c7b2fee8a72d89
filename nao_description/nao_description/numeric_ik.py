r"""Numeric inverse kinematics: the damped iterative Jacobian algorithm of the seed notes.

For a stack of tasks (frame poses, frame positions, CoM positions) with error :math:`e(q)` and
Jacobian :math:`J(q)` over the active degrees of freedom, iterate::

    while e is too large:
        J   = J(q)                                   # stacked task Jacobian (m, k)
        de  = alpha * e                              # step on the task error, 0 < alpha <= 1
        dq  = J^T (J J^T + lambda^2 I)^-1 de         # damped least squares (singularity robust)
        q   = clamp(q (+) dq, joint limits)

Errors are in world axes, matching the LOCAL_WORLD_ALIGNED Jacobians: position error
:math:`p^* - p` [m] and rotation error :math:`\log_3(R^* R^T)` [rad]. The damped inverse
:math:`J^T (J J^T + \lambda^2 I)^{-1}` stays bounded at singularities (and for tasks with more
rows than joints, e.g. a 6-D hand pose with the 5-joint arm) where :math:`J^{-1}` or the plain
pseudo-inverse would blow up; the price is a small bias of order :math:`\lambda^2` that the
iteration removes when the target is reachable. Joint limits are enforced by projection after
every step, so every returned configuration is within limits. The shared HipYawPitch is one
degree of freedom (``NaoKinematics.coupling``). ``restarts`` retries from random within-limit
configurations when a run ends in a local minimum (our addition to the seed's algorithm).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from nao_description.joints import JOINTS_BY_NAME
from nao_description.kinematics import COUPLED_JOINTS, NaoKinematics


@dataclass(frozen=True)
class FrameTarget:
    """Put frame ``frame`` at ``pose`` (world, or base_link for a fixed base).

    Attributes:
        frame: Frame name (link or fixed frame).
        pose: Target pose.
        position_only: Ignore the orientation (3 task rows instead of 6).
        weight: Row weight (relative importance; errors are not scaled in the tolerance check).
    """

    frame: str
    pose: pin.SE3
    position_only: bool = False
    weight: float = 1.0


@dataclass(frozen=True)
class ComTarget:
    """Put the centre of mass at ``position`` [m] (3 task rows)."""

    position: np.ndarray
    weight: float = 1.0


Target = FrameTarget | ComTarget


@dataclass(frozen=True)
class NumericIkParams:
    """Parameters of :class:`NumericIk`.

    Attributes:
        alpha: Step size on the task error, in (0, 1] [-].
        damping: lambda of the damped least-squares inverse [m or rad, task units].
        max_iterations: Iterations per start.
        position_tolerance: Convergence threshold on every position error [m].
        rotation_tolerance: Convergence threshold on every rotation error [rad].
        max_step: Largest change of one coordinate per iteration [rad or m] (trust region).
        restarts: Extra starts from random within-limit configurations after a failure.
        seed: Seed of the restart generator (results are deterministic).
    """

    alpha: float = 0.8
    damping: float = 1e-3
    max_iterations: int = 150
    position_tolerance: float = 1e-6
    rotation_tolerance: float = 1e-6
    max_step: float = 0.3
    restarts: int = 5
    seed: int = 0

    def __post_init__(self) -> None:
        if not 0.0 < self.alpha <= 1.0:
            raise ValueError(f"alpha must be in (0, 1], got {self.alpha}")
        # damping 0 makes the normal equations singular for a task with more rows than joints
        # (a 6-D gripper target of the 5-joint arm)
        checks = (("damping", self.damping > 0.0), ("max_step", self.max_step > 0.0),
                  ("position_tolerance", self.position_tolerance > 0.0),
                  ("rotation_tolerance", self.rotation_tolerance > 0.0))
        for name, ok in checks:
            value = getattr(self, name)
            if not (ok and math.isfinite(value)):
                raise ValueError(f"{name} must be a positive number, got {value}")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be >= 1, got {self.max_iterations}")
        if self.restarts < 0:
            raise ValueError(f"restarts must be >= 0, got {self.restarts}")


@dataclass(frozen=True)
class NumericIkResult:
    """Outcome of :meth:`NumericIk.solve`.

    Attributes:
        q: Final configuration (within joint limits, HipYawPitch coupled).
        success: All task errors below the tolerances.
        iterations: Iterations used over all starts.
        position_error: Largest position error [m].
        rotation_error: Largest rotation error [rad].
        reason: Why not (empty on success).
    """

    q: np.ndarray
    success: bool
    iterations: int
    position_error: float
    rotation_error: float
    reason: str


class NumericIk:
    """Damped iterative Jacobian IK over a chosen set of joints.

    Args:
        kin: The kinematics (fixed or floating base). It is updated in place while solving.
        joints: Active joint names (default: all but the hands). ``RHipYawPitch`` is the same
            degree of freedom as ``LHipYawPitch``; naming either activates the pair.
        include_base: Move the floating base too (default: True for a floating-base model).
        params: Algorithm parameters.
    """

    def __init__(self, kin: NaoKinematics, joints: Sequence[str] | None = None,
                 include_base: bool | None = None,
                 params: NumericIkParams | None = None) -> None:
        self.kin = kin
        self.params = params or NumericIkParams()
        names = list(joints) if joints is not None else [
            n for n in kin.joint_names if not n.endswith("Hand")]
        if not names:
            raise ValueError("NumericIk needs at least one joint to move")
        unknown = [n for n in names if n not in JOINTS_BY_NAME]
        if unknown:
            raise KeyError(f"unknown NAO joints: {unknown}")
        use_base = kin.floating_base if include_base is None else include_base
        if use_base and not kin.floating_base:
            raise ValueError("include_base needs a floating-base NaoKinematics")
        self._selection = self._selection_matrix(names, use_base)
        self._column_q, self._column_lower, self._column_upper = self._column_limits()
        self._joint_names = names
        self._lower = np.array([JOINTS_BY_NAME[n].lower for n in kin.joint_names])
        self._upper = np.array([JOINTS_BY_NAME[n].upper for n in kin.joint_names])
        self._leader_q, self._follower_q = (kin.q_index[kin.joint_names.index(n)]
                                            for n in COUPLED_JOINTS)

    def solve(self, targets: Sequence[Target], q_init: np.ndarray) -> NumericIkResult:
        """Iterate from ``q_init`` (then from random restarts) until all targets are met.

        Raises:
            ValueError: no targets, or a non-finite ``q_init``, target pose, CoM position or
                weight (NaN would otherwise compare as converged), or a CoM position that is
                not 3 values.
        """
        if not targets:
            raise ValueError("numeric IK needs at least one target")
        if not np.isfinite(np.asarray(q_init, dtype=float)).all():
            raise ValueError("numeric IK: q_init is not finite")
        for index, target in enumerate(targets):
            values = (np.asarray(target.position, dtype=float) if isinstance(target, ComTarget)
                      else target.pose.homogeneous)
            if not (np.isfinite(values).all() and math.isfinite(target.weight)):
                raise ValueError(f"numeric IK: target {index} is not finite")
            if isinstance(target, ComTarget) and values.shape != (3,):
                raise ValueError(f"numeric IK: target {index}: a CoM position has 3 values, "
                                 f"not shape {values.shape}")
        rng = np.random.default_rng(self.params.seed)
        q_start = self._clamp(np.array(q_init, dtype=float))
        used = 0
        best: tuple[np.ndarray, float, float] | None = None
        for attempt in range(self.params.restarts + 1):
            if attempt > 0:
                q_start = self._random_start(q_init, rng)
            q, iterations, pos_err, rot_err, converged = self._descend(targets, q_start)
            used += iterations
            if converged and np.isfinite(q).all():
                return NumericIkResult(q, True, used, pos_err, rot_err, "")
            if best is None or pos_err + rot_err < best[1] + best[2]:
                best = (q, pos_err, rot_err)
        assert best is not None
        reason = (f"no convergence after {used} iterations ({self.params.restarts + 1} starts): "
                  f"position error {best[1]:.3g} m, rotation error {best[2]:.3g} rad")
        return NumericIkResult(best[0], False, used, best[1], best[2], reason)

    # ----- iteration ------------------------------------------------------------------------

    def _descend(self, targets: Sequence[Target], q: np.ndarray
                 ) -> tuple[np.ndarray, int, float, float, bool]:
        p = self.params
        for iteration in range(1, p.max_iterations + 1):
            self.kin.update(q)
            error, jacobian, pos_err, rot_err = self._stack(targets)
            if pos_err <= p.position_tolerance and rot_err <= p.rotation_tolerance:
                return q, iteration - 1, pos_err, rot_err, True
            step = self._step(jacobian @ self._selection, p.alpha * error, q)
            largest = np.max(np.abs(step))
            if largest > p.max_step:
                step *= p.max_step / largest
            q = self._clamp(pin.integrate(self.kin.model, q, self._selection @ step))
        self.kin.update(q)
        _, _, pos_err, rot_err = self._stack(targets)
        converged = pos_err <= p.position_tolerance and rot_err <= p.rotation_tolerance
        return q, p.max_iterations, pos_err, rot_err, converged

    def _step(self, jacobian: np.ndarray, de: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Damped least-squares step ``J^T (J J^T + lambda^2 I)^-1 de`` (k,).

        Joints that sit on a limit and would be pushed further out are removed from ``J`` and
        the step is recomputed (a small active set), so the other joints take over instead of
        the projection silently cancelling the step.
        """
        free = np.ones(jacobian.shape[1], dtype=bool)
        step = np.zeros(jacobian.shape[1])
        damping = (self.params.damping ** 2) * np.eye(jacobian.shape[0])
        position = np.where(self._column_q >= 0, q[np.maximum(self._column_q, 0)], 0.0)
        at_lower = (self._column_q >= 0) & (position <= self._column_lower + 1e-12)
        at_upper = (self._column_q >= 0) & (position >= self._column_upper - 1e-12)
        for _ in range(jacobian.shape[1]):
            sub = jacobian[:, free]
            step[:] = 0.0
            step[free] = sub.T @ np.linalg.solve(sub @ sub.T + damping, de)
            blocked = free & ((at_lower & (step < 0.0)) | (at_upper & (step > 0.0)))
            if not blocked.any():
                break
            free &= ~blocked
        return step

    def _stack(self, targets: Sequence[Target]) -> tuple[np.ndarray, np.ndarray, float, float]:
        """Weighted error vector, Jacobian (m, nv), largest position and rotation errors."""
        errors, rows = [], []
        pos_err = rot_err = 0.0
        for target in targets:
            if isinstance(target, ComTarget):
                e = np.asarray(target.position, dtype=float) - self.kin.com()
                j = self.kin.com_jacobian()
                pos_err = max(pos_err, float(np.linalg.norm(e)))
            else:
                pose = self.kin.frame_pose(target.frame)
                j = self.kin.frame_jacobian(target.frame)
                e_lin = target.pose.translation - pose.translation
                pos_err = max(pos_err, float(np.linalg.norm(e_lin)))
                if target.position_only:
                    e, j = e_lin, j[:3]
                else:
                    e_ang = pin.log3(target.pose.rotation @ pose.rotation.T)
                    rot_err = max(rot_err, float(np.linalg.norm(e_ang)))
                    e = np.concatenate([e_lin, e_ang])
            errors.append(target.weight * e)
            rows.append(target.weight * j)
        return np.concatenate(errors), np.vstack(rows), pos_err, rot_err

    # ----- helpers --------------------------------------------------------------------------

    def _selection_matrix(self, names: Sequence[str], use_base: bool) -> np.ndarray:
        """(nv, k) map from active reduced coordinates to ``v`` (the HYP pair is one column)."""
        kin = self.kin
        leader, follower = COUPLED_JOINTS
        columns: list[np.ndarray] = []
        if use_base:
            for i in range(6):
                column = np.zeros(kin.nv)
                column[i] = 1.0
                columns.append(column)
        seen = set()
        for name in names:
            key = leader if name == follower else name
            if key in seen:
                continue
            seen.add(key)
            column = np.zeros(kin.nv)
            column[kin.v_index[kin.joint_names.index(key)]] = 1.0
            if key == leader:
                column[kin.v_index[kin.joint_names.index(follower)]] = 1.0
            columns.append(column)
        return np.column_stack(columns)

    def _column_limits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per active column: its joint's index in ``q`` (-1 for base columns) and limits."""
        kin = self.kin
        index = np.full(self._selection.shape[1], -1)
        lower = np.full(self._selection.shape[1], -np.inf)
        upper = np.full(self._selection.shape[1], np.inf)
        for name in kin.joint_names:
            column = np.flatnonzero(self._selection[kin.v_index[kin.joint_names.index(name)]])
            if column.size and index[column[0]] < 0:
                facts = JOINTS_BY_NAME[name]
                index[column[0]] = kin.q_index[kin.joint_names.index(name)]
                lower[column[0]], upper[column[0]] = facts.lower, facts.upper
        return index, lower, upper

    def _clamp(self, q: np.ndarray) -> np.ndarray:
        """Project onto the joint limits and onto RHipYawPitch = LHipYawPitch."""
        q = q.copy()
        q[self.kin.q_index] = np.clip(q[self.kin.q_index], self._lower, self._upper)
        q[self._follower_q] = q[self._leader_q]
        return q

    def _random_start(self, q_init: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """``q_init`` with the active joints drawn uniformly within their limits."""
        q = np.array(q_init, dtype=float)
        for name in self._joint_names:
            facts = JOINTS_BY_NAME[COUPLED_JOINTS[0] if name == COUPLED_JOINTS[1] else name]
            q[self.kin.q_index[self.kin.joint_names.index(facts.name)]] = rng.uniform(
                facts.lower, facts.upper)
        return self._clamp(q)
