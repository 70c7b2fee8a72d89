"""The state publisher node over real DDS: fed /joint_states by this test process, it must
publish a REP-120 TF tree whose poses equal the kinematics FK, plus the URDF."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from nao_description.conversions import transform_to_se3
from nao_description.frames import FIXED_FRAMES, LINKS, PARENTS, REP120_FRAMES, ROOT_LINK
from nao_description.joints import JOINT_NAMES
from nao_description.kinematics import NaoKinematics
from nao_description.urdf import nao_urdf
from tf2_msgs.msg import TFMessage

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
TIMEOUT = 30.0  # s, failure guard only


class Probe:
    """The test side: publishes joint states and records /tf, /tf_static, /robot_description."""

    def __init__(self) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node("state_publisher_probe", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.tf: list[TFMessage] = []
        self.tf_static: list[TFMessage] = []
        self.description: list[str] = []
        self.node.create_subscription(TFMessage, "/tf", self.tf.append, 100)
        self.node.create_subscription(TFMessage, "/tf_static", self.tf_static.append, LATCHED)
        self.node.create_subscription(String, "/robot_description",
                                      lambda m: self.description.append(m.data), LATCHED)
        self.joints = self.node.create_publisher(JointState, "/joint_states", 10)

    def spin_until(self, condition: Callable[[], bool], what: str,
                   tick: Callable[[], None] | None = None) -> None:
        deadline = time.monotonic() + TIMEOUT
        while not condition():
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out waiting for {what}")
            if tick is not None:
                tick()
            self.executor.spin_once(timeout_sec=0.05)

    def joint_state(self, angles: dict[str, float], sec: int) -> JointState:
        msg = JointState(name=list(angles), position=list(angles.values()))
        msg.header.stamp.sec = sec
        return msg

    def tf_with_stamp(self, sec: int) -> TFMessage | None:
        return next((m for m in self.tf if m.transforms and
                     m.transforms[0].header.stamp.sec == sec), None)

    def exchange(self, msg: JointState) -> TFMessage:
        """Publish ``msg`` until a /tf message with its stamp arrives; return that message."""
        sec = msg.header.stamp.sec
        self.spin_until(lambda: self.tf_with_stamp(sec) is not None, f"/tf stamped {sec}",
                        tick=lambda: self.joints.publish(msg))
        return self.tf_with_stamp(sec)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture()
def publisher(tmp_path: Path) -> Iterator[subprocess.Popen[str]]:
    process = subprocess.Popen(
        [sys.executable, "-m", "nao_description.state_publisher_node"], cwd=tmp_path,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONFAULTHANDLER": "1"})
    yield process
    if process.poll() is None:
        process.kill()
        process.wait(timeout=10)


@pytest.fixture()
def probe() -> Iterator[Probe]:
    probe = Probe()
    yield probe
    probe.close()


def _tree(messages: list[TFMessage]) -> dict[str, tuple[str, pin.SE3]]:
    """child -> (parent, parentMchild); fails on a frame with two different parents."""
    tree: dict[str, tuple[str, pin.SE3]] = {}
    for message in messages:
        for t in message.transforms:
            parent = t.header.frame_id
            assert tree.get(t.child_frame_id, (parent,))[0] == parent, t.child_frame_id
            tree[t.child_frame_id] = (parent, transform_to_se3(t.transform))
    return tree


def _pose_in_root(tree: dict[str, tuple[str, pin.SE3]], frame: str) -> pin.SE3:
    pose = pin.SE3.Identity()
    hops = 0
    while frame != ROOT_LINK:
        parent, step = tree[frame]
        pose, frame = step * pose, parent
        hops += 1
        assert hops < 50, "cycle in the TF tree"
    return pose


def test_tf_tree_follows_joint_states(publisher: subprocess.Popen[str], probe: Probe) -> None:
    probe.spin_until(lambda: probe.tf_static and probe.description, "/tf_static and URDF")
    assert probe.description[0] == nao_urdf()
    assert len(probe.tf_static) == 1  # the whole set in one latched message
    static = _tree(probe.tf_static)
    assert set(static) == {f.name for f in FIXED_FRAMES}

    kin = NaoKinematics()
    angles = kin.joint_dict(kin.random_configuration(np.random.default_rng(4)))
    moving = _tree([probe.exchange(probe.joint_state(angles, sec=1001))])
    assert set(moving) == {link.name for link in LINKS if link.parent}
    tree = static | moving
    assert {child: parent for child, (parent, _) in tree.items()} == {
        k: v for k, v in PARENTS.items() if v is not None}
    assert set(REP120_FRAMES) - {ROOT_LINK} <= set(tree)
    assert ROOT_LINK not in tree  # the root has no parent in our tree

    kin.update(kin.configuration(angles))
    for frame in tree:
        error = _pose_in_root(tree, frame).actInv(kin.frame_pose(frame))
        assert np.linalg.norm(error.translation) < 1e-9, frame
        assert np.linalg.norm(pin.log3(error.rotation)) < 1e-9, frame


def test_partial_and_bad_joint_states(publisher: subprocess.Popen[str], probe: Probe) -> None:
    probe.spin_until(lambda: probe.tf_static, "/tf_static")
    # one answered joint state first: the node's reader has matched the probe's writer, so
    # the bad messages below reach it (a missing /tf of stamp 5 would prove nothing otherwise)
    probe.exchange(probe.joint_state({"LKneePitch": 0.1}, 1500))
    bad = JointState(name=["LKneePitch", "RKneePitch"], position=[0.3])
    bad.header.stamp.sec = 5
    for _ in range(5):
        probe.joints.publish(bad)
        probe.executor.spin_once(timeout_sec=0.05)
    partial = probe.exchange(probe.joint_state({"LHipYawPitch": -0.4, "LKneePitch": 0.7}, 2002))
    tree = _tree([partial])
    assert set(tree) == {"LPelvis", "RPelvis", "LTibia"}  # RHipYawPitch follows its mimic
    kin = NaoKinematics()
    kin.forward(kin.configuration({"LHipYawPitch": -0.4, "LKneePitch": 0.7}))
    np.testing.assert_allclose(tree["RPelvis"][1].rotation,
                               kin.relative_pose("base_link", "RPelvis").rotation, atol=1e-12)
    assert probe.tf_with_stamp(5) is None
    nan = JointState(name=["LKneePitch"], position=[float("nan")])
    nan.header.stamp.sec = 6
    for _ in range(5):
        probe.joints.publish(nan)
        probe.executor.spin_once(timeout_sec=0.05)
    assert publisher.poll() is None

    rest = {n: 0.1 for n in JOINT_NAMES if n not in ("LHipYawPitch", "RHipYawPitch")}
    tree = _tree([probe.exchange(probe.joint_state(rest, 2003))])
    # only the links of the message's joints, as robot_state_publisher (the pelvises' joint
    # was not in it: their old angle is not re-stamped as new)
    assert set(tree) == {link.name for link in LINKS if link.parent} - {"LPelvis", "RPelvis"}
    # /tf arrives in order: a transform of the NaN message (stamp 6) would have come by now
    assert probe.tf_with_stamp(6) is None  # dropped, not kept as the knee's last angle
    assert probe.tf_with_stamp(5) is None
    assert all(np.isfinite(pose.homogeneous).all() for _, pose in tree.values())
    # a resent tick (a stalled lockstep resends its stamp every second) is not republished:
    # tf2 listeners warn TF_REPEATED_DATA for every link of it
    resent = probe.joint_state(rest, 2003)
    for _ in range(5):
        probe.joints.publish(resent)
        probe.executor.spin_once(timeout_sec=0.05)
    probe.exchange(probe.joint_state(rest, 2004))
    assert sum(1 for m in probe.tf if m.transforms and m.transforms[0].header.stamp.sec == 2003
               ) == 1
    # ... but other joints at that stamp (a second publisher) are new: they are published
    hip = probe.joint_state({"LHipYawPitch": -0.2}, 2004)
    probe.spin_until(lambda: any(t.child_frame_id == "LPelvis" for m in probe.tf
                                 for t in m.transforms if t.header.stamp.sec == 2004),
                     "the pelvises at the repeated stamp", tick=lambda: probe.joints.publish(hip))

    publisher.send_signal(signal.SIGINT)
    _, stderr = publisher.communicate(timeout=TIMEOUT)
    assert publisher.returncode == 0, stderr[-3000:]
    assert "Traceback" not in stderr


@pytest.mark.parametrize("override, expected", [
    ([], ReliabilityPolicy.BEST_EFFORT),
    (["--ros-args", "-p", "qos_overrides./joint_states.subscription.reliability:=reliable",
      "-p", "qos_overrides./joint_states.subscription.depth:=500"], ReliabilityPolicy.RELIABLE),
])
def test_joint_states_qos_can_be_overridden(tmp_path: Path, probe: Probe, override: list[str],
                                            expected: ReliabilityPolicy) -> None:
    process = subprocess.Popen(
        [sys.executable, "-m", "nao_description.state_publisher_node", *override],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        def readers() -> list:
            return [info for info in probe.node.get_subscriptions_info_by_topic("/joint_states")
                    if info.node_name == "robot_state_publisher"]
        probe.spin_until(lambda: bool(readers()), "the state publisher's /joint_states reader")
        # (discovery carries the reliability, not the history depth)
        assert readers()[0].qos_profile.reliability == expected
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=TIMEOUT)
        assert process.returncode == 0, stderr[-3000:]
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)


@pytest.mark.parametrize("override", ["reliability:=sometimes", "depth:=-1"])
def test_a_bad_qos_override_is_one_line_and_exit_1(tmp_path: Path, override: str) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "nao_description.state_publisher_node", "--ros-args", "-p",
         f"qos_overrides./joint_states.subscription.{override}"],
        cwd=tmp_path, capture_output=True, text=True, timeout=TIMEOUT)
    assert result.returncode == 1
    assert "cannot start: /joint_states QoS overrides" in result.stderr
    assert "Traceback" not in result.stderr
