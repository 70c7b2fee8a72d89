"""The main job end to end: `nao mission` brings up sim + state publisher + walking node, stands,
walks the default course (1.2 m, 90 deg left, 0.8 m) through /execute_footsteps, stands, and
leaves a run folder whose bag, pictures and report agree with what happened."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from rosbags.typesys import Stores, get_typestore

from nao_bringup.bag.reader import read_messages, summarize
from nao_bringup.mission_file import load_mission
from nao_bringup.orchestrator.mission import mission_plans
from nao_bringup.system_file import load_system_file
from nao_walking.params import WalkParams

NAO = str(Path(sys.executable).parent / "nao")
STORE = get_typestore(Stores.ROS2_JAZZY)
MISSION = load_mission("default")
PLAN = mission_plans(MISSION, load_system_file(MISSION.system))[0][0]  # as the runner plans


def nao_mission(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([NAO, "mission", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    result = nao_mission("-o", str(root), cwd=root)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert "Traceback" not in result.stdout + result.stderr
    printed = Path(result.stdout.strip().splitlines()[-1])
    assert printed.is_dir() and printed.parent == root
    # every node ends cleanly on the shutdown's SIGINT (no exit code 1 from a traceback)
    assert "process has died" not in result.stdout + result.stderr
    for log in (printed / "logs").glob("*.log"):
        assert "Traceback" not in log.read_text(), log.name
    # the progress lines never count past the plan (it showed "footstep 47 of 46" while the
    # walk closed)
    progress = re.findall(r"footstep (\d+) of (\d+)", result.stdout + result.stderr)
    assert progress, "no progress line"
    for shown, total in progress:
        assert int(shown) <= int(total), f"footstep {shown} of {total}"
    return printed


@pytest.fixture(scope="module")
def report(run_dir) -> str:
    return (run_dir / "report.md").read_text()


def row(report: str, label: str) -> str:
    match = re.search(rf"^\| {re.escape(label)} \| (.*) \|$", report, re.MULTILINE)
    assert match, f"no '{label}' row in the report"
    return match.group(1)


def number(text: str) -> float:
    return float(re.match(r"[-+0-9.]+", text).group(0))


def poses(run_dir: Path, topic: str) -> np.ndarray:
    """(t, x, y, yaw) of every Odometry message on ``topic``."""
    rows = []
    for _, msgtype, _, data in read_messages(run_dir / "bag", (topic,)):
        msg = STORE.deserialize_cdr(data, msgtype)
        q, p = msg.pose.pose.orientation, msg.pose.pose.position
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        rows.append((stamp, p.x, p.y, math.atan2(2 * (q.w * q.z + q.x * q.y),
                                                 1 - 2 * (q.y * q.y + q.z * q.z))))
    return np.array(rows)


def test_report_says_what_happened(run_dir, report):
    assert row(report, "result") == "success"
    assert row(report, "fallen") == "no"
    assert row(report, "world") == "`empty`"
    assert row(report, "steps").startswith("3 of 3 done: stand 2 s, walk: forward +1.2 m")
    assert number(row(report, "real-time factor")) > 0.0
    for name in ("bag", "logs", "scene.png", "path.png", "zmp_com.png", "mission.yaml"):
        assert (run_dir / name).exists(), name
    assert "![path walked" in report and "(zmp_com.png)" in report


def test_the_walk_succeeded_and_went_the_distance(report):
    count = len(PLAN.footsteps)
    assert row(report, "result") == "success"
    assert f"| result | success ({count} of {count} steps) |" in report
    walked = number(row(report, "walked (ground truth)"))
    assert walked >= PLAN.length - 0.1, f"walked {walked} m of {PLAN.length} m"
    assert number(row(report, "final position error")) < 0.05
    drift = row(report, "leg-odometry drift")
    assert number(re.search(r"\(([0-9.]+) %", drift).group(1)) < 5.0
    assert report.count("| fallen | no |") == 2  # the mission and the walk


def test_ground_truth_followed_the_course(run_dir):
    """Independently of the report: the torso went 1.2 m ahead, turned left, 0.8 m on."""
    truth = poses(run_dir, "/ground_truth/odom")
    start, end = truth[0], truth[-1]
    heading = start[3]
    c, s = math.cos(heading), math.sin(heading)
    dx, dy = end[1] - start[1], end[2] - start[2]
    ahead, left = c * dx + s * dy, -s * dx + c * dy  # in the start heading's frame
    assert ahead == pytest.approx(1.2, abs=0.08) and left == pytest.approx(0.8, abs=0.08)
    turned = np.unwrap(truth[:, 3])[-1] - np.unwrap(truth[:, 3])[0]
    assert turned == pytest.approx(math.pi / 2, abs=math.radians(8))
    # never fallen: the torso stayed up the whole time
    heights = [STORE.deserialize_cdr(d, t).pose.pose.position.z
               for _, t, _, d in read_messages(run_dir / "bag", ("/ground_truth/odom",))]
    assert min(heights) > 0.25


def test_bag_holds_the_ticks_of_every_sensor(run_dir):
    """Every tick from 0 to the end of the last stand, give or take 5 %: the publishers keep
    only their last 10 messages (reliable, keep_last 10), so when the recorder is starved of
    CPU for more than 10 ticks (a loaded 2-core machine) it loses some (seen: 1.2 %). The
    walking node's topics prove how many ticks there were."""
    info = summarize(run_dir / "bag")
    counts = {t.name: t.message_count for t in info.topics}
    ticks = max(counts["/walking/state"], counts["/clock"])
    gait = WalkParams().gait  # the mission's plan leaves the step times to the walking node
    step_time = gait.step_duration + gait.transfer_duration
    assert ticks >= 100 * (2.0 + 2.0 + step_time * len(PLAN.footsteps))
    for topic in ("/clock", "/joint_states", "/imu/data", "/foot_pressure",
                  "/ground_truth/odom", "/joint_commands", "/walking/state", "/odom"):
        assert counts.get(topic, 0) >= 0.95 * ticks, (topic, counts.get(topic), ticks)
    assert counts["/tf_static"] == 1 and counts["/robot_description"] == 1
    # stamps are sim time: the bag starts at tick 0, one message per 10 ms tick
    assert info.start_ns < 0.1e9
    steps = np.diff(poses(run_dir, "/ground_truth/odom")[:, 0])
    assert np.all(steps > 0.0) and np.mean(np.abs(steps - 0.01) < 1e-6) >= 0.95


