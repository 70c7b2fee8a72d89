"""The map server and the footstep planner as processes (orchestrator API), driven over DDS:
plans in the office map, bad requests answered with reasons while the node keeps serving, and
planning from the current feet on /tf_static and /tf (stale /tf refused)."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time

import pytest
import yaml
from geometry_msgs.msg import TransformStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

from nao_bringup.orchestrator import load_system
from nao_msgs.msg import Footstep, FootstepPlan
from nao_msgs.srv import PlanFootsteps
from tf2_msgs.msg import TFMessage

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
PLANNER = {"name": "footstep_planner", "module": "nao_footstep_planner.planner_node",
           "use_sim_time": False, "ready": {"service": "/plan_footsteps"},
           "parameters": [{"search": {"planner": "weighted_astar", "heuristic": "dijkstra",
                                      "time_limit": 10.0}}]}
MAP_SERVER = {"name": "map_server", "module": "nao_mapping.map_server_node",
              "use_sim_time": False, "ready": {"topic": "/map"},
              "parameters": [{"yaml_filename": "package://nao_mapping/maps/office.yaml"}]}


def system(tmp_path, name: str, nodes: list[dict]):
    folder = tmp_path / name
    folder.mkdir()
    path = folder / "system.yaml"
    path.write_text(yaml.safe_dump({"name": name, "nodes": nodes}))
    return load_system(path, log_dir=folder / "log", stream=None)




def wait_until(condition, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not condition():
        time.sleep(0.02)
    return bool(condition())


def sole(foot: int, x: float, y: float, yaw: float = 0.0) -> Footstep:
    step = Footstep(foot=foot)
    step.pose.position.x, step.pose.position.y = x, y
    step.pose.orientation.z, step.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return step


def request(goal=(4.0, 4.3, math.pi / 2), **fields) -> PlanFootsteps.Request:
    req = PlanFootsteps.Request()
    req.goal.header.frame_id = "map"
    req.goal.pose.position.x, req.goal.pose.position.y = goal[0], goal[1]
    req.goal.pose.orientation.z = math.sin(goal[2] / 2)
    req.goal.pose.orientation.w = math.cos(goal[2] / 2)
    req.start_left = sole(Footstep.LEFT, 1.0, 3.05)
    req.start_right = sole(Footstep.RIGHT, 1.0, 2.95)
    for name, value in fields.items():
        setattr(req, name, value)
    return req


def call(ros_node, client, req, timeout: float = 60.0) -> PlanFootsteps.Response:
    future = client.call_async(req)
    assert wait_until(future.done, timeout), "no answer from /plan_footsteps"
    return future.result()


def test_planner_node_plans_and_rejects_bad_requests(ros_node, tmp_path):
    plans: list[FootstepPlan] = []
    markers: list[MarkerArray] = []
    ros_node.create_subscription(FootstepPlan, "/footstep_plan", plans.append, LATCHED)
    ros_node.create_subscription(MarkerArray, "/footstep_planner/markers", markers.append, 10)
    client = ros_node.create_client(PlanFootsteps, "/plan_footsteps")
    with system(tmp_path, "planner", [PLANNER]) as planner_system:
        assert wait_until(client.service_is_ready, 30.0)
        no_map = call(ros_node, client, request())
        assert not no_map.success and "no map received yet" in no_map.message
        with system(tmp_path, "maps", [MAP_SERVER]):
            # the map arrived when a goal off the map is refused for that reason instead
            assert wait_until(lambda: "no map received yet" not in call(ros_node, client, request(
                goal=(50.0, 50.0, 0.0))).message, 30.0)
            good = call(ros_node, client, request())
            assert good.success, good.message
            plan = good.plan
            assert plan.header.frame_id == "map" and len(plan.steps) > 20
            assert plan.cost > 0 and plan.epsilon >= 1.0 and plan.planning_time > 0
            assert plan.expanded_states > 0 and plan.planner == "weighted_astar"
            assert plan.start_left.foot == Footstep.LEFT
            feet = [s.foot for s in plan.steps]
            assert all(a != b for a, b in zip(feet, feet[1:], strict=False))
            last = plan.steps[-2:]
            centre = (0.5 * (last[0].pose.position.x + last[1].pose.position.x),
                      0.5 * (last[0].pose.position.y + last[1].pose.position.y))
            assert centre == pytest.approx((4.0, 4.3), abs=1e-6)
            assert wait_until(lambda: plans and len(plans[-1].steps) == len(plan.steps), 10.0)
            assert wait_until(lambda: markers and len(markers[-1].markers) >= len(plan.steps),
                              10.0)
            bad = {
                "goal pose is not finite": request(goal=(math.nan, 3.0, 0.0)),
                "unknown planner 'dstar'": request(planner="dstar"),
                "is outside the map": request(goal=(50.0, 50.0, 0.0)),
                "is in collision": request(goal=(4.0, 2.5, 0.0)),
                "use_current_feet: no transform chain": request(use_current_feet=True),
                "is not the map frame 'map'": request(),
                "initial_epsilon must be >= 1": request(initial_epsilon=0.5),
            }
            bad["is not the map frame 'map'"].goal.header.frame_id = "odom"
            for reason, req in bad.items():
                response = call(ros_node, client, req)
                assert not response.success and reason in response.message, response.message
            again = call(ros_node, client, request(goal=(2.5, 3.0, 0.0), planner="arastar",
                                                   time_limit=3.0))
            assert again.success, again.message
            slashed = request(goal=(2.5, 3.0, 0.0))
            slashed.goal.header.frame_id = "/map"  # accepted, but tf2 refuses '/map' in plans
            answer = call(ros_node, client, slashed)
            assert answer.success and answer.plan.header.frame_id == "map", answer.message
            assert planner_system.is_alive("footstep_planner")


def test_plan_from_the_current_feet_on_tf(ros_node, tmp_path):
    tf_static = ros_node.create_publisher(TFMessage, "/tf_static", LATCHED)
    transforms = []
    for parent, child, (x, y) in (("map", "odom", (0.5, 0.0)), ("odom", "l_sole", (0.5, 3.05)),
                                  ("odom", "r_sole", (0.5, 2.95))):
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = parent, child
        t.transform.translation.x, t.transform.translation.y = x, y
        t.transform.rotation.w = 1.0
        transforms.append(t)
    tf_static.publish(TFMessage(transforms=transforms))
    client = ros_node.create_client(PlanFootsteps, "/plan_footsteps")
    with system(tmp_path, "both", [MAP_SERVER, PLANNER]):
        assert wait_until(client.service_is_ready, 30.0)
        assert wait_until(lambda: "no map" not in call(ros_node, client, request()).message,
                          30.0)
        response = call(ros_node, client, request(goal=(2.5, 3.0, 0.0), use_current_feet=True))
        assert response.success, response.message
        start = response.plan.start_left.pose.position
        assert (start.x, start.y) == pytest.approx((1.0, 3.05), abs=1e-9)
        # a goal in odom is moved into the map frame by /tf (odom is 0.5 m ahead of map)
        in_odom = request(goal=(2.0, 3.0, 0.0), use_current_feet=True)
        in_odom.goal.header.frame_id = "odom"
        moved = call(ros_node, client, in_odom)
        assert moved.success and moved.plan.header.frame_id == "map", moved.message
        last = moved.plan.steps[-2:]
        assert 0.5 * (last[0].pose.position.x + last[1].pose.position.x) == pytest.approx(2.5)
        # a failed request reports the work it did
        short = call(ros_node, client, request(goal=(2.5, 3.0, 0.0), use_current_feet=True,
                                               planner="astar",
                                               time_limit=1e-6))
        assert not short.success and "time limit" in short.message, short.message
        assert short.plan.planning_time > 0 and short.plan.planner == "astar"
        # /tf (not static) replaces the soles: used while its stamps are within
        # transform_tolerance (1 s) of the planner's clock (here the wall clock), refused after
        tf = ros_node.create_publisher(TFMessage, "/tf", 10)
        assert wait_until(lambda: tf.get_subscription_count() > 0, 10.0)
        for age, expected in ((30.0, None), (0.0, (1.1, 3.05))):
            stamp = ros_node.get_clock().now().nanoseconds * 1e-9 - age
            for t in transforms[1:]:
                t.transform.translation.x = 0.6
                t.header.stamp.sec = int(stamp)
                t.header.stamp.nanosec = int((stamp % 1.0) * 1e9)
            tf.publish(TFMessage(transforms=transforms[1:]))
            answers = []  # the message and the request travel apart: ask until it is in

            def answered(expected=expected, answers=answers) -> bool:
                answers.append(call(ros_node, client,
                                    request(goal=(2.5, 3.0, 0.0), use_current_feet=True)))
                if expected is None:
                    return "transform_tolerance" in answers[-1].message
                start = answers[-1].plan.start_left.pose.position
                return answers[-1].success and (start.x, start.y) == pytest.approx(expected)

            assert wait_until(answered, 10.0), answers[-1].message
            if expected is None:
                assert not answers[-1].success
                assert "from 'l_sole' to 'map'" in answers[-1].message, answers[-1].message


def test_a_signal_while_the_planner_starts_is_a_clean_stop(ros_node, tmp_path):
    """Ctrl-C during the planner's warm-up (its step tables: seconds) ends it with 0 and no
    traceback; it used to exit with 1, the code of refused parameters."""
    process = subprocess.Popen([sys.executable, "-m", "nao_footstep_planner.planner_node"],
                               cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    try:
        # the node joins the graph before its warm-up, and serves only after it
        assert ros_node.spin_until(lambda: "footstep_planner" in ros_node.get_node_names(),
                                   60.0), "the planner node did not appear"
        # still warming up: the service comes after the tables
        assert "/plan_footsteps" not in dict(ros_node.get_service_names_and_types())
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
        assert process.returncode == 0, stderr[-3000:]
        assert "Traceback" not in stderr
        assert "footstep planner ready" not in stderr  # it was stopped while it started
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)
