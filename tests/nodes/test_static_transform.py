"""The static transform publisher over DDS: a late subscriber still gets the transform
(transient local), with the rotation of the given RPY; bad parameters end the node with one
error line."""

from __future__ import annotations

import math
import select
import subprocess
import sys
import time

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from tf2_msgs.msg import TFMessage

LATCHED = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def start(tmp_path, *params: str) -> subprocess.Popen[str]:
    args = [sys.executable, "-m", "nao_bringup.static_transform_node", "--ros-args"]
    for p in params:
        args += ["-p", p]
    return subprocess.Popen(args, cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def stop(process: subprocess.Popen[str]) -> str:
    """SIGTERM, then SIGKILL if it does not end within 20 s (never leak a publisher: a
    leaked one joins the next run that draws the same DDS domain). Returns the output."""
    process.terminate()
    try:
        out, _ = process.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        process.kill()
        out, _ = process.communicate(timeout=20)
    return out


def wait_for_line(process: subprocess.Popen[str], text: str, timeout: float) -> bool:
    """Read the process's output until a line contains ``text`` (False on timeout or exit)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([process.stdout], [], [], 0.5)
        if ready:
            line = process.stdout.readline()
            if not line:
                return False
            if text in line:
                return True
    return False


def test_late_subscriber_gets_the_static_transform(ros_node, tmp_path):
    # x given as an int: float parameters take ints (declared with dynamic typing)
    node = start(tmp_path, "frame_id:=map", "child_frame_id:=odom", "x:=1", "y:=3.0",
                 "yaw:=1.5707963")
    try:
        # subscribe only after the transform was published (the node logs it): a late joiner
        assert wait_for_line(node, "map -> odom", 60.0), "the node did not publish"
        received: list[TFMessage] = []
        ros_node.create_subscription(TFMessage, "/tf_static", received.append, LATCHED)
        assert ros_node.spin_until(lambda: received, 60.0), "no /tf_static"
        t = received[0].transforms[0]
        assert (t.header.frame_id, t.child_frame_id) == ("map", "odom")
        assert (t.transform.translation.x, t.transform.translation.y) == (1.0, 3.0)
        q = t.transform.rotation
        assert (q.x, q.y) == (0.0, 0.0)
        assert 2 * math.atan2(q.z, q.w) == pytest.approx(math.pi / 2, abs=1e-6)
    finally:
        out = stop(node)
    assert node.returncode == 0 and "Traceback" not in out


@pytest.mark.parametrize("params, error", [
    (("frame_id:=map", "child_frame_id:=map"), "bad static transform 'map' -> 'map'"),
    (("yaw:=left",), "bad static transform 'map' -> 'odom': not a finite number: yaw"),
])
def test_bad_parameters_give_one_error_line(tmp_path, params, error):
    node = start(tmp_path, *params)
    try:
        out, _ = node.communicate(timeout=30)
    finally:
        if node.poll() is None:
            stop(node)
    assert node.returncode == 1  # as every node's bad start parameter (start_node)
    assert f"static_transform_publisher: error: cannot start: {error}" in out
    assert "Traceback" not in out
