"""Goto mission steps without a running system: parsing and validation, the system check, the
plan moved from map into odom, and the report and plots of a goto (synthetic tracks)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from nao_bringup.mission_course import Segment, course_plan
from nao_bringup.mission_file import (
    Mission,
    MissionError,
    ObstacleContact,
    RunSummary,
    StandStep,
    WalkResult,
    check_system,
    format_report,
    goto_plan,
    load_mission,
    parse_mission,
)
from nao_bringup.mission_goto import (
    GotoStep,
    PlanningInfo,
    body_path_length,
    plan_in_odom,
    transform_foot,
)
from nao_bringup.report.tracks import PHASE_SINGLE_SUPPORT, RunData, Track, WalkingTrace
from nao_bringup.report.walk_analysis import compose
from nao_bringup.report.walk_report import (
    goal_error,
    measure_walks,
    obstacle_outlines,
    write_walk_plots,
)
from nao_bringup.system_file import load_system_file
from nao_walking.footsteps import FootPose, Footstep
from nao_walking.gait import nominal_feet
from nao_walking.params import WalkParams

GOTO = {"name": "g", "system": "navigate"}
ODOM_IN_MAP = (1.0, 3.0, 0.0)  # the office spawn: navigate's static map -> odom


def nodes(system: str) -> set[str]:
    return {n.name for n in load_system_file(system).nodes}


def test_office_mission_goes_through_the_doorway_and_across_the_room():
    mission = load_mission("office")
    assert (mission.system, mission.world) == ("navigate", "office")
    assert mission.gotos and not mission.walks and mission.record
    kinds = [type(step) for step in mission.steps]
    assert kinds == [StandStep, GotoStep, GotoStep, StandStep]
    into_room, across = mission.steps[1], mission.steps[2]
    assert 1.6 < into_room.x < 2.4 and into_room.y < 2.5 - 0.5  # past the doorway
    assert into_room.yaw == pytest.approx(-math.pi / 2) and into_room.planner == "arastar"
    assert into_room.x + 0.5 < across.x < 4.0 and across.y < 2.5 - 0.5  # still in the room
    check_system(mission, "navigate", nodes("navigate"))  # the system can run it
    assert parse_mission(mission.to_data()) == mission


def test_goto_defaults_and_round_trip():
    mission = parse_mission({**GOTO, "steps": [{"goto": {"pose": [1, -2.5, 450]}}]})
    (step,) = mission.steps
    assert step == GotoStep(1.0, -2.5, pytest.approx(math.pi / 2), "arastar", None, None, "map")
    assert step.describe() == "goto (1, -2.5) m, 90 deg (map)"
    assert parse_mission(mission.to_data()) == mission
    full = parse_mission({**GOTO, "steps": [{"goto": {
        "pose": [2, 1, -90], "planner": "weighted_astar", "time_limit": 1.5,
        "initial_epsilon": 2}}]}).steps[0]
    assert (full.planner, full.time_limit, full.initial_epsilon) == ("weighted_astar", 1.5, 2.0)


@pytest.mark.parametrize("goto, reason", [
    ([1, 2, 3], r"steps\[0\].goto must be a mapping with 'pose: \[x, y, yaw_deg\]'"),
    ({}, r"steps\[0\].goto.pose must be \[x, y, yaw_deg\]"),
    ({"pose": [1, 2]}, r"pose must be \[x, y, yaw_deg\] \(m, m, deg in 'map'\)"),
    ({"pose": "2.4 1.6 -90"}, r"pose must be \[x, y, yaw_deg\]"),
    ({"pose": [1, float("nan"), 0]}, r"goto.pose\[1\] must be a finite number"),
    ({"pose": [1, 2, True]}, r"goto.pose\[2\] must be a finite number"),
    ({"pose": [1, 2, 0], "planner": "dijkstra"},
     "unknown planner 'dijkstra' \\(expected one of astar, weighted_astar, arastar\\)"),
    ({"pose": [1, 2, 0], "time_limit": 0}, r"time_limit must be a positive number \[s\]"),
    ({"pose": [1, 2, 0], "time_limit": "5"}, "time_limit must be a finite number"),
    ({"pose": [1, 2, 0], "initial_epsilon": 0.5}, "initial_epsilon must be >= 1"),
    ({"pose": [1, 2, 0], "frame": "odom"}, r"unknown keys \['frame'\]"),
])
def test_malformed_gotos(goto, reason):
    with pytest.raises(MissionError, match=reason) as error:
        parse_mission({**GOTO, "steps": [{"goto": goto}]})
    assert "\n" not in str(error.value)


def test_walks_come_before_gotos():
    walk = {"walk": {"course": [{"forward": 0.5}]}}
    goto = {"goto": {"pose": [2, 3, 0]}}
    mission = parse_mission({**GOTO, "steps": [walk, goto]})  # fine: the goto plans from there
    assert mission.walks and mission.gotos
    with pytest.raises(MissionError, match=r"steps\[2\]: a walk cannot follow a goto "
                                           r"\(steps\[1\]\)"):
        parse_mission({**GOTO, "steps": [{"stand": 1}, goto, walk]})
    with pytest.raises(MissionError, match=r"steps\[0\] must be .*\{goto: \{pose"):
        parse_mission({**GOTO, "steps": [{"fly": {"pose": [1, 2, 3]}}]})


def test_gotos_need_a_footstep_planner_and_a_walking_node():
    mission = parse_mission({**GOTO, "steps": [{"stand": 1}, {"goto": {"pose": [2, 3, 0]}}]})
    with pytest.raises(MissionError, match=r"mission 'g' has a goto step \(step 2\), but system "
                                           r"'mission_walk' has no node named "
                                           r"'footstep_planner' \(the footstep planner\)"):
        check_system(mission, "mission_walk", nodes("mission_walk"))
    with pytest.raises(MissionError, match="system 'sim_stand' has no node named 'walking'"):
        check_system(mission, "sim_stand", nodes("sim_stand"))
    walk = parse_mission({**GOTO, "steps": [{"walk": {"course": [{"forward": 1}]}}]})
    check_system(walk, "mission_walk", nodes("mission_walk"))  # a walk needs no planner
    with pytest.raises(MissionError, match=r"walks \(step 1\).*no node named 'walking'"):
        check_system(walk, "sim_stand", nodes("sim_stand"))


def map_plan(length: float = 1.0) -> tuple[FootPose, FootPose, list[Footstep]]:
    """A straight plan in map, as the planner would answer: from the spawn pose, ``length`` m
    forward (a course plan moved into map)."""
    left, right = nominal_feet()
    steps = course_plan(left, right, [Segment("forward", length)], 0.2, 1.0, WalkParams())
    moved = [Footstep(s.side, transform_foot(s.pose, ODOM_IN_MAP)) for s in steps]
    return transform_foot(left, ODOM_IN_MAP), transform_foot(right, ODOM_IN_MAP), moved


def info(steps: int = 10, odom: tuple[float, float, float] = ODOM_IN_MAP) -> PlanningInfo:
    return PlanningInfo("arastar", steps, 4.158, 1.14, 2.05, 9520, "map", odom, attempts=2)


def test_plans_move_from_map_into_odom():
    odom_in_map = (1.0, 3.0, math.radians(30))
    left = FootPose(1.2, 3.4, 0.5)
    steps = [Footstep("r", FootPose(1.5, 3.2, 0.7), 0.02, 0.3, 0.05)]
    odom_left, odom_right, odom_steps = plan_in_odom(left, left, steps, odom_in_map)
    back = transform_foot(odom_steps[0].pose, odom_in_map)
    assert (back.x, back.y, back.yaw) == pytest.approx((1.5, 3.2, 0.7))
    assert transform_foot(odom_left, odom_in_map).x == pytest.approx(1.2)
    assert odom_steps[0].swing_height == 0.02 and odom_steps[0].step_duration == 0.3
    # the goto's plan: in odom, from the start feet, leading to the goal
    start_left, start_right, map_steps = map_plan(1.0)
    step = GotoStep(2.0, 3.0, 0.0)
    plan = goto_plan(1, step, start_left, start_right, map_steps, info(len(map_steps)))
    assert (plan.start.x, plan.start.y, plan.start.yaw) == pytest.approx((0, 0, 0), abs=1e-9)
    assert (plan.target.x, plan.target.y, plan.target.yaw) == pytest.approx((1, 0, 0), abs=1e-9)
    assert (plan.end.x, plan.end.y) == pytest.approx((1.0, 0.0), abs=1e-6)
    assert plan.length == pytest.approx(1.0, abs=1e-6)
    assert body_path_length(start_left, start_right, map_steps) == pytest.approx(plan.length)


def synthetic_goto_run(overshoot: float = 0.01) -> RunData:
    """The torso walks 1 m (+ overshoot) along map x from the spawn; truth in map (world),
    swaying 3 cm sideways (the odometry does not), odometry in odom; single support
    throughout the walk."""
    t = np.arange(0.0, 12.0, 0.01)
    progress = np.clip((t - 1.0) / 10.0, 0.0, 1.0) * (1.0 + overshoot)
    walking = (t > 1.0) & (t < 11.0)
    odom = Track(t, np.column_stack([progress, np.zeros_like(t)]), np.zeros_like(t))
    sway = np.where(walking, 0.03 * np.sin(2 * math.pi * (t - 1.0) / 0.7), 0.0)
    truth = Track(t, np.column_stack([progress, sway]) + np.array(ODOM_IN_MAP[:2]),
                  np.zeros_like(t))
    phase = np.where(walking, PHASE_SINGLE_SUPPORT, 0)
    zeros = np.zeros((len(t), 2))
    walking = WalkingTrace(t, phase, np.ones(len(t), int), zeros, zeros,
                           np.zeros((len(t), 3)))
    return RunData(truth, odom, walking)


def test_goto_report_has_the_plan_numbers_goal_error_and_contacts(tmp_path):
    start_left, start_right, map_steps = map_plan(1.0)
    step = GotoStep(2.0, 3.0, 0.0)
    plan = goto_plan(1, step, start_left, start_right, map_steps, info(len(map_steps)))
    count = len(map_steps)
    walk = WalkResult(plan, 0.5, 11.5, True, count, planning=info(count))
    data = synthetic_goto_run(overshoot=0.01)
    measure_walks([walk], data)
    assert walk.goal_error == pytest.approx((0.01, 0.0), abs=1e-6)
    assert walk.metrics is not None and walk.metrics.odometry_drift == pytest.approx(0.0,
                                                                                   abs=1e-9)
    assert goal_error(data.truth, data.odometry, 50.0, 60.0, (0, 0, 0), (0, 0, 0)) is None
    # the goal is a feet centre: a torso 4 mm ahead of the feet does not count as an error
    ahead = RunData(Track(data.truth.t, data.truth.xy + (0.004, 0.0), data.truth.yaw),
                    Track(data.odometry.t, data.odometry.xy + (0.004, 0.0), data.odometry.yaw),
                    data.walking)
    assert goal_error(ahead.truth, ahead.odometry, 0.5, 11.5, (2.0, 3.0, 0.0),
                      (0.0, 0.0, 0.0)) == pytest.approx((0.01, 0.0), abs=1e-6)
    mission = Mission("g", "navigate", "office", steps=(step,))
    summary = RunSummary(mission, tmp_path, completed=True, steps_done=1, walks=[walk],
                         status_count=120, obstacles=("wall_a", "desk"))
    report = format_report(summary)
    assert "| result | success |" in report
    assert "## Walk 1: goto (2, 3) m, 0 deg (map)" in report
    assert (f"| plan | {count} steps from arastar in 2.05 s: cost 4.158, ε 1.14, 9520 states "
            "expanded (2 requests: the first came before the feet were on /tf); 1.00 m along "
            "the feet centre's path, ends at "
            "(2.000, 3.000) m, 0.0 deg (map) |") in report
    assert "| goal error | 0.010 m, heading 0.0 deg (feet centre at the end vs the goal, map: " \
           "the ground-truth torso less its offset at the start) |" in report
    assert ("| obstacle contacts | none (120 /sim/status messages, 2 obstacle geoms in "
            "`office`) |") in report
    # contacts are listed (they do not fail the mission: the test of a mission decides)
    summary.contacts = [ObstacleContact("wall_a|l_ankle", 4.2, 4.5, 3)]
    report = format_report(summary)
    assert "| obstacle contacts | 1 pair, first at 4.20 s of sim time" in report
    assert "| `wall_a` with `l_ankle` | 4.20 s | 4.50 s | 3 |" in report
    # a failed plan: the error row says why
    failed = RunSummary(mission, tmp_path, steps_done=0,
                        error="goto failed: no plan: goal in collision")
    assert "| error | goto failed: no plan: goal in collision |" in format_report(failed)


def test_goto_paths_are_drawn_in_map_with_the_obstacles(tmp_path):
    start_left, start_right, map_steps = map_plan(1.0)
    step = GotoStep(2.0, 3.0, 0.0)
    plan = goto_plan(1, step, start_left, start_right, map_steps, info(len(map_steps)))
    walk = WalkResult(plan, 0.5, 11.5, True, len(map_steps), planning=info(len(map_steps)))
    data = synthetic_goto_run()
    assert write_walk_plots(tmp_path, [walk], data, "goto", "office") == ["path.png",
                                                                          "zmp_com.png"]
    rgb = np.asarray(Image.open(tmp_path / "path.png").convert("RGB")).astype(int)

    def count(color, tolerance=40):
        return int((np.abs(rgb - np.array(color)).sum(axis=2) < tolerance).sum())

    assert count((191, 191, 191), 10) > 1000  # obstacles (the corridor walls) filled grey
    assert count((148, 103, 189)) > 20  # the goal (purple)
    assert count((128, 198, 128), 40) > 200  # the ground truth (green, alpha 0.6)
    # the office's obstacles: 16 outlines where the world has them
    outlines = obstacle_outlines("office")
    assert len(outlines) == 16 and obstacle_outlines("no_such_world") == []
    wall = outlines[0]  # wall_south: 8.05 x 0.05 m at (4, 0)
    assert wall.min(axis=0) == pytest.approx((-0.025, -0.025))
    assert wall.max(axis=0) == pytest.approx((8.025, 0.025))
    assert compose(ODOM_IN_MAP, (1.0, 0.0, 0.0)) == pytest.approx((2.0, 3.0, 0.0))


def test_a_mission_needs_the_simulator_and_fails_before_making_a_run_folder(tmp_path):
    from nao_bringup.orchestrator.mission import run_mission

    stand = parse_mission({"name": "s", "system": "demo", "steps": [{"stand": 1}]})
    with pytest.raises(MissionError, match="system 'demo' has no node named 'sim'"):
        run_mission(stand, runs_root=tmp_path / "runs")
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())
