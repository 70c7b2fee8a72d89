"""Probe (not part of the planner): a turn-aware heuristic on a benchmark map (wall_gap).

Run from the repository root::

    .venv/bin/python benchmarks/probe_turn_aware_heuristic.py [TURN_RATE] [--max-expansions N]
        [--map NAME] [--epsilon EPS]

The dijkstra heuristic's deficit is mostly turning (``bench_footstep_planner.py --deficit``).
This probe builds a coarse (x, y, heading) graph on the dijkstra heuristic's 5 cm grid: 16
headings along the 16-neighbourhood moves (0°, 26.6°, 45°, ...), a move forward costs the
forward walking rate times its length (a knight move needs both cells beside it free), a
change to the next heading costs ``TURN_RATE`` per radian. One scipy Dijkstra from the goal
cell at the goal heading gives the cost-to-go D(x, y, k); a state's value is the smaller of its
two nearest headings' D (bilinear in x, y) plus the turn to them, shifted as the dijkstra
heuristic is (- rate * half the goal stance + the last step), and never below the dijkstra
heuristic. Weighted A* (default ε = 1: plain A*) with it runs in the Python core (25-50 µs
per expansion), and the cost is compared with the exhaustive optimum (wall_gap: 8.7637).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import numpy as np
from bench_footstep_planner import maps
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from nao_footstep_planner.params import PlannerParams
from nao_footstep_planner.planner import START_KEYS, FootstepPlanner
from nao_footstep_planner.search import anytime_search

MOVES = ((1, 0), (2, 1), (1, 1), (1, 2), (0, 1), (-1, 2), (-1, 1), (-2, 1),
         (-1, 0), (-2, -1), (-1, -1), (-1, -2), (0, -1), (1, -2), (1, -1), (2, -1))  # (dc, dr)
HEADINGS = np.array([math.atan2(dr, dc) for dc, dr in MOVES])


def wrapped(angles):
    return (angles + math.pi) % (2 * math.pi) - math.pi


def beside(dc: int, dr: int) -> list[tuple[int, int]]:
    """The cells a move passes between: none for 8-neighbour moves, two for knight moves."""
    if abs(dc) == 2:
        return [(dc // 2, 0), (dc // 2, dr)]
    if abs(dr) == 2:
        return [(0, dr // 2), (dc, dr // 2)]
    return []


def cost_to_go(free: np.ndarray, res: float, walk: float, turn: float, goal: tuple[int, int, int],
               seeds: tuple[np.ndarray, np.ndarray] | None = None):
    """D[k, r, c]: the graph's cost from (heading k, row r, column c) to ``goal``, or, with
    ``seeds`` (node indices (k * rows + r) * cols + c, costs), to the cheapest seed plus its
    cost."""
    rows_n, cols_n = free.shape
    k_n = len(MOVES)
    r, c = np.nonzero(free)

    def index(k, rr, cc):
        return (k * rows_n + rr) * cols_n + cc

    def inside_free(rr, cc):
        ok = (rr >= 0) & (rr < rows_n) & (cc >= 0) & (cc < cols_n)
        ok[ok] = free[rr[ok], cc[ok]]
        return ok

    sources, targets, weights = [], [], []
    for k, (dc, dr) in enumerate(MOVES):
        ok = inside_free(r + dr, c + dc)
        for mc, mr in beside(dc, dr):
            ok &= inside_free(r + mr, c + mc)
        sources.append(index(k, r[ok], c[ok]))
        targets.append(index(k, r[ok] + dr, c[ok] + dc))
        weights.append(np.full(ok.sum(), walk * res * math.hypot(dc, dr)))
        for k2 in ((k + 1) % k_n, (k - 1) % k_n):
            sources.append(index(k, r, c))
            targets.append(index(k2, r, c))
            weights.append(np.full(len(r), turn * abs(wrapped(HEADINGS[k2] - HEADINGS[k]))))
    s, t, w = (np.concatenate(x) for x in (sources, targets, weights))
    n = k_n * rows_n * cols_n
    if seeds is None:
        backwards = coo_matrix((w, (t, s)), shape=(n, n)).tocsr()
        return dijkstra(backwards, directed=True,
                        indices=index(*goal)).reshape(k_n, rows_n, cols_n)
    # a virtual goal node n reached from each seed node at its seed cost
    seed_nodes, seed_costs = seeds
    s, t = np.concatenate([s, seed_nodes]), np.concatenate([t, np.full(len(seed_nodes), n)])
    w = np.concatenate([w, seed_costs])
    backwards = coo_matrix((w, (t, s)), shape=(n + 1, n + 1)).tocsr()
    return dijkstra(backwards, directed=True, indices=n)[:n].reshape(k_n, rows_n, cols_n)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("turn", type=float, nargs="?", default=0.23, help="cost per radian")
    parser.add_argument("--max-expansions", type=int, default=1_500_000)
    parser.add_argument("--map", default="wall_gap_4x4", help="a map of the benchmark")
    parser.add_argument("--goal-radius", type=float, default=0.0,
                        help="m: cells this near the goal end the graph at any heading, at the "
                             "walking rate times their distance")
    parser.add_argument("--epsilon", type=float, default=1.0, help="weighted A*'s ε")
    args = parser.parse_args()
    planner = FootstepPlanner(PlannerParams())
    planner.warm_up()
    source, request = maps()[args.map]
    planner.set_occupancy_grid(source)
    problem, _ = planner.prepare(dataclasses.replace(
        request, heuristic="dijkstra", planner="astar", initial_epsilon=1.0, time_limit=900.0))
    dijkstra_h = problem.h
    field, (walk, _) = dijkstra_h.distance_field, dijkstra_h.rates
    terrain = field.terrain
    coarse = next(v for k, v in terrain.cache.items()
                  if isinstance(k, tuple) and k[0] == "coarse_graph")
    rows_n, cols_n = coarse.shape
    goals = problem.goals
    gx, gy = 0.5 * (goals[0][0] + goals[1][0]), 0.5 * (goals[0][1] + goals[1][1])

    def grid(x: float, y: float) -> tuple[float, float]:
        return ((x / terrain.cell + terrain.pad) / coarse.factor - 0.5,
                (y / terrain.cell + terrain.pad) / coarse.factor - 0.5)

    gu, gv = grid(gx, gy)
    goal_k = int(np.argmin(np.abs(wrapped(HEADINGS - goals[0][2]))))
    started = time.perf_counter()
    seeds = None
    if args.goal_radius > 0:
        rr, cc = np.nonzero(coarse.passable)
        d = coarse.res * np.hypot(rr - gv, cc - gu)
        near = d <= args.goal_radius
        k_n = len(MOVES)
        nodes = np.concatenate([(k * rows_n + rr[near]) * cols_n + cc[near] for k in range(k_n)])
        seeds = (nodes, np.tile(walk * d[near], k_n))
    table = cost_to_go(coarse.passable, coarse.res, walk, args.turn,
                       (goal_k, round(gv), round(gu)), seeds)
    field_s = time.perf_counter() - started
    half = 0.5 * math.hypot(goals[0][0] - goals[1][0], goals[0][1] - goals[1][1])
    tail = 2 * half + problem.step_cost

    def at(x: float, y: float, k: int) -> float:
        u, v = grid(x, y)
        c0, r0 = math.floor(u), math.floor(v)
        if not (0 <= r0 < rows_n - 1 and 0 <= c0 < cols_n - 1):
            return math.inf
        a, b = u - c0, v - r0
        q = table[k, r0:r0 + 2, c0:c0 + 2]
        if not np.isfinite(q).all():
            return float(q[round(b), round(a)])
        return float((1 - b) * ((1 - a) * q[0, 0] + a * q[0, 1])
                     + b * ((1 - a) * q[1, 0] + a * q[1, 1]))

    def turn_aware(x: float, y: float, theta: float, side: int) -> float:
        offsets = wrapped(HEADINGS - theta)
        best = min(at(x, y, int(k)) + args.turn * abs(offsets[k])
                   for k in np.argsort(np.abs(offsets))[:2])
        return max(dijkstra_h(x, y, theta, side), best - walk * half + tail)

    problem.h, problem._h = turn_aware, {}
    problem._yaw_part = problem._position_part = None
    problem.position_only = False
    h_start = min(problem.heuristic(k) for k in START_KEYS.values())
    started = time.perf_counter()
    result = anytime_search(problem, list(START_KEYS.values()), initial_epsilon=args.epsilon,
                            final_epsilon=args.epsilon, time_limit=900.0,
                            max_expansions=args.max_expansions)
    cost = result.solution.cost if result.solution else None
    print(f"turn rate {args.turn}: field {field_s * 1e3:.0f} ms, h(start) {h_start:.4f}, "
          f"wA* ε {args.epsilon} cost {cost}, {result.expansions} expansions, "
          f"{time.perf_counter() - started:.1f} s (Python core)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
