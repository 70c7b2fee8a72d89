"""The walking node over DDS with the simulator in lockstep: walk 1 m forward through the
/execute_footsteps action, and refuse malformed plans with a clear result message."""

from __future__ import annotations

import itertools
import math
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from action_msgs.msg import GoalStatus
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy

from nao_bringup.orchestrator import load_system
from nao_common.action_client import ActionClient
from nao_msgs.action import ExecuteFootsteps
from nao_msgs.msg import FootstepPlan, SimStatus, WalkingState
from nao_walking.conversions import footstep_to_msg
from nao_walking.footsteps import FootPose, Footstep
from nao_walking.gait import nominal_feet
from nao_walking.params import WalkParams
from nao_walking.velocity_steps import VelocityCommand, velocity_plan
from nao_walking.walk_controller import PHASE_STANDING
from tf2_msgs.msg import TFMessage

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)




def yaw_of(q) -> float:
    """Yaw [rad] of a geometry_msgs quaternion (z-y-x Euler angles)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def wait_until(condition, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not condition():
        time.sleep(0.01)
    return bool(condition())


def system(tmp_path, walking: dict | None = None):
    """The simulator and the walking node; ``walking``: inline parameters for the latter."""
    nodes = [{"name": "sim", "module": "nao_sim.sim_node", "use_sim_time": False,
              "parameters": [{"mode": "lockstep", "depth.rate": 0.0}],
              "ready": {"topic": "/sim/status"}, "required": True},
             {"name": "walking", "module": "nao_walking.walking_node",
              "parameters": ["package://nao_walking/config/walking.yaml", walking or {}],
              "ready": {"topic": "/walking/state"}, "required": True}]
    path = tmp_path / "walk.yaml"
    path.write_text(yaml.safe_dump({"name": "walk_test", "use_sim_time": True, "nodes": nodes}))
    return load_system(path, log_dir=tmp_path / "log", stream=None)


def plan_message(steps: list[Footstep], frame: str = "odom") -> FootstepPlan:
    plan = FootstepPlan(steps=[footstep_to_msg(s) for s in steps])
    plan.header.frame_id = frame
    return plan


def send(client: ActionClient, plan: FootstepPlan, feedback: list, timeout: float):
    goal_future = client.send_goal_async(ExecuteFootsteps.Goal(plan=plan),
                                         feedback_callback=feedback.append)
    assert wait_until(goal_future.done, 20.0)
    handle = goal_future.result()
    assert handle.accepted
    result_future = handle.get_result_async()
    assert wait_until(result_future.done, timeout), "no result in time"
    return result_future.result().result


def test_walk_one_metre_through_the_action(ros_node, tmp_path):
    states: list[WalkingState] = []
    truths: list[Odometry] = []
    odoms: list[Odometry] = []
    statuses: list[SimStatus] = []
    ros_node.create_subscription(WalkingState, "/walking/state", states.append, QOS)
    ros_node.create_subscription(Odometry, "/ground_truth/odom", truths.append, QOS)
    ros_node.create_subscription(Odometry, "/odom", odoms.append, QOS)
    ros_node.create_subscription(SimStatus, "/sim/status", statuses.append, QOS)
    footprints: list = []  # base_link -> base_footprint, from the walking node's /tf
    ros_node.create_subscription(TFMessage, "/tf", lambda m: footprints.extend(
        t for t in m.transforms if t.child_frame_id == "base_footprint"), QOS)
    client = ActionClient(ros_node, ExecuteFootsteps, "/execute_footsteps")
    params = WalkParams()
    left, right = nominal_feet()
    step_time = params.gait.step_duration + params.gait.transfer_duration
    count = math.ceil(1.02 * 1.0 / (0.1 * step_time))  # steps for 1 m at 0.1 m/s
    steps = velocity_plan(left, right, VelocityCommand(0.1), count, step_time, 0.1,
                          params.limits)
    with system(tmp_path):
        assert wait_until(lambda: client.server_is_ready() and states and truths and odoms,
                          60.0)
        # Let the blend into the walking posture finish (2 s of sim time).
        assert wait_until(lambda: states[-1].header.stamp.sec >= 2, 60.0)
        start = truths[-1].pose.pose.position
        start_yaw = yaw_of(truths[-1].pose.pose.orientation)
        odom_start = odoms[-1].pose.pose

        # Malformed plans are refused with a reason, the robot keeps standing.
        feedback: list = []
        wrong_frame = send(client, plan_message(steps, "map"), feedback, 20.0)
        assert not wrong_frame.success and "frame 'map'" in wrong_frame.message
        crossing = [Footstep("l", FootPose(0.0, -0.2, 0.0))]
        crossed = send(client, plan_message(crossing), feedback, 20.0)
        assert not crossed.success and "crossed" in crossed.message
        tilted = plan_message(steps[:3])
        tilted.steps[2].pose.orientation.x = math.sin(0.3)
        tilted.steps[2].pose.orientation.w = math.cos(0.3)
        bad = send(client, tilted, feedback, 20.0)
        assert not bad.success and "step 2: sole tilted" in bad.message, bad.message

        goal_future = client.send_goal_async(ExecuteFootsteps.Goal(plan=plan_message(steps)),
                                             feedback_callback=feedback.append)
        assert wait_until(goal_future.done, 20.0) and goal_future.result().accepted
        result_future = goal_future.result().get_result_async()
        # one plan at a time: a second goal is rejected while the first runs
        second = client.send_goal_async(ExecuteFootsteps.Goal(plan=plan_message(steps)))
        assert wait_until(second.done, 20.0)
        assert not second.result().accepted
        assert wait_until(result_future.done, 240.0), "no result in time"
        assert result_future.result().status == GoalStatus.STATUS_SUCCEEDED
        result = result_future.result().result
        assert result.success, result.message
        assert result.steps_done == len(steps)
        # Read the ground truth of the tick the walk ended on (messages may still be queued).
        finished = states[-1].header.stamp.sec + 1
        assert wait_until(lambda: truths[-1].header.stamp.sec >= finished
                          and odoms[-1].header.stamp.sec >= finished, 30.0)
        end = truths[-1].pose.pose.position
        assert wait_until(lambda: statuses and statuses[-1].sim_time >= finished, 30.0)
        assert not any(s.fallen for s in statuses)
    distance = math.hypot(end.x - start.x, end.y - start.y)
    assert distance > 0.95, f"walked only {distance:.2f} m"
    assert abs(end.y - start.y) < 0.05
    # Feedback carried the step index and the state, and the steps went up to the last one.
    indices = [f.feedback.current_step for f in feedback]
    assert max(indices) >= len(steps) - 2 and indices == sorted(indices)
    assert {s.phase for s in states} >= {0, 1, 2} and states[-1].phase == PHASE_STANDING
    # Leg odometry followed the ground truth within 5 % of the distance: the displacement
    # since the start as a vector (direction included), the truth's turned into odom.
    odom = odoms[-1].pose.pose.position
    assert odoms[-1].header.frame_id == "odom" and odoms[-1].child_frame_id == "base_link"
    # the covariance diagonals robot_localization reads (zeros would claim an exact odometry)
    assert np.diag(np.reshape(odoms[-1].pose.covariance, (6, 6))).tolist() == [
        0.001, 0.001, 0.001, 0.001, 0.001, 0.03]
    assert np.count_nonzero(odoms[-1].twist.covariance) == 6
    # REP-120 base_footprint: below base_link on the floor, at its height above the soles
    assert footprints and all(t.header.frame_id == "base_link" for t in footprints)
    assert -0.40 < footprints[-1].transform.translation.z < -0.25
    moved = np.array([odom.x - odom_start.position.x, odom.y - odom_start.position.y])
    turn = yaw_of(odom_start.orientation) - start_yaw
    rotation = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    truth_in_odom = rotation @ np.array([end.x - start.x, end.y - start.y])
    assert np.linalg.norm(moved - truth_in_odom) < 0.05 * distance, (moved, truth_in_odom)


def test_cmd_vel_walks_and_bad_velocities_stop_safely(ros_node, tmp_path):
    from geometry_msgs.msg import Twist

    states: list[WalkingState] = []
    truths: list[Odometry] = []
    ros_node.create_subscription(WalkingState, "/walking/state", states.append, QOS)
    ros_node.create_subscription(Odometry, "/ground_truth/odom", truths.append, QOS)
    pub = ros_node.create_publisher(Twist, "/cmd_vel", QOS)

    def drive(vx: float, seconds: float) -> None:
        """Send vx every 0.1 s of sim time (the lockstep sim runs faster than the wall clock:
        a fixed wall-clock period left gaps beyond the 0.5 s sim-time /cmd_vel timeout when
        the test process was slow)."""
        def now() -> float:
            stamp = states[-1].header.stamp
            return stamp.sec + stamp.nanosec * 1e-9

        end = now() + seconds
        deadline = time.monotonic() + 60.0 + 10.0 * seconds  # wall clock: a stalled sim
        sent = -math.inf
        while now() < end:
            assert time.monotonic() < deadline, f"sim time stuck at {now():.2f} s"
            if now() - sent >= 0.1:
                sent = now()
                twist = Twist()
                twist.linear.x = vx
                pub.publish(twist)
            time.sleep(0.002)

    with system(tmp_path):
        assert wait_until(lambda: states and truths and pub.get_subscription_count() > 0, 60.0)
        assert wait_until(lambda: states[-1].header.stamp.sec >= 2, 60.0)
        start = truths[-1].pose.pose.position
        drive(0.5, 4.0)  # clipped to the 0.30 m/s limit, reached at 0.25 m/s² per step
        assert any(s.phase == 2 for s in states[-200:])
        drive(math.nan, 0.2)  # NaN: stop
        assert wait_until(lambda: states[-1].phase == PHASE_STANDING, 60.0)
        finished = states[-1].header.stamp.sec + 1
        assert wait_until(lambda: truths[-1].header.stamp.sec >= finished, 30.0)
        end = truths[-1].pose.pose.position
        assert all(s.phase != 4 for s in states)  # never FALLEN
    moved = end.x - start.x
    assert 0.4 < moved < 1.2, f"moved {moved:.2f} m"  # about 4 s at <= 0.30 m/s, then slowing


def test_sim_reset_aborts_the_walk_and_the_walk_starts_over(ros_node, tmp_path):
    from nao_msgs.srv import ResetSimulation

    states: list[WalkingState] = []
    truths: list[Odometry] = []
    statuses: list[SimStatus] = []
    ros_node.create_subscription(WalkingState, "/walking/state", states.append, QOS)
    ros_node.create_subscription(Odometry, "/ground_truth/odom", truths.append, QOS)
    ros_node.create_subscription(SimStatus, "/sim/status", statuses.append, QOS)
    client = ActionClient(ros_node, ExecuteFootsteps, "/execute_footsteps")
    reset = ros_node.create_client(ResetSimulation, "/sim/reset")
    params = WalkParams()
    left, right = nominal_feet()
    step_time = params.gait.step_duration + params.gait.transfer_duration
    steps = velocity_plan(left, right, VelocityCommand(0.15), 20, step_time, 0.1, params.limits)

    def sim_seconds() -> float:
        stamp = states[-1].header.stamp
        return stamp.sec + stamp.nanosec * 1e-9

    # an int for a float parameter is taken (1 rad/s, the default)
    with system(tmp_path, {"velocity.max_turn": 1}):
        assert wait_until(lambda: client.server_is_ready() and reset.service_is_ready()
                          and states and truths, 60.0)
        assert wait_until(lambda: sim_seconds() >= 2.0, 60.0)
        feedback: list = []
        goal_future = client.send_goal_async(ExecuteFootsteps.Goal(plan=plan_message(steps)),
                                             feedback_callback=feedback.append)
        assert wait_until(goal_future.done, 20.0) and goal_future.result().accepted
        result_future = goal_future.result().get_result_async()
        assert wait_until(lambda: feedback and feedback[-1].feedback.current_step >= 4, 60.0)
        before = sim_seconds()
        response_future = reset.call_async(ResetSimulation.Request())
        assert wait_until(response_future.done, 20.0)
        assert response_future.result().success, response_future.result().message
        # The walk in progress ends: its plan was for a robot that is no longer there.
        assert wait_until(result_future.done, 30.0), "the walk went on after the reset"
        result = result_future.result().result
        assert not result.success and "reset" in result.message
        assert result.steps_done < len(steps)
        # The controller started over from the new state and keeps the robot standing ...
        assert wait_until(lambda: sim_seconds() >= before + 5.0, 60.0)
        # the reset skipped ahead, never back: no state's stamp goes below an earlier one
        stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in list(states)]
        assert all(b >= a for a, b in itertools.pairwise(stamps)), "sim time went back"
        assert states[-1].phase == PHASE_STANDING
        start = truths[-1].pose.pose.position
        assert (start.x, start.y) == pytest.approx((0.0, 0.0), abs=0.02)  # the spawn pose
        # ... and walks a new plan.
        short = velocity_plan(left, right, VelocityCommand(0.1), 8, step_time, 0.1,
                              params.limits)
        done = send(client, plan_message(short), [], 120.0)
        assert done.success, done.message
        finished = states[-1].header.stamp.sec + 1
        assert wait_until(lambda: truths[-1].header.stamp.sec >= finished, 30.0)
        end = truths[-1].pose.pose.position
        assert wait_until(lambda: statuses, 5.0)
        assert not any(s.fallen for s in statuses)
        # the command in flight for the tick before the reset was dropped, not rejected
        assert statuses[-1].rejected_commands == 0, statuses[-1].last_command_error
    assert end.x - start.x > 0.15


@pytest.mark.parametrize(("module", "arguments", "reason"), [
    ("nao_walking.walking_node", ["velocity.steps_ahead:=0"], "velocity.steps_ahead >= 1"),
    ("nao_walking.walking_node", ["mode:=3"], "mode"),  # an int for a string parameter
    ("nao_walking.walking_node", ["pose_covariance_diagonal:=[0.1, 0.1]"],
     "pose_covariance_diagonal must be 6 finite variances"),
    ("nao_walking.walking_node", ["fall.max_tilt:=.nan"], "fall.max_tilt"),  # NaN passed
    ("nao_walking.walking_node", ["feedback_period:=0.0"], "feedback_period must be positive"),
    ("nao_footstep_planner.planner_node", ["lattice.angle_bins:=2"], "lattice.angle_bins"),
    ("nao_footstep_planner.planner_node", ["search.time_limit:=.inf"], "search.time_limit"),
    ("nao_sim.sim_node", ["control_period:=-0.01"], "control_period"),
    ("nao_sim.sim_node", ["camera.rate:=5.0", "camera.width:=1280", "camera.height:=960"],
     "offscreen buffer"),
])
def test_bad_start_parameters_are_one_line_and_exit_1(module, arguments, reason):
    """A user's bad value ends the node with one line naming it (it was a traceback)."""
    ros_args = [part for a in arguments for part in ("-p", a)]
    result = subprocess.run([sys.executable, "-m", module, "--ros-args", *ros_args],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    assert "error: cannot start:" in result.stderr and reason in result.stderr, result.stderr


def test_every_tick_gets_an_answer_once(ros_node, tmp_path):
    """Sensors from the test (no simulator): a tick sent twice (a lockstep resend) gets the
    same answer without a second /odom; a tick the controller cannot use (a zero IMU
    quaternion) gets the held posture, so that a lockstep simulator is not left waiting."""
    from sensor_msgs.msg import Imu, JointState

    from nao_description.joints import ACTUATED_JOINT_NAMES, JOINT_NAMES
    from nao_msgs.msg import FootPressure, JointCommand
    from nao_sim.posture import keyframe_targets

    commands: list[JointCommand] = []
    odoms: list[Odometry] = []
    ros_node.create_subscription(JointCommand, "/joint_commands", commands.append, QOS)
    ros_node.create_subscription(Odometry, "/odom", odoms.append, QOS)
    pubs = [ros_node.create_publisher(kind, topic, QOS) for kind, topic in (
        (JointState, "/joint_states"), (Imu, "/imu/data"), (FootPressure, "/foot_pressure"))]
    stand = dict(zip(ACTUATED_JOINT_NAMES, keyframe_targets("stand").tolist(), strict=True))

    def send_tick(tick: int, upright: bool = True) -> JointCommand:
        joints = JointState(name=list(JOINT_NAMES),
                            position=[stand.get(n, stand["LHipYawPitch"]) for n in JOINT_NAMES])
        imu = Imu()
        imu.orientation.w = 1.0 if upright else 0.0
        pressure = FootPressure(left_total=26.0, right_total=26.0, left_contact=True,
                                right_contact=True)
        count = len(commands)
        for msg, pub in zip((joints, imu, pressure), pubs, strict=True):
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(tick * 10_000_000,
                                                                    1_000_000_000)
            pub.publish(msg)
        assert wait_until(lambda: len(commands) > count, 10.0), f"no answer to tick {tick}"
        assert len(commands) == count + 1
        return commands[-1]

    nodes = [{"name": "walking", "module": "nao_walking.walking_node",
              "parameters": ["package://nao_walking/config/walking.yaml"]}]
    path = tmp_path / "walking_only.yaml"
    path.write_text(yaml.safe_dump({"name": "walking_only", "use_sim_time": False,
                                    "nodes": nodes}))
    with load_system(path, log_dir=tmp_path / "log", stream=None):
        # every path matched (all reliable with history: a late reader side is repaired)
        assert wait_until(lambda: all(p.get_subscription_count() > 0 for p in pubs)
                          and ros_node.count_publishers("/joint_commands") > 0
                          and ros_node.count_publishers("/odom") > 0, 60.0)
        for tick in range(1, 31):
            answer = send_tick(tick)
            assert answer.tick == tick
        assert wait_until(lambda: len(odoms) == 30, 5.0)
        again = send_tick(30)  # the resend
        assert again.tick == 30 and list(again.position) == list(answer.position)
        time.sleep(0.3)
        assert len(odoms) == 30  # the tick was not run (nor its odometry sent) twice
        held = send_tick(31, upright=False)
        assert held.tick == 31 and list(held.position) == list(answer.position)
        assert send_tick(32).tick == 32
    log = (tmp_path / "log" / "walking.log").read_text()
    assert "not a unit quaternion" in log and "Traceback" not in log
