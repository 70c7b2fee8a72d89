"""`nao mission office` end to end: the navigate system in the office, two goto steps planned
by the footstep planner from the current feet (through the doorway into the south-west room,
then back into the corridor) and walked by the walking node. Checked against the bag, not
only the report: the robot never fell, went into the room, ends at the last goal, and no
/sim/status ever listed a contact with an obstacle of the office."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message

from nao_bringup.bag.reader import read_messages
from nao_bringup.mission_file import load_mission
from nao_bringup.mission_goto import GotoStep
from nao_msgs.msg import FootstepPlan, SimStatus
from nao_sim.world import load_world

NAO = str(Path(sys.executable).parent / "nao")
MISSION = load_mission("office")
GOTOS = [step for step in MISSION.steps if isinstance(step, GotoStep)]
ROOM_WALL_Y = 2.5  # m: the corridor's south wall, with the doorway at x in [1.6, 2.4]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("runs")
    result = subprocess.run([NAO, "mission", "office", "-o", str(root)], capture_output=True,
                            text=True, timeout=280, cwd=root)
    output = result.stdout + result.stderr
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert "Traceback" not in output
    assert len(re.findall(r"\[mission\] step \d/4 \(goto .*\): plan: \d+ steps", output)) == 2
    printed = Path(result.stdout.strip().splitlines()[-1])
    assert printed.is_dir() and printed.parent == root
    return printed


def messages(run_dir: Path, topic: str, msg_type) -> list:
    return [deserialize_message(data, msg_type)
            for _, _, _, data in read_messages(run_dir / "bag", (topic,))]


def row(report: str, label: str) -> list[str]:
    return re.findall(rf"^\| {re.escape(label)} \| (.*) \|$", report, re.MULTILINE)


def test_report_has_both_plans_and_no_contacts(run_dir):
    report = (run_dir / "report.md").read_text()
    assert row(report, "result")[0] == "success"
    assert row(report, "fallen") == ["no", "no", "no"]  # the mission and both gotos
    assert row(report, "obstacle contacts")[0].startswith("none (")
    plans = row(report, "plan")
    assert len(plans) == 2
    for plan in plans:
        assert re.match(r"\d+ steps from arastar in [0-9.]+ s: cost [0-9.]+, ε [0-9.]+, \d+ "
                        r"states expanded", plan), plan
    errors = row(report, "goal error")
    assert len(errors) == 2  # one per goto
    for error in errors:
        assert float(error.split(" m,")[0]) < 0.05
    assert (run_dir / "path.png").stat().st_size > 10_000


def test_the_robot_went_into_the_room_and_ended_at_the_last_goal(run_dir):
    truth = messages(run_dir, "/ground_truth/odom", Odometry)
    xy = np.array([(m.pose.pose.position.x, m.pose.pose.position.y) for m in truth])
    heights = np.array([m.pose.pose.position.z for m in truth])
    assert heights.min() > 0.25  # never fell
    assert xy[:, 1].min() < ROOM_WALL_Y - 0.5  # through the doorway, inside the room
    last = GOTOS[-1]
    assert np.hypot(xy[-1, 0] - last.x, xy[-1, 1] - last.y) < 0.05
    q = truth[-1].pose.pose.orientation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    assert abs(math.remainder(yaw - last.yaw, 2 * math.pi)) < math.radians(10)
    plans = messages(run_dir, "/footstep_plan", FootstepPlan)
    assert len(plans) == len(GOTOS) and all(p.header.frame_id == "map" for p in plans)


def test_no_status_ever_listed_an_obstacle_contact(run_dir):
    obstacles = {g.name for g in load_world("office").geoms}
    statuses = messages(run_dir, "/sim/status", SimStatus)
    # 10 Hz of sim time over the whole mission (its length depends on the plan found)
    assert statuses[-1].sim_time > 10.0
    assert len(statuses) >= 0.95 * 10 * statuses[-1].sim_time
    assert any(s.contacts for s in statuses)  # the feet on the floor are listed
    touched = {pair for s in statuses for pair in s.contacts
               if obstacles & set(pair.split("|"))}
    assert not touched, sorted(touched)
    assert not any(s.fallen for s in statuses)
