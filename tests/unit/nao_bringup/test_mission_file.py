from __future__ import annotations

import dataclasses
import math

import pytest

from nao_bringup.mission_course import Segment
from nao_bringup.mission_file import (
    Mission,
    MissionError,
    RunSummary,
    StandStep,
    WalkResult,
    WalkStep,
    format_report,
    load_mission,
    new_run_dir,
    parse_mission,
    plan_walks,
)
from nao_bringup.orchestrator.mission import mission_plans
from nao_bringup.report.walk_analysis import WalkMetrics
from nao_bringup.system_file import load_system_file

WALK = {"name": "w", "system": "mission_walk"}


def test_default_mission_stands_walks_two_metres_with_a_turn_and_stands():
    mission = load_mission("default")
    assert mission.system == "mission_walk" and mission.world == "empty"
    assert mission.record and mission.render
    kinds = [type(step) for step in mission.steps]
    assert kinds == [StandStep, WalkStep, StandStep]
    (plan,) = plan_walks(mission)
    assert plan.length >= 2.0
    assert any(s.kind == "turn" and abs(s.amount) >= math.pi / 2 - 1e-9
               for s in plan.step.segments)
    assert (plan.end.x, plan.end.y) == pytest.approx((plan.target.x, plan.target.y), abs=1e-6)


def test_stand_mission_keeps_the_format_without_steps():
    mission = load_mission("stand")
    assert mission.system == "sim_stand" and mission.steps == () and mission.duration == 10.0
    assert mission.timeline == (StandStep(10.0),) and not mission.walks
    assert "duration" in mission.to_data() and "steps" not in mission.to_data()


def test_steps_parse_and_round_trip():
    data = {**WALK, "steps": [
        {"stand": 1.5},
        {"walk": {"course": [{"forward": 0.5}, {"turn": -90}], "speed": 0.05,
                  "turn_speed": 10}},
        {"walk": {"waypoints": [[0.5, -0.5]]}},
    ]}
    mission = parse_mission(data)
    stand, first, second = mission.steps
    assert stand == StandStep(1.5)
    assert first.segments == (Segment("forward", 0.5), Segment("turn", -math.pi / 2))
    assert first.speed == 0.05 and first.turn_speed == pytest.approx(math.radians(10))
    # waypoints continue from where the previous course ended: (0.5, 0) facing -y
    assert second.segments == (Segment("forward", pytest.approx(0.5)),)
    assert parse_mission(mission.to_data()) == mission
    first_plan, second_plan = plan_walks(mission)
    assert (second_plan.start_left, second_plan.start_right) == first_plan.end_feet
    assert (second_plan.end.x, second_plan.end.y) == pytest.approx((0.5, -0.5), abs=1e-6)


@pytest.mark.parametrize("data, reason", [
    ([], "mapping"),
    ({"name": "m"}, "'system'"),
    ({"name": "m", "system": "s", "speed": 1}, "unknown keys"),
    ({"name": "m", "system": "s", "duration": -1}, "positive"),
    ({"name": "m", "system": "s", "duration": float("nan")}, "positive"),
    ({"name": "m", "system": "s", "record": "yes"}, "true or false"),
    ({**WALK, "duration": 5, "steps": [{"stand": 1}]}, "either 'duration' or 'steps'"),
    ({**WALK, "steps": []}, "non-empty list"),
    ({**WALK, "steps": [{"sit": 1}]}, r"steps\[0\] must be \{stand: seconds\}"),
    ({**WALK, "steps": [{"stand": 0}]}, r"steps\[0\].stand must be a positive number"),
    ({**WALK, "steps": [{"walk": [1]}]}, "mapping with 'course' or 'waypoints'"),
    ({**WALK, "steps": [{"walk": {}}]}, "exactly one of 'course' and 'waypoints'"),
    ({**WALK, "steps": [{"walk": {"course": [{"forward": 1}], "waypoints": [[1, 0]]}}]},
     "exactly one"),
    ({**WALK, "steps": [{"walk": {"course": [{"forward": 1}], "pace": 2}}]},
     r"unknown keys \['pace'\]"),
    ({**WALK, "steps": [{"walk": {"course": [{"fly": 1}]}}]}, "unknown segment 'fly'"),
    ({**WALK, "steps": [{"walk": {"course": [{"turn": 0}]}}]}, "does not move"),
    ({**WALK, "steps": [{"walk": {"course": [{"forward": 1}], "speed": -1}}]},
     r"speed must be a positive number \[m/s\]"),
])
def test_malformed_missions(data, reason):
    with pytest.raises(MissionError, match=reason):
        parse_mission(data)


