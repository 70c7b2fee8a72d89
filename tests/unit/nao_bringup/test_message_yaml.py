"""Generic message <-> plain data / YAML conversion (nao_bringup.message_yaml)."""

from __future__ import annotations

import array

import numpy
import pytest
import yaml
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, PointCloud2, PointField
from std_msgs.msg import String
from test_msgs.msg import Arrays, BasicTypes, BoundedSequences, UnboundedSequences

from nao_bringup.message_yaml import (
    MessageYamlError,
    get_field,
    message_constants,
    message_fields,
    message_from_dict,
    message_from_yaml,
    message_to_dict,
    message_to_ordereddict,
    message_to_yaml,
    set_message_fields,
)
from nao_msgs.msg import FootPressure, Footstep, FootstepPlan


def checked_copy(msg):
    """Copy ``msg`` through setters that validate types (``check_fields=True``).

    The generated setters assert the exact Python type of every field only in this
    mode, so a copy that succeeds proves the converted message is well typed.
    """
    copy = type(msg)(check_fields=True)
    for name, _ in message_fields(msg):
        value = getattr(msg, name)
        if hasattr(value, "get_fields_and_field_types"):
            value = checked_copy(value)
        elif isinstance(value, list) and value and hasattr(value[0], "SLOT_TYPES"):
            value = [checked_copy(item) for item in value]
        setattr(copy, name, value)
    return copy


def round_trip(msg):
    text = message_to_yaml(msg)
    back = message_from_yaml(type(msg), text)
    assert back == msg, text
    checked_copy(back)
    return back, text


def test_string_yaml_is_like_ros2_echo():
    assert message_to_yaml(String(data="hello world")) == "data: hello world\n"
    assert message_from_yaml(String, "data: hello world").data == "hello world"
    assert message_from_yaml(String, "{data: 42}").data == "42"  # YAML int for a string field


def test_imu_covariances_round_trip_as_float64_numpy_arrays():
    msg = Imu()
    msg.header.frame_id = "ImuTorsoAccelerometer_frame"
    msg.orientation.w = 0.5
    msg.orientation_covariance = numpy.arange(9, dtype=numpy.float64) * 0.1
    msg.linear_acceleration.z = 9.81
    data = message_to_dict(msg)
    assert data["orientation_covariance"] == pytest.approx([0.1 * i for i in range(9)])
    assert all(type(v) is float for v in data["orientation_covariance"])
    back, _ = round_trip(msg)
    assert isinstance(back.orientation_covariance, numpy.ndarray)
    assert back.orientation_covariance.dtype == numpy.float64
    assert back.linear_acceleration.z == 9.81


def test_odometry_nested_round_trip():
    msg = Odometry(child_frame_id="base_link")
    msg.header.frame_id = "odom"
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 500
    msg.pose.pose.position.x = 1.25
    msg.pose.covariance[0] = 0.01
    msg.pose.covariance[35] = 0.04
    msg.twist.twist.angular.z = -0.3
    back, text = round_trip(msg)
    parsed = yaml.safe_load(text)
    assert list(parsed) == ["header", "child_frame_id", "pose", "twist"]  # field order kept
    assert parsed["pose"]["covariance"][35] == 0.04
    assert len(parsed["twist"]["covariance"]) == 36
    assert back.header.stamp.nanosec == 500


def test_pointcloud2_data_bytes_and_field_sequence():
    msg = PointCloud2(height=1, width=2, point_step=4, row_step=8, is_dense=True)
    msg.fields = [PointField(name="x", offset=0, datatype=PointField.FLOAT32, count=1)]
    msg.data = bytes([0, 1, 254, 255, 7, 8, 9, 10])
    data = message_to_dict(msg)
    assert data["data"] == [0, 1, 254, 255, 7, 8, 9, 10]
    assert data["fields"] == [{"name": "x", "offset": 0, "datatype": 7, "count": 1}]
    back, _ = round_trip(msg)
    assert isinstance(back.data, array.array) and back.data.typecode == "B"
    assert bytes(back.data) == bytes([0, 1, 254, 255, 7, 8, 9, 10])
    assert isinstance(back.fields[0], PointField)
    # YAML !!binary gives bytes, accepted for a uint8 sequence
    binary = message_from_yaml(PointCloud2, "data: !!binary AAH+/w==")
    assert bytes(binary.data) == bytes([0, 1, 254, 255])


