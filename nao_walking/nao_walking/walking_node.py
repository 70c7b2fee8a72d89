"""The walking node: answers every sensor tick of the simulator with a JointCommand.

Subscribes ``/joint_states``, ``/imu/data``, ``/foot_pressure`` (a tick is processed once all
three with the same stamp have arrived; its ``tick`` is stamp / control period, as the
simulator's lockstep mode needs) and ``/cmd_vel``. Publishes ``/joint_commands``,
``/walking/state``, ``/odom`` and ``odom -> base_link`` on ``/tf`` (leg odometry), with
REP-120's ``base_link -> base_footprint`` (parameter ``footprint_frame``, empty: not
published) in the same message. Serves the
``/execute_footsteps`` action (feedback: current step and WalkingState; cancel stops after the
current step, in double support).

Bad input: ``/cmd_vel`` with NaN stops the walk, values beyond the limits are clipped (both
with a throttled warning); a plan in a frame that ``/tf_static`` connects to ``odom`` (e.g.
``map``) is moved into ``odom``, and plans in other frames, with malformed poses, or with
unreachable or crossing steps are rejected with a result message; the controller only accepts
plans while standing, one at a time (a second goal is rejected). A stamp jumping back or
ahead by more than a second (``/sim/reset``) restarts the controller from the measured
posture.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin
import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from sensor_msgs.msg import Imu, JointState

from nao_common.dataclass_params import convert, from_flat, to_flat
from nao_common.lean_spin_node import start_node, until_shutdown
from nao_common.ros_params import declare_flat
from nao_common.tf_tree import TransformTree, apply_planar, matrix
from nao_msgs.action import ExecuteFootsteps
from nao_msgs.msg import FootPressure, JointCommand, WalkingState
from nao_walking import conversions as conv
from nao_walking.params import WalkParams
from nao_walking.velocity_steps import sanitize_velocity
from nao_walking.walk_controller import PHASE_FALLEN, PHASE_STANDING, WalkController
from tf2_msgs.msg import TFMessage

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)  # as tf2's broadcaster
TF_STATIC_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
WARN_THROTTLE = 2.0  # s of wall time between repeated warnings
# /odom covariance diagonals (x, y, z [m²], roll, pitch, yaw [rad²]; twist per s): the
# starting values diff_drive_controller's examples give wheel odometry, for a user to tune
# (parameters pose_covariance_diagonal, twist_covariance_diagonal); zeros told
# robot_localization the leg odometry was exact
ODOM_COVARIANCE = (0.001, 0.001, 0.001, 0.001, 0.001, 0.03)


def covariance_diagonal(name: str, value) -> tuple[float, ...]:
    """Six finite variances >= 0 (raises ValueError naming the parameter)."""
    try:
        values = convert(name, value, ODOM_COVARIANCE)
    except (TypeError, ValueError):
        values = ()
    if len(values) != 6 or not all(math.isfinite(v) and v >= 0 for v in values):
        raise ValueError(f"{name} must be 6 finite variances >= 0 (x, y, z, roll, pitch, "
                         f"yaw), got {value}")
    return values


#: The node's own parameters beside WalkParams' (config/walking.yaml lists both).
NODE_DEFAULTS = {"odom_frame": "odom", "base_frame": "base_link",
                 "footprint_frame": "base_footprint", "feedback_period": 0.1,
                 "pose_covariance_diagonal": list(ODOM_COVARIANCE),
                 "twist_covariance_diagonal": list(ODOM_COVARIANCE)}


class WalkingNode(Node):
    def __init__(self) -> None:
        super().__init__("walking")
        flat = declare_flat(self, to_flat(WalkParams()) | NODE_DEFAULTS)
        self.odom_frame = str(flat.pop("odom_frame"))
        self.base_frame = str(flat.pop("base_frame"))
        self.footprint_frame = str(flat.pop("footprint_frame"))  # "": not published
        self.feedback_period = convert("feedback_period", flat.pop("feedback_period"), 0.1)
        if self.feedback_period <= 0:
            raise ValueError(f"feedback_period must be positive [s], got "
                             f"{self.feedback_period}")
        self.covariances = [covariance_diagonal(name, flat.pop(name))
                            for name in ("pose_covariance_diagonal", "twist_covariance_diagonal")]
        self.params = from_flat(WalkParams, flat)
        self.controller = WalkController(self.params)
        self.period_ns = round(self.params.control_period * 1e9)
        self._pending: dict[str, dict[int, object]] = {"joints": {}, "imu": {}, "pressure": {}}
        self._last_tick: int | None = None
        self._last_cmd_vel: float | None = None
        self._last_torso: pin.SE3 | None = None
        self._last_command: JointCommand | None = None  # the answer to tick _last_tick
        self._warned: dict[str, float] = {}
        self.now = 0.0
        self._goal: _Goal | None = None

        self.pub_command = self.create_publisher(JointCommand, "/joint_commands", QOS)
        self.pub_state = self.create_publisher(WalkingState, "/walking/state", QOS)
        self.pub_odom = self.create_publisher(Odometry, "/odom", QOS)
        self.pub_tf = self.create_publisher(TFMessage, "/tf", TF_QOS)
        self.create_subscription(JointState, "/joint_states",
                                 lambda m: self.on_sensor("joints", m), QOS)
        self.create_subscription(Imu, "/imu/data", lambda m: self.on_sensor("imu", m), QOS)
        self.create_subscription(FootPressure, "/foot_pressure",
                                 lambda m: self.on_sensor("pressure", m), QOS)
        self.create_subscription(Twist, "/cmd_vel", self.on_cmd_vel, QOS)
        # Plans in another frame (e.g. map) are moved into odom by the static transforms
        # (/tf is not read: its 100 Hz robot transforms would load the lockstep loop).
        self.static_tf = TransformTree()
        self.create_subscription(TFMessage, "/tf_static", self.on_tf_static, TF_STATIC_QOS)
        # Single-threaded: the action's execute coroutine awaits a future the tick completes.
        self.action = ActionServer(self, ExecuteFootsteps, "/execute_footsteps",
                                   self.execute, goal_callback=self.on_goal,
                                   cancel_callback=lambda _goal: CancelResponse.ACCEPT)
        self.get_logger().info(
            f"walking controller ready ({self.params.mode}, preview {self.params.preview.solver},"
            f" step {self.params.gait.step_duration:g} + {self.params.gait.transfer_duration:g} s)")

    # ----- ticks ----------------------------------------------------------------------------

    def on_sensor(self, kind: str, msg) -> None:
        stamp = conv.stamp_ns(msg.header.stamp)
        pending = self._pending[kind]
        pending[stamp] = msg
        if all(stamp in p for p in self._pending.values()):
            joints = self._pending["joints"].pop(stamp)
            imu = self._pending["imu"].pop(stamp)
            pressure = self._pending["pressure"].pop(stamp)
            for p in self._pending.values():  # older, incomplete ticks will never complete
                for old in [s for s in p if s < stamp]:
                    del p[old]
            self.process(joints, imu, pressure)
        elif len(pending) > 50:
            del pending[min(pending)]

    def process(self, joints: JointState, imu: Imu, pressure: FootPressure) -> None:
        stamp_ns = conv.stamp_ns(joints.header.stamp)
        tick = round(stamp_ns / self.period_ns)
        if self._last_command is not None and tick == self._last_tick:
            # the simulator sent this tick again (our answer was late or lost): the same
            # answer, without stepping the controller, the odometry and /tf a second time
            self.pub_command.publish(self._last_command)
            return
        try:
            sensors = conv.sensors_from_msgs(joints, imu, pressure)
        except conv.ConversionError as error:
            self._hold(tick, joints.header.stamp, f"skipping tick {tick}: {error}")
            return
        self.now = sensors.time
        restarted = self._last_tick is None or tick < self._last_tick or (
            tick - self._last_tick > round(1e9 / self.period_ns))
        try:
            if restarted:
                if self._last_tick is not None:
                    self.get_logger().warn(f"tick jumped to {tick}: restarting the walk")
                    self._abort_goal("the simulation was reset")
                    self.controller = WalkController(self.params)
                    self._last_cmd_vel = None
                self.controller.start(sensors)
            self._check_cmd_vel_timeout(sensors.time)
            out = self.controller.tick(sensors)
        except (KeyError, ValueError) as error:
            self._hold(tick, joints.header.stamp, f"cannot control tick {tick}: {error}")
            return
        status = self.controller.status_in_odom(out.status)  # the points in /odom's frame
        torso = self.controller.odom_torso
        self._last_command = conv.command_to_msg(out, tick, joints.header.stamp)
        self.pub_command.publish(self._last_command)
        self.pub_state.publish(conv.state_to_msg(status, joints.header.stamp, self.odom_frame))
        twist = np.zeros(6)
        elapsed = 0.0 if restarted else (tick - self._last_tick) * self.params.control_period
        if self._last_torso is not None and elapsed > 0:  # (ticks may have been lost)
            twist = pin.log6(self._last_torso.actInv(torso)).vector / elapsed
        self._last_torso = torso
        self._last_tick = tick
        footprint = ((self.footprint_frame, self.controller.base_footprint())
                     if self.footprint_frame else None)
        odom, tf = conv.odometry_to_msgs(torso, twist, joints.header.stamp, self.odom_frame,
                                         self.base_frame, *self.covariances, footprint)
        self.pub_odom.publish(odom)
        self.pub_tf.publish(tf)
        if status.phase == PHASE_FALLEN and status.message:
            self._warn("fallen", f"fallen: {status.message}")
        self._update_goal(status)

    def _hold(self, tick: int, stamp, reason: str) -> None:
        """A tick the controller cannot use: answer it with the last command (the posture
        held), so that a lockstep simulator goes on (it waited for ever, re-sending the same
        tick), and end a running plan."""
        self._warn("tick", reason)
        self._abort_goal(f"a tick could not be controlled: {reason}")
        last = self._last_command
        if last is not None:
            command = JointCommand(tick=tick, name=last.name, position=last.position,
                                   stiffness=last.stiffness)
            command.header.stamp = stamp
            self.pub_command.publish(command)

    # ----- velocity -------------------------------------------------------------------------

    def on_cmd_vel(self, msg: Twist) -> None:
        v = self.params.velocity
        command, warning = sanitize_velocity(msg.linear.x, msg.linear.y, msg.angular.z,
                                             v.max_forward, v.max_backward, v.max_lateral,
                                             v.max_turn)
        if warning:
            self._warn("cmd_vel", warning)
        if not self.controller.started:
            return
        if self._goal is not None:
            self._warn("cmd_vel_busy", "ignoring /cmd_vel while a footstep plan runs")
            return
        refused = self.controller.set_velocity(command, self.now)
        if refused:  # it was dropped silently
            self._warn("cmd_vel_stopping", f"ignoring /cmd_vel: {refused}")
            return
        self._last_cmd_vel = self.now

    def _check_cmd_vel_timeout(self, now: float) -> None:
        if self._last_cmd_vel is not None and self.controller.velocity is not None and (
                now - self._last_cmd_vel > self.params.velocity.timeout):
            self._warn("timeout", "no /cmd_vel for "
                       f"{self.params.velocity.timeout:g} s: stopping")
            self.controller.set_velocity(None, now)
            self._last_cmd_vel = None

    # ----- footstep plans -------------------------------------------------------------------

    def on_tf_static(self, msg: TFMessage) -> None:
        for t in msg.transforms:
            r, p = t.transform.rotation, t.transform.translation
            try:
                self.static_tf.set(t.header.frame_id, t.child_frame_id,
                                   matrix((p.x, p.y, p.z), (r.x, r.y, r.z, r.w)))
            except ValueError as error:
                self._warn("tf_static", f"ignoring /tf_static {t.child_frame_id}: {error}")

    def _plan_in_odom(self, frame: str, steps: list) -> tuple[list, str]:
        """Steps of a plan in ``frame`` expressed in the odometry frame (or a reason why not)."""
        frame = frame.lstrip("/")
        if frame == self.odom_frame:
            return steps, ""
        if not frame:
            return [], "plan has no frame_id"
        try:
            t_odom_frame = self.static_tf.lookup(self.odom_frame, frame)
        except LookupError as error:
            return [], (f"plan frame '{frame}' is not the odometry frame '{self.odom_frame}' "
                        f"and /tf_static does not connect them ({error})")
        moved = []
        for step in steps:
            x, y, yaw, z = apply_planar(t_odom_frame, step.pose.x, step.pose.y, step.pose.yaw,
                                        step.pose.z)
            moved.append(replace(step, pose=replace(step.pose, x=x, y=y, yaw=yaw, z=z)))
        return moved, ""

    def on_goal(self, _goal) -> GoalResponse:
        """One plan at a time: a goal sent while one runs is rejected (cancel the running one
        first)."""
        if self._goal is not None:
            self.get_logger().warn("footstep plan rejected: another footstep plan is running")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    async def execute(self, goal_handle) -> ExecuteFootsteps.Result:
        """Validate and start a plan; the result is completed by the tick callback."""
        plan = goal_handle.request.plan
        result = ExecuteFootsteps.Result()
        reason = ""
        steps = []
        try:
            for s in plan.steps:
                steps.append(conv.footstep_from_msg(s))
        except conv.ConversionError as error:
            reason = f"step {len(steps)}: {error}"  # the index of the step that failed
        if not reason:
            steps, reason = self._plan_in_odom(plan.header.frame_id, steps)
        if not reason and not self.controller.started:
            reason = "no sensor data yet"
        if not reason and self._goal is not None:
            reason = "another footstep plan is running"
        if not reason:
            steps = [replace(s, pose=self.controller.odom_to_walking(s.pose)) for s in steps]
            reason = self.controller.set_plan(steps, self.now)
        if reason:
            self.get_logger().warn(f"footstep plan rejected: {reason}")
            goal_handle.abort()
            result.message = reason
            return result
        self.get_logger().info(f"walking a plan of {len(steps)} steps")
        self._goal = _Goal(goal_handle, Future(), len(steps), self.now)
        return await self._goal.future

    def _update_goal(self, status) -> None:
        """Feedback, cancel and completion of the running plan (called every tick)."""
        goal = self._goal
        if goal is None:
            return
        handle = goal.handle
        now = self.now
        if handle.is_cancel_requested and not goal.canceled:
            kept = self.controller.request_stop(now)
            goal.canceled = True
            self.get_logger().info(f"plan canceled: stopping after {kept} steps")
        if now >= goal.next_feedback:
            handle.publish_feedback(ExecuteFootsteps.Feedback(
                current_step=status.step_index,
                state=conv.state_to_msg(status, _stamp(now), self.odom_frame)))
            goal.next_feedback = now + self.feedback_period
        done = self.controller.steps_done(now)
        result = ExecuteFootsteps.Result(steps_done=done)
        if status.phase == PHASE_FALLEN:
            handle.abort()
            result.message = f"the robot fell: {status.message}"
        elif now > goal.start + 0.05 and status.phase == PHASE_STANDING:
            if goal.canceled:
                handle.canceled()
                result.message = f"canceled after {done} of {goal.count} steps"
            else:
                result.success = done == goal.count
                result.message = "" if result.success else f"{done} of {goal.count} steps"
                if result.success:
                    handle.succeed()
                else:  # a client that checks the status alone must not see SUCCEEDED
                    handle.abort()
        else:
            return
        self._goal = None
        goal.future.set_result(result)

    # ----- helpers --------------------------------------------------------------------------

    def _abort_goal(self, message: str) -> None:
        if self._goal is not None:
            self._goal.handle.abort()
            self._goal.future.set_result(ExecuteFootsteps.Result(message=message))
            self._goal = None

    def _warn(self, key: str, text: str) -> None:
        now = time.monotonic()
        if now - self._warned.get(key, -math.inf) > WARN_THROTTLE:
            self._warned[key] = now
            self.get_logger().warn(text)


@dataclass
class _Goal:
    """The footstep plan being executed."""

    handle: object
    future: Future
    count: int
    start: float
    canceled: bool = False
    next_feedback: float = 0.0


def _stamp(seconds: float) -> Time:
    ns = round(seconds * 1e9)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    refused = False  # the parameters were refused (not: a signal during the start)
    executor = SingleThreadedExecutor()
    try:
        with until_shutdown():
            node = start_node(WalkingNode, "walking")
            refused = node is None
            if node is not None:
                executor.add_node(node)
                executor.spin()
    finally:
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if refused:
        sys.exit(1)


if __name__ == "__main__":
    main()
