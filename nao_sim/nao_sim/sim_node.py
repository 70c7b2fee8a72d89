"""The simulator node: the NAO's low-level interface over ROS 2.

Publishes per control tick k (stamped with sim time k * control_period), in this order:
``/joint_states``, ``/imu/data``, ``/foot_pressure`` (a controller's inputs first), ``/clock``,
``/ground_truth/odom``; at their own rates ``/depth/points``, ``/camera/top/image_raw`` +
``camera_info`` (made only while someone subscribes) and ``/sim/status``. Depth frames are ray
cast by a worker thread on a copy of their tick's state and published when done, a few ticks
later in wall time (stamped with their tick, identical to frames cast in line). Subscribes
``/joint_commands``; serves ``/sim/reset``. Spun by :func:`nao_common.lean_spin_node.spin_lean`
(the lockstep loop's per-tick overhead in rclpy's executor was larger than the physics).

Modes (parameter ``mode``):
- ``lockstep``: after publishing the sensors of tick k, physics advances only when the
  ``JointCommand`` with ``tick == k`` arrives (commands for other ticks are rejected as stale).
  If none arrives within ``lockstep_resend`` s of wall time, the sensors of tick k are sent
  again (a controller that started late still gets its tick). Physics starts only once
  ``/joint_states`` has ``wait_for_subscribers`` subscribers (the controller, plus e.g. a bag
  recorder that must not miss tick 0) and ``start_delay`` s more have passed (DDS matches a
  writer and a reader one side at a time; a reader that has not yet matched the writer drops
  its samples); until then commands are ignored.
- ``realtime``: a wall-clock timer steps every ``control_period``; the newest command is used,
  a tick without a new command counts as a deadline miss (the last targets are held).
- ``fast``: like realtime, without pacing.
Sim time never runs backwards: ``/sim/reset`` restarts the world ``RESET_GAP`` s of sim time
after the current tick, so controllers see a tick gap of more than a second and start over
(the walking and stand controllers do). A request's ``seed`` 0 keeps the ``seed`` parameter.
"""

from __future__ import annotations

import collections
import math
import os
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor

import mujoco
import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, Imu, JointState, PointCloud2

from nao_common.dataclass_params import from_flat, to_flat
from nao_common.lean_spin_node import spin_lean, start_node, until_shutdown
from nao_common.qos_overrides import overridable_publisher
from nao_common.ros_params import declare_flat
from nao_description.joints import JOINT_NAMES
from nao_msgs.msg import FootPressure, JointCommand, SimStatus
from nao_msgs.srv import ResetSimulation
from nao_sim import conversions as conv
from nao_sim.params import SimParams
from nao_sim.sensors import CONTACT_THRESHOLD
from nao_sim.simulation import NaoSimulation

# A reliable writer keeps the last 100 samples (1 s of ticks) for readers that fall behind,
# e.g. a bag recorder starved of CPU for a moment; a depth of 10 lost samples then.
SENSOR_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
# Sim time skipped by a reset [s]: more than the one-second tick gap at which the controllers
# (nao_walking.walking_node, nao_sim.stand_controller_node) restart from the measured state.
RESET_GAP = 2.0
COMMAND_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
ERROR_THROTTLE = 1.0  # s of wall time between two logged command errors
DEPTH_WORKER_NICENESS = 10  # added to the depth thread's nice value (lower CPU priority)


