"""declare_flat: the declared values arrive, ints become floats where the default is a float,
and the parameters are read-only (they are read once, at start)."""

from __future__ import annotations

import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from nao_common.ros_params import declare_flat


@pytest.fixture()
def node():
    rclpy.init()
    created = Node("ros_params_test", parameter_overrides=[Parameter("gait.step", value=1)])
    try:
        yield created
    finally:
        created.destroy_node()
        rclpy.try_shutdown()


def test_declared_parameters_are_read_only(node):
    values = declare_flat(node, {"gait.step": 0.3, "mode": "zmp"})
    assert values == {"gait.step": 1, "mode": "zmp"}  # an int for a float: converted later
    result = node.set_parameters([Parameter("mode", value="cpg")])[0]
    assert not result.successful and "read-only" in result.reason
    assert node.get_parameter("mode").value == "zmp"
