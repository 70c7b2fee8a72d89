"""The map server over DDS: a late subscriber gets the latched map, and SIGTERM ends the idle
node cleanly with exit code 0 and no traceback."""

from __future__ import annotations

import subprocess
import sys
import time

from nav_msgs.msg import OccupancyGrid
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_latched_map_and_clean_sigterm(ros_node, tmp_path):
    server = subprocess.Popen(
        [sys.executable, "-m", "nao_mapping.map_server_node", "--ros-args", "-p",
         "yaml_filename:=package://nao_mapping/maps/office.yaml"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        received: list[OccupancyGrid] = []
        ros_node.create_subscription(OccupancyGrid, "/map", received.append, LATCHED)
        assert ros_node.spin_until(lambda: received, 60.0), "no /map"
        grid = received[0]
        assert grid.info.width * grid.info.height == len(grid.data) > 0
        assert grid.header.frame_id == "map"
        time.sleep(1.0)  # idle: no callback is pending any more
        server.terminate()
        out, _ = server.communicate(timeout=10)
    finally:
        if server.poll() is None:
            server.kill()
            server.communicate(timeout=10)
    assert server.returncode == 0, out
    assert "Traceback" not in out
