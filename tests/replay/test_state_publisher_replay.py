"""Replay `bags/stand_tf` into a fresh state publisher: its /tf must match the recorded /tf,
stamp by stamp and frame by frame, and /tf_static and /robot_description must equal the
recorded ones (compared as messages: CDR padding bytes are not part of the message)."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from nao_bringup.bag.reader import read_messages
from nao_bringup.orchestrator import load_system
from tf2_msgs.msg import TFMessage

BAG = Path(__file__).resolve().parents[2] / "bags" / "stand_tf"
NAO = str(Path(sys.executable).parent / "nao")
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def transforms_by_stamp(messages: list[TFMessage]) -> dict[int, dict[str, tuple]]:
    table: dict[int, dict[str, tuple]] = {}
    for msg in messages:
        for t in msg.transforms:
            stamp = _stamp_ns(t.header.stamp)
            tr, q = t.transform.translation, t.transform.rotation
            table.setdefault(stamp, {})[t.child_frame_id] = (
                t.header.frame_id, (tr.x, tr.y, tr.z, q.x, q.y, q.z, q.w))
    return table


def test_state_publisher_reproduces_the_recorded_tf(tmp_path):
    recorded = {"/tf": [], "/tf_static": [], "/robot_description": [], "/joint_states": []}
    for topic, _, _, data in read_messages(BAG, tuple(recorded)):
        recorded[topic].append(data)
    assert recorded["/tf"] and len(recorded["/tf_static"]) == 1
    expected = transforms_by_stamp([deserialize_message(d, TFMessage) for d in recorded["/tf"]])
    played = {_stamp_ns(deserialize_message(d, JointState).header.stamp)
              for d in recorded["/joint_states"]}

    system_file = tmp_path / "system.yaml"
    # The state publisher's /joint_states reader is best effort with depth 10 by default; on a
    # loaded host its history overflowed (CI: 396 of 418). Replay is a regression test, so it
    # asks for what a replay needs through the standard QoS override parameters: a reliable
    # reader and a player deep enough that no message is lost.
    deep = {"reliability": "reliable", "history": "keep_last", "depth": 1000}
    system_file.write_text(yaml.safe_dump({"name": "replay", "use_sim_time": True, "nodes": [
        {"name": "state_publisher", "module": "nao_description.state_publisher_node",
         "parameters": [{"qos_overrides": {"/joint_states": {"subscription": deep}}}],
         "ready": {"topic": "/robot_description"}}]}))
    player_qos = tmp_path / "player_qos.yaml"
    player_qos.write_text(yaml.safe_dump({"/joint_states": deep}))
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = Node("replay_tester", context=context)
    received: list[TFMessage] = []
    static: list[TFMessage] = []
    description: list[String] = []
    tf_subscription = node.create_subscription(
        TFMessage, "/tf", received.append,
        QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    node.create_subscription(TFMessage, "/tf_static", static.append, LATCHED)
    node.create_subscription(String, "/robot_description", description.append, LATCHED)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        with load_system(system_file, log_dir=tmp_path / "log", stream=None):
            # Both hops must be matched before the first message: the player waits for the
            # state publisher's /joint_states reader, and we wait for its /tf writer here
            # (a reader that has not matched a writer yet drops what it sends).
            deadline = time.monotonic() + 30.0
            while tf_subscription.get_publisher_count() == 0 and time.monotonic() < deadline:
                time.sleep(0.05)
            assert tf_subscription.get_publisher_count() > 0, "no /tf publisher matched"
            play = subprocess.run([NAO, "bag", "play", str(BAG), "--topics", "/joint_states",
                                   "--clock", "100", "--wait-for-subscribers", "30",
                                   "--qos-profile-overrides-path", str(player_qos),
                                   "--delay", "1.0"],
                                  capture_output=True, text=True, timeout=120, cwd=tmp_path)
            assert play.returncode == 0, play.stderr
            last = max(expected)  # wait for the transforms still in flight
            deadline = time.monotonic() + 10.0
            while time.monotonic() < deadline and not any(
                    _stamp_ns(t.header.stamp) == last for m in received[-50:]
                    for t in m.transforms[:1]):
                time.sleep(0.05)
    finally:
        executor.shutdown()
        spinner.join(timeout=5.0)
        node.destroy_node()
        rclpy.shutdown(context=context)

    assert static == [deserialize_message(d, TFMessage) for d in recorded["/tf_static"]]
    assert description == [deserialize_message(d, String)
                           for d in recorded["/robot_description"]]
    actual = transforms_by_stamp(received)
    assert set(actual) <= played  # one /tf per played joint state, stamped with it
    common = sorted(set(expected) & set(actual))
    assert len(common) == len(expected), (len(common), len(expected))  # reliable: none lost
    for stamp in common:
        assert set(actual[stamp]) == set(expected[stamp])
        for child, (parent, values) in expected[stamp].items():
            assert actual[stamp][child][0] == parent
            assert actual[stamp][child][1] == pytest.approx(values, abs=1e-9), (stamp, child)


def _stamp_ns(stamp) -> int:
    return stamp.sec * 10**9 + stamp.nanosec