def test_unknown_mission():
    with pytest.raises(MissionError, match="unknown mission 'nope'"):
        load_mission("nope")


def test_run_dirs_are_fresh(tmp_path):
    first, second = new_run_dir(tmp_path), new_run_dir(tmp_path)
    assert first != second and first.is_dir() and second.is_dir()


def test_a_run_folder_that_can_not_be_made_is_a_mission_error(tmp_path):
    in_the_way = tmp_path / "README.md"
    in_the_way.write_text("a file, not a folder")
    with pytest.raises(MissionError, match="cannot create the run folder"):
        new_run_dir(in_the_way)


def test_a_binary_mission_file_is_a_mission_error(tmp_path):
    path = tmp_path / "blob.yaml"
    path.write_bytes(bytes(range(256)))
    with pytest.raises(MissionError, match="not a UTF-8 text file"):
        load_mission(str(path))


def test_malformed_yaml_is_one_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: m\nsteps: [stand: 1\n")
    with pytest.raises(MissionError, match="cannot read mission") as error:
        load_mission(str(path))
    assert str(error.value).count("\n") == 0


def test_report_has_the_walk_numbers(tmp_path):
    mission = load_mission("default")
    (plan,) = plan_walks(mission)
    metrics = WalkMetrics(distance=2.05, displacement=1.44, final_error=0.012,
                          final_yaw_error=math.radians(2.0), odometry_drift=0.041,
                          walking_time=26.0, zmp_rms=0.015, fallen=False)
    walk = WalkResult(plan, 2.0, 30.0, True, len(plan.footsteps), "", metrics)
    summary = RunSummary(mission, tmp_path, sim_time=32.0, wall_time=16.0, completed=True,
                         steps_done=3, walks=[walk], files=["path.png", "zmp_com.png"])
    report = format_report(summary)
    assert "| result | success |" in report
    assert "| steps | 3 of 3 done: stand 2 s, walk: forward +1.2 m, turn +90 deg" in report
    assert f"| result | success ({len(plan.footsteps)} of {len(plan.footsteps)} steps) |" in report
    assert "| walked (ground truth) | 2.050 m along the torso path" in report
    assert "| final position error | 0.012 m, heading 2.0 deg" in report
    assert "| leg-odometry drift | 0.041 m (2.0 % of the distance walked) |" in report
    assert "RMS 15.0 mm" in report
    assert "](path.png)" in report and "](zmp_com.png)" in report
    # a failed walk fails the mission and says why
    failed = WalkResult(plan, 2.0, 9.0, False, 12, "the robot fell: tilt", None)
    summary = RunSummary(mission, tmp_path, completed=False, steps_done=1, walks=[failed])
    report = format_report(summary)
    assert "| result | FAILED |" in report
    assert f"FAILED (12 of {len(plan.footsteps)} steps: the robot fell: tilt)" in report
    assert not RunSummary(mission, tmp_path, completed=True, walks=[failed]).success
    # a walk cut short (timeout) says where it was
    cut = WalkResult(plan, 2.0, None, False, 5)
    report = format_report(RunSummary(mission, tmp_path, steps_done=1, walks=[cut],
                                      error="timeout: 12 s of wall time elapsed"))
    assert f"not finished (interrupted at step 6 of {len(plan.footsteps)})" in report
    assert "| measured | no ground truth / odometry in the bag |" in report


def test_report_shows_failure_and_rtf(tmp_path):
    summary = RunSummary(Mission("m", "s"), tmp_path, sim_time=10.0, wall_time=2.0,
                         fallen=True, completed=True)
    report = format_report(summary)
    assert "| result | FAILED |" in report and "| fallen | yes |" in report
    assert "| real-time factor | 5.00 |" in report


def test_report_says_what_was_not_measured(tmp_path):
    mission = dataclasses.replace(load_mission("default"), record=False)
    plans, _ = mission_plans(mission, load_system_file(mission.system))
    walk = WalkResult(plans[0], 2.0, 20.0, True, len(plans[0].footsteps))
    report = format_report(RunSummary(mission, tmp_path, walks=[walk]))  # no tick, no status
    assert "| wall time | n/a (fewer than two sim ticks seen) |" in report
    assert "| real-time factor | n/a |" in report
    assert "| obstacle contacts | not checked (no /sim/status received) |" in report
    assert "| measured | not measured (record: false) |" in report
    recorded = format_report(RunSummary(dataclasses.replace(mission, record=True), tmp_path,
                                        walks=[walk]))
    assert "| measured | no ground truth / odometry in the bag |" in recorded