class SimNode(Node):
    def __init__(self) -> None:
        super().__init__("sim")
        defaults = to_flat(SimParams())
        flat = declare_flat(self, defaults)
        self.params = from_flat(SimParams, flat)
        self.sim = NaoSimulation(self.params)

        self.pub_clock = self.create_publisher(Clock, "/clock", SENSOR_QOS)
        self.pub_joints = overridable_publisher(self, JointState, "/joint_states", SENSOR_QOS)
        self.pub_imu = overridable_publisher(self, Imu, "/imu/data", SENSOR_QOS)
        self.pub_pressure = overridable_publisher(self, FootPressure, "/foot_pressure", SENSOR_QOS)
        self.pub_truth = overridable_publisher(self, Odometry, "/ground_truth/odom", SENSOR_QOS)
        self.pub_depth = overridable_publisher(self, PointCloud2, "/depth/points", SENSOR_QOS)
        self.pub_status = overridable_publisher(self, SimStatus, "/sim/status", SENSOR_QOS)
        camera_on = self.params.camera.rate > 0
        self.renderer = None
        if camera_on:  # at start: the first render would have raised mid-run
            camera = self.params.camera
            self.sim.check_camera(camera.name, camera.width, camera.height)
            try:  # an OpenGL back end (MUJOCO_GL=egl on the CPU) is there: render once
                self.render_image(conv.stamp_from_ns(0))
            except Exception as error:  # noqa: BLE001 - mujoco.FatalError and GL errors
                raise ValueError(f"camera.rate > 0 but offscreen rendering fails ({error}); "
                                 "set MUJOCO_GL=egl (or osmesa) before the node starts") from None
        self.pub_image = (self.create_publisher(Image, "/camera/top/image_raw", SENSOR_QOS)
                          if camera_on else None)
        self.pub_camera_info = (self.create_publisher(CameraInfo, "/camera/top/camera_info",
                                                      SENSOR_QOS) if camera_on else None)
        self.create_subscription(JointCommand, "/joint_commands", self.on_command, COMMAND_QOS)
        self.create_service(ResetSimulation, "/sim/reset", self.on_reset)

        self.deadline_misses = 0
        self.rejected = 0
        self.clipped = 0
        self.last_error = ""
        self._last_error_log = -math.inf
        self._command_since_step = False
        self._rtf_window: collections.deque[tuple[float, float]] = collections.deque()
        # the per-tick messages, refilled in place (publishing serializes them at once; the
        # kept copies of the current tick stay valid until the next tick refills them)
        self._reused_messages: dict = {}
        self._tick_messages: list = []
        self._tick_frames: set[str] = set()  # depth/camera frames made for this tick
        self._depth_worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="depth",
                                                initializer=_lower_thread_priority)
        self._depth_in_flight: Future | None = None  # the frame the worker casts
        self._last_publish_wall = time.monotonic()

        mode = self.params.mode
        self._reset_tick = 0  # commands for earlier ticks are dropped quietly
        self._resent_tick = -1  # the last tick sent again (lockstep): its late answers too
        self._waiting = mode == "lockstep"
        self._subscribers_since: float | None = None
        # wall-clock timers: the simulator makes sim time, it must not wait for it (with
        # use_sim_time true, timers on the ROS clock would wait for a /clock that never comes)
        wall = RosClock(clock_type=ClockType.STEADY_TIME)
        if mode == "lockstep":
            self.create_timer(0.05, self.resend_if_stalled, clock=wall)
        else:
            self.create_timer(self.params.control_period if mode == "realtime" else 0.0,
                              self.free_running_tick, clock=wall)
        self.publish_tick()
        self.get_logger().info(
            f"simulating world '{self.sim.world.name}' in {mode} mode "
            f"(dt {self.params.timestep * 1e3:g} ms, control {self.params.control_period * 1e3:g}"
            f" ms)")

    # --- commands and stepping --------------------------------------------------------------
    def on_command(self, msg: JointCommand) -> None:
        if self._waiting:
            return
        if msg.tick < self._reset_tick:
            return  # answers a tick before the last /sim/reset, for a robot no longer there
        if msg.tick == self._resent_tick and msg.tick < self.sim.tick:
            return  # a second answer to a resent tick: the first one already stepped it
        if self.params.mode == "lockstep" and msg.tick != self.sim.tick:
            self._report(False, f"stale command for tick {msg.tick} (now {self.sim.tick}; "
                                "is the controller's control_period the simulator's "
                                f"{self.params.control_period:g} s?)")
            return
        result = self.sim.apply_command(*conv.command_from_msg(msg))
        self._report(result.accepted, result.error, result.clipped)
        if result.accepted:  # a tick with only refused commands counts as a deadline miss
            self._command_since_step = True
        if self.params.mode == "lockstep":
            self.advance()

    def _report(self, accepted: bool, error: str, clipped: bool = False) -> None:
        if accepted and not clipped:
            return
        if accepted:
            self.clipped += 1
        else:
            self.rejected += 1
        self.last_error = error
        now = time.monotonic()
        if now - self._last_error_log > ERROR_THROTTLE:
            self._last_error_log = now
            kind = "clipped" if accepted else "rejected"
            self.get_logger().error(f"joint command {kind}: {error} "
                                    f"(rejected {self.rejected}, clipped {self.clipped})")

    def free_running_tick(self) -> None:
        if not self._command_since_step:
            self.deadline_misses += 1
        self._command_since_step = False
        self.advance()

    def advance(self) -> None:
        self.sim.step()
        self.publish_tick()

    def resend_if_stalled(self) -> None:
        if self._waiting:
            now = time.monotonic()
            if self.pub_joints.get_subscription_count() < self.params.wait_for_subscribers:
                self._subscribers_since = None
                return
            self._subscribers_since = self._subscribers_since or now
            if now - self._subscribers_since < self.params.start_delay:
                return
            self._waiting = False
            self.get_logger().info("subscribers present, starting lockstep")
            self.resend_tick()
        elif time.monotonic() - self._last_publish_wall > self.params.lockstep_resend:
            self.resend_tick()

    # --- publishing -------------------------------------------------------------------------
    def _every(self, rate: float) -> bool:
        if rate <= 0:
            return False
        period = max(1, round(1.0 / (rate * self.params.control_period)))
        return self.sim.tick % period == 0

    def publish_tick(self) -> None:
        """Sample the sensors due at the current tick and publish each message as soon as it
        is built: the controller's inputs first (``/joint_states``, ``/imu/data``,
        ``/foot_pressure``, then ``/clock``), so that a controller computes its command while
        the rest is built. The messages are kept, so that a resend of the tick publishes the
        same bytes (noise is drawn once per tick, in this fixed order). Depth and camera frames
        are made only when someone subscribes (see :meth:`publish_on_demand`)."""
        sim, params = self.sim, self.params
        if sim.has_nan():
            self.get_logger().fatal("NaN in the physics state; resetting the world")
            sim.reset(start_tick=sim.tick + self._reset_gap())  # controllers see the gap
            self.renderer = None
            self._rtf_window.clear()  # the gap is not time the simulation ran
            self._reset_tick = sim.tick
        stamp = conv.stamp_from_ns(round(sim.time * 1e9))
        noise = params.noise
        self._tick_messages = []
        self._tick_frames = set()
        reuse = self._reused_messages
        self._send(self.pub_joints, conv.joint_state_to_msg(
            JOINT_NAMES, *sim.joint_state(), stamp, reuse.get(self.pub_joints)))
        self._send(self.pub_imu, conv.imu_to_msg(
            sim.imu(), stamp, noise.orientation_std, noise.gyro_std, noise.accel_std,
            reuse.get(self.pub_imu)))
        self._send(self.pub_pressure, conv.foot_pressure_to_msg(
            sim.foot_pressure(), stamp, CONTACT_THRESHOLD, reuse.get(self.pub_pressure)))
        self._send(self.pub_clock, conv.clock_to_msg(stamp))
        self._send(self.pub_truth, conv.ground_truth_to_msg(
            sim.ground_truth(), stamp, reuse.get(self.pub_truth)))
        for publisher, msg in self._tick_messages:
            reuse[publisher] = msg
        self.publish_on_demand()
        now = time.monotonic()
        self._rtf_window.append((now, sim.time))
        while len(self._rtf_window) > 2 and now - self._rtf_window[0][0] > 1.0:
            self._rtf_window.popleft()
        if self._every(params.status_rate):
            self._send(self.pub_status, self.status_message(stamp))
        self._last_publish_wall = time.monotonic()

    def publish_on_demand(self) -> None:
        """Depth and camera frames of the current tick, if due, subscribed and not yet sent:
        ray casting (3-7 ms) and rendering (60 ms) are skipped while nobody listens. A frame
        made late (a subscriber that matched on a resend) equals the on-time one: the depth
        noise of a tick is seeded by the tick."""
        sim, params = self.sim, self.params
        stamp = conv.stamp_from_ns(round(sim.time * 1e9))
        if ("depth" not in self._tick_frames and self._every(params.depth.rate)
                and self.pub_depth.get_subscription_count() > 0):
            self._tick_frames.add("depth")
            if self._depth_in_flight is not None:
                self._depth_in_flight.result()  # at most one frame in flight
            self._depth_in_flight = self._depth_worker.submit(
                self._publish_depth, sim.depth_frame(), stamp)
        if ("camera" not in self._tick_frames and self.pub_image is not None
                and self._every(params.camera.rate)
                and self.pub_image.get_subscription_count()
                + self.pub_camera_info.get_subscription_count() > 0):
            self._tick_frames.add("camera")
            camera = params.camera
            frame = f"{camera.name}_optical_frame"
            self._send(self.pub_image, self.render_image(stamp))
            fov_y = float(sim.model.cam_fovy[sim.model.camera(camera.name).id])
            self._send(self.pub_camera_info, conv.camera_info_to_msg(
                camera.width, camera.height, fov_y, stamp, frame))

    def _publish_depth(self, frame: Callable[[], np.ndarray], stamp: Time) -> None:
        """Depth worker thread: cast and publish one frame. Frames are cast on a copy of
        their tick's state (``mj_multiRay`` releases the GIL), at a lower CPU priority, so
        the 3-7 ms per frame overlap with the lockstep loop instead of stalling it; a frame
        is therefore published a few ticks after the proprioception of its tick (like a real
        depth camera's latency), stamped with its tick and identical to one cast in line."""
        self.pub_depth.publish(conv.points_to_msg(frame(), stamp))

    def destroy_node(self) -> None:
        self._depth_worker.shutdown(wait=True, cancel_futures=True)
        super().destroy_node()

    def _send(self, publisher, msg) -> None:
        publisher.publish(msg)
        self._tick_messages.append((publisher, msg))

    def resend_tick(self) -> None:
        """Publish the kept messages of the current tick again (plus frames now wanted)."""
        self._resent_tick = self.sim.tick
        for publisher, msg in list(self._tick_messages):
            publisher.publish(msg)
        self.publish_on_demand()
        self._last_publish_wall = time.monotonic()

    def render_image(self, stamp) -> Image:
        camera = self.params.camera
        if self.renderer is None:
            self.renderer = mujoco.Renderer(self.sim.model, camera.height, camera.width)
        self.renderer.update_scene(self.sim.data, camera=camera.name)
        return conv.image_to_msg(self.renderer.render(), stamp, f"{camera.name}_optical_frame")

    def real_time_factor(self) -> float:
        (wall0, sim0), (wall1, sim1) = self._rtf_window[0], self._rtf_window[-1]
        return (sim1 - sim0) / (wall1 - wall0) if wall1 > wall0 else 0.0

    def status_message(self, stamp) -> SimStatus:
        sim = self.sim
        msg = SimStatus(mode=self.params.mode, world=sim.world.name, tick=sim.tick,
                        sim_time=sim.time, real_time_factor=self.real_time_factor(),
                        deadline_misses=self.deadline_misses, rejected_commands=self.rejected,
                        clipped_commands=self.clipped, last_command_error=self.last_error,
                        fallen=sim.fallen(), contacts=sim.contacts_since_last_call())
        msg.header.stamp = stamp
        return msg

    # --- services ---------------------------------------------------------------------------
    def _reset_gap(self) -> int:
        """Ticks a reset skips: ``RESET_GAP`` s, and more than a second in any case."""
        period = self.params.control_period
        return max(round(RESET_GAP / period), round(1.0 / period) + 2)

    def on_reset(self, request: ResetSimulation.Request,
                 response: ResetSimulation.Response) -> ResetSimulation.Response:
        pose = None
        if request.set_pose:
            p, q = request.pose.position, request.pose.orientation
            try:
                if not (math.isfinite(p.x) and math.isfinite(p.y)):
                    raise ValueError("position has non-finite values")
                pose = (p.x, p.y, conv.yaw_from_quaternion(q.w, q.x, q.y, q.z))
            except ValueError as error:
                response.success, response.message = False, f"pose: {error}"
                return response
        try:
            self.sim.reset(world=request.world or None, keyframe=request.keyframe or None,
                           base_pose=pose, seed=request.seed or None,
                           start_tick=self.sim.tick + self._reset_gap())
        except (ValueError, OSError) as error:
            response.success, response.message = False, str(error)
            return response
        except Exception as error:  # noqa: BLE001 - a request must never kill the simulator
            self.get_logger().error(f"reset failed unexpectedly: {error!r}")
            response.success, response.message = False, f"reset failed: {error!r}"
            return response
        self.renderer = None
        self._reset_tick = self.sim.tick
        self._rtf_window.clear()  # the gap is not time the simulation ran
        self.publish_tick()
        response.success = True
        response.message = f"world '{self.sim.world.name}' running from tick {self.sim.tick}"
        self.get_logger().info(response.message)
        return response


def _lower_thread_priority() -> None:
    """Make the calling thread nicer (Linux: per-thread nice value), so that the lockstep
    loop and its controller get the CPU first; depth frames may be a few ticks late."""
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), DEPTH_WORKER_NICENESS)
    except OSError:  # not permitted or not Linux: keep the normal priority
        pass


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    refused = False  # the parameters were refused (not: a signal during the start)
    try:
        with until_shutdown():
            node = start_node(SimNode, "sim")
            refused = node is None
            if node is not None:
                spin_lean(node)
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if refused:
        sys.exit(1)


if __name__ == "__main__":
    main()