def test_foot_pressure_fixed_arrays():
    msg = FootPressure(left=[1.0, 2.0, 3.0, 4.0], left_total=10.0, left_contact=True)
    back, _ = round_trip(msg)
    assert back.left.dtype == numpy.float64 and back.left.shape == (4,)
    assert back.left.tolist() == [1.0, 2.0, 3.0, 4.0]
    built = message_from_yaml(FootPressure, "{left: [1, 2, 3, 4]}")  # ints become float64
    assert built.left.dtype == numpy.float64 and built.left[3] == 4.0
    totals = message_from_yaml(FootPressure, "{left_total: 10, left_contact: 1}")
    checked_copy(totals)  # YAML ints stored as float / bool, as the setters require
    assert type(totals.left_total) is float and totals.left_contact is True


def test_footstep_plan_sequence_of_messages():
    steps = [Footstep(foot=Footstep.LEFT, swing_height=0.02), Footstep(foot=Footstep.RIGHT)]
    steps[1].pose.position.x = 0.08
    msg = FootstepPlan(steps=steps, planner="astar", expanded_states=123, epsilon=1.5)
    back, text = round_trip(msg)
    assert [type(s) for s in back.steps] == [Footstep, Footstep]
    assert [s.foot for s in back.steps] == [0, 1]
    assert yaml.safe_load(text)["steps"][1]["pose"]["position"]["x"] == 0.08
    built = message_from_yaml(
        FootstepPlan, "{steps: [{foot: 1}, {pose: {position: {x: 0.1}}}], planner: x}")
    assert built.steps[0].foot == 1 and built.steps[1].pose.position.x == 0.1
    assert built.steps[1].pose.orientation.w == 1.0  # unset nested fields keep defaults


def test_a_flow_style_plan_is_one_line_that_makes_an_identical_goal():
    """The README's shell recipe: ``echo /footstep_plan --once --flow-style`` prints the plan
    on one line, and ``{plan: <that line>}`` is the ``ExecuteFootsteps`` goal of the same plan
    (floats written as their shortest repr, so nothing is rounded)."""
    from nao_msgs.action import ExecuteFootsteps

    steps = []
    for i in range(40):
        step = Footstep(foot=i % 2, swing_height=0.02, step_duration=0.4)
        step.pose.position.x, step.pose.position.y = i / 3.0, -1e-17 * i
        step.pose.orientation.z, step.pose.orientation.w = 0.3826834323650898, 0.9238795325112867
        steps.append(step)
    plan = FootstepPlan(steps=steps, cost=8.763700000000002, epsilon=1.0, planner="arastar")
    plan.header.frame_id = "map"
    line = message_to_yaml(plan, flow_style=True)
    assert line.count("\n") == 1
    goal = message_from_yaml(ExecuteFootsteps.Goal, "{plan: " + line.strip() + "}")
    assert goal.plan == plan


def test_test_msgs_arrays_and_sequences_keep_dtypes_and_typecodes():
    arrays = message_from_dict(Arrays, {
        "int8_values": [-128, 0, 127], "uint64_values": [0, 1, 2**64 - 1],
        "float32_values": [1.5, 0, -2], "bool_values": [True, False, True],
        "byte_values": [0, 255, 7], "string_values": ["a", "b", "c"],
        "basic_types_values": [{"int32_value": 5}, {}, {"uint8_value": 3}],
    })
    assert arrays.int8_values.dtype == numpy.int8
    assert arrays.uint64_values[2] == 2**64 - 1
    assert arrays.float32_values.dtype == numpy.float32
    assert arrays.byte_values == [b"\x00", b"\xff", b"\x07"]
    assert arrays.basic_types_values[0].int32_value == 5
    round_trip(arrays)
    sequences = message_from_dict(UnboundedSequences, {
        "int16_values": [1, -2], "float64_values": [0.5], "uint32_values": [],
        "byte_values": [1, 2],
    })
    assert sequences.int16_values.typecode == "h"
    assert sequences.float64_values.typecode == "d"
    round_trip(sequences)
    round_trip(BoundedSequences(int32_values=[1, 2, 3]))


def test_basic_types_round_trip_extremes():
    msg = message_from_dict(BasicTypes, {
        "bool_value": True, "byte_value": 255, "char_value": 65, "float32_value": -1.5,
        "float64_value": 1e-300, "int8_value": -128, "uint16_value": 65535,
        "int64_value": -(2**63), "uint64_value": 2**64 - 1,
    })
    assert msg.byte_value == b"\xff"
    back, _ = round_trip(msg)
    assert back.int64_value == -(2**63)


