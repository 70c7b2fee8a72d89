"""The map server over DDS: a late subscriber gets the latched map (the file's, cell for
cell), and SIGTERM ends the idle node cleanly with exit code 0 and no traceback."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from nav_msgs.msg import OccupancyGrid
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

import nao_mapping
from nao_mapping.map_io import load_occupancy_map
from nao_mapping.map_msgs import occupancy_from_msg

MAPS = Path(nao_mapping.__file__).parent / "maps"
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
        # the file's map, cell for cell (rows, values, unknown -1), resolution and origin
        expected = load_occupancy_map(MAPS / "office.yaml")
        got = occupancy_from_msg(grid)
        np.testing.assert_array_equal(got.data, expected.data)
        assert got.info.resolution == pytest.approx(expected.info.resolution)
        assert got.info.origin == pytest.approx(expected.info.origin)
        # read once, so read-only: a change is refused, not ignored (it answered successful)
        from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
        from rcl_interfaces.srv import SetParameters

        setter = ros_node.create_client(SetParameters, "/map_server/set_parameters")
        assert setter.wait_for_service(timeout_sec=20.0)
        change = Parameter(name="frame_id", value=ParameterValue(
            type=ParameterType.PARAMETER_STRING, string_value="odom"))
        future = setter.call_async(SetParameters.Request(parameters=[change]))
        assert ros_node.spin_until(future.done, 20.0)
        answer = future.result().results[0]
        assert not answer.successful and "read-only" in answer.reason, answer.reason
        time.sleep(1.0)  # idle: no callback is pending any more
        server.terminate()
        out, _ = server.communicate(timeout=10)
    finally:
        if server.poll() is None:
            server.kill()
            server.communicate(timeout=10)
    assert server.returncode == 0, out
    assert "Traceback" not in out


def test_an_unloadable_map_file_ends_the_node_with_one_error_line(tmp_path):
    image = "package://nao_mapping/maps/office.png"  # the image, not the map's YAML
    server = subprocess.run(
        [sys.executable, "-m", "nao_mapping.map_server_node", "--ros-args", "-p",
         f"yaml_filename:={image}"], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    out = server.stdout + server.stderr
    assert server.returncode == 1, out
    assert "map_server: error:" in out and "is not a text (YAML) file" in out
    assert "Traceback" not in out


@pytest.mark.parametrize("argument, reason", [("yaml_filename:=5", "yaml_filename"),
                                              ("frame_id:=''", "frame_id must name a frame")])
def test_a_bad_parameter_ends_the_node_with_one_line(tmp_path, argument, reason):
    server = subprocess.run(
        [sys.executable, "-m", "nao_mapping.map_server_node", "--ros-args", "-p", argument],
        cwd=tmp_path, capture_output=True, text=True, timeout=60)
    out = server.stdout + server.stderr
    assert server.returncode == 1, out
    assert "map_server: error: cannot start:" in out and reason in out, out
    assert "Traceback" not in out
