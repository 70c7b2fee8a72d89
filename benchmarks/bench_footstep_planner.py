"""Footstep planner benchmark: planners x heuristics on anchor-like maps, and the local planner.

Run from the repository root::

    .venv/bin/python benchmarks/bench_footstep_planner.py [--quick] [--repeats N]
    .venv/bin/python benchmarks/bench_footstep_planner.py --optimum [--maps wall_gap_4x4]

Writes ``benchmarks/results/footstep_planner.json``. Maps (1 cm cells unless noted): a 4 x 4 m
room with a wall and a 0.5 m gap, 4 x 4 m with scattered blobs, 4 x 4 m with thin strips, and
the shipped ``office`` map (2 cm). For each map, planner (A*, weighted A* with ε = 3, ARA* from
ε = 3 with its tunnel refinement, the default) and heuristic (euclidean, euclidean_step,
dijkstra), ``--repeats`` requests (default 3), each on a freshly set map (empty landing cache;
the lattice and its tables compiled for the map width are warm, as in a running node), through
:meth:`FootstepPlanner.plan`. Per run: time to the first solution and its cost, time to ε = 1,
time to a solution of the lattice optimum's cost (``time_to_optimum_s``, proved or not), the
cost reached within 1 s, the final cost and ε, expansions, CPU time; per combination the
medians. The machine load (/proc/loadavg) is recorded per map.

**What "optimal" means here.** A plan is optimal if no cheaper plan exists on the same lattice
(same successor function). ARA*'s ε is a proof only with an admissible, consistent heuristic
(euclidean, euclidean_step); the dijkstra heuristic is not admissible, so its "ε = 1" is not a
proof. ``--optimum`` computes the true lattice optimum of the 4 x 4 maps by exhaustive A* with
the consistent euclidean_step heuristic in the compiled core (about 10 million expansions:
about a minute per map) and writes ``benchmarks/results/footstep_planner_optimum.json``; the
main run then reports every cost over that optimum. ``--proof`` times the **proved optimum**:
A* (ε = 1) in the compiled core with the admissible geodesic heuristic, to the end (its cost
must equal the exhaustive optimum), ``--repeats`` times per map, into the main results.
``--sweep`` runs weighted A* with the default dijkstra heuristic at several ε (1: A*) and ARA*
to their ends (time, expansions, cost over the optimum) into the main results.
``--deficit`` (about 2 min) measures where the dijkstra heuristic falls short: along a plan of
the optimum's cost on wall_gap (weighted A* ε 1.05 in the Python core, whose states it keeps),
the deficit (remaining cost - h) at every state, and on an empty map the cost of a 2 m walk
at each yaw bin between 0 and 45 degrees (the lattice's anisotropy).
``--resolution`` (about 2 min) proves the wall_gap optimum (as ``--proof``, one run each) on
coarser lattices (RESOLUTIONS: cell size, yaw bins), with the default ARA*'s plan after 1 s
on each: what a coarser state space buys in proof time and costs in plan cost.
``--tunnel`` (about 2 min) runs the default request (ARA* from ε = 3, dijkstra heuristic) with
and without its tunnel refinement (:mod:`nao_footstep_planner.tunnel`) at 1, 2 and 4 s.
The dijkstra heuristic's admissibility is measured along
the best plan: max over its states of h(s) / (remaining cost of that plan), and at the start
against the optimum. The local planner (aborting A*, 15 ms budget) is timed over cycles along a
global plan.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import platform
import statistics
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from nao_footstep_planner.local_planner import LocalPlanner
from nao_footstep_planner.params import PlannerParams
from nao_footstep_planner.planner import START_KEYS, FootstepPlanner, PlanRequest
from nao_footstep_planner.search import GOAL, anytime_search
from nao_footstep_planner.terrain import MapSource
from nao_mapping.map_io import load_occupancy_map, resolve_path

RESULTS = Path(__file__).resolve().parent / "results" / "footstep_planner.json"
OPTIMUM = RESULTS.with_name("footstep_planner_optimum.json")
COMMAND = ".venv/bin/python benchmarks/bench_footstep_planner.py"
PLANNERS = (("astar", 1.0), ("weighted_astar", 3.0), ("arastar", 3.0))
HEURISTICS = ("euclidean", "euclidean_step", "geodesic", "dijkstra")
WITHIN = 1.0  # s: the "cost within 1 s" column (the goal for the optimal plan)
SWEEP_EPSILONS = (1.0, 1.02, 1.05, 1.1, 1.2, 1.5, 2.0, 3.0)  # --sweep: weighted A*'s ε
SWEEP_LIMIT = 120.0  # s per --sweep request: long enough to end on the 4 x 4 maps
RESOLUTIONS = ((0.01, 64), (0.01, 32), (0.02, 64), (0.02, 32))  # --resolution: m, yaw bins
TUNNEL_LIMITS = (1.0, 2.0, 4.0)  # --tunnel: s per request (2 s: the default time_limit)


def room(size: float = 4.0) -> np.ndarray:
    n = int(round(size / 0.01))
    grid = np.zeros((n, n), np.int8)
    grid[:2, :] = grid[-2:, :] = grid[:, :2] = grid[:, -2:] = 100
    return grid


def maps() -> dict[str, tuple[MapSource, PlanRequest]]:
    out = {}
    wall = room()
    wall[:, 195:205] = 100
    wall[250:300, 195:205] = 0  # 0.5 m gap at y in [2.5, 3.0]
    out["wall_gap_4x4"] = (MapSource(wall, 0.01), feet((0.5, 1.0, 0.0), (3.5, 1.0, 0.0)))
    rng = np.random.default_rng(7)
    blobs = room()
    yy, xx = np.mgrid[0:400, 0:400]
    for _ in range(25):
        cx, cy = rng.uniform(60, 340, 2)
        r = rng.uniform(8, 25)
        blobs[(xx - cx) ** 2 + (yy - cy) ** 2 <= r * r] = 100
    blobs[:40, :40] = 0
    blobs[-40:, -40:] = 0
    # start and goal 0.35 / 0.4 m from the walls: the soles keep a 0.1 m margin
    out["blobs_4x4"] = (MapSource(blobs, 0.01), feet((0.35, 0.35, 0.6), (3.6, 3.6, 0.8)))
    strips = room()
    for i, x in enumerate((100, 200, 300)):
        strips[:, x:x + 2] = 100  # 2 cm strips with one opening each
        opening = (60, 320, 150)[i]
        strips[opening:opening + 40, x:x + 2] = 0
    out["strips_4x4"] = (MapSource(strips, 0.01), feet((0.4, 2.0, 0.0), (3.6, 2.0, 0.0)))
    office = load_occupancy_map(resolve_path("package://nao_mapping/maps/office.yaml"))
    out["office"] = (MapSource(office.data, office.info.resolution, office.info.origin),
                     feet((1.0, 3.0, 0.0), (6.5, 4.6, math.pi / 2)))
    return out


def feet(start: tuple[float, float, float], goal: tuple[float, float, float]) -> PlanRequest:
    c, s = math.cos(start[2]), math.sin(start[2])
    left = (start[0] - s * 0.05, start[1] + c * 0.05, start[2])
    right = (start[0] + s * 0.05, start[1] - c * 0.05, start[2])
    return PlanRequest(left, right, goal)


def host_speed() -> dict:
    """A fixed workload timed on this host, so that runs on the shared hosts (whose speed
    varies up to 3x within a day) can be compared: a pure-Python loop like the planner's
    Python side, and random look-ups in a 200 MB array like the compiled search's memory
    traffic; median of 5, in ms."""
    rng = np.random.default_rng(0)
    big = np.ones(25_000_000)  # written: untouched zero pages would all be one page
    index = rng.integers(0, len(big), 2_000_000)

    def python_loop() -> None:
        table: dict[int, float] = {}
        for i in range(200_000):
            table[i % 5003] = table.get(i % 4001, 0.0) + math.hypot(i, 1.0)

    def lookups() -> None:
        big[index].sum()

    out = {}
    for name, work in (("python_loop_ms", python_loop), ("random_lookups_ms", lookups)):
        times = []
        for _ in range(5):
            t = time.perf_counter()
            work()
            times.append(1000 * (time.perf_counter() - t))
        out[name] = round(statistics.median(times), 2)
    return out


def load_average() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


def run(planner: FootstepPlanner, source: MapSource, request: PlanRequest, name: str,
        eps: float, heuristic: str, limit: float, optimum: float | None = None) -> dict:
    """One request on a freshly set map; ``optimum``: the exhaustive lattice optimum, for the
    time at which a solution of that cost was first returned (proved or not)."""
    planner.set_occupancy_grid(source)
    req = dataclasses.replace(request, planner=name, initial_epsilon=eps, heuristic=heuristic,
                              time_limit=limit)
    cpu = time.process_time()
    result = planner.plan(req)
    cpu = time.process_time() - cpu
    sols = result.solutions
    first = sols[0] if sols else None
    within = [s for s in sols if s[0] <= WITHIN]
    return {"first_solution_s": first[0] if first else None,
            "first_cost": first[1] if first else None,
            "first_epsilon": first[2] if first else None,
            "time_to_epsilon_1_s": next((t for t, _, e in sols if e <= 1.0), None),
            "time_to_optimum_s": next((t for t, c, _ in sols if c <= optimum + 1e-9), None)
            if optimum else None,
            "cost_within_1s": within[-1][1] if within else None,
            "final_cost": result.cost if result.success else None,
            "final_epsilon": result.epsilon if result.success else None,
            "steps": len(result.steps) if result.success else None,
            "expansions": result.expansions, "elapsed_s": result.planning_time,
            "cpu_s": cpu, "solutions": sols, "message": result.message,
            "success": result.success}


def median(values: list) -> float | None:
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def summarize(runs: list[dict], optimum: float | None) -> dict:
    row = {key: median([r[key] for r in runs]) for key in
           ("first_solution_s", "first_cost", "time_to_epsilon_1_s", "time_to_optimum_s",
            "cost_within_1s",
            "final_cost", "final_epsilon", "expansions", "elapsed_s", "cpu_s")}
    row["solved"] = sum(r["success"] for r in runs)
    row["runs"] = len(runs)
    if optimum:
        for key in ("first_cost", "cost_within_1s", "final_cost"):
            row[key + "_over_optimum"] = row[key] / optimum if row[key] else None
    return row


def path_costs(problem, path: list[int]) -> list[float]:
    """g (cost from the start) at each key of a solution path."""
    g = [0.0]
    for a, b in zip(path, path[1:], strict=False):
        g.append(g[-1] + dict(problem.successors(a))[b])
    return g


def admissibility(planner: FootstepPlanner, request: PlanRequest, optimum: float | None,
                  limit: float) -> dict:
    """The dijkstra heuristic along its own best plan: max h / remaining cost; and h(start)
    over the lattice optimum (> 1: it overestimates there)."""
    req = dataclasses.replace(request, heuristic="dijkstra", planner="arastar",
                              initial_epsilon=3.0, time_limit=limit)
    problem, _ = planner.prepare(req)
    search = anytime_search(problem, list(START_KEYS.values()), initial_epsilon=3.0,
                            time_limit=limit)
    out: dict = {"h_start": min(problem.heuristic(k) for k in START_KEYS.values())}
    if optimum:
        out["h_start_over_optimum"] = out["h_start"] / optimum
    solution = search.solution
    if solution is None:
        return out
    g = path_costs(problem, solution.path)
    worst = 0.0
    for key, g_key in zip(solution.path[:-1], g[:-1], strict=True):
        remaining = solution.cost - g_key
        if key != GOAL and remaining > 1e-9:
            worst = max(worst, problem.heuristic(key) / remaining)
    out["max_h_over_remaining_cost"] = worst
    return out


def bench_local(planner: FootstepPlanner, source: MapSource, request: PlanRequest,
                cycles: int) -> dict:
    planner.set_occupancy_grid(source)
    plan = planner.plan(dataclasses.replace(request, planner="weighted_astar",
                                            heuristic="dijkstra", time_limit=30.0))
    if not plan.success:
        return {"error": plan.message}
    path = np.array([[0.5 * (a.x + b.x), 0.5 * (a.y + b.y)]
                     for a, b in zip(plan.steps, plan.steps[1:], strict=False)])
    local = LocalPlanner(planner)
    times, reached, steps, failures = [], 0, [], 0
    sequence = plan.steps[:-2]
    stances = [{0: plan.start_left, 1: plan.start_right}]  # the feet after each global step
    for step in sequence:
        stances.append({**stances[-1], step.side: step})
    for i in range(cycles):  # walk along the global plan
        feet = stances[(i * len(sequence)) // cycles]
        result = local.plan(feet[0].pose, feet[1].pose, path, final_yaw=request.goal[2])
        times.append(result.time)
        reached += result.reached_goal
        failures += not result.success
        steps.append(len(result.steps))
    times = np.array(times) * 1e3
    lp = planner.params.local
    return {"cycles": cycles, "budget_ms": lp.budget * 1e3, "heuristic": lp.heuristic,
            "epsilon": lp.epsilon, "median_ms": float(np.median(times)),
            "p95_ms": float(np.percentile(times, 95)), "max_ms": float(times.max()),
            "reached_intermediate_goal": reached, "failed": failures,
            "mean_steps": float(np.mean(steps))}


# --- the exact lattice optimum --------------------------------------------------------------
def proved_optimum(planner: FootstepPlanner, source: MapSource, request: PlanRequest,
                   heuristic: str, limit: float) -> dict:
    """A* (ε = 1) to the end in the compiled core, on a freshly set map."""
    planner.set_occupancy_grid(source)
    req = dataclasses.replace(request, planner="astar", heuristic=heuristic, time_limit=limit)
    max_expansions = planner.params.search.max_expansions
    planner.params.search.max_expansions = 10**9
    cpu = time.process_time()
    try:
        result = planner.plan(req)
    finally:
        planner.params.search.max_expansions = max_expansions
    return {"heuristic": heuristic, "cost": result.cost if result.success else None,
            "epsilon": result.epsilon if result.success else None,
            "time_s": result.planning_time, "cpu_s": time.process_time() - cpu,
            "expansions": result.expansions, "message": result.message,
            "loadavg": load_average()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="1 s limits, one repeat")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--limit", type=float, default=4.0, help="s per request")
    parser.add_argument("--maps", nargs="*", help="map names (default: all)")
    parser.add_argument("--optimum", action="store_true",
                        help="compute the exact lattice optima (slow) instead")
    parser.add_argument("--proof", action="store_true",
                        help="time the proved optimum (compiled A*, geodesic) into the results")
    parser.add_argument("--sweep", action="store_true",
                        help="weighted A* over SWEEP_EPSILONS and ARA* to the end (dijkstra "
                             "heuristic) into the results")
    parser.add_argument("--deficit", action="store_true",
                        help="the dijkstra heuristic's deficit along the wall_gap optimum and "
                             "the free-space cost per heading, into the results")
    parser.add_argument("--resolution", action="store_true",
                        help="the proved wall_gap optimum on coarser lattices, into the results")
    parser.add_argument("--tunnel", action="store_true",
                        help="the default ARA* with and without its tunnel refinement at "
                             "TUNNEL_LIMITS, into the results")
    parser.add_argument("--local-only", action="store_true",
                        help="re-run only the local planner into the existing results")
    args = parser.parse_args()
    limit, repeats = (1.0, 1) if args.quick else (args.limit, args.repeats)
    planner = FootstepPlanner(PlannerParams())
    started = time.perf_counter()
    planner.warm_up()
    warm_up = time.perf_counter() - started
    all_maps = maps()
    names = args.maps or list(all_maps)
    if args.resolution:
        return resolution_main(all_maps)
    if args.optimum:
        return optimum_main(planner, all_maps, args.maps or [n for n in names if "4x4" in n])
    if args.proof:
        results = json.loads(RESULTS.read_text())
        optima = json.loads(OPTIMUM.read_text()) if OPTIMUM.exists() else {}
        for name in args.maps or [n for n in names if "4x4" in n]:
            source, request = all_maps[name]
            runs = [proved_optimum(planner, source, request, "geodesic", 600.0)
                    for _ in range(repeats)]
            optimum = (optima.get(name) or {}).get("cost")
            entry = {"date": datetime.now(UTC).isoformat(), "command": f"{COMMAND} --proof",
                     "runs": runs, "median_time_s": median([r["time_s"] for r in runs]),
                     "exhaustive_optimum": optimum,
                     "equals_optimum": bool(optimum) and all(
                         r["cost"] is not None and abs(r["cost"] - optimum) < 1e-9
                         for r in runs)}
            results.setdefault("proved_optimum", {})[name] = entry
            print(name, entry["median_time_s"], [r["cost"] for r in runs],
                  [r["expansions"] for r in runs], entry["equals_optimum"], flush=True)
            RESULTS.write_text(json.dumps(results, indent=1))
        return 0
    if args.tunnel:
        return tunnel_main(planner, all_maps, names, repeats)
    if args.sweep:
        return sweep_main(planner, all_maps, args.maps or [n for n in names if "4x4" in n],
                          repeats)
    if args.deficit:
        results = json.loads(RESULTS.read_text())
        results["heuristic_deficit"] = deficit_main(planner, all_maps)
        RESULTS.write_text(json.dumps(results, indent=1))
        print(f"wrote {RESULTS}")
        return 0
    if args.local_only:
        results = json.loads(RESULTS.read_text())
        results.update(local_results(planner, all_maps, 20 if args.quick else 60, repeats))
        RESULTS.write_text(json.dumps(results, indent=1))
        print("local planner", results["local_planner"], f"\nwrote {RESULTS}")
        return 0
    optima = json.loads(OPTIMUM.read_text()) if OPTIMUM.exists() else {}
    results: dict = {"command": COMMAND, "date": datetime.now(UTC).isoformat(),
                     "machine": f"{platform.machine()}, {platform.python_version()}",
                     "time_limit_s": limit, "repeats": repeats,
                     "lattice_warm_up_s": warm_up, "host_speed_before": host_speed(),
                     "maps": {}}
    if RESULTS.exists():  # the --proof, --sweep and --deficit sections (each dated) stay
        previous = json.loads(RESULTS.read_text())
        results.update({k: previous[k] for k in ("proved_optimum", "epsilon_sweep",
                                                 "heuristic_deficit", "lattice_resolution",
                                                 "tunnel_refinement")
                        if k in previous})
    for map_name in names:
        source, request = all_maps[map_name]
        optimum = (optima.get(map_name) or {}).get("cost")
        load_before = load_average()
        planner.set_occupancy_grid(source)  # compiles the tables for this width (untimed)
        rows = []
        for heuristic in HEURISTICS:
            for name, eps in PLANNERS:
                runs = [run(planner, source, request, name, eps, heuristic, limit, optimum)
                        for _ in range(repeats)]
                row = {"planner": name, "heuristic": heuristic, "initial_epsilon": eps,
                       **summarize(runs, optimum), "each": runs}
                rows.append(row)
                print(f"{map_name:13s} {name:15s} {heuristic:15s} first "
                      f"{_ms(row['first_solution_s'])} cost {_num(row['first_cost'])} "
                      f"| 1 s: {_num(row['cost_within_1s'])} | eps1 "
                      f"{_ms(row['time_to_epsilon_1_s'])} | optimum "
                      f"{_ms(row['time_to_optimum_s'])} | final {_num(row['final_cost'])} "
                      f"eps {_num(row['final_epsilon'])} exp {row['expansions']}", flush=True)
        planner.set_occupancy_grid(source)
        results["maps"][map_name] = {
            "optimum": optima.get(map_name), "rows": rows,
            "dijkstra_heuristic": admissibility(planner, request, optimum, limit),
            "loadavg_before": load_before, "loadavg_after": load_average()}
    results.update(local_results(planner, all_maps, 20 if args.quick else 60, repeats))
    print("local planner", results["local_planner"], flush=True)
    results["host_speed_after"] = host_speed()
    print("host speed", results["host_speed_before"], results["host_speed_after"])
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=1))
    print(f"wrote {RESULTS}")
    return 0


def local_results(planner: FootstepPlanner, all_maps: dict, cycles: int, repeats: int) -> dict:
    source, request = all_maps["wall_gap_4x4"]
    load_before = load_average()
    runs = [bench_local(planner, source, request, cycles) for _ in range(repeats)]
    return {"local_planner": runs, "local_planner_loadavg": [load_before, load_average()],
            "local_planner_run": {"date": datetime.now(UTC).isoformat(),
                                  "command": f"{COMMAND} --local-only"}}


def resolution_main(all_maps: dict) -> int:
    """The proved wall_gap optimum (compiled A*, geodesic, to the end) and the default ARA*'s
    plan after 1 s, for each lattice of RESOLUTIONS, into ``results["lattice_resolution"]``."""
    results = json.loads(RESULTS.read_text())
    source, request = all_maps["wall_gap_4x4"]
    rows = []
    for cell_size, bins in RESOLUTIONS:
        params = PlannerParams()
        params.lattice.cell_size, params.lattice.angle_bins = cell_size, bins
        planner = FootstepPlanner(params)
        planner.warm_up()
        proof = proved_optimum(planner, source, request, "geodesic", 600.0)
        planner.set_occupancy_grid(source)
        default = planner.plan(dataclasses.replace(request, time_limit=WITHIN))
        rows.append({"cell_size_m": cell_size, "angle_bins": bins, "proof": proof,
                     "default_after_1s": {"cost": default.cost, "epsilon": default.epsilon,
                                          "expansions": default.expansions}})
        print(cell_size, bins, proof["cost"], proof["time_s"], proof["expansions"],
              default.cost, flush=True)
    results["lattice_resolution"] = {"date": datetime.now(UTC).isoformat(),
                                     "command": f"{COMMAND} --resolution", "rows": rows}
    RESULTS.write_text(json.dumps(results, indent=1))
    print(f"wrote {RESULTS}")
    return 0


def tunnel_main(planner: FootstepPlanner, all_maps: dict, names: list[str], repeats: int) -> int:
    """The default request (ARA* from ε = 3, dijkstra) at each of TUNNEL_LIMITS, with the
    tunnel refinement (the default) and without it (``search.tunnel_radius`` 0), into
    ``results["tunnel_refinement"]``."""
    results = json.loads(RESULTS.read_text())
    optima = json.loads(OPTIMUM.read_text()) if OPTIMUM.exists() else {}
    radius = planner.params.search.tunnel_radius
    section = {"date": datetime.now(UTC).isoformat(), "command": f"{COMMAND} --tunnel",
               "tunnel": dataclasses.asdict(planner.params.search), "maps": {}}
    try:
        for name in names:
            source, request = all_maps[name]
            optimum = (optima.get(name) or {}).get("cost")
            load_before = load_average()
            rows = []
            for limit in TUNNEL_LIMITS:
                for refined in (True, False):
                    planner.params.search.tunnel_radius = radius if refined else 0.0
                    runs = [run(planner, source, request, "arastar", 3.0, "dijkstra", limit,
                                optimum) for _ in range(repeats)]
                    row = {"time_limit_s": limit, "tunnel": refined,
                           **summarize(runs, optimum), "each": runs}
                    rows.append(row)
                    print(f"{name:13s} limit {limit} tunnel {refined!s:5s} cost "
                          f"{_num(row['final_cost'])} ({_num(row.get('final_cost_over_optimum'))})"
                          f" {[_num(r['final_cost']) for r in runs]} optimum at "
                          f"{[_ms(r['time_to_optimum_s']) for r in runs]}", flush=True)
            section["maps"][name] = {"optimum": optimum, "rows": rows,
                                     "loadavg_before": load_before,
                                     "loadavg_after": load_average()}
    finally:
        planner.params.search.tunnel_radius = radius
    results["tunnel_refinement"] = section
    RESULTS.write_text(json.dumps(results, indent=1))
    print(f"wrote {RESULTS}")
    return 0


def sweep_main(planner: FootstepPlanner, all_maps: dict, names: list[str], repeats: int) -> int:
    """How the default heuristic's search effort grows towards the optimum: weighted A* with
    the dijkstra heuristic at each ε of SWEEP_EPSILONS (1: plain A*) and ARA* from ε = 3, each
    run to its end (SWEEP_LIMIT), into ``results["epsilon_sweep"]``."""
    results = json.loads(RESULTS.read_text())
    optima = json.loads(OPTIMUM.read_text()) if OPTIMUM.exists() else {}
    max_expansions = planner.params.search.max_expansions
    planner.params.search.max_expansions = 10**9
    try:
        for name in names:
            source, request = all_maps[name]
            optimum = (optima.get(name) or {}).get("cost")
            load_before = load_average()
            rows = []
            for planner_name, eps in ([("astar", 1.0)]
                                      + [("weighted_astar", e) for e in SWEEP_EPSILONS[1:]]
                                      + [("arastar", 3.0)]):
                runs = [run(planner, source, request, planner_name, eps, "dijkstra",
                            SWEEP_LIMIT, optimum) for _ in range(repeats)]
                row = {"planner": planner_name, "heuristic": "dijkstra",
                       "initial_epsilon": eps, **summarize(runs, optimum), "each": runs}
                rows.append(row)
                print(f"{name:13s} {planner_name:15s} eps {eps:<5} time "
                      f"{_ms(row['elapsed_s'])} eps1 {_ms(row['time_to_epsilon_1_s'])} "
                      f"optimum {_ms(row['time_to_optimum_s'])} cost {_num(row['final_cost'])}"
                      f" ({_num(row.get('final_cost_over_optimum'))}) exp {row['expansions']}",
                      flush=True)
            results.setdefault("epsilon_sweep", {})[name] = {
                "rows": rows, "time_limit_s": SWEEP_LIMIT, "optimum": optimum,
                "command": f"{COMMAND} --sweep", "date": datetime.now(UTC).isoformat(),
                "loadavg_before": load_before, "loadavg_after": load_average()}
            RESULTS.write_text(json.dumps(results, indent=1))
    finally:
        planner.params.search.max_expansions = max_expansions
    print(f"wrote {RESULTS}")
    return 0


def deficit_main(planner: FootstepPlanner, all_maps: dict, epsilon: float = 1.05) -> dict:
    """The dijkstra heuristic's deficit along a wall_gap plan, and free-space costs per yaw."""
    source, request = all_maps["wall_gap_4x4"]
    planner.set_occupancy_grid(source)
    req = dataclasses.replace(request, heuristic="dijkstra", planner="weighted_astar",
                              initial_epsilon=epsilon, time_limit=600.0)
    problem, _ = planner.prepare(req)
    started = time.perf_counter()
    search = anytime_search(problem, list(START_KEYS.values()), initial_epsilon=epsilon,
                            final_epsilon=epsilon, time_limit=600.0)
    solution = search.solution
    out: dict = {"date": datetime.now(UTC).isoformat(), "command": f"{COMMAND} --deficit",
                 "map": "wall_gap_4x4", "epsilon": epsilon,
                 "search_s": time.perf_counter() - started}
    if solution is not None:
        states = []
        for key, g_key in zip(solution.path, path_costs(problem, solution.path), strict=True):
            if key == GOAL:
                break
            h = problem.heuristic(key)
            yaw_bin = problem.unpack(key)[2] if key >= 0 else None
            states.append({"g": g_key, "remaining": solution.cost - g_key, "h": h,
                           "deficit": solution.cost - g_key - h, "yaw_bin": yaw_bin})
        out.update(cost=solution.cost, states=states)
        print("deficit along the plan:", " ".join(f"{s['deficit']:.2f}" for s in states),
              flush=True)
    planner.set_occupancy_grid(MapSource(room(), 0.01))  # the costs do not depend on caches
    walks = []
    for b in range(problem.lattice.bins // 8 + 1):
        theta = problem.lattice.angle(b)
        sx, sy = 2 - math.cos(theta), 2 - math.sin(theta)
        walk = feet((sx, sy, theta), (sx + 2 * math.cos(theta), sy + 2 * math.sin(theta), theta))
        result = planner.plan(dataclasses.replace(walk, planner="weighted_astar",
                                                  initial_epsilon=1.02, heuristic="dijkstra",
                                                  time_limit=60.0))
        walks.append({"yaw_deg": math.degrees(theta), "cost": result.cost,
                      "steps": len(result.steps), "expansions": result.expansions})
        print(f"2 m at {math.degrees(theta):4.1f} deg: cost {result.cost:.4f}", flush=True)
    out["free_walks_2m"] = walks
    return out


def optimum_main(planner: FootstepPlanner, all_maps: dict, names: list[str]) -> int:
    optima = json.loads(OPTIMUM.read_text()) if OPTIMUM.exists() else {}
    for name in names:
        source, request = all_maps[name]
        print(f"{name}: exhaustive A* (euclidean_step, compiled) ...", flush=True)
        load_before = load_average()
        found = proved_optimum(planner, source, request, "euclidean_step", 4 * 3600.0)
        found.update(command=f"{COMMAND} --optimum --maps {name}",
                     date=datetime.now(UTC).isoformat(), loadavg_before=load_before,
                     loadavg_after=load_average())
        print(name, found, flush=True)
        optima[name] = found
        OPTIMUM.parent.mkdir(parents=True, exist_ok=True)
        OPTIMUM.write_text(json.dumps(optima, indent=1))
    print(f"wrote {OPTIMUM}")
    return 0


def _ms(seconds: float | None) -> str:
    return "   -   " if seconds is None else f"{seconds * 1e3:7.1f} ms"


def _num(value: float | None) -> str:
    return "  -  " if value is None else f"{value:.3f}"


if __name__ == "__main__":
    sys.exit(main())