def test_every_sensor_frame_is_in_tf(run_dir):
    tf_frames, sensor_frames = set(), set()
    for topic, msgtype, _, data in read_messages(run_dir / "bag",
                                                 ("/tf", "/tf_static", "/imu/data",
                                                  "/depth/points")):
        msg = STORE.deserialize_cdr(data, msgtype)
        if topic in ("/tf", "/tf_static"):
            for t in msg.transforms:
                tf_frames |= {t.header.frame_id, t.child_frame_id}
        else:
            sensor_frames.add(msg.header.frame_id)
    assert sensor_frames == {"imu", "CameraDepth_optical_frame"}
    assert sensor_frames <= tf_frames
    assert {"odom", "base_link", "l_sole", "r_sole", "torso", "gaze"} <= tf_frames


def test_the_pictures_show_something(run_dir):
    image = Image.open(run_dir / "scene.png")
    assert image.size == (640, 480)
    for name in ("scene.png", "path.png", "zmp_com.png"):
        pixels = np.asarray(Image.open(run_dir / name).convert("L"))
        assert int(pixels.max()) - int(pixels.min()) > 100, name  # not a blank frame
    # the path plot has the leg odometry (orange) and ground truth (green) drawn
    rgb = np.asarray(Image.open(run_dir / "path.png").convert("RGB")).astype(int)
    for color in ((255, 127, 14), (44, 160, 44)):
        close = np.abs(rgb - np.array(color)).sum(axis=2) < 120
        assert close.sum() > 200, color


def test_bad_mission_files_are_one_line_errors(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: m\nsystem: mission_walk\nsteps: [stand: 1\n")
    result = nao_mission(str(bad), "-o", str(tmp_path), cwd=tmp_path, timeout=60)
    assert result.returncode != 0 and "Traceback" not in result.stderr
    assert result.stderr.strip().count("\n") == 0, result.stderr
    assert result.stderr.startswith("nao mission: error: cannot read mission")
    assert "invalid YAML" in result.stderr
    # a walk in a system that has no walking node; --duration on a mission with steps
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("name: m\nsystem: sim_stand\nsteps: [{walk: {course: [{forward: 1}]}}]\n")
    result = nao_mission(str(wrong), "-o", str(tmp_path), cwd=tmp_path, timeout=60)
    assert result.returncode != 0 and result.stderr.strip().count("\n") == 0, result.stderr
    assert "has no node named 'walking'" in result.stderr
    result = nao_mission("--duration", "4", "-o", str(tmp_path), cwd=tmp_path, timeout=60)
    assert result.returncode != 0 and "missions without steps" in result.stderr
    assert not any(tmp_path.glob("2*")), "no run folder for a mission that cannot run"


def test_a_terminated_mission_stops_its_nodes(tmp_path):
    """SIGTERM (what ``timeout`` and CI send) ends ``nao mission`` as Ctrl-C does: every node
    it started is gone (they run in sessions of their own and outlived the mission)."""
    import os
    import signal
    import time

    mission = tmp_path / "long_stand.yaml"
    mission.write_text("name: long_stand\nsystem: sim_stand\nworld: empty\nduration: 3000.0\n"
                       "timeout: 600.0\nrecord: false\nrender: false\n")
    runs = tmp_path / "runs"
    runner = subprocess.Popen([NAO, "mission", str(mission), "-o", str(runs)],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not list(runs.glob("*/logs/sim.log")):
            time.sleep(0.5)
        logs = list(runs.glob("*/logs/sim.log"))
        assert logs, "the mission's simulator never started"
        while time.monotonic() < deadline and "starting lockstep" not in logs[0].read_text():
            time.sleep(0.5)
        runner.send_signal(signal.SIGTERM)
        output, _ = runner.communicate(timeout=60)
    finally:
        if runner.poll() is None:
            runner.kill()
            runner.communicate(timeout=10)
    pids = [int(p) for p in re.findall(r"process started with pid \[(\d+)\]", output)]
    assert len(pids) == 3, output[-2000:]  # sim, state publisher, stand controller
    left = [pid for pid in pids if Path(f"/proc/{pid}").exists()
            and "python" in Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")]
    for pid in left:  # a failed run must leave nothing behind
        os.kill(pid, signal.SIGKILL)
    assert not left, f"nodes left running: {left}"
    assert runner.returncode == 130, output[-2000:]
    assert "Traceback" not in output
