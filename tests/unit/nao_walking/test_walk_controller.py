"""The walking controller's interface: requests, bad input, stopping, fall detection, and the
stabilizer's sign conventions (no simulator: synthetic sensors)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walking.footsteps import FootPose, Footstep
from nao_walking.params import StabilizerParams, WalkParams
from nao_walking.stabilizer import Stabilizer
from nao_walking.velocity_steps import VelocityCommand
from nao_walking.walk_controller import (
    PHASE_DOUBLE_SUPPORT,
    PHASE_FALLEN,
    PHASE_SINGLE_SUPPORT,
    PHASE_STANDING,
    Sensors,
    WalkController,
)
from nao_walking.whole_body import keyframe_posture

LEVEL = np.array([1.0, 0.0, 0.0, 0.0])


def sensors(t: float, quaternion: np.ndarray = LEVEL) -> Sensors:
    return Sensors(t, keyframe_posture("crouch"), np.zeros(3), quaternion, 26.0, 26.0,
                   np.zeros(2), np.zeros(2))


@pytest.fixture(scope="module")
def controller() -> WalkController:
    c = WalkController(WalkParams())
    c.start(sensors(0.0))
    return c


def fresh() -> WalkController:
    c = WalkController(WalkParams())
    c.start(sensors(0.0), blend_duration=0.0)
    return c


def test_the_walking_frame_is_between_the_feet(controller):
    assert controller.left.y == pytest.approx(0.05, abs=1e-6)
    assert controller.right.y == pytest.approx(-0.05, abs=1e-6)
    assert controller.left.x == pytest.approx(controller.right.x, abs=1e-9)


def test_reported_points_are_moved_into_the_odometry_frame():
    c = fresh()
    status = c.tick(sensors(0.01)).status
    assert np.allclose(c.status_in_odom(status).zmp_reference, status.zmp_reference)
    # the odometry has drifted from the pattern: 2 cm, -1 cm, 0.1 rad about the soles' middle
    turn, shift = 0.1, np.array([0.02, -0.01])
    for side, foot in c.odometry.feet.items():
        ct, st = math.cos(turn), math.sin(turn)
        c.odometry.feet[side] = FootPose(ct * foot.x - st * foot.y + shift[0],
                                         st * foot.x + ct * foot.y + shift[1],
                                         foot.yaw + turn, foot.z)
    moved = c.status_in_odom(status)
    for name in ("com", "zmp_reference", "zmp_measured"):
        walking, odom = getattr(status, name), getattr(moved, name)
        # odom_to_walking is its inverse (what plans in /odom go through)
        back = c.odom_to_walking(FootPose(float(odom[0]), float(odom[1]), 0.0))
        assert (back.x, back.y) == pytest.approx((walking[0], walking[1]), abs=1e-12), name
        assert odom[2:] == pytest.approx(walking[2:])
    v, w = status.com_velocity, moved.com_velocity
    assert np.linalg.norm(w) == pytest.approx(np.linalg.norm(v))
    assert math.atan2(w[1], w[0]) - math.atan2(v[1], v[0]) == pytest.approx(turn) or (
        np.linalg.norm(v[:2]) < 1e-12)


def test_standing_ticks_hold_a_valid_posture(controller):
    out = None
    for k in range(1, 20):
        out = controller.tick(sensors(0.01 * k))
    assert out.status.phase == PHASE_STANDING
    assert len(out.positions) == 25 and np.all(np.isfinite(out.positions))
    assert np.all(out.stiffness == 1.0)


def test_bad_plans_are_rejected_with_a_reason():
    c = fresh()
    assert "no steps" in c.set_plan([], 0.0)
    assert "crossed" in c.set_plan([Footstep("l", FootPose(0.0, -0.2, 0.0))], 0.0)
    assert "forward" in c.set_plan([Footstep("l", FootPose(0.5, 0.05, 0.0))], 0.0)
    assert "non-finite" in c.set_plan([Footstep("l", FootPose(math.nan, 0.05, 0.0))], 0.0)
    assert c.status.phase == PHASE_STANDING


def test_a_plan_runs_through_its_phases_and_a_second_is_refused_meanwhile():
    c = fresh()
    plan = [Footstep("l", FootPose(0.03, 0.05, 0.0)), Footstep("r", FootPose(0.03, -0.05, 0.0))]
    assert c.set_plan(plan, 0.0) == ""
    assert "walking" in c.set_plan(plan, 0.1)
    phases = {c.tick(sensors(0.01 * k)).status.phase for k in range(1, 200)}
    assert {PHASE_DOUBLE_SUPPORT, PHASE_SINGLE_SUPPORT} <= phases
    assert c.steps_done(10.0) == 2


def test_stop_request_keeps_only_the_begun_steps():
    c = fresh()
    plan = [Footstep("l" if i % 2 == 0 else "r",
                     FootPose(0.03 * (i + 1), 0.05 if i % 2 == 0 else -0.05, 0.0))
            for i in range(8)]
    assert c.set_plan(plan, 0.0) == ""
    for k in range(1, 70):  # into the first swing (transfer 0.5 s, swing from 0.5 s)
        c.tick(sensors(0.01 * k))
    kept = c.request_stop(0.7)
    assert kept == 1  # in the first swing: that step is finished, the rest dropped
    assert len(c.schedule.steps) == 1
    for k in range(70, 200):
        out = c.tick(sensors(0.01 * k))
    assert out.status.phase == PHASE_STANDING and c.steps_done(2.0) == 1


def test_velocity_walk_starts_and_stops_with_closed_feet():
    c = fresh()
    assert c.set_velocity(VelocityCommand(0.1), 0.0) == ""
    assert len(c.schedule.steps) == c.params.velocity.steps_ahead
    for k in range(1, 150):
        c.tick(sensors(0.01 * k))
    assert c.set_velocity(VelocityCommand(), 1.5) == ""
    left, right = c.schedule.end_feet
    dx, dy, dyaw = right.relative(left)
    assert abs(dx) < 0.01 and dy == pytest.approx(0.1, abs=0.01)
    # while the closing steps run, a new command is refused with the reason
    assert "stopping" in c.set_velocity(VelocityCommand(0.1), 1.51)
    assert c.velocity is None


def test_fall_detection_goes_limp_and_refuses_plans():
    c = fresh()
    tilt = math.radians(40.0)
    tilted = np.array([math.cos(tilt / 2), math.sin(tilt / 2), 0.0, 0.0])
    out = c.tick(sensors(0.01, tilted))
    assert out.status.phase == PHASE_FALLEN and "tilt" in out.status.message
    assert np.all(out.stiffness == c.params.fall.fallen_stiffness)
    assert "fallen" in c.set_plan([Footstep("l", FootPose(0.03, 0.05, 0.0))], 0.02)
    assert c.tick(sensors(0.02)).status.phase == PHASE_FALLEN


def test_a_first_tick_that_finds_the_robot_down_still_has_an_odometry_pose():
    """A walking node started (or reset) beside a fallen robot: its first tick falls, and the
    node reads the odometry pose of that tick (it was unset, and the node died of it)."""
    c = WalkController(WalkParams())
    tilt = math.radians(80.0)
    out = c.tick(sensors(0.0, np.array([math.cos(tilt / 2), 0.0, math.sin(tilt / 2), 0.0])))
    assert out.status.phase == PHASE_FALLEN
    assert np.isfinite(c.odom_torso.translation).all()


def test_invalid_parameters_are_refused():
    params = WalkParams()
    params.preview.solver = "magic"
    with pytest.raises(ValueError):
        WalkController(params)
    for name, value in (("steps_ahead", 0), ("timeout", 0.0), ("timeout", math.nan)):
        params = WalkParams()
        setattr(params.velocity, name, value)
        with pytest.raises(ValueError, match=f"velocity.{name}"):
            WalkController(params)


def test_stabilizer_signs_and_limits():
    params = StabilizerParams(ankle_gyro_gain=(0.05, 0.05), attitude_gain=(0.5, 0.5),
                              com_gain=0.5, gyro_filter=0.0, max_correction=0.1)
    stab = Stabilizer(params, 0.01, math.sqrt(9.81 / 0.26))
    zero = np.zeros(2)
    out = stab.update(np.array([0.0, 1.0, 0.0]), 0.0, 0.05, 0.0, 0.0, zero, zero, zero, zero,
                      "l")
    # Torso pitching forward: toes down (positive AnklePitch), hip pitch positive.
    assert out.joints["LAnklePitch"] == pytest.approx(0.05)
    assert out.joints["LHipPitch"] == pytest.approx(0.025)
    assert "RAnklePitch" not in out.joints
    out = stab.update(np.array([10.0, 0.0, 0.0]), 0.0, 0.0, 0.0, 0.0, zero, zero, zero, zero,
                      "both")
    assert out.joints["LAnkleRoll"] == pytest.approx(0.1)  # clipped
    # CoM ahead of the pattern: the command is pulled back.
    out = stab.update(np.zeros(3), 0.0, 0.0, 0.0, 0.0, np.array([0.01, 0.0]), zero, zero, zero,
                      "both")
    assert out.com_offset[0] == pytest.approx(-0.005)
    disabled = Stabilizer(StabilizerParams(enabled=False), 0.01, 6.0)
    assert disabled.update(np.ones(3), 0.1, 0.1, 0, 0, zero, zero, zero, zero, "l").joints == {}
