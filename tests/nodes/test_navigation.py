"""Plan and walk in the office over DDS: the footstep planner plans from the robot's current
feet (/tf through the static map -> odom) around the walls to a goal in another room, the
walking node executes the plan (moved from map into odom) in the lockstep simulator.

Measured against the simulator: the action succeeds, the robot never falls, no robot geom
ever touches an obstacle of the world (contacts of every tick, reported by /sim/status), and
the torso ends at the goal.
"""

from __future__ import annotations

import math

import numpy as np
from nav_msgs.msg import Odometry

from nao_bringup.orchestrator import load_system
from nao_bringup.system_file import resolve_system_path
from nao_common.action_client import ActionClient
from nao_msgs.action import ExecuteFootsteps
from nao_msgs.msg import SimStatus, WalkingState
from nao_msgs.srv import PlanFootsteps
from nao_sim.world import load_world
from nao_walking.walk_controller import PHASE_FALLEN

GOAL = (2.4, 1.6, -math.pi / 2)  # feet centre in the south-west room, through the doorway


def test_plan_in_the_office_and_walk_it_without_touching_anything(ros_node, tmp_path):
    statuses: list[SimStatus] = []
    truths: list[Odometry] = []
    states: list[WalkingState] = []
    ros_node.create_subscription(SimStatus, "/sim/status", statuses.append, 100)
    ros_node.create_subscription(Odometry, "/ground_truth/odom", truths.append, 100)
    ros_node.create_subscription(WalkingState, "/walking/state", states.append, 100)
    planner = ros_node.create_client(PlanFootsteps, "/plan_footsteps")
    walker = ActionClient(ros_node, ExecuteFootsteps, "/execute_footsteps")
    obstacles = {g.name for g in load_world("office").geoms}

    with load_system(resolve_system_path("navigate"), log_dir=tmp_path / "log", stream=None):
        assert ros_node.spin_until(lambda: planner.service_is_ready() and truths, 60.0)
        request = PlanFootsteps.Request(use_current_feet=True, planner="arastar",
                                        time_limit=5.0, initial_epsilon=3.0)
        request.goal.header.frame_id = "map"
        request.goal.pose.position.x, request.goal.pose.position.y = GOAL[:2]
        request.goal.pose.orientation.z = math.sin(GOAL[2] / 2)
        request.goal.pose.orientation.w = math.cos(GOAL[2] / 2)
        # the feet reach /tf once the state publisher and the walking node's odom are up
        response = None
        for _ in range(20):
            future = planner.call_async(request)
            assert ros_node.spin_until(future.done, 60.0), "no answer from /plan_footsteps"
            response = future.result()
            if response.success or not ("use_current_feet" in response.message
                                        or "no map received yet" in response.message):
                break
            ros_node.spin_until(lambda: False, 0.25)  # the map or the feet are on their way
        assert response.success, response.message
        plan = response.plan
        assert plan.header.frame_id == "map" and len(plan.steps) > 15

        assert walker.wait_for_server(timeout_sec=30.0)
        goal_future = walker.send_goal_async(ExecuteFootsteps.Goal(plan=plan))
        assert ros_node.spin_until(goal_future.done, 30.0)
        handle = goal_future.result()
        assert handle.accepted
        result_future = handle.get_result_async()
        assert ros_node.spin_until(result_future.done, 240.0), "the walk did not finish"
        result = result_future.result().result
        # the statuses up to the walk's last tick (their contacts cover every tick before)
        stamp = states[-1].header.stamp
        finished = stamp.sec + stamp.nanosec * 1e-9 + 0.5
        assert ros_node.spin_until(lambda: statuses[-1].sim_time >= finished, 30.0)

    touched = {pair for s in statuses for pair in s.contacts
               if obstacles & set(pair.split("|"))}
    assert result.success, f"{result.message}; touched {sorted(touched)}"
    assert result.steps_done == len(plan.steps)
    assert not any(s.fallen for s in statuses) and all(s.phase != PHASE_FALLEN for s in states)
    assert not touched, f"the robot touched {sorted(touched)}"
    # the torso ends over the goal (feet centre), in the room behind the wall
    end = truths[-1].pose.pose
    assert np.hypot(end.position.x - GOAL[0], end.position.y - GOAL[1]) < 0.05
    assert end.position.y < 2.5 - 0.3
