"""The walking controller: one call per control tick, sensors in, joint targets out.

Per tick ``k`` (sensor time ``t``; the command acts from ``t`` to ``t + T``):

1. **estimate**: CoM state (encoders + IMU tilt on the planned stance sole) and leg odometry;
2. **fall check**: IMU tilt or torso height beyond the limits -> phase FALLEN, the joints are
   held limp where they are and walking stops;
3. **pattern** (open loop, one tick ahead): the preview controller (LQR gains or OSQP) moves
   the cart-table CoM to ``t + 2T`` from the ZMP reference of the gait schedule; the posture
   (feet from the schedule and swing trajectories, torso lean, CoM) is solved by IK;
4. **feed-forward**: joint velocities and accelerations of the planned motion by central
   differences over ``t, t + T, t + 2T``; the servo feed-forward (inverse dynamics + motor
   terms) becomes target offsets ``tau / kp``;
5. **stabilizer**: capture-point feedback shifts the commanded CoM (the posture at ``t + T``
   is re-solved), gyro and tilt feedback add ankle and hip corrections;
6. the motor targets of ``t + T`` go out, clipped to the joint limits.

The walking (pattern) frame starts as ``odom``: at :meth:`WalkController.start` both are the
ground frame midway between the measured soles. They then differ by what the re-anchoring has
not seen (:meth:`WalkController.odom_to_walking` takes plans from ``odom`` into the pattern,
:meth:`WalkController.status_in_odom` takes the reported points back). Plans and velocity
commands are accepted in STANDING; a running walk can be stopped after its current step
(:meth:`request_stop`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin

from nao_description.joints import JOINTS_BY_NAME
from nao_description.kinematics import NaoKinematics
from nao_walking.cart_table import CartTable
from nao_walking.cpg import CpgGait
from nao_walking.footsteps import FootPose, Footstep, validate_plan, wrap_angle
from nao_walking.gait import DOUBLE, SINGLE, GaitSchedule, torso_yaw
from nao_walking.params import WalkParams
from nao_walking.preview_lqr import LqrPreview
from nao_walking.preview_qp import QpPreview, ZmpRegion
from nao_walking.servo_compensation import (
    MOTOR_NAMES,
    ServoFeedforward,
    actuator_limits,
    sag_compensation,
)
from nao_walking.stabilizer import Stabilizer
from nao_walking.state_estimation import (
    ComEstimator,
    LegOdometry,
    base_footprint,
    tilt_from_quaternion,
    torso_from_sole,
    yaw_of,
)
from nao_walking.velocity_steps import (
    VelocityCommand,
    body_pose,
    closing_step,
    feet_aligned,
    next_step,
    ramp,
)
from nao_walking.whole_body import WholeBodyPosture, keyframe_posture

PHASE_STANDING, PHASE_DOUBLE_SUPPORT, PHASE_SINGLE_SUPPORT, PHASE_STOPPING, PHASE_FALLEN = range(5)
SUPPORT_LEFT, SUPPORT_RIGHT, SUPPORT_BOTH = 0, 1, 2
PHASE_NAMES = ("STANDING", "DOUBLE_SUPPORT", "SINGLE_SUPPORT", "STOPPING", "FALLEN")


@dataclass
class Sensors:
    """One tick of measurements (the simulator's, or a robot's)."""

    time: float  # s
    joints: dict[str, float]  # measured angles [rad] by name
    gyro: np.ndarray  # (3,) rad/s, torso frame
    quaternion_wxyz: np.ndarray  # (4,) torso (IMU) orientation in the world
    force_left: float  # N, sum of the left FSRs
    force_right: float  # N
    cop_left: np.ndarray  # (2,) m, in l_sole
    cop_right: np.ndarray  # (2,) m, in r_sole
    velocities: dict[str, float] | None = None  # measured joint rates [rad/s] (optional)


@dataclass
class WalkStatus:
    """What the controller reports every tick (the content of nao_msgs/WalkingState)."""

    phase: int = PHASE_STANDING
    support: int = SUPPORT_BOTH
    step_index: int = 0
    steps_remaining: int = 0
    steps_done: int = 0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    com_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    zmp_reference: np.ndarray = field(default_factory=lambda: np.zeros(2))
    zmp_measured: np.ndarray = field(default_factory=lambda: np.zeros(2))
    mode: str = "zmp_preview"
    message: str = ""


@dataclass
class TickOutput:
    """Motor targets for the tick (``MOTOR_NAMES`` order) and the status."""

    positions: np.ndarray
    stiffness: np.ndarray
    status: WalkStatus
    names: tuple[str, ...] = MOTOR_NAMES


@dataclass
class _Sample:
    """The open-loop pattern at one time."""

    time: float
    com: np.ndarray  # (3, 2) cart-table state
    joints: dict[str, float]
    torso: pin.SE3
    roll: float
    left: FootPose
    right: FootPose
    support: str
    weight_left: float


class WalkController:
    """ZMP preview walking controller (see the module docstring).

    Args:
        params: All parameters (validated).
    """

    def __init__(self, params: WalkParams | None = None) -> None:
        self.params = params or WalkParams()
        self.params.validate()
        p = self.params
        self.dt = p.control_period
        self.kin = NaoKinematics()
        self.base_posture = keyframe_posture(p.posture.keyframe)
        self.pattern_posture = WholeBodyPosture(self.base_posture, self.kin)
        self.command_posture = WholeBodyPosture(self.base_posture, NaoKinematics(), iterations=1)
        self.feedforward = ServoFeedforward()
        self.estimator = ComEstimator(NaoKinematics(), self.dt, p.estimator.velocity_filter)
        self.odometry = LegOdometry(NaoKinematics())
        self.com_height = p.posture.com_height or self._keyframe_com_height()
        self.model = CartTable(self.dt, self.com_height)
        self.horizon = int(round(p.preview.horizon / self.dt))
        if p.preview.solver == "qp":
            self.preview: QpPreview | LqrPreview = QpPreview(
                self.model, self.horizon, p.preview.zmp_weight, p.preview.jerk_weight,
                constrained=p.preview.constrain_zmp)
        else:
            self.preview = LqrPreview(self.model, self.horizon, p.preview.zmp_weight, 0.0,
                                      p.preview.jerk_weight)
        self.stabilizer = Stabilizer(p.stabilizer, self.dt, math.sqrt(9.81 / self.com_height))
        self.cpg = CpgGait(p.cpg, p.posture.keyframe) if p.mode == "cpg" else None
        self._leg_kp = {n: kp for n, (kp, _) in actuator_limits().items()
                        if JOINTS_BY_NAME[n].chain in ("LLeg", "RLeg")}
        self._lower = np.array([JOINTS_BY_NAME[n].lower for n in MOTOR_NAMES])
        self._upper = np.array([JOINTS_BY_NAME[n].upper for n in MOTOR_NAMES])
        self.started = False
        self.status = WalkStatus(mode=p.mode)
        self.odom_torso = pin.SE3.Identity()  # T_odom_torso of the last tick

    # ----- set-up ---------------------------------------------------------------------------

    def _keyframe_com_height(self) -> float:
        self.kin.forward(self.kin.configuration(self.base_posture))
        sole = self.kin.frame_pose("l_sole").translation
        return float(self.kin.com()[2] - sole[2])

    def start(self, sensors: Sensors, blend_duration: float = 1.0) -> None:
        """Define the walking frame from the measured feet and start the blend to the walk
        posture (standing, CoM between the feet)."""
        kin = self.kin
        kin.forward(kin.configuration(sensors.joints))
        poses = {s: kin.frame_pose(f"{s}_sole") for s in ("l", "r")}
        mid = 0.5 * (poses["l"].translation + poses["r"].translation)
        heading = 0.5 * (yaw_of(poses["l"].rotation) + yaw_of(poses["r"].rotation))
        ground = pin.SE3(pin.utils.rotate("z", heading), mid)
        feet = {}
        for side, pose in poses.items():
            local = ground.actInv(pose)
            feet[side] = FootPose(float(local.translation[0]), float(local.translation[1]),
                                  yaw_of(local.rotation), 0.0)
        self.left, self.right = feet["l"], feet["r"]
        # IMU heading of the walking frame (the IMU reads the world; odom starts at the feet).
        torso_heading = yaw_of(ground.inverse().rotation)
        self._imu_yaw_offset = wrap_angle(self._imu_yaw(sensors) - torso_heading)
        self.schedule = GaitSchedule(self.params.gait, sensors.time, self.left, self.right)
        self.odometry.reset(self.left, self.right)
        self.estimator.reset()
        self.stabilizer.reset()
        if isinstance(self.preview, LqrPreview):
            self.preview.reset()
        center = self.schedule.center(self.left, self.right)
        self._x = np.zeros((3, 2))
        self._x[0] = center
        self._x_time = sensors.time
        self._samples: deque[_Sample] = deque()
        self._samples.append(self._pattern(sensors.time))
        self._samples.append(self._samples[0])
        self._blend_start = np.array([sensors.joints[n] for n in MOTOR_NAMES])
        self._blend_t0 = sensors.time
        self._blend_duration = max(blend_duration, 0.0)
        self.velocity: VelocityCommand | None = None
        self._step_commands: dict[int, VelocityCommand] = {}  # schedule index -> ramped command
        self._plan_targets: dict[int, FootPose] = {}
        self._relocated = -1
        self._waited: dict[int, float] = {}
        self.fallen = False
        self.started = True
        self.status = WalkStatus(mode=self.params.mode)

    # ----- requests -------------------------------------------------------------------------

    @property
    def standing(self) -> bool:
        return self.started and not self.fallen and self.status.phase == PHASE_STANDING and (
            self.velocity is None)

    def odom_to_walking(self, pose: FootPose) -> FootPose:
        """A pose in the leg-odometry frame (``/odom``) -> the walking (pattern) frame.

        Both frames start identical; they differ by what the re-anchoring has not seen (the
        odometry follows the measured feet, the pattern its re-anchored plan). The transform
        maps the odometry's body frame (between its feet) onto the pattern's, now.
        """
        if not self.started or not self.odometry.feet:
            return pose
        walking, odom = self._body_frames()
        dx, dy, dyaw = odom.relative(pose)
        return walking.compose(dx, dy, dyaw)

    def _body_frames(self) -> tuple[FootPose, FootPose]:
        """The body frame (between the feet) now, in the walking (pattern) frame and in the
        leg-odometry frame: the pair that maps one frame onto the other."""
        feet = self.schedule.feet_at(self._x_time)
        return (body_pose(feet.left, feet.right),
                body_pose(self.odometry.feet["l"], self.odometry.feet["r"]))

    def base_footprint(self) -> pin.SE3:
        """T_base_footprint of the last tick (REP-120; :func:`state_estimation.base_footprint`
        from the leg odometry's torso and its forward kinematics of the measured joints)."""
        kin = self.odometry.kin
        return base_footprint(self.odom_torso, kin.frame_pose("l_sole"),
                              kin.frame_pose("r_sole"))

    def status_in_odom(self, status: WalkStatus) -> WalkStatus:
        """``status`` with its points (CoM, its velocity, the ZMPs) moved from the walking
        (pattern) frame into the leg-odometry frame (``/odom``): the inverse of
        :meth:`odom_to_walking` (a point at (dx, dy) in the pattern's body frame goes to
        (dx, dy) in the odometry's; vectors turn by the yaw between the two)."""
        if not self.started or not self.odometry.feet:
            return status
        walking, odom = self._body_frames()
        turn = odom.yaw - walking.yaw
        c, s = math.cos(turn), math.sin(turn)

        def point(xy: np.ndarray) -> np.ndarray:
            dx, dy, _ = walking.relative(FootPose(float(xy[0]), float(xy[1]), 0.0))
            moved = odom.compose(dx, dy, 0.0)
            return np.array([moved.x, moved.y, *xy[2:]])

        def vector(v: np.ndarray) -> np.ndarray:
            return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], *v[2:]])

        return replace(status, com=point(status.com), com_velocity=vector(status.com_velocity),
                       zmp_reference=point(status.zmp_reference),
                       zmp_measured=point(status.zmp_measured))

    def set_plan(self, steps: list[Footstep], now: float) -> str:
        """Walk ``steps`` (walking frame). Returns "" if accepted, else why not."""
        if not self.started:
            return "the controller has not started"
        if self.fallen:
            return "the robot has fallen"
        if not self.standing or now < self.schedule.end_time:
            return "the robot is walking; stop it first"
        if not steps:
            return "the plan has no steps"
        if self.cpg is not None:
            return "footstep plans need mode 'zmp_preview' (the CPG walk is open loop)"
        left, right = self.schedule.end_feet
        reason = validate_plan(steps, left, right, self.params.limits)
        if reason:
            return reason
        self.schedule = GaitSchedule(self.params.gait, now, left, right, list(steps))
        self._step_commands = {}
        self._plan_targets = {i: step.pose for i, step in enumerate(steps)}
        self._relocated = -1
        self._waited = {}
        return ""

    def set_velocity(self, command: VelocityCommand | None, now: float) -> str:
        """Walk with a body velocity (None or zero: stop after closing the feet). Returns why
        a command was not taken ("" when it was, or when there is nothing to do)."""
        if not self.started or self.fallen:
            return ""
        if command is not None and command.is_zero():
            command = None
        if command is None:
            if self.velocity is not None:
                self.velocity = None
                self._finish_velocity_walk(now)
            return ""
        if self.velocity is None and now < self.schedule.end_time:
            return ("a footstep plan runs, or the walk is stopping (its last steps close the "
                    "feet)")
        changed = self.velocity is None or command != self.velocity
        self.velocity = command
        if changed:
            keep = self.schedule.first_replaceable_step(now)
            if now >= self.schedule.end_time:
                left, right = self.schedule.end_feet
                self.schedule = GaitSchedule(self.params.gait, now, left, right)
                self._step_commands = {}
                self._plan_targets = {}
                self._relocated = -1
                self._waited = {}
                keep = 0
            self.schedule.truncate(keep)
            self._extend_velocity_walk(now)
        return ""

    def request_stop(self, now: float) -> int:
        """Stop after the steps already begun (their transfer started). Returns how many
        steps of the current plan will have been executed."""
        self.velocity = None
        keep = self.schedule.first_replaceable_step(now)
        self.schedule.truncate(keep)
        return keep

    # ----- velocity walking -----------------------------------------------------------------

    def _step_time(self) -> float:
        g = self.params.gait
        return g.step_duration + g.transfer_duration

    def _extend_velocity_walk(self, now: float) -> None:
        command = self.velocity
        if command is None:
            return
        current = self.schedule.first_replaceable_step(now)
        while len(self.schedule.steps) < current + self.params.velocity.steps_ahead:
            left, right = self.schedule.end_feet
            last = self.schedule.steps[-1].side if self.schedule.steps else None
            if last is None:
                # Start with the foot that leads the sideways / turning motion.
                lead = command.vy if abs(command.vy) > 1e-4 else command.wz
                swing = "r" if lead < 0 else "l"
            else:
                swing = "r" if last == "l" else "l"
            self._append_velocity_step(swing, command)

    def _append_velocity_step(self, swing: str, command: VelocityCommand) -> None:
        """Append the next step towards ``command``, ramped from the last step's command."""
        index = len(self.schedule.steps)
        previous = self._step_commands.get(index - 1, VelocityCommand())
        stepped = ramp(previous, command, self.params.velocity.acceleration, self._step_time())
        left, right = self.schedule.end_feet
        step, _ = next_step(swing, left, right, stepped, self._step_time(),
                            self._nominal_width(), self.params.limits)
        self.schedule.append(step)
        self._step_commands[index] = stepped

    def _finish_velocity_walk(self, now: float) -> None:
        keep = self.schedule.first_replaceable_step(now)
        self.schedule.truncate(keep)
        # Slow down at the acceleration limit, then close the feet.
        while (self.schedule.steps and not self._step_commands.get(
                len(self.schedule.steps) - 1, VelocityCommand()).is_zero(0.01)):
            last = self.schedule.steps[-1].side
            self._append_velocity_step("r" if last == "l" else "l", VelocityCommand())
        left, right = self.schedule.end_feet
        width = self._nominal_width()
        if self.schedule.steps and not feet_aligned(left, right, width):
            last = self.schedule.steps[-1].side
            swing = "r" if last == "l" else "l"
            self.schedule.append(closing_step(swing, left, right, width, self.params.limits))

    def _nominal_width(self) -> float:
        return float(np.linalg.norm(self.left.xy - self.right.xy)) if self.started else 0.1

    # ----- the pattern ----------------------------------------------------------------------

    def _zmp_window(self, t: float) -> np.ndarray:
        return self.schedule.zmp_reference(t + self.dt * np.arange(1, self.horizon + 1))

    def _advance_model(self) -> None:
        """Move the cart-table state one period further (to ``_x_time + dt``)."""
        t = self._x_time
        window = self._zmp_window(t)
        if isinstance(self.preview, LqrPreview):
            now = self.schedule.zmp_reference(np.array([t]))[0]
            jerk = self.preview.control(self._x, now, window)
        else:
            region = None
            if self.preview.constrained:
                times = t + self.dt * np.arange(1, self.horizon + 1)
                c, y, h = self.schedule.support_regions(times, self.params.preview.zmp_margin)
                region = ZmpRegion(c, y, h)
            jerk = self.preview.solve(self._x, window, region).first_jerk
        self._x = self.model.step(self._x, jerk)
        self._x_time = t + self.dt

    def _pattern(self, t: float) -> _Sample:
        """Posture of the pattern at ``t`` from the current cart-table state."""
        p = self.params.posture
        feet = self.schedule.feet_at(t)
        yaw = torso_yaw(feet.left, feet.right)
        com = np.array([self._x[0, 0], self._x[0, 1], self.com_height])
        sway = self._sway(com[:2], feet.left, feet.right, yaw)
        roll = float(np.clip(-p.lateral_lean * sway, -p.max_lean, p.max_lean))
        extra = {}
        if p.arm_abduction:
            extra["LShoulderRoll"] = self.base_posture["LShoulderRoll"] + p.arm_abduction * max(
                sway, 0.0)
            extra["RShoulderRoll"] = self.base_posture["RShoulderRoll"] - p.arm_abduction * max(
                -sway, 0.0)
        weight = self.schedule.support_weight_left(t)
        hyp_weight = 1.0 if weight > 0.99 else (0.0 if weight < 0.01 else 0.5)
        posture = self.pattern_posture.solve(com, feet.left, feet.right, yaw, p.torso_pitch,
                                             roll, extra, hyp_weight)
        phase = feet.phase
        support = phase.support if phase is not None and phase.kind == SINGLE else "both"
        return _Sample(t, self._x.copy(), posture.joints, posture.torso, roll, feet.left,
                       feet.right, support, weight)

    @staticmethod
    def _sway(com_xy: np.ndarray, left: FootPose, right: FootPose, yaw: float) -> float:
        """Lateral CoM offset [m] from the midline of the feet (+: towards the left sole)."""
        mid = 0.5 * (left.xy + right.xy)
        lateral = np.array([-math.sin(yaw), math.cos(yaw)])
        return float((com_xy - mid) @ lateral)

    # ----- the tick -------------------------------------------------------------------------

    def tick(self, sensors: Sensors) -> TickOutput:
        """Targets for the tick of ``sensors`` (see the module docstring)."""
        if not self.started:
            self.start(sensors)
        p = self.params
        t = sensors.time
        if self.fallen:
            return self._fallen_output(sensors)
        if self.cpg is not None:
            return self._cpg_tick(sensors)
        if self.velocity is not None:
            self._extend_velocity_walk(t)
        # Pattern samples for t + dt and t + 2 dt (the model runs one tick ahead).
        while self._x_time < t + 2.0 * self.dt - 1e-9:
            self._advance_model()
            self._samples.append(self._pattern(self._x_time))
        while len(self._samples) > 3:
            self._samples.popleft()
        previous, target, ahead = self._samples
        estimate = self.estimator.update(sensors.joints, sensors.quaternion_wxyz,
                                         target.left, target.right, target.weight_left)
        odom_torso = self.odometry.update(sensors.joints, sensors.quaternion_wxyz,
                                          sensors.force_left, sensors.force_right)
        self._wait_for_touchdown(t, sensors)
        self._relocate_landed_foot(t, sensors)
        reason = self._fall_reason(estimate.roll, estimate.pitch, estimate.torso)
        if reason:
            self.fallen = True
            self.velocity = None
            self.status.message = reason
            self.odom_torso = odom_torso  # also on a first tick that finds the robot down
            return self._fallen_output(sensors)
        joints = dict(target.joints)
        if p.stabilizer.enabled:
            correction = self.stabilizer.update(
                sensors.gyro, estimate.roll, estimate.pitch, target.roll, p.posture.torso_pitch,
                estimate.position, estimate.velocity, target.com[0], target.com[1],
                target.support)
        else:
            correction = None
        offset = correction.com_offset if correction is not None else np.zeros(2)
        if np.any(offset != 0.0):
            com = np.array([target.com[0, 0] + offset[0], target.com[0, 1] + offset[1],
                            self.com_height])
            yaw = torso_yaw(target.left, target.right)
            hyp = 1.0 if target.weight_left > 0.99 else (0.0 if target.weight_left < 0.01
                                                         else 0.5)
            posture = self.command_posture.solve(com, target.left, target.right, yaw,
                                                 p.posture.torso_pitch, target.roll, None, hyp)
            joints.update({n: v for n, v in posture.joints.items()
                           if JOINTS_BY_NAME[n].chain in ("LLeg", "RLeg")})
        command = np.array([joints[n] for n in MOTOR_NAMES])
        if p.feedforward.enabled:
            command += self._feedforward(previous, target, ahead)
            if p.feedforward.velocity_feedback > 0.0 and sensors.velocities is not None:
                command += self._velocity_feedback(sensors.velocities, previous, ahead)
        if correction is not None:
            for name, value in correction.joints.items():
                command[MOTOR_NAMES.index(name)] += value
        command = self._blend(t, command)
        command = np.clip(command, self._lower, self._upper)
        self._update_status(t, target, estimate, sensors, odom_torso)
        return TickOutput(command, np.full(len(MOTOR_NAMES), p.stiffness), self.status)

    def _wait_for_touchdown(self, t: float, sensors: Sensors) -> None:
        """At the end of a swing whose foot has not touched down yet (FSRs below
        ``touchdown_force`` and the sole still above the stance sole by the encoders), extend
        the swing by one tick, up to ``touchdown_wait`` per step: the weight moves onto a foot
        only once it is on the ground."""
        p = self.params.stabilizer
        if not p.enabled or p.touchdown_wait <= 0.0:
            return
        phase = self.schedule.phase_at(t)
        if phase is None or phase.kind != SINGLE or t + 1.5 * self.dt < phase.end:
            return
        waited = self._waited.get(phase.step_index, 0.0)
        if waited >= p.touchdown_wait - 1e-9:
            return
        swing = phase.swing_side
        load = sensors.force_left if swing == "l" else sensors.force_right
        kin = self.estimator.kin
        height = kin.frame_pose(f"{phase.support}_sole").actInv(
            kin.frame_pose(f"{swing}_sole")).translation[2]
        if load < p.touchdown_force and height > 0.002:
            self.schedule.delay(t, self.dt)
            self._waited[phase.step_index] = waited + self.dt

    def _relocate_landed_foot(self, t: float, sensors: Sensors) -> None:
        """At the last tick of a transfer (both feet down), measure where the foot that just
        landed stands relative to the other one (FK of the encoders) and re-anchor the
        remaining schedule on it (see ``GaitSchedule.relocate``). Skipped when that foot is
        not really down: its sole more than 5 mm above or tilted against the other sole, or
        more than 1.5 mm above it with less than 10 N on its FSRs (after a short transfer the
        landed foot carries only 2-7 N at this tick, though flat on the floor). The shift is
        clipped to ``relocate_limit``."""
        if not (self.params.stabilizer.enabled and self.params.stabilizer.relocate):
            return
        schedule = self.schedule
        phase = schedule.phase_at(t)
        stopping = phase is None and schedule.stopping(t)
        if phase is not None and (phase.kind != DOUBLE or phase.step_index == 0
                                  or t + 1.5 * self.dt < phase.end):
            return
        if stopping and t + 1.5 * self.dt < schedule.steps_end_time + 0.5 * (
                schedule.end_time - schedule.steps_end_time):
            return
        if phase is None and not stopping:
            return
        index = (phase.step_index if phase is not None else len(schedule.steps)) - 1
        if index < 0 or getattr(self, "_relocated", -1) == index:
            return
        landed = schedule.steps[index].side
        anchor = "r" if landed == "l" else "l"
        feet = schedule.feet_at(t)
        anchor_pose = feet.left if anchor == "l" else feet.right
        self._relocated = index  # one attempt per landing
        load = sensors.force_left if landed == "l" else sensors.force_right
        kin = self.estimator.kin
        relative = kin.frame_pose(f"{anchor}_sole").actInv(kin.frame_pose(f"{landed}_sole"))
        height = abs(relative.translation[2])
        if height > 0.005 or relative.rotation[2, 2] < math.cos(0.05) or (
                load < 10.0 and height > 0.0015):
            return  # not down: loaded and flat within 5 mm, or flat within 1.5 mm
        anchor_se3 = pin.SE3(pin.utils.rotate("z", anchor_pose.yaw),
                             np.array([anchor_pose.x, anchor_pose.y, 0.0]))
        # Torsional slip of the anchor foot is invisible to the kinematics: the IMU heading
        # against the heading the kinematics predict tells how much the anchor has turned.
        torso_fk = torso_from_sole(kin.frame_pose(f"{anchor}_sole"),
                                   tilt_from_quaternion(sensors.quaternion_wxyz), anchor_pose)
        slip = wrap_angle(self._imu_yaw(sensors) - self._imu_yaw_offset
                          - yaw_of(torso_fk.rotation))
        slip = max(-0.1, min(0.1, slip))
        turned = pin.SE3(pin.utils.rotate("z", slip), np.zeros(3))
        anchor_se3 = pin.SE3(turned.rotation @ anchor_se3.rotation, anchor_se3.translation)
        world = anchor_se3 * relative
        planned = self._plan_targets.get(index, schedule.steps[index].pose)
        shift = world.translation[:2] - planned.xy
        limit = self.params.stabilizer.relocate_limit
        norm = float(np.linalg.norm(shift))
        if norm > limit:
            shift *= limit / norm
        pose = FootPose(planned.x + float(shift[0]), planned.y + float(shift[1]),
                        yaw_of(world.rotation), anchor_pose.z)
        schedule.relocate(landed, pose, t)

    @staticmethod
    def _imu_yaw(sensors: Sensors) -> float:
        w, x, y, z = (float(v) for v in sensors.quaternion_wxyz)
        return yaw_of(pin.Quaternion(w, x, y, z).normalized().toRotationMatrix())

    def _cpg_tick(self, sensors: Sensors) -> TickOutput:
        """Open-loop CPG walk (``mode == "cpg"``): velocity commands only, no stabilizer."""
        t = sensors.time
        weight = 0.5
        total = sensors.force_left + sensors.force_right
        if total > 1.0:
            weight = sensors.force_left / total
        estimate = self.estimator.update(sensors.joints, sensors.quaternion_wxyz, self.left,
                                         self.right, weight)
        odom_torso = self.odometry.update(sensors.joints, sensors.quaternion_wxyz,
                                          sensors.force_left, sensors.force_right)
        reason = self._fall_reason(estimate.roll, estimate.pitch, estimate.torso)
        if reason:
            self.fallen = True
            self.velocity = None
            self.status.message = reason
            self.odom_torso = odom_torso  # also on a first tick that finds the robot down
            return self._fallen_output(sensors)
        speed = self.velocity.vx if self.velocity is not None else 0.0
        joints = self.cpg.targets(t, speed, self.velocity is not None)
        command = self._blend(t, np.array([joints[n] for n in MOTOR_NAMES]))
        s = self.status
        if self.cpg.walking:
            single = min(sensors.force_left, sensors.force_right) < 0.1 * max(total, 1.0)
            s.phase = PHASE_SINGLE_SUPPORT if single else PHASE_DOUBLE_SUPPORT
            s.support = SUPPORT_BOTH if not single else (
                SUPPORT_LEFT if sensors.force_left > sensors.force_right else SUPPORT_RIGHT)
        else:
            s.phase, s.support = PHASE_STANDING, SUPPORT_BOTH
        s.com, s.com_velocity = estimate.position, estimate.velocity
        s.mode = "cpg"
        self.odom_torso = odom_torso
        return TickOutput(np.clip(command, self._lower, self._upper),
                          np.full(len(MOTOR_NAMES), self.params.stiffness), s)

    def _feedforward(self, previous: _Sample, target: _Sample, ahead: _Sample) -> np.ndarray:
        """Target offsets [rad] (MOTOR_NAMES order) of the planned motion at ``target``."""
        p = self.params.feedforward
        dt = self.dt
        names = list(target.joints)
        q0 = np.array([previous.joints[n] for n in names])
        q1 = np.array([target.joints[n] for n in names])
        q2 = np.array([ahead.joints[n] for n in names])
        scale = p.dynamic_scale
        velocity = dict(zip(names, (scale * (q2 - q0) / (2 * dt)).tolist(), strict=True))
        acceleration = dict(zip(names, (scale * (q2 - 2 * q1 + q0) / dt ** 2).tolist(),
                                strict=True))
        twist_in = pin.log6(previous.torso.actInv(target.torso)).vector / dt
        twist_out = pin.log6(target.torso.actInv(ahead.torso)).vector / dt
        base_velocity = scale * 0.5 * (twist_in + twist_out)
        base_acceleration = scale * (twist_out - twist_in) / dt
        torques = self.feedforward.torques(target.joints, target.torso, target.weight_left,
                                           velocity, acceleration, base_velocity,
                                           base_acceleration)
        offsets = sag_compensation(torques, self.params.stiffness, p.torque_margin)
        return np.array([offsets[n] for n in MOTOR_NAMES])

    def _velocity_feedback(self, measured: dict[str, float], previous: _Sample,
                           ahead: _Sample) -> np.ndarray:
        """Extra damping of the leg motors through their targets:
        ``-K_v (qdot_measured - qdot_planned) / kp`` (the servos have only P gain)."""
        gain = self.params.feedforward.velocity_feedback
        out = np.zeros(len(MOTOR_NAMES))
        for i, name in enumerate(MOTOR_NAMES):
            if name not in self._leg_kp:
                continue
            planned = (ahead.joints[name] - previous.joints[name]) / (2.0 * self.dt)
            out[i] = -gain * (measured.get(name, planned) - planned) / (
                self._leg_kp[name] * self.params.stiffness)
        return out

    def _blend(self, t: float, command: np.ndarray) -> np.ndarray:
        """Cosine blend from the posture measured at start into the walk targets."""
        if self._blend_duration <= 0.0:
            return command
        s = min(max((t - self._blend_t0) / self._blend_duration, 0.0), 1.0)
        weight = (1.0 - math.cos(math.pi * s)) / 2.0
        return self._blend_start + weight * (command - self._blend_start)

    def _fall_reason(self, roll: float, pitch: float, torso: pin.SE3) -> str:
        f = self.params.fall
        tilt = math.acos(max(-1.0, min(1.0, math.cos(roll) * math.cos(pitch))))
        if tilt > f.max_tilt:
            return f"torso tilt {math.degrees(tilt):.0f} deg"
        height = float(torso.translation[2])
        if height < f.min_height:
            return f"torso {height:.2f} m above the stance sole"
        return ""

    def _fallen_output(self, sensors: Sensors) -> TickOutput:
        self.status.phase = PHASE_FALLEN
        held = np.array([sensors.joints[n] for n in MOTOR_NAMES])
        stiffness = np.full(len(MOTOR_NAMES), self.params.fall.fallen_stiffness)
        return TickOutput(np.clip(held, self._lower, self._upper), stiffness, self.status)

    def _update_status(self, t: float, target: _Sample, estimate, sensors: Sensors,
                       odom_torso: pin.SE3) -> None:
        s = self.status
        schedule = self.schedule
        phase = schedule.phase_at(t)
        if phase is None:
            s.phase = PHASE_STOPPING if schedule.stopping(t) else PHASE_STANDING
            s.support = SUPPORT_BOTH
            s.step_index = len(schedule.steps)
        else:
            s.phase = PHASE_SINGLE_SUPPORT if phase.kind == SINGLE else PHASE_DOUBLE_SUPPORT
            s.support = SUPPORT_BOTH if phase.kind == DOUBLE else (
                SUPPORT_LEFT if phase.support == "l" else SUPPORT_RIGHT)
            s.step_index = phase.step_index
        s.steps_done = self.steps_done(t)
        s.steps_remaining = len(schedule.steps) - s.steps_done
        s.com = estimate.position
        s.com_velocity = estimate.velocity
        s.zmp_reference = schedule.zmp_reference(np.array([t]))[0]
        s.zmp_measured = self._measured_zmp(sensors, target)
        s.mode = self.params.mode
        self.odom_torso = odom_torso

    def steps_done(self, t: float) -> int:
        """Steps whose swing has ended by ``t``."""
        done = 0
        for ph in self.schedule.phases:
            if ph.kind == SINGLE and ph.end <= t + 1e-9:
                done = ph.step_index + 1
        return done

    @staticmethod
    def _measured_zmp(sensors: Sensors, target: _Sample) -> np.ndarray:
        """CoP of both feet in the walking frame (FSR CoPs on the planned sole poses)."""
        total = sensors.force_left + sensors.force_right
        if total < 1.0:
            return np.zeros(2)
        left = target.left.transform(np.asarray(sensors.cop_left, dtype=float))
        right = target.right.transform(np.asarray(sensors.cop_right, dtype=float))
        return (sensors.force_left * left + sensors.force_right * right) / total
