"""Simulator benchmark: physics step, control tick, sensors, depth frame, and the real-time
factor of the simulator and its stand controller in lockstep over DDS.

Run from the repository root::

    MUJOCO_GL=egl .venv/bin/python benchmarks/bench_sim.py

Writes ``benchmarks/results/sim.json``. In-process times are medians over repeated calls (robust
against other processes on the 2-core machine). The real-time factor (RTF) is sim time advanced
per wall time over ``RTF_SIM_SECONDS`` of a running lockstep graph, measured by a monitor that
takes ``/sim/status`` (10 Hz; a ``/clock`` monitor at 100 Hz cost about 0.4 ms of CPU per tick
itself); next to it, the CPU time per tick of each process (from ``/proc``) and the load average,
since the machine is shared. Each graph runs ``REPEATS`` times, interleaved with the others;
the JSON holds every run and the medians. Goal: RTF >= 5 for sim + stand controller.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import tempfile
import threading
import time
from datetime import UTC, datetime
from pathlib import Path

import mujoco
import rclpy
import yaml
from rclpy.node import Node
from sensor_msgs.msg import PointCloud2

from nao_bringup.orchestrator import load_system
from nao_msgs.msg import SimStatus
from nao_sim.params import DepthParams, SimParams
from nao_sim.simulation import NaoSimulation

RESULTS = Path(__file__).resolve().parent / "results" / "sim.json"
COMMAND = "MUJOCO_GL=egl .venv/bin/python benchmarks/bench_sim.py"
SYSTEM = Path(__file__).resolve().parents[1] / "nao_bringup/nao_bringup/systems/sim_stand.yaml"
RTF_SIM_SECONDS = 20.0
RTF_WARM_UP = 1.0  # s of sim time after the monitor has every pid, before the window opens
REPEATS = 3
RTF_GOAL = 5.0
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")
# graph name -> (with the state publisher, with a 10 Hz depth consumer); the sim casts depth
# frames only while someone subscribes /depth/points
GRAPHS = {
    "sim_and_stand_controller": (False, False),
    "sim_and_stand_controller_depth_consumer": (False, True),
    "sim_stand_system": (True, False),
    "sim_stand_system_depth_consumer": (True, True),
}
GOAL_GRAPH = "sim_and_stand_controller"  # the graph: sim + stand controller


def median_us(call, count: int) -> float:
    samples = []
    for _ in range(count):
        start = time.perf_counter()
        call()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples) * 1e6


def in_process(world: str) -> dict[str, float]:
    sim = NaoSimulation(SimParams(world=world, depth=DepthParams(width=160, height=120)))
    for _ in range(50):
        sim.step()
    return {
        "physics_step_us": median_us(lambda: mujoco.mj_step(sim.model, sim.data), 2000),
        "control_tick_us": median_us(sim.step, 500),
        "proprioception_us": median_us(lambda: (sim.joint_state(), sim.imu(),
                                                sim.foot_pressure(), sim.ground_truth()), 500),
        "depth_frame_160x120_ms": median_us(sim.depth_points, 50) / 1e3,
        "depth_points_per_frame": float(len(sim.depth_points())),
    }


def cpu_seconds(pid: int) -> float:
    """User + system CPU time [s] of a process (all its threads) from /proc."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def graph_file(directory: Path, state_publisher: bool) -> Path:
    """The ``sim_stand`` system (sim, state publisher, stand controller; depth at 10 Hz), or
    the same without the state publisher (then physics starts with the controller alone)."""
    spec = yaml.safe_load(SYSTEM.read_text())
    if not state_publisher:
        spec["nodes"] = [n for n in spec["nodes"] if n["name"] != "state_publisher"]
        spec["nodes"][0]["parameters"].append({"wait_for_subscribers": 1})
    spec["nodes"][0]["parameters"].append({"depth.rate": 10.0})
    path = directory / "system.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


class Window:
    """Wall time, sim time and each process's CPU time at the first ``/sim/status`` once the
    pids are known (plus the warm-up) and at the first one ``RTF_SIM_SECONDS`` later."""

    def __init__(self) -> None:
        self.pids: dict[str, int] = {}
        self.marks: list[tuple[float, float, dict[str, float]]] = []
        self._start: float | None = None

    def on_status(self, msg: SimStatus) -> None:
        if not self.pids or len(self.marks) == 2:
            return
        sim_time = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if self._start is None:
            self._start = sim_time + RTF_WARM_UP
        end = self.marks[0][1] + RTF_SIM_SECONDS - 1e-6 if self.marks else self._start
        if sim_time >= end:
            self.marks.append((time.monotonic(), sim_time,
                               {name: cpu_seconds(pid) for name, pid in self.pids.items()}))


def lockstep_rtf(state_publisher: bool, depth_consumer: bool) -> dict:
    """One run: RTF, wall and CPU time per tick of each process over the window."""
    window = Window()
    frames: list[int] = []
    load = [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory() as tmp:
        system_file = graph_file(Path(tmp), state_publisher)
        context = rclpy.context.Context()
        rclpy.init(context=context)
        node = Node("_bench_rtf", context=context)
        node.create_subscription(SimStatus, "/sim/status", window.on_status, 100)
        if depth_consumer:
            node.create_subscription(PointCloud2, "/depth/points",
                                     lambda m: frames.append(m.width), 10)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        spinner = threading.Thread(target=executor.spin, daemon=True)
        spinner.start()
        try:
            with load_system(system_file, log_dir=Path(tmp) / "log", stream=None) as system:
                window.pids = {name: system.pid(name) for name in system.names}
                deadline = time.monotonic() + 300
                while len(window.marks) < 2 and time.monotonic() < deadline:
                    time.sleep(0.05)
        finally:
            executor.shutdown()
            spinner.join(timeout=5)
            node.destroy_node()
            rclpy.try_shutdown(context=context)
    load.append(os.getloadavg()[0])
    (wall0, sim0, cpu0), (wall1, sim1, cpu1) = window.marks
    ticks = (sim1 - sim0) / 0.01
    return {"real_time_factor": (sim1 - sim0) / (wall1 - wall0), "sim_seconds": sim1 - sim0,
            "wall_ms_per_tick": (wall1 - wall0) / ticks * 1e3,
            "cpu_ms_per_tick": {name: (cpu1[name] - cpu0[name]) / ticks * 1e3 for name in cpu0},
            "depth_frames_received": len(frames), "load_average_before_after": load}


def lockstep_graphs() -> dict:
    runs: dict[str, list[dict]] = {name: [] for name in GRAPHS}
    for _ in range(REPEATS):
        for name, (state_publisher, depth_consumer) in GRAPHS.items():
            runs[name].append(lockstep_rtf(state_publisher, depth_consumer))
    return {name: {"median_real_time_factor": statistics.median(
                       r["real_time_factor"] for r in results),
                   "runs": results} for name, results in runs.items()}


def main() -> int:
    load = os.getloadavg()[0]
    in_process_results = {world: in_process(world) for world in ("empty", "office")}
    lockstep = lockstep_graphs()
    results = {
        "command": COMMAND,
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                    "mujoco": mujoco.__version__, "load_average_at_start": load},
        "in_process": in_process_results,
        "lockstep_dds": lockstep,
        "goal": {"real_time_factor": RTF_GOAL, "graph": GOAL_GRAPH},
    }
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(json.dumps(results, indent=2))
    return 0 if lockstep[GOAL_GRAPH]["median_real_time_factor"] >= RTF_GOAL else 1


if __name__ == "__main__":
    sys.exit(main())
