"""Walking benchmark: speeds reached without a fall, falls over random footstep plans and
over the start times of /cmd_vel walking at the speed limit, ZMP tracking, controller tick
time, QP vs LQR preview, ZMP preview vs CPG walk, odometry drift.

Run from the repository root::

    .venv/bin/python benchmarks/bench_walking.py [--plans 50]

Writes ``benchmarks/results/walking.json``. Everything runs in the simulator core in-process
(``nao_walking.sim_walk``): one controller tick per simulator tick, exactly as in lockstep
mode, measured against the simulator's ground truth. Random plans are seeded. Exits non-zero
when the tick-time budget (median <= 2 ms) is missed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from nao_walking.cart_table import CartTable
from nao_walking.params import WalkParams
from nao_walking.preview_lqr import LqrPreview
from nao_walking.preview_qp import QpPreview, ZmpRegion
from nao_walking.sim_walk import SimWalk, WalkRecord
from nao_walking.velocity_steps import VelocityCommand, chain_plans, sanitize_velocity
from nao_walking.walk_controller import PHASE_SINGLE_SUPPORT

RESULTS = Path(__file__).resolve().parent / "results" / "walking.json"
COMMAND = ".venv/bin/python benchmarks/bench_walking.py"
TICK_BUDGET_MS = 2.0


def run_plan(segments, params: WalkParams | None = None, timeout: float = 200.0
             ) -> tuple[list, WalkRecord, float]:
    """Walk a plan built from velocity segments; returns (plan, record, walking time [s])."""
    params = params or WalkParams()
    sim = SimWalk(params)
    sim.settle(1.5)
    left, right = sim.controller.schedule.end_feet
    step_time = params.gait.step_duration + params.gait.transfer_duration
    plan = chain_plans(left, right, segments, step_time, 0.1, params.limits,
                       acceleration=params.velocity.acceleration)
    start = sim.sim.time
    record = sim.walk_plan(plan, timeout=timeout)
    return plan, record, sim.sim.time - start


def steps_for(distance: float, speed: float) -> int:
    """Steps of a velocity plan covering ``distance`` [m] at ``speed`` [m/s] (default gait)."""
    gait = WalkParams().gait
    return int(round(distance / (speed * (gait.step_duration + gait.transfer_duration))))


def summary(plan, record: WalkRecord, duration: float) -> dict[str, object]:
    position, yaw = record.max_landing_error()
    torso = np.array(record.torso_truth)
    return {"steps": len(plan), "fell": record.fell, "landings": len(record.landings),
            "max_landing_error_m": round(position, 4),
            "max_landing_yaw_error_deg": round(math.degrees(yaw), 2),
            "cop_in_support_polygon": round(record.cop_in_support_fraction, 4),
            "cop_inside_stance_sole": round(record.cop_inside_fraction, 4),
            "final_torso": [round(v, 4) for v in torso[-1]],
            "duration_s": round(duration, 2)}


def speed_sweep(axis: str, values: list[float], steps: int) -> dict[str, object]:
    """Highest commanded speed on ``axis`` walked without a fall (and the measured speed)."""
    params = WalkParams()
    rows = []
    best = None
    for value in values:
        command = {"vx": VelocityCommand(value), "vy": VelocityCommand(0.0, value),
                   "wz": VelocityCommand(0.0, 0.0, value)}[axis]
        plan, record, duration = run_plan([(command, steps)], params)
        torso = np.array(record.torso_truth)
        travelled = (np.unwrap(torso[:, 2])[-1] - torso[0, 2] if axis == "wz" else
                     float(np.hypot(*(torso[-1, :2] - torso[0, :2]))))
        step_time = params.gait.step_duration + params.gait.transfer_duration
        walking_time = len(plan) * step_time
        # steady state: from the end of the acceleration ramp to the last full-speed step
        limit = params.velocity.acceleration[{"vx": 0, "vy": 1, "wz": 2}[axis]]
        ramp_steps = math.ceil(value / (limit * step_time) - 1e-9)
        start = record.times[-1] - duration + params.gait.start_duration
        window = (start + ramp_steps * step_time, start + steps * step_time)
        row = summary(plan, record, duration) | {
            "command": value, "measured": round(travelled / walking_time, 4),
            "measured_steady": round(steady_speed(record, axis, window), 4)}
        rows.append(row)
        if not record.fell and record.max_landing_error()[0] < 0.05:
            best = row
    return {"runs": rows, "best_without_fall": best}


def steady_speed(record: WalkRecord, axis: str, window: tuple[float, float]) -> float:
    """Mean ground-truth speed [m/s or rad/s] of the torso over a sim-time window, averaged
    over whole steps (the body sways within a step)."""
    times = np.array(record.times)
    torso = np.array(record.torso_truth)
    a, b = (min(int(np.searchsorted(times, t)), len(times) - 1) for t in window)
    if b <= a:
        return float("nan")
    if axis == "wz":
        moved = float(np.unwrap(torso[:, 2])[b] - np.unwrap(torso[:, 2])[a])
    else:
        moved = float(np.hypot(*(torso[b, :2] - torso[a, :2])))
    return moved / (times[b] - times[a])


def random_plans(count: int, seed: int) -> dict[str, object]:
    """Falls over ``count`` random feasible plans (2-3 random velocity segments each): each
    component drawn from its limits, the command then clipped as the walking node clips
    /cmd_vel (``sanitize_velocity``: onto the combined-limit ellipsoid)."""
    rng = np.random.default_rng(seed)
    v = WalkParams().velocity
    falls, errors, rows = 0, [], []
    for i in range(count):
        segments = []
        for _ in range(int(rng.integers(2, 4))):
            command, _ = sanitize_velocity(float(rng.uniform(-v.max_backward, v.max_forward)),
                                           float(rng.uniform(-v.max_lateral, v.max_lateral)),
                                           float(rng.uniform(-v.max_turn, v.max_turn)),
                                           v.max_forward, v.max_backward, v.max_lateral,
                                           v.max_turn)
            segments.append((command, int(rng.integers(4, 9))))
        plan, record, duration = run_plan(segments)
        falls += record.fell
        errors.append(record.max_landing_error()[0])
        rows.append({"plan": i, "steps": len(plan), "fell": record.fell,
                     "max_landing_error_m": round(errors[-1], 4),
                     "commands": [[round(c.vx, 3), round(c.vy, 3), round(c.wz, 3)]
                                  for c, _ in segments]})
    return {"plans": count, "falls": falls, "median_max_landing_error_m":
            round(float(np.median(errors)), 4), "worst_landing_error_m": round(max(errors), 4),
            "runs": rows}


def tracking(record: WalkRecord) -> dict[str, float]:
    """ZMP tracking: measured CoP (FSRs) against the reference, in single support."""
    phases = np.array(record.phases)
    single = phases == PHASE_SINGLE_SUPPORT
    error = np.linalg.norm(np.array(record.zmp_measured) - np.array(record.zmp_reference), axis=1)
    com = np.linalg.norm(np.array(record.com_estimate)[:, :2] - np.array(record.com_truth)[:, :2],
                         axis=1)
    return {"zmp_rms_single_support_m": round(float(np.sqrt(np.mean(error[single] ** 2))), 4),
            "zmp_rms_all_m": round(float(np.sqrt(np.mean(error ** 2))), 4),
            "com_estimate_rms_m": round(float(np.sqrt(np.mean(com ** 2))), 4)}


def tick_times(record: WalkRecord) -> dict[str, float]:
    ticks = np.array(record.tick_seconds) * 1e3
    return {"median_ms": round(float(np.median(ticks)), 3),
            "p99_ms": round(float(np.percentile(ticks, 99)), 3),
            "budget_ms": TICK_BUDGET_MS,
            "within_budget": bool(np.median(ticks) <= TICK_BUDGET_MS)}


def preview_comparison() -> dict[str, object]:
    """QP (OSQP, unconstrained and ZMP-constrained) vs LQR preview on the cart-table model
    (a ZMP reference of 12 steps), and both solvers driving the simulated walk."""
    model = CartTable(0.01, WalkParams().posture.com_height or 0.2656)
    horizon = 100
    steps, count = 12, 1200
    ref = np.zeros((count + horizon + 1, 2))
    for k in range(steps):
        start = 100 + k * 35
        ref[start:, 0] = 0.035 * (k + 1)
        ref[start:, 1] = 0.05 if k % 2 == 0 else -0.05
    ref[100 + steps * 35:, 1] = 0.0
    out = {}
    for name in ("lqr", "qp", "qp_constrained"):
        controller = LqrPreview(model, horizon) if name == "lqr" else QpPreview(
            model, horizon, constrained=name == "qp_constrained")
        x = np.zeros((3, 2))
        zmp, jerks, times = [], [], []
        for k in range(count):
            window = ref[k + 1:k + 1 + horizon]
            t0 = time.perf_counter()
            if name == "lqr":
                u = controller.control(x, ref[k], window)
            else:
                region = ZmpRegion(window, np.zeros(horizon), np.full((horizon, 2), 0.03)) \
                    if name == "qp_constrained" else None
                u = controller.solve(x, window, region).first_jerk
            times.append(time.perf_counter() - t0)
            x = model.step(x, u)
            zmp.append(model.zmp(x))
            jerks.append(u)
        error = np.linalg.norm(np.array(zmp) - ref[1:count + 1], axis=1)
        cost = float(0.5 * np.sum(error ** 2) + 0.5 * 1e-6 * np.sum(np.square(jerks)))
        out[name] = {"zmp_rms_m": round(float(np.sqrt(np.mean(error ** 2))), 5),
                     "zmp_max_m": round(float(error.max()), 4), "cost": round(cost, 6),
                     "solve_median_ms": round(float(np.median(times)) * 1e3, 3),
                     "solve_p99_ms": round(float(np.percentile(times, 99)) * 1e3, 3)}
    for solver in ("lqr", "qp"):
        params = WalkParams()
        params.preview.solver = solver
        plan, record, duration = run_plan([(VelocityCommand(0.1), steps_for(1.0, 0.1))], params)
        out[f"sim_walk_{solver}"] = summary(plan, record, duration) | tracking(record) | {
            "tick": tick_times(record)}
    return out


def cpg_comparison(distance: float = 2.0) -> dict[str, object]:
    """The same course (2 m straight at 0.1 m/s commanded) with the ZMP walk and the CPG."""
    steps = steps_for(distance, 0.1)
    plan, record, duration = run_plan([(VelocityCommand(0.1), steps)])
    zmp = summary(plan, record, duration) | tracking(record)
    params = WalkParams()
    params.mode = "cpg"
    sim = SimWalk(params)
    sim.settle(1.5)
    sim.controller.set_velocity(VelocityCommand(0.1), sim.sim.time)
    start = sim.sim.time
    sim.run(distance / 0.1)
    sim.controller.set_velocity(None, sim.sim.time)
    cpg_record = sim.run(2.0)
    torso = np.array(cpg_record.torso_truth)
    cpg = {"fell": cpg_record.fell, "duration_s": round(sim.sim.time - start, 2),
           "distance_m": round(float(np.hypot(*torso[-1, :2])), 4),
           "lateral_deviation_m": round(float(abs(torso[-1, 1])), 4),
           "heading_error_deg": round(math.degrees(abs(torso[-1, 2])), 2)}
    zmp_torso = np.array(record.torso_truth)[-1]
    zmp |= {"distance_m": round(float(np.hypot(*zmp_torso[:2])), 4),
            "lateral_deviation_m": round(float(abs(zmp_torso[1])), 4)}
    return {"course_m": distance, "zmp_preview": zmp, "cpg": cpg}


def velocity_starts(speeds: tuple[float, ...], starts: int = 30, walk: float = 4.0
                    ) -> dict[str, object]:
    """/cmd_vel-style walking (``set_velocity``, steps generated on the fly) from standing at
    each speed for ``walk`` s, then stop, from ``starts`` start times 20 ms apart: the walk is
    deterministic for one start time, so one run says little about a speed near the limit
    (whether it falls changes from one start time to the next, 10-20 ms apart)."""
    out = {}
    for speed in speeds:
        falls = []
        for k in range(starts):
            sim = SimWalk(WalkParams())
            sim.settle(1.5 + 0.02 * k)
            sim.controller.set_velocity(VelocityCommand(speed), sim.sim.time)
            sim.run(walk)
            sim.controller.set_velocity(None, sim.sim.time)
            if sim.run(3.0).fell:
                falls.append(round(0.02 * k, 2))
        out[f"{speed:g}"] = {"starts": starts, "falls": len(falls), "fell_at_offsets_s": falls}
    return out


def odometry_drift(distance: float = 5.0) -> dict[str, float]:
    plan, record, _ = run_plan([(VelocityCommand(0.1), steps_for(distance, 0.1))])
    truth = np.array(record.torso_truth)[-1]
    odom = np.array(record.torso_odometry)[-1]
    walked = float(np.hypot(*truth[:2]))
    drift = float(np.hypot(*(odom[:2] - truth[:2])))
    return {"distance_m": round(walked, 3), "drift_m": round(drift, 4),
            "drift_percent": round(100.0 * drift / walked, 2),
            "heading_drift_deg": round(math.degrees(abs(odom[2] - truth[2])), 2),
            "fell": record.fell} | tick_times(record)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plans", type=int, default=50, help="random plans (default 50)")
    args = parser.parse_args()
    started = time.perf_counter()
    results: dict[str, object] = {
        "benchmark": "walking",
        "command": COMMAND,
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "machine": {"python": sys.version.split()[0], "platform": platform.platform(),
                    "cpus": os.cpu_count(), "load_average_1min": os.getloadavg()[0]},
        "gait": {"step_duration_s": WalkParams().gait.step_duration,
                 "transfer_duration_s": WalkParams().gait.transfer_duration},
    }
    results["odometry_drift_5m"] = odometry_drift()
    results["speed_forward"] = speed_sweep("vx", [0.1, 0.15, 0.2, 0.25, 0.28, 0.3, 0.32], 24)
    results["speed_lateral"] = speed_sweep("vy", [0.05, 0.1, 0.12, 0.15, 0.18], 16)
    results["speed_turn"] = speed_sweep("wz", [0.4, 0.6, 0.8, 1.0, 1.2], 16)
    results["preview_qp_vs_lqr"] = preview_comparison()
    results["zmp_vs_cpg"] = cpg_comparison()
    results["random_plans"] = random_plans(args.plans, seed=7)
    limit = WalkParams().velocity.max_forward
    results["velocity_starts"] = velocity_starts((limit, 0.32) if limit < 0.32 else (limit,))
    results["wall_time_s"] = round(time.perf_counter() - started, 1)
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    brief = {k: v for k, v in results.items() if k != "random_plans"}
    brief["random_plans"] = {k: v for k, v in results["random_plans"].items() if k != "runs"}
    print(json.dumps(brief, indent=2))
    return 0 if results["odometry_drift_5m"]["within_budget"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
