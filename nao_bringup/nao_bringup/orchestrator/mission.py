"""Run a mission: bring up its system with a bag recorder, do the mission's steps in sim time
(stand: let the sim time pass; walk: send the course's footstep plan to the walking node's
``/execute_footsteps`` action and wait for the result; goto: ask ``/plan_footsteps`` for a plan
from the current feet, then execute it the same way), stop everything, then render the final
state, measure and plot the walks from the bag, and write the report. Contacts with the
world's obstacles are collected from every ``/sim/status`` along the way.

The simulator starts physics only when ``/joint_states`` has enough subscribers
(``wait_for_subscribers``), so the runner raises that count by one for its bag recorder: the
bag then holds every tick from 0.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections.abc import Callable
from pathlib import Path

import rclpy
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from nao_bringup.bag.reader import BagError, read_messages, summarize
from nao_bringup.mission_course import CourseError, flatten_params_file, walk_params
from nao_bringup.mission_file import (
    SIM_NODE,
    WALKING_NODE,
    GotoStep,
    Mission,
    MissionError,
    ObstacleContact,
    RunSummary,
    StandStep,
    TopicCount,
    WalkPlan,
    WalkResult,
    check_system,
    goto_plan,
    new_run_dir,
    plan_walks,
    write_run_files,
)
from nao_bringup.mission_goto import PlanningInfo
from nao_bringup.orchestrator.system import OrchestratorError, System
from nao_bringup.system_file import NodeSpec, SystemSpec, load_system_file
from nao_common.action_client import ActionClient
from nao_common.dataclass_params import flatten_parameters
from nao_common.tf_tree import TransformTree, matrix, planar_pose
from nao_msgs.action import ExecuteFootsteps
from nao_msgs.msg import FootstepPlan, SimStatus, WalkingState
from nao_msgs.srv import PlanFootsteps
from tf2_msgs.msg import TFMessage

ACTION = "/execute_footsteps"
PLAN_SERVICE = "/plan_footsteps"
PROGRESS_PERIOD = 2.0  # s of wall time between progress lines
PLAN_RETRY = 0.5  # s of wall time between plan requests while the feet are not in /tf yet
MAX_PLAN_ATTEMPTS = 40
TF_STATIC_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)


class _Monitor:
    """Sim time, status (and every contact it lists), walking state and the static transforms,
    from a node of its own spun in a background thread; the clients of the walking node's
    action and of the footstep planner."""

    def __init__(self) -> None:
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context)
        self.node = Node("_nao_mission_monitor", context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.sim_time = 0.0
        self.first_sim_time = 0.0  # first sim time seen (the monitor may join late)
        self.first_tick_wall: float | None = None
        self.last_tick_wall: float | None = None
        self.status: SimStatus | None = None
        self.walking: WalkingState | None = None
        self.current_step = 0  # of the running footstep plan (action feedback)
        self.status_count = 0
        self.contacts: dict[str, list] = {}  # "a|b" -> [first, last sim time, count]
        self.static_tf = TransformTree()
        self.node.create_subscription(Clock, "/clock", self._on_clock, 10)
        self.node.create_subscription(SimStatus, "/sim/status", self._on_status, 100)
        self.node.create_subscription(WalkingState, "/walking/state", self._on_walking, 10)
        self.node.create_subscription(TFMessage, "/tf_static", self._on_tf_static,
                                      TF_STATIC_QOS)
        self.action = ActionClient(self.node, ExecuteFootsteps, ACTION)
        self.planner = self.node.create_client(PlanFootsteps, PLAN_SERVICE)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _on_clock(self, msg: Clock) -> None:
        t = msg.clock.sec + msg.clock.nanosec * 1e-9
        now = time.monotonic()
        if t > 0 and self.first_tick_wall is None:
            self.first_tick_wall, self.first_sim_time = now, t
        if t > self.sim_time:
            self.sim_time, self.last_tick_wall = t, now

    def _on_status(self, msg: SimStatus) -> None:
        if self.status is not None and msg.tick == self.status.tick:
            return  # a lockstep resend of the same tick's status: counted once
        self.status = msg
        self.status_count += 1
        for pair in msg.contacts:
            seen = self.contacts.setdefault(pair, [msg.sim_time, msg.sim_time, 0])
            seen[1], seen[2] = msg.sim_time, seen[2] + 1

    def _on_tf_static(self, msg: TFMessage) -> None:
        for t in msg.transforms:
            tr, q = t.transform.translation, t.transform.rotation
            try:
                self.static_tf.set(t.header.frame_id, t.child_frame_id,
                                   matrix((tr.x, tr.y, tr.z), (q.x, q.y, q.z, q.w)))
            except ValueError:
                continue

    def obstacle_contacts(self, obstacles: set[str]) -> list[ObstacleContact]:
        """The contact pairs seen that involve one of ``obstacles``, first seen first."""
        found = [ObstacleContact(pair, first, last, count)
                 for pair, (first, last, count) in self.contacts.items()
                 if obstacles & set(pair.split("|"))]
        return sorted(found, key=lambda c: (c.first, c.pair))

    def _on_walking(self, msg: WalkingState) -> None:
        self.walking = msg

    def on_feedback(self, msg) -> None:
        self.current_step = msg.feedback.current_step

    @property
    def wall_time(self) -> float:
        if self.first_tick_wall is None or self.last_tick_wall is None:
            return 0.0
        return self.last_tick_wall - self.first_tick_wall

    def close(self) -> None:
        self.action.destroy()
        self.node.destroy_client(self.planner)
        self.executor.shutdown()
        self.thread.join(timeout=5.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def node_parameters(node: NodeSpec) -> dict:
    """The dotted parameters the system file gives ``node`` (params files, then inline).

    Raises:
        CourseError: a params file that can not be read or is not YAML.
    """
    flat: dict = {}
    for entry in node.parameters:
        if isinstance(entry, dict):
            flat.update(flatten_parameters(entry))
            continue
        try:
            text = Path(entry).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as error:
            reason = getattr(error, "strerror", None) or "not a UTF-8 text file"
            raise CourseError(f"parameters of {node.name}: cannot read {entry}: {reason}"
                              ) from None
        flat.update(flatten_params_file(text, node.name))
    return flat


def simulator_parameters(spec: SystemSpec) -> dict:
    """The system's simulator parameters (flat).

    Raises:
        MissionError: unreadable simulator parameters.
    """
    try:
        return node_parameters(spec.node(SIM_NODE))
    except CourseError as error:
        raise MissionError(str(error)) from None


def recorder_wait(spec: SystemSpec, parameters: dict | None = None) -> int:
    """The simulator's ``wait_for_subscribers`` plus one (the mission's bag recorder);
    ``parameters``: the simulator's, if already read.

    Raises:
        MissionError: unreadable simulator parameters, or a value that is not an integer.
    """
    if parameters is None:
        parameters = simulator_parameters(spec)
    value = parameters.get("wait_for_subscribers", 1)
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise MissionError(f"parameters of {SIM_NODE}: wait_for_subscribers must be an "
                           f"integer >= 0, got {value!r}")
    return value + 1


def mission_plans(mission: Mission, spec: SystemSpec) -> tuple[list[WalkPlan], str]:
    """The footstep plans of the mission's walks for the system's walking node, and the odom
    frame it expects them in (goto plans are made while the mission runs).

    Raises:
        MissionError: the mission walks (or has gotos) but the system has no walking node
            (or no footstep planner), or a course the node's limits refuse.
    """
    check_system(mission, spec.name, {n.name for n in spec.nodes})
    if not (mission.walks or mission.gotos):
        return [], "odom"
    try:
        flat = node_parameters(spec.node(WALKING_NODE))
        params = walk_params(flat)
    except CourseError as error:
        raise MissionError(str(error)) from None
    return plan_walks(mission, params), str(flat.get("odom_frame", "odom"))


def check_world(mission: Mission, system: str, parameters: dict) -> None:
    """Refuse goto steps in another world than the one the system's simulator names
    (``parameters``: the simulator's): the system's map server and map -> odom are made for
    that world, so planning elsewhere would use the wrong map and a wrong goal error.

    Raises:
        MissionError: the mission has gotos and the worlds differ.
    """
    world = parameters.get("world")
    if mission.gotos and world is not None and str(world) != mission.world:
        raise MissionError(
            f"mission '{mission.name}' has goto steps, which plan on the map of system "
            f"'{system}', made for world '{world}' (its simulator's world), not "
            f"'{mission.world}': use a system for that world")


def plan_request(step: GotoStep) -> PlanFootsteps.Request:
    """The /plan_footsteps request of a goto: from the current feet to the step's goal."""
    request = PlanFootsteps.Request(use_current_feet=True, planner=step.planner,
                                    time_limit=step.time_limit or 0.0,
                                    initial_epsilon=step.initial_epsilon or 0.0)
    request.goal.header.frame_id = step.frame
    request.goal.pose.position.x, request.goal.pose.position.y = step.x, step.y
    request.goal.pose.orientation.z = math.sin(step.yaw / 2)
    request.goal.pose.orientation.w = math.cos(step.yaw / 2)
    return request


def plan_message(plan: WalkPlan, frame: str) -> FootstepPlan:
    """The ExecuteFootsteps plan of a walk."""
    from nao_walking.conversions import footstep_to_msg
    from nao_walking.footsteps import Footstep

    msg = FootstepPlan(steps=[footstep_to_msg(s) for s in plan.footsteps],
                       start_left=footstep_to_msg(Footstep("l", plan.start_left)),
                       start_right=footstep_to_msg(Footstep("r", plan.start_right)),
                       planner="mission course")
    msg.header.frame_id = frame
    return msg


def mission_system(mission: Mission, run_dir: Path, spec: SystemSpec | None = None,
                   wait: int | None = None) -> SystemSpec:
    """The mission's system file, with the world set on the simulator and a bag recorder (a
    system :func:`check_system` accepted: it has the simulator); ``wait``: the simulator's
    :func:`recorder_wait`, if already read."""
    spec = spec or load_system_file(mission.system)
    sim = spec.node(SIM_NODE)
    overrides = {"world": mission.world}
    if mission.record:
        overrides["wait_for_subscribers"] = recorder_wait(spec) if wait is None else wait
    nodes = [dataclasses.replace(n, parameters=(*n.parameters, overrides)) if n is sim else n
             for n in spec.nodes]
    if mission.record:
        nodes.append(NodeSpec(
            name="bag_recorder", module="nao_bringup.cli.main",
            arguments=("bag", "record", "-a", "-o", str(run_dir / "bag"), "--use-sim-time"),
            ros_args=False))
    return dataclasses.replace(spec, nodes=tuple(nodes))


def run_mission(mission: Mission, runs_root: str | Path = "runs",
                progress: Callable[[str], None] = print) -> RunSummary:
    """Run ``mission``; return what it measured (the run folder holds bag, logs, report).

    Raises:
        MissionError, SystemFileError: before anything starts, for a mission that cannot run.
    """
    spec = load_system_file(mission.system)
    plans, frame = mission_plans(mission, spec)
    # the simulator's parameters, read once (their errors come before a run folder)
    sim = simulator_parameters(spec) if mission.gotos or mission.record else {}
    check_world(mission, spec.name, sim)
    wait = recorder_wait(spec, sim) if mission.record else None
    obstacles = world_obstacles(mission.world)  # (and an unknown world's)
    run_dir = new_run_dir(runs_root)
    summary = RunSummary(mission=mission, run_dir=run_dir)
    system = System(mission_system(mission, run_dir, spec, wait), log_dir=run_dir / "logs",
                    stream=True, echo_nodes=False)
    monitor = _Monitor()
    summary.obstacles = obstacles
    try:
        system.up()
        _Steps(mission, summary, system, monitor, progress, {p.index: p for p in plans},
               frame).run()
    except OrchestratorError as error:
        summary.error = str(error)
    finally:
        system.down()
        summary.sim_time, summary.wall_time = monitor.sim_time, monitor.wall_time
        summary.measured_sim_time = monitor.sim_time - monitor.first_sim_time
        summary.status_count = monitor.status_count
        summary.contacts = monitor.obstacle_contacts(set(summary.obstacles))
        status = monitor.status
        monitor.close()
    summary.fallen = bool(status and status.fallen)
    if mission.record:
        _summarize_bag(summary, mission)
        if summary.walks:
            _report_walks(summary)
    summary.files = sorted({*(str(p.relative_to(run_dir)) for p in run_dir.iterdir()),
                            "mission.yaml", "report.md"})
    write_run_files(summary)
    return summary


def world_obstacles(world: str) -> tuple[str, ...]:
    """Names of the world's geoms (its obstacles: the floor is not one of them).

    Raises:
        MissionError: the world does not load (a typo in ``--world``: the simulator would only
            die with it, the reason in its log).
    """
    from nao_sim.world import WorldError, load_world

    try:
        return tuple(g.name for g in load_world(world).geoms)
    except WorldError as error:
        raise MissionError(f"world: {error}") from None


class _Steps:
    """The mission's steps, one after the other, in sim time."""

    def __init__(self, mission: Mission, summary: RunSummary, system: System, monitor: _Monitor,
                 progress: Callable[[str], None], plans: dict[int, WalkPlan], frame: str
                 ) -> None:
        self.mission, self.summary, self.system, self.monitor = mission, summary, system, monitor
        self.progress, self.plans, self.frame = progress, plans, frame
        self.deadline = time.monotonic() + mission.timeout
        self.next_progress = time.monotonic()
        self.label = ""

    def run(self) -> None:
        steps = self.mission.timeline
        step_start = 0.0  # s of sim time
        for index, step in enumerate(steps):
            self.label = (f"step {index + 1}/{len(steps)} ({step.describe()})"
                          if self.mission.steps else "")
            if isinstance(step, StandStep):
                target = step_start + step.seconds
                ok = self.wait(lambda target=target: self.monitor.sim_time >= target - 1e-9)
                step_start = target
            elif isinstance(step, GotoStep):
                ok = self.goto(index, step)
                step_start = self.monitor.sim_time
            else:
                ok = self.walk(self.plans[index])
                step_start = self.monitor.sim_time
            if not ok:
                return
            self.summary.steps_done += 1
        self.summary.completed = True

    def wait(self, condition: Callable[[], bool], detail: Callable[[], str] = str) -> bool:
        """Wait until ``condition()``; False (and the summary's error set) on timeout or when
        the system failed."""
        while not condition():
            if time.monotonic() > self.deadline:
                self.summary.error = f"timeout: {self.mission.timeout:g} s of wall time elapsed"
                return False
            if self.system.failure is not None:
                self.summary.error = str(self.system.failure)
                return False
            if time.monotonic() >= self.next_progress:
                total = f" of {self.mission.duration:g}" if not self.mission.steps else ""
                where = f"{self.label}: " if self.label else ""
                self.progress(f"[mission] {where}sim time {self.monitor.sim_time:6.2f} s"
                              f"{total}{detail()}")
                self.next_progress = max(self.next_progress + PROGRESS_PERIOD,
                                         time.monotonic())
            time.sleep(0.05)
        return True

    def walk(self, plan: WalkPlan) -> bool:
        """Send the plan to the walking node and wait for its result."""
        monitor, client = self.monitor, self.monitor.action
        if not self.wait(lambda: client.server_is_ready() and monitor.walking is not None,
                         lambda: f", waiting for {ACTION}"):
            return False
        return self.execute(WalkResult(plan, start_time=monitor.sim_time),
                            plan_message(plan, self.frame), "walk failed")

    def goto(self, index: int, step: GotoStep) -> bool:
        """Plan from the current feet to the goal, then walk the plan."""
        monitor, client, planner = self.monitor, self.monitor.action, self.monitor.planner
        if not self.wait(lambda: planner.service_is_ready() and client.server_is_ready()
                         and monitor.walking is not None,
                         lambda: f", waiting for {PLAN_SERVICE} and {ACTION}"):
            return False
        request, attempts = plan_request(step), 0
        while True:
            attempts += 1
            future = planner.call_async(request)
            if not self.wait(future.done, lambda: ", planning"):
                return False
            response = future.result()
            # the feet reach /tf a moment after the start: ask again until they are there
            if (response.success or "use_current_feet" not in response.message
                    or attempts >= MAX_PLAN_ATTEMPTS):
                break
            retry = time.monotonic() + PLAN_RETRY
            if not self.wait(lambda retry=retry: time.monotonic() >= retry,
                             lambda: ", the feet are not on /tf yet: planning again"):
                return False
        if not response.success:
            self.summary.error = f"goto failed: no plan: {' '.join(response.message.split())}"
            return False
        from nao_walking.conversions import ConversionError, footstep_from_msg

        msg = response.plan
        try:
            x, y, yaw, _ = planar_pose(monitor.static_tf.lookup(msg.header.frame_id,
                                                                self.frame))
            steps = [footstep_from_msg(s) for s in msg.steps]
            left, right = (footstep_from_msg(s).pose for s in (msg.start_left, msg.start_right))
        except (LookupError, ConversionError) as error:
            self.summary.error = f"goto failed: the plan in '{msg.header.frame_id}': {error}"
            return False
        info = PlanningInfo(msg.planner, len(msg.steps), msg.cost, msg.epsilon,
                            msg.planning_time, msg.expanded_states, msg.header.frame_id,
                            (x, y, yaw), attempts)
        self.progress(f"[mission] {self.label}: plan: {info.describe()}")
        plan = goto_plan(index, step, left, right, steps, info)
        return self.execute(WalkResult(plan, start_time=monitor.sim_time, planning=info), msg,
                            "goto failed")

    def execute(self, result: WalkResult, msg: FootstepPlan, failure: str) -> bool:
        """Send ``msg`` (the plan of ``result``) to the walking node, wait for its result;
        a failed walk sets the summary's error to ``failure: <the result's message>``."""
        monitor, client = self.monitor, self.monitor.action
        plan = result.plan
        self.summary.walks.append(result)
        monitor.current_step = 0
        sent = client.send_goal_async(ExecuteFootsteps.Goal(plan=msg),
                                      feedback_callback=monitor.on_feedback)
        if not self.wait(sent.done):
            return False
        handle = sent.result()
        if handle is None or not handle.accepted:
            result.message = "the walking node did not accept the goal"
        else:
            done = handle.get_result_async()
            count = len(plan.footsteps)
            # after the last step the feedback index is the step count (the walk closes)
            if not self.wait(done.done, lambda: ", footstep "
                             f"{min(monitor.current_step + 1, count)} of {count}"):
                result.steps_done = monitor.current_step  # the one in progress is not done
                return False
            answer = done.result().result
            result.success, result.steps_done = bool(answer.success), int(answer.steps_done)
            result.message = answer.message
        result.end_time = monitor.sim_time
        if not result.success:
            self.summary.error = f"{failure}: {' '.join(result.message.split())}"
            return False
        return True


def _summarize_bag(summary: RunSummary, mission: Mission) -> None:
    bag = summary.run_dir / "bag"
    try:
        info = summarize(bag)
    except BagError as error:
        summary.error = summary.error or f"bag: {error}"
        return
    summary.topics = [TopicCount(t.name, t.type, t.message_count)
                      for t in sorted(info.topics, key=lambda t: t.name)]
    last: dict[str, bytes] = {}
    try:
        for topic, _, _, data in read_messages(bag, ("/ground_truth/odom", "/joint_states")):
            last[topic] = data
    except BagError as error:  # what was read before the corrupt record still counts
        summary.error = summary.error or f"bag: {error}"
    if "/ground_truth/odom" not in last:
        return
    odom = deserialize_message(last["/ground_truth/odom"], Odometry)
    summary.final_torso_height = odom.pose.pose.position.z
    if mission.render and "/joint_states" in last:
        _render(summary, odom, deserialize_message(last["/joint_states"], JointState))


def _report_walks(summary: RunSummary) -> None:
    """Measure the walks and plot them from the bag."""
    from nao_bringup.report.bag_tracks import load_run_data
    from nao_bringup.report.walk_report import measure_walks, write_walk_plots

    try:
        data = load_run_data(summary.run_dir / "bag")
    except BagError as error:
        summary.error = summary.error or f"bag: {error}"
        return
    measure_walks(summary.walks, data)
    summary.fallen = summary.fallen or any(w.metrics and w.metrics.fallen for w in summary.walks)
    write_walk_plots(summary.run_dir, summary.walks, data, f"mission {summary.mission.name}",
                     summary.mission.world)


def _render(summary: RunSummary, odom: Odometry, joints: JointState) -> None:
    import numpy as np

    from nao_sim.params import SimParams
    from nao_sim.render import pose_simulation, render_view, save_png
    from nao_sim.simulation import NaoSimulation

    p, q = odom.pose.pose.position, odom.pose.pose.orientation
    sim = NaoSimulation(SimParams(world=summary.mission.world))
    pose_simulation(sim, np.array([p.x, p.y, p.z]), np.array([q.w, q.x, q.y, q.z]),
                    dict(zip(joints.name, joints.position, strict=True)))
    save_png(render_view(sim), summary.run_dir / "scene.png")
