"""Walk analysis and plots on synthetic data with known answers, and the bag reader on a bag
written with the project's writer."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from nao_bringup.bag.typedefs import TypeDefinitions
from nao_bringup.bag.writer import TopicSpec, write_bag
from nao_bringup.mission_file import WalkResult, load_mission, plan_walks
from nao_bringup.report.bag_tracks import load_run_data
from nao_bringup.report.plots import plot_path, plot_zmp_com
from nao_bringup.report.tracks import (
    PHASE_DOUBLE_SUPPORT,
    PHASE_FALLEN,
    PHASE_SINGLE_SUPPORT,
    PHASE_STANDING,
    RunData,
    Track,
    WalkingTrace,
    yaw_from_quaternion,
)
from nao_bringup.report.walk_analysis import (
    DEFAULT_CYCLE,
    align,
    compose,
    gait_cycle,
    inverse,
    smoothed_path_length,
    transform_track,
    walk_metrics,
    zmp_rms,
)
from nao_bringup.report.walk_report import measure_walks, planned_geometry, write_walk_plots

DT = 0.01
WALK_START, WALK_END, END = 1.0, 11.0, 12.0  # s
CYCLE = 0.6  # s: 0.05 s double + 0.25 s single support, twice (not DEFAULT_CYCLE)
SWAY = 0.02  # m
TORSO_BEHIND = 0.01  # m: the torso sits behind the point between the feet
WALKED = 1.02  # m the torso moves, against the 1.0 m the plan asks for
DRIFT = 0.03  # m of leg-odometry error gained by the end
WORLD = (2.0, -1.0, math.radians(30.0))  # odom -> world of the synthetic ground truth


def synthetic_run() -> RunData:
    """Straight walk along odom x, with sway; the truth in a rotated, shifted world frame."""
    t = np.arange(0.0, END + DT / 2, DT)
    progress = np.clip((t - WALK_START) / (WALK_END - WALK_START), 0.0, 1.0)
    walking = (t >= WALK_START) & (t < WALK_END)
    xy = np.column_stack([-TORSO_BEHIND + WALKED * progress,
                          np.where(walking, SWAY * np.sin(2 * math.pi * (t - WALK_START) / CYCLE),
                                   0.0)])
    yaw = np.zeros_like(t)
    in_odom = Track(t, xy, yaw)
    drift = np.column_stack([DRIFT * progress, np.zeros_like(t)])
    odometry = Track(t, xy + drift, yaw)
    truth = transform_track(in_odom, WORLD)
    phase_time = (t - WALK_START) % (CYCLE / 2)
    phase = np.where(walking, np.where(phase_time < 0.05, PHASE_DOUBLE_SUPPORT,
                                       PHASE_SINGLE_SUPPORT), PHASE_STANDING)
    reference = np.zeros((len(t), 2))
    measured = np.where(walking[:, None], [0.003, 0.004], [1.0, 1.0])  # standing: not counted
    com = np.column_stack([xy, np.full(len(t), 0.26)])
    trace = WalkingTrace(t, phase, np.full(len(t), 2), reference, measured, com)
    return RunData(truth, odometry, trace)


def test_planar_transforms():
    a, b = (1.0, 2.0, 0.5), (-0.3, 0.7, -1.2)
    assert compose(a, inverse(a)) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    x, y, yaw = compose(a, b)
    back = compose(inverse(a), (x, y, yaw))
    assert back == pytest.approx(b)
    assert yaw_from_quaternion(math.cos(0.4), 0.0, 0.0, math.sin(0.4)) == pytest.approx(0.8)


def test_align_brings_the_truth_into_odom():
    data = synthetic_run()
    aligned = align(data.truth, data.odometry, WALK_START)
    # the odometry drifts along x only, growing from 0 to DRIFT
    gap = data.odometry.xy - aligned.xy
    assert np.allclose(gap[:, 1], 0.0, atol=1e-9)
    assert gap[:, 0].min() > -1e-9 and np.all(np.diff(gap[:, 0]) > -1e-9)
    # exact where the odometry has not drifted yet, DRIFT apart at the end
    assert aligned.xy[0] == pytest.approx(data.odometry.xy[0], abs=1e-9)
    assert np.linalg.norm(aligned.xy[-1] - data.odometry.xy[-1]) == pytest.approx(DRIFT)
    assert np.allclose(aligned.yaw, 0.0, atol=1e-9)


def test_gait_cycle_and_zmp_rms():
    data = synthetic_run()
    assert gait_cycle(data.walking) == pytest.approx(CYCLE, abs=DT)
    assert zmp_rms(data.walking) == pytest.approx(0.005)
    standing = data.walking.between(0.0, WALK_START - DT)
    assert zmp_rms(standing) is None and gait_cycle(standing) == DEFAULT_CYCLE


def test_sway_averages_out_of_the_path_length():
    data = synthetic_run()
    raw = float(np.linalg.norm(np.diff(data.odometry.xy, axis=0), axis=1).sum())
    smooth = smoothed_path_length(data.odometry, CYCLE)
    assert raw > 1.5 * (WALKED + DRIFT)  # the sway alone nearly doubles the raw length
    assert smooth == pytest.approx(WALKED + DRIFT, rel=0.02)


def test_walk_metrics_know_the_answers():
    data = synthetic_run()
    m = walk_metrics(data.truth, data.odometry, data.walking, WALK_START - 0.5, math.inf,
                     (0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    assert m is not None
    assert m.distance == pytest.approx(WALKED, rel=0.02)
    assert m.displacement == pytest.approx(WALKED, abs=1e-6)
    # planned torso end: the plan's end with the torso 1 cm behind; it walked 2 cm further
    assert m.final_error == pytest.approx(WALKED - 1.0, abs=1e-6)
    assert m.final_yaw_error == pytest.approx(0.0, abs=1e-9)
    assert m.odometry_drift == pytest.approx(DRIFT, abs=1e-6)
    assert m.drift_fraction == pytest.approx(DRIFT / m.distance)
    assert m.walking_time == pytest.approx(WALK_END - WALK_START, abs=2 * DT)
    assert m.zmp_rms == pytest.approx(0.005) and not m.fallen
    # a FALLEN phase in the window is reported; an empty window gives nothing
    fallen = data.walking.phase.copy()
    fallen[-5:] = PHASE_FALLEN
    trace = WalkingTrace(data.walking.t, fallen, data.walking.support,
                         data.walking.zmp_reference, data.walking.zmp_measured,
                         data.walking.com)
    assert walk_metrics(data.truth, data.odometry, trace, 0.0, math.inf, (0, 0, 0),
                        (1, 0, 0)).fallen
    assert walk_metrics(data.truth, data.odometry, trace, 50.0, 60.0, (0, 0, 0),
                        (1, 0, 0)) is None


def colored_pixels(path, rgb, tolerance=40) -> int:
    pixels = np.asarray(Image.open(path).convert("RGB")).astype(int)
    return int((np.abs(pixels - np.array(rgb)).sum(axis=2) < tolerance).sum())


def test_plots_are_written(tmp_path):
    data = synthetic_run()
    aligned = align(data.truth, data.odometry, WALK_START)
    feet = [("l", np.array([[0, 0.04], [0.1, 0.04], [0.1, 0.09], [0, 0.09]])),
            ("r", np.array([[0, -0.09], [0.1, -0.09], [0.1, -0.04], [0, -0.04]]))]
    planned = np.array([[0.0, 0.0], [1.0, 0.0]])
    path = plot_path(tmp_path / "path.png", feet, planned, aligned, data.odometry, "test")
    zmp = plot_zmp_com(tmp_path / "zmp.png", data.walking)
    for png in (path, zmp):
        assert png.stat().st_size > 10_000
        pixels = np.asarray(Image.open(png).convert("L"))
        assert int(pixels.max()) - int(pixels.min()) > 100
    assert Image.open(path).size == (700, 700)
    assert colored_pixels(path, (255, 127, 14)) > 200  # the leg odometry line (orange)
    assert colored_pixels(zmp, (31, 119, 180)) > 200  # the CoM lines (blue)


def test_walk_report_of_a_planned_walk(tmp_path):
    """The glue: a real plan of the default mission, measured on synthetic tracks."""
    (plan,) = plan_walks(load_mission("default"))
    footprints, path = planned_geometry(plan)
    assert len(footprints) == len(plan.footsteps) + 2  # plus the two start feet
    assert len(path) == len(plan.footsteps) + 1
    assert path[-1] == pytest.approx((plan.end.x, plan.end.y))
    data = synthetic_run()
    walk = WalkResult(plan, WALK_START - 0.5, WALK_END, True, len(plan.footsteps))
    measure_walks([walk], data)
    assert walk.metrics is not None and walk.metrics.odometry_drift == pytest.approx(DRIFT)
    assert write_walk_plots(tmp_path, [walk], data) == ["path.png", "zmp_com.png"]
    assert (tmp_path / "path.png").stat().st_size > 10_000


def odometry_message(stamp_ns: int, x: float, y: float, yaw: float):
    from nav_msgs.msg import Odometry

    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.w, msg.pose.pose.orientation.z = math.cos(yaw / 2), math.sin(yaw / 2)
    return msg


def test_bag_reader_decodes_our_types(tmp_path):
    from rclpy.serialization import serialize_message

    from nao_msgs.msg import WalkingState

    types = TypeDefinitions()
    specs = []
    for topic, name in (("/ground_truth/odom", "nav_msgs/msg/Odometry"),
                        ("/odom", "nav_msgs/msg/Odometry"),
                        ("/walking/state", "nao_msgs/msg/WalkingState"),
                        ("/other", "std_msgs/msg/String")):
        definition = types.get(name)
        specs.append(TopicSpec(topic, definition.name, definition.text, definition.type_hash))
    messages = []
    for i in range(5):
        stamp = 1_000_000_000 + i * 10_000_000
        messages.append(("/ground_truth/odom", stamp,
                         serialize_message(odometry_message(stamp, 0.1 * i, 1.0, 0.2))))
        messages.append(("/odom", stamp,
                         serialize_message(odometry_message(stamp, 0.1 * i, 0.0, 0.0))))
        state = WalkingState(phase=PHASE_SINGLE_SUPPORT, support_foot=1)
        state.header.stamp.sec, state.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
        state.zmp_reference.x, state.zmp_measured.y, state.com.z = 0.01 * i, -0.02, 0.26
        messages.append(("/walking/state", stamp, serialize_message(state)))
    write_bag(tmp_path / "bag", specs, messages)
    data = load_run_data(tmp_path / "bag")
    assert len(data.truth) == len(data.odometry) == len(data.walking) == 5
    assert data.truth.t == pytest.approx(1.0 + 0.01 * np.arange(5))
    assert data.truth.xy[:, 0] == pytest.approx(0.1 * np.arange(5))
    assert data.truth.yaw == pytest.approx(np.full(5, 0.2))
    assert list(data.walking.phase) == [PHASE_SINGLE_SUPPORT] * 5
    assert list(data.walking.support) == [1] * 5
    assert data.walking.zmp_reference[:, 0] == pytest.approx(0.01 * np.arange(5))
    assert data.walking.zmp_measured[:, 1] == pytest.approx(np.full(5, -0.02))
    assert data.walking.com[:, 2] == pytest.approx(np.full(5, 0.26))


def test_a_bag_without_the_report_topics_gives_empty_tracks(tmp_path):
    """rosbags reads every topic when given no connections: a /clock-only bag raised KeyError."""
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    definition = TypeDefinitions().get("rosgraph_msgs/msg/Clock")
    spec = TopicSpec("/clock", definition.name, definition.text, definition.type_hash)
    write_bag(tmp_path / "bag", [spec], [("/clock", 1_000, serialize_message(Clock()))])
    data = load_run_data(tmp_path / "bag")
    assert len(data.truth) == len(data.odometry) == len(data.walking) == 0


def test_a_resent_status_is_counted_once():
    from nao_bringup.orchestrator.mission import _Monitor
    from nao_msgs.msg import SimStatus

    monitor = _Monitor.__new__(_Monitor)  # only the status bookkeeping, no node
    monitor.status, monitor.status_count, monitor.contacts = None, 0, {}
    first = SimStatus(tick=10, sim_time=0.1, contacts=["a|b"])
    for msg in (first, first, SimStatus(tick=20, sim_time=0.2, contacts=["a|b"])):
        monitor._on_status(msg)
    assert monitor.status_count == 2 and monitor.contacts["a|b"] == [0.1, 0.2, 2]