def test_header_auto_and_time_now_use_the_given_clock():
    now = 1_700_000_000_123_456_789
    msg = message_from_yaml(PoseStamped, "header: auto", now_ns=lambda: now)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1_700_000_000, 123_456_789)
    msg = message_from_yaml(PoseStamped, "{header: {stamp: now, frame_id: odom}}",
                            now_ns=lambda: 5_000_000_001)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == (
        5, 1, "odom")


def test_truncation_and_no_arr():
    msg = PointCloud2(data=bytes(range(10)))
    data = message_to_ordereddict(msg, truncate_length=3)
    assert data["data"] == [0, 1, 2, "..."]
    assert message_to_ordereddict(String(data="abcdef"), truncate_length=2)["data"] == "ab..."
    summary = message_to_ordereddict(msg, no_arr=True)["data"]
    assert summary == "<sequence type: uint8, length: 10>"
    summary = message_to_ordereddict(FootPressure(), no_arr=True)["left"]
    assert summary == "<array type: double[4]>"


def test_get_field_dotted_path():
    plan = message_from_dict(FootstepPlan, {"steps": [{"foot": 1}]})
    assert get_field(plan, "steps.0.foot") == 1
    assert get_field(plan, "header.frame_id") == ""
    with pytest.raises(MessageYamlError, match="no field 'nope'"):
        get_field(plan, "header.nope")


def test_constants_listing():
    assert message_constants(Footstep) == {"LEFT": 0, "RIGHT": 1}
    assert message_constants(Footstep()) == {"LEFT": 0, "RIGHT": 1}
    assert list(message_constants(FootPressure)) == [
        "FRONT_LEFT", "FRONT_RIGHT", "REAR_LEFT", "REAR_RIGHT"]
    assert message_constants(String) == {}
    assert "int8_values_default" not in message_constants(Arrays)  # defaults are not constants


@pytest.mark.parametrize(("cls", "text", "match"), [
    (String, "{dat: x}", r"field 'dat': std_msgs/msg/String has no field 'dat'"),
    (FootstepPlan, "{steps: [{foot: 1}, {fooot: 2}]}", r"field 'steps\[1\].fooot'"),
    (FootPressure, "{left: [1, 2]}", r"'left': expected exactly 4 elements, got 2"),
    (FootPressure, "{left: 3}", r"'left': expected a list"),
    (FootPressure, "{left: [1, 2, x, 4]}", r"'left\[2\]': expected a number"),
    (Footstep, "{foot: 256}", r"'foot': 256 is out of range of uint8"),
    (Footstep, "{foot: -1}", r"out of range of uint8"),
    (Footstep, "{foot: 1.5}", r"expected an integer"),
    (Footstep, "{pose: 7}", r"'pose': expected a mapping of geometry_msgs/msg/Pose"),
    (Footstep, "{pose: {position: {x: true}}}", r"'pose.position.x': expected a number"),
    (FootPressure, "{left_contact: maybe}", r"expected a boolean"),
    (String, "{data: [1, 2]}", r"expected a string"),
    (BoundedSequences, "{int32_values: [1, 2, 3, 4]}", r"exceed the sequence bound of 3"),
    (BasicTypes, "{float32_value: 1e39}", r"out of range of float32"),
    (String, "{data: [}", r"malformed YAML"),
    (String, "just text", r"expected a mapping"),
    (String, "[1, 2]", r"expected a mapping"),
])
def test_errors_are_message_yaml_errors(cls, text, match):
    with pytest.raises(MessageYamlError, match=match):
        message_from_yaml(cls, text)


def test_error_is_a_value_error_and_empty_yaml_gives_defaults():
    assert issubclass(MessageYamlError, ValueError)
    assert message_from_yaml(Footstep, "") == Footstep()
    assert message_from_yaml(Footstep, "{}") == Footstep()
    with pytest.raises(MessageYamlError):
        set_message_fields(String(), ["data"])


def test_float_written_without_dot_is_accepted():
    # PyYAML (YAML 1.1) reads 1e-3 as a string; a float field takes it as the number.
    assert message_from_yaml(Footstep, "{swing_height: 2e-2}").swing_height == 0.02


def test_checked_copy_catches_wrong_python_types():
    msg = FootPressure()
    msg.left_total = 10  # the unchecked setter stores an int in a float64 field
    with pytest.raises(AssertionError):
        checked_copy(msg)
