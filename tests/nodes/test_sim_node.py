"""The simulator node over DDS: lockstep determinism with the stand controller, /sim/reset,
and a fuzz of bad joint commands that the node survives."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState, PointCloud2

from nao_bringup.orchestrator import load_system
from nao_description.joints import JOINT_NAMES
from nao_msgs.msg import JointCommand, SimStatus
from nao_msgs.srv import ResetSimulation

QOS = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE)
# The simulator's sensor writers keep 100 samples; lockstep runs at 10x real time and more, so
# a slow observer (this test on a loaded host: 921 of 1000 ticks in CI-like runs) lost
# samples. The determinism test asks the writers, through the standard QoS overrides, to keep
# every sample until this reader has it.
DEEP_WRITERS = {"qos_overrides": {topic: {"publisher": {"depth": 2000}}
                                  for topic in ("/joint_states", "/depth/points")}}


def write_system(tmp_path, sim_params: dict, stand: bool = True, sim_time: bool = False):
    nodes = [{"name": "sim", "module": "nao_sim.sim_node", "use_sim_time": sim_time,
              "parameters": [sim_params], "ready": {"topic": "/sim/status"}, "required": True}]
    if stand:
        nodes.append({"name": "stand_controller", "module": "nao_sim.stand_controller_node",
                      "parameters": [{"duration": 0.5}], "ready": {"topic": "/joint_commands"}})
    path = tmp_path / "system.yaml"
    path.write_text(yaml.safe_dump({"name": "sim_test", "use_sim_time": True, "nodes": nodes}))
    return load_system(path, log_dir=tmp_path / "log", stream=None)





def record(ros_node, tmp_path, run: str, until: float) -> dict[str, dict[int, bytes]]:
    """Raw /joint_states and /depth/points payloads by stamp [ns] of one lockstep run."""
    payloads: dict[str, dict[int, bytes]] = {"/joint_states": {}, "/depth/points": {}}

    def recorder(topic: str, msg_type):
        def on_raw(raw: bytes) -> None:
            stamp = deserialize_message(raw, msg_type).header.stamp
            payloads[topic].setdefault(stamp.sec * 10**9 + stamp.nanosec, raw)
        return on_raw

    subs = [ros_node.create_subscription(JointState, "/joint_states",
                                         recorder("/joint_states", JointState), QOS, raw=True),
            ros_node.create_subscription(PointCloud2, "/depth/points",
                                         recorder("/depth/points", PointCloud2), QOS, raw=True)]
    joints = payloads["/joint_states"]
    (tmp_path / run).mkdir()
    try:
        with write_system(tmp_path / run, {"seed": 5, "mode": "lockstep", "depth.rate": 10.0,
                                            "depth.width": 40, "depth.height": 30,
                                            "wait_for_subscribers": 2,
                                            # our reader's side of the match may come after
                                            # the writer's: tick 0 must still be ahead
                                            "start_delay": 2.0,
                                            "noise.joint_position_std": 0.001,
                                            **DEEP_WRITERS}):
            assert ros_node.spin_until(lambda: max(joints, default=0) >= until * 1e9, 120.0)
    finally:
        for sub in subs:
            ros_node.destroy_subscription(sub)
    return payloads


def test_lockstep_runs_are_byte_identical(ros_node, tmp_path):
    first = record(ros_node, tmp_path, "a", until=10.0)
    second = record(ros_node, tmp_path, "b", until=10.0)
    joints = sorted(set(first["/joint_states"]) & set(second["/joint_states"]))
    assert len(joints) >= 1000, f"only {len(joints)} common ticks"  # none lost
    assert joints[0] == 0
    differing = [t for t in joints if first["/joint_states"][t] != second["/joint_states"][t]]
    assert not differing, f"{len(differing)} ticks differ, first at {differing[0] * 1e-9} s"
    last = deserialize_message(first["/joint_states"][joints[-1]], JointState)
    assert list(last.name) == list(JOINT_NAMES)
    # depth frames (10 Hz, noisy, cast off the lockstep loop) are identical too
    frames = sorted(set(first["/depth/points"]) & set(second["/depth/points"]))
    assert len(frames) >= 90, f"only {len(frames)} common depth frames"
    assert all(t % 100_000_000 == 0 for t in frames)
    assert all(first["/depth/points"][t] == second["/depth/points"][t] for t in frames)
    cloud = deserialize_message(first["/depth/points"][frames[-1]], PointCloud2)
    assert cloud.width > 500  # most of the 40 x 30 rays hit the floor


def test_reset_switches_world_and_pose(ros_node, tmp_path):
    statuses: list[SimStatus] = []
    truths: list[Odometry] = []
    ros_node.create_subscription(SimStatus, "/sim/status", statuses.append, 10)
    ros_node.create_subscription(Odometry, "/ground_truth/odom", truths.append, 10)
    client = ros_node.create_client(ResetSimulation, "/sim/reset")
    with write_system(tmp_path, {"mode": "lockstep", "depth.rate": 0.0}):
        assert ros_node.spin_until(lambda: client.service_is_ready() and statuses, 20.0)
        assert statuses[-1].world == "empty"

        def call(**fields):
            future = client.call_async(ResetSimulation.Request(**fields))
            assert ros_node.spin_until(future.done, 20.0)
            return future.result()

        request_pose = {"set_pose": True}
        response = call(world="clutter", **request_pose)
        assert response.success, response.message
        bad = call(world="moon")
        assert not bad.success and "unknown world 'moon'" in bad.message
        malformed = tmp_path / "malformed.yaml"
        malformed.write_text("name: malformed\nspawn: [1, 2]\n")
        bad = call(world=str(malformed))
        assert not bad.success and "spawn must be a mapping" in bad.message
        tick_before = statuses[-1].tick
        pose = ResetSimulation.Request().pose
        pose.position.x, pose.position.y = 0.2, 0.2
        pose.orientation.w, pose.orientation.z = math.cos(0.15), math.sin(0.15)
        unnormalized = ResetSimulation.Request().pose
        unnormalized.orientation.w, unnormalized.orientation.z = 1.0, 1.0
        bad = call(world="clutter", set_pose=True, pose=unnormalized)
        assert not bad.success and "not a unit quaternion" in bad.message, bad.message
        response = call(world="clutter", set_pose=True, pose=pose, seed=3)
        assert response.success, response.message
        tick_after_reset = None
        statuses.clear()
        truths.clear()
        assert ros_node.spin_until(lambda: len(statuses) >= 3 and truths, 20.0)
        assert statuses[-1].world == "clutter"
        assert not statuses[-1].fallen
        tick_after_reset = statuses[-1].tick
        p = truths[-1].pose.pose.position
        assert (p.x, p.y) == pytest.approx((0.2, 0.2), abs=0.01)
        # sim time skipped ahead by 2 s (controllers restart at such a gap), it did not jump back
        assert tick_after_reset >= tick_before + 200


def test_sim_with_use_sim_time_still_runs(ros_node, tmp_path):
    """The simulator makes /clock; given use_sim_time it must not wait for it."""
    statuses: list[SimStatus] = []
    ros_node.create_subscription(SimStatus, "/sim/status", statuses.append, 10)
    with write_system(tmp_path, {"mode": "lockstep", "depth.rate": 0.0}, sim_time=True):
        assert ros_node.spin_until(lambda: statuses and statuses[-1].tick >= 100, 60.0), (
            f"lockstep stalled at tick {statuses[-1].tick if statuses else None}")


def test_fuzzed_commands_do_not_hurt_the_node(ros_node, tmp_path):
    statuses: list[SimStatus] = []
    truths: list[Odometry] = []
    ros_node.create_subscription(SimStatus, "/sim/status", statuses.append, 10)
    ros_node.create_subscription(Odometry, "/ground_truth/odom", truths.append, 10)
    pub = ros_node.create_publisher(JointCommand, "/joint_commands", QOS)
    rng = np.random.default_rng(1)
    names = list(JOINT_NAMES) + ["Foo", ""]
    with write_system(tmp_path, {"mode": "fast", "depth.rate": 0.0}, stand=False) as system:
        assert ros_node.spin_until(lambda: pub.get_subscription_count() > 0 and statuses, 20.0)
        for _ in range(300):
            chosen = list(rng.choice(names, size=rng.integers(0, 6)))
            values = rng.normal(0.0, 4.0, max(0, len(chosen) + rng.integers(-1, 2)))
            values[rng.random(values.shape) < 0.2] = np.nan
            pub.publish(JointCommand(tick=int(rng.integers(0, 10**6)), name=chosen,
                                     position=values.tolist(),
                                     stiffness=rng.normal(0.5, 1.0, len(chosen)).tolist()))
            # paced: a burst of 20 overran the sim's queue on a loaded machine (27 of 300
            # arrived as rejections in a fresh clone's run)
            ros_node.spin_until(lambda: False, 0.005)
        statuses.clear()
        truths.clear()
        assert ros_node.spin_until(lambda: len(statuses) >= 3 and truths, 20.0)
        assert system.is_alive("sim")
    last = statuses[-1]
    assert last.rejected_commands > 50 and last.clipped_commands > 10
    assert last.last_command_error
    p = truths[-1].pose.pose.position
    assert all(math.isfinite(v) for v in (p.x, p.y, p.z))


def test_realtime_mode_paces_to_the_wall_clock_and_counts_missed_commands(ros_node, tmp_path):
    statuses: list[SimStatus] = []
    ros_node.create_subscription(SimStatus, "/sim/status", statuses.append, 10)
    with write_system(tmp_path, {"mode": "realtime", "depth.rate": 0.0}, stand=False):
        assert ros_node.spin_until(lambda: statuses and statuses[-1].sim_time >= 2.0, 30.0)
        status = statuses[-1]
    assert status.mode == "realtime"
    # paced: about one sim second per wall second (a loaded machine may lag, never run ahead)
    assert 0.3 < status.real_time_factor < 1.1
    # nobody sends commands: every tick held the last targets and was counted
    assert status.deadline_misses >= status.tick - 1
    assert not status.fallen


def test_stand_controller_survives_a_foreign_joint_state(ros_node):
    """A hand-made /joint_states (another layout, stamp 0: a restart for the controller), and
    one with the known names but no positions, are refused with a log line; the node used the
    first message's layout and died of it, and then of the empty one (IndexError)."""
    import subprocess
    import sys
    import time

    commands: list[JointCommand] = []
    ros_node.create_subscription(JointCommand, "/joint_commands", commands.append, 10)
    joints = ros_node.create_publisher(JointState, "/joint_states", 10)
    stand = subprocess.Popen([sys.executable, "-m", "nao_sim.stand_controller_node"],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        full = JointState(name=list(JOINT_NAMES), position=[0.0] * len(JOINT_NAMES))
        full.header.stamp.sec = 5
        assert ros_node.spin_until(lambda: (joints.publish(full), bool(commands))[1], 30.0)
        foreign = JointState(name=["HeadYaw"], position=[0.1])  # stamp 0: a restart
        for _ in range(5):
            joints.publish(foreign)
            time.sleep(0.05)
        count = len(commands)
        full.header.stamp.nanosec = 10_000_000
        assert ros_node.spin_until(lambda: (joints.publish(full), len(commands) > count)[1],
                                   10.0)
        # the same names without positions (legal in ROS), as a restart: 3 s later
        empty = JointState(name=list(JOINT_NAMES))
        empty.header.stamp.sec = 8
        for _ in range(5):
            joints.publish(empty)
            time.sleep(0.05)
        count = len(commands)
        full.header.stamp.nanosec = 20_000_000
        assert ros_node.spin_until(lambda: (joints.publish(full), len(commands) > count)[1],
                                   10.0)
        assert stand.poll() is None
    finally:
        stand.terminate()
        try:
            output, _ = stand.communicate(timeout=30)
        except subprocess.TimeoutExpired:  # hung: it must not stay in the DDS domain
            stand.kill()
            output, _ = stand.communicate(timeout=10)
    assert "Traceback" not in output, output
    assert "lacks NAO joints" in output, output
    assert "names and positions of different lengths" in output, output


def test_a_second_answer_to_a_resent_tick_is_not_a_rejected_command(ros_node, tmp_path):
    """A controller that answers late gets its tick again (``lockstep_resend``) and answers
    both copies; the late copy's answer is for the tick just stepped, not a stale command."""
    import time

    statuses: list[SimStatus] = []
    ros_node.create_subscription(SimStatus, "/sim/status", statuses.append, 10)
    commands = ros_node.create_publisher(JointCommand, "/joint_commands", QOS)
    seen: list[int] = []

    def answer(msg: JointState) -> None:
        tick = round((msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec) / 1e7)
        seen.append(tick)
        if seen.count(tick) == 1 and len(set(seen)) % 20 == 5:
            time.sleep(0.35)  # slow on every 20th tick: the simulator sends it again
        commands.publish(JointCommand(tick=tick, name=["HeadYaw"], position=[0.0]))

    ros_node.create_subscription(JointState, "/joint_states", answer, QOS)
    with write_system(tmp_path, {"mode": "lockstep", "lockstep_resend": 0.2}, stand=False):
        assert ros_node.spin_until(lambda: len(set(seen)) >= 60 and any(
            s.tick >= 60 for s in statuses), 60.0)
        assert len(seen) > len(set(seen)), "no tick was sent twice"
        last = max(statuses, key=lambda s: s.tick)
        assert last.rejected_commands == 0, last.last_command_error


def test_a_bad_qos_override_is_one_line_and_exit_1(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "nao_sim.sim_node", "--ros-args", "-p",
         "qos_overrides./joint_states.publisher.reliability:=sometimes"],
        cwd=tmp_path, capture_output=True, text=True, timeout=60,
        env={**os.environ, "MUJOCO_GL": "egl"})
    assert result.returncode == 1, result.stderr[-2000:]
    assert "sim: error: cannot start: /joint_states QoS overrides" in result.stderr
    assert "Traceback" not in result.stderr
