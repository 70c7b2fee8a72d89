"""The NAO walks in the simulator core (in-process, lockstep-equivalent: one command per tick).

Every test measures against the simulator's ground truth: no fall, each foot's landing
against its planned pose, the final torso against the plan's end, the measured CoP inside the
stance sole during single support, and the leg-odometry drift.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_walking.params import WalkParams
from nao_walking.sim_walk import SimWalk, WalkRecord
from nao_walking.velocity_steps import VelocityCommand, chain_plans, velocity_plan
from nao_walking.walk_controller import PHASE_STANDING

STEP_TIME = WalkParams().gait.step_duration + WalkParams().gait.transfer_duration


def steps_for(distance: float, speed: float) -> int:
    """Steps of a velocity plan that covers ``distance`` [m or rad] at ``speed`` (+ 2 %)."""
    return math.ceil(1.02 * distance / (speed * STEP_TIME))


def walk(segments: list[tuple[VelocityCommand, int]]) -> tuple[SimWalk, list, WalkRecord]:
    sim = SimWalk(WalkParams())
    sim.settle(1.5)
    left, right = sim.controller.schedule.end_feet
    plan = chain_plans(left, right, segments, STEP_TIME, 0.1, sim.controller.params.limits)
    record = sim.walk_plan(plan, timeout=120.0)
    return sim, plan, record


def plan_end(plan) -> np.ndarray:
    """(x, y, yaw) midway between the final feet of a plan."""
    last = {step.side: step.pose for step in plan}
    yaw = last["r"].yaw + 0.5 * math.remainder(last["l"].yaw - last["r"].yaw, 2 * math.pi)
    return np.array([0.5 * (last["l"].x + last["r"].x), 0.5 * (last["l"].y + last["r"].y), yaw])


def check(plan, record: WalkRecord, position_tol: float, yaw_tol: float,
          cop_fraction: float) -> None:
    assert not record.fell, f"fell at {record.fall_time:.2f} s"
    assert len(record.landings) == len(plan)
    position, yaw = record.max_landing_error()
    assert position < position_tol, f"landing error {position:.3f} m"
    assert yaw < yaw_tol, f"landing yaw error {math.degrees(yaw):.1f} deg"
    end = plan_end(plan)
    torso = record.torso_truth[-1]
    assert np.hypot(*(torso[:2] - end[:2])) < 0.05
    # The CoP inside the support polygon (the stance sole, and the swing sole from its
    # touchdown on), and mostly inside the stance sole alone (the swing foot touches down
    # in the last tenth of some single supports, taking load before the schedule says so).
    assert record.cop_in_support_fraction > cop_fraction
    assert record.cop_inside_fraction > 0.97
    assert record.phases[-1] == PHASE_STANDING


def test_walk_3m_forward_with_odometry_drift_below_5_percent():
    _, plan, record = walk([(VelocityCommand(0.1), steps_for(3.0, 0.1))])
    check(plan, record, 0.02, math.radians(3.0), 0.99)
    drift = np.hypot(*(record.torso_odometry[-1][:2] - record.torso_truth[-1][:2]))
    distance = np.hypot(*record.torso_truth[-1][:2])
    assert distance > 2.9
    assert drift < 0.05 * distance, f"odometry drift {drift:.3f} m over {distance:.2f} m"


def test_leg_odometry_drift_after_5m_is_below_5_percent():
    """The acceptance's 5 m (benchmarks/bench_walking.py reports the same walk at 0.1 m/s)."""
    _, plan, record = walk([(VelocityCommand(0.25), steps_for(5.0, 0.25))])
    assert not record.fell, f"fell at {record.fall_time:.2f} s"
    drift = np.hypot(*(record.torso_odometry[-1][:2] - record.torso_truth[-1][:2]))
    distance = np.hypot(*record.torso_truth[-1][:2])
    assert distance > 4.9
    assert drift < 0.05 * distance, f"odometry drift {drift:.3f} m over {distance:.2f} m"


def test_walk_1m_sideways():
    _, plan, record = walk([(VelocityCommand(0.0, 0.05), steps_for(1.0, 0.05))])
    check(plan, record, 0.02, math.radians(3.0), 0.99)
    assert record.torso_truth[-1][1] > 0.95


def test_walk_1m_backward():
    _, plan, record = walk([(VelocityCommand(-0.06), steps_for(1.0, 0.06))])
    check(plan, record, 0.02, math.radians(3.0), 0.99)
    assert record.torso_truth[-1][0] < -0.95


def test_turn_a_full_circle_in_place():
    _, plan, record = walk([(VelocityCommand(0.0, 0.0, 0.4), steps_for(2 * math.pi, 0.4))])
    check(plan, record, 0.02, math.radians(3.0), 0.99)
    # The torso turned by the plan's total yaw (the final yaw wraps: compare the winding).
    yaws = np.unwrap([pose[2] for pose in record.torso_truth])
    assert yaws[-1] - yaws[0] > 2 * math.pi - 0.2


def test_s_shaped_plan_of_more_than_30_steps():
    _, plan, record = walk([(VelocityCommand(0.06, 0.0, 0.2), 16),
                            (VelocityCommand(0.06, 0.0, -0.2), 16)])
    assert len(plan) >= 30
    check(plan, record, 0.02, math.radians(3.0), 0.99)


@pytest.mark.parametrize("cancel_after", [2.0])
def test_cancel_mid_plan_stops_in_double_support_and_stays_standing(cancel_after):
    sim = SimWalk(WalkParams())
    sim.settle(1.5)
    controller = sim.controller
    left, right = controller.schedule.end_feet
    plan = velocity_plan(left, right, VelocityCommand(0.1), 20, STEP_TIME, 0.1,
                         controller.params.limits)
    assert controller.set_plan(plan, sim.sim.time) == ""
    sim._plan = plan
    sim.run(cancel_after)
    kept = controller.request_stop(sim.sim.time)
    assert 0 < kept < len(plan)
    sim.run(5.0, until=lambda out: out.status.phase == PHASE_STANDING)
    assert sim.record.phases[-1] == PHASE_STANDING
    sim.run(1.0)
    assert not sim.record.fell and not sim.sim.fallen()
    # Both feet down and loaded, the feet side by side is not required (stopped mid-plan).
    pressure = sim.sim.foot_pressure()
    assert pressure.left_total > 5.0 and pressure.right_total > 5.0
    assert controller.steps_done(sim.sim.time) == kept


def test_cpg_walk_moves_forward_open_loop():
    params = WalkParams()
    params.mode = "cpg"
    sim = SimWalk(params)
    sim.settle(1.5)
    assert "zmp_preview" in sim.controller.set_plan(
        velocity_plan(*sim.controller.schedule.end_feet, VelocityCommand(0.1), 2, STEP_TIME,
                      0.1, params.limits), sim.sim.time)
    sim.controller.set_velocity(VelocityCommand(0.1), sim.sim.time)
    record = sim.run(10.0)
    sim.controller.set_velocity(None, sim.sim.time)
    record = sim.run(2.0)
    assert not record.fell
    assert record.torso_truth[-1][0] > 0.3  # open loop: slower than commanded (0.1 m/s)
    assert record.phases[-1] == PHASE_STANDING
