"""The search core on small lattices: A* is optimal (checked against a brute-force Dijkstra
over the same lattice), ARA*'s reported bounds hold, weighted A* expands fewer states within
its bound; the Dijkstra heuristic's admissibility is measured; the aborting local planner."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from nao_footstep_planner.local_planner import LocalPlanner, intermediate_goal
from nao_footstep_planner.params import CollisionParams, LatticeParams, PlannerParams
from nao_footstep_planner.planner import START_KEYS, FootstepPlanner, PlanRequest
from nao_footstep_planner.search import GOAL, anytime_search
from nao_footstep_planner.terrain import MapSource

REQUEST = PlanRequest((0.15, 0.45, 0.0), (0.15, 0.35, 0.0), (0.68, 0.45, 0.3),
                      heuristic="euclidean_step", time_limit=120.0)


@pytest.fixture(scope="module")
def small_world(brute_force):
    """0.9 x 0.8 m at 1 cm with a block in the way, on a coarse lattice (2 cm, 16 bins), with
    a 1 cm sole margin (the default 0.1 m body margin leaves no room on so small a map)."""
    grid = np.zeros((80, 90), np.int8)
    grid[30:60, 40:50] = 100
    params = PlannerParams(lattice=LatticeParams(cell_size=0.02, angle_bins=16),
                           collision=CollisionParams(margin=0.01))
    planner = FootstepPlanner(params)
    planner.set_occupancy_grid(MapSource(grid, 0.01))
    problem, _ = planner.prepare(REQUEST)
    return planner, grid, brute_force(problem)[0]


def test_astar_is_optimal(small_world, plan_checker):
    planner, grid, optimal = small_world
    assert math.isfinite(optimal)
    result = planner.plan(PlanRequest(**{**REQUEST.__dict__, "planner": "astar"}))
    plan_checker(result, planner.params, grid, 0.01, (0.0, 0.0))
    assert result.cost == pytest.approx(optimal, abs=1e-9)
    assert result.epsilon == 1.0


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("heuristic", ["euclidean_step", "geodesic"])
def test_arastar_bounds_hold_and_reach_the_optimum(small_world, compiled, heuristic):
    """In both cores (compiled: the default on 2D maps; Python: the reference)."""
    planner, _, optimal = small_world
    planner.params.search.compiled = compiled
    try:
        result = planner.plan(PlanRequest(**{**REQUEST.__dict__, "planner": "arastar",
                                             "heuristic": heuristic, "initial_epsilon": 4.0}))
    finally:
        planner.params.search.compiled = True
    assert result.success, result.message
    assert len(result.solutions) >= 2
    for _, cost, epsilon in result.solutions:
        assert cost <= epsilon * optimal + 1e-9
    costs = [c for _, c, _ in result.solutions]
    assert costs == sorted(costs, reverse=True)
    assert result.epsilon == 1.0 and result.cost == pytest.approx(optimal, abs=1e-9)


def test_compiled_and_python_arastar_agree_with_the_dijkstra_heuristic(small_world):
    """The inadmissible default heuristic: both cores end at ε = 1 on the same cost (here the
    optimum), and the compiled heuristic equals the Python one on every state it evaluates."""
    from nao_footstep_planner import compiled_search

    planner, _, optimal = small_world
    request = PlanRequest(**{**REQUEST.__dict__, "planner": "arastar", "heuristic": "dijkstra"})
    results = {}
    try:
        for compiled in (True, False):
            planner.params.search.compiled = compiled
            results[compiled] = planner.plan(request)
    finally:
        planner.params.search.compiled = True
    for result in results.values():
        assert result.success and result.epsilon == 1.0, result.message
    assert results[True].cost == pytest.approx(results[False].cost, abs=1e-9)
    assert results[True].cost == pytest.approx(optimal, abs=1e-9)
    problem, _ = planner.prepare(request)
    hp, values, cols = compiled_search.heuristic_params(problem, "dijkstra")
    cos_b, sin_b = compiled_search.angle_tables(problem.lattice)
    rng = np.random.default_rng(3)
    keys = rng.integers(0, 2 * problem.terrain.shape[0] * problem.cols * problem.bins, 3000)
    for key in keys:
        expected = problem.heuristic(int(key))
        got = compiled_search.heuristic_value(int(key), hp, cos_b, sin_b, values, cols)
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-9) or got == expected == math.inf


def test_weighted_astar_is_faster_and_within_its_bound(small_world):
    planner, _, optimal = small_world
    exact = planner.plan(PlanRequest(**{**REQUEST.__dict__, "planner": "astar"}))
    for eps in (1.5, 3.0):
        fast = planner.plan(PlanRequest(**{**REQUEST.__dict__, "planner": "weighted_astar",
                                           "initial_epsilon": eps}))
        assert fast.success, fast.message
        assert fast.expansions < exact.expansions
        assert fast.cost <= fast.epsilon * optimal + 1e-9 and fast.epsilon <= eps


def test_admissibility_of_the_heuristics(small_world):
    """Euclidean heuristics never overestimate at the start; the 2D Dijkstra heuristic is
    measured (seed: generally not admissible) and must at least be finite and informative."""
    planner, _, optimal = small_world
    ratios = {}
    for name in ("euclidean", "euclidean_step", "dijkstra", "rtr"):
        problem, _ = planner.prepare(PlanRequest(**{**REQUEST.__dict__, "heuristic": name}))
        ratios[name] = min(problem.heuristic(k) for k in START_KEYS.values()) / optimal
    assert ratios["euclidean"] <= ratios["euclidean_step"] <= 1.0
    assert 0.3 < ratios["dijkstra"] < 2.0 and ratios["dijkstra"] > ratios["euclidean_step"]


def test_aborting_local_planner_returns_steps_within_its_budget(plan_checker):
    planner = FootstepPlanner()
    grid = np.zeros((200, 400), np.int8)
    grid[60:140, 150:160] = 100  # a wall segment to walk around
    planner.set_occupancy_grid(MapSource(grid, 0.01))
    local = LocalPlanner(planner)
    path = np.array([[0.3, 1.0], [1.2, 1.0], [1.6, 1.5], [3.5, 1.5]])
    feet = ((0.3, 1.05, 0.0), (0.3, 0.95, 0.0))
    planner.params.local.lookahead = 2.5  # a goal behind the wall: not reached in 2 ms
    tiny = local.plan(*feet, path, budget=0.002)
    assert tiny.success and tiny.steps and not tiny.reached_goal  # aborted: partial steps
    planner.params.local.lookahead = 0.8
    plan_checker(_as_result(tiny, feet), planner.params, grid, 0.01, (0.0, 0.0))
    roomy = local.plan(*feet, path, budget=5.0)
    assert roomy.success and roomy.reached_goal
    plan_checker(_as_result(roomy, feet), planner.params, grid, 0.01, (0.0, 0.0))
    goal = intermediate_goal(path, (0.3, 1.0), planner.params.local.lookahead)
    assert goal == pytest.approx((0.3 + planner.params.local.lookahead, 1.0, 0.0))
    for bad in (np.zeros((0, 2)), np.array([[0.0, math.nan]]), np.zeros(3)):
        with pytest.raises(ValueError, match="global path"):
            intermediate_goal(bad, (0.3, 1.0), 0.8)
        refused = local.plan(*feet, bad)
        assert not refused.success and "global path" in refused.message


def test_local_goal_moves_back_while_its_feet_would_collide(plan_checker):
    planner = FootstepPlanner()
    grid = np.zeros((200, 300), np.int8)
    grid[90:110, 105:120] = 100  # a block on the path, 0.75-0.9 m ahead of the feet
    planner.set_occupancy_grid(MapSource(grid, 0.01))
    path = np.array([[0.3, 1.0], [3.0, 1.0]])
    feet = ((0.3, 1.05, 0.0), (0.3, 0.95, 0.0))
    assert not planner.goal_stance_free(intermediate_goal(path, (0.3, 1.0), 0.8))
    result = LocalPlanner(planner).plan(*feet, path, budget=1.0)
    assert result.success and result.reached_goal, result.message
    assert 0.3 < result.goal[0] < 0.3 + 0.8 - 0.05 and result.goal[1] == pytest.approx(1.0)
    assert planner.goal_stance_free(result.goal)
    plan_checker(_as_result(result, feet), planner.params, grid, 0.01, (0.0, 0.0))


def test_time_limit_stops_after_the_minimum_expansions(small_world):
    """The Python core reads the clock at every expansion; ``min_expansions`` holds the
    limit off (aborting A* after a set-up that used up the budget)."""
    planner, _, _ = small_world
    problem, _ = planner.prepare(REQUEST)
    starts = list(START_KEYS.values())
    assert anytime_search(problem, starts, time_limit=0.0).expansions == 0
    aborted = anytime_search(problem, starts, time_limit=0.0, keep_best=True, min_expansions=12)
    assert aborted.expansions == 12 and aborted.stop_reason == "time_limit"
    assert len(aborted.best_path) >= 2  # the path to a state beyond the start stance


def _as_result(local_plan, feet):
    from nao_footstep_planner.planner import FootPose, PlanResult

    return PlanResult(True, steps=local_plan.steps, start_left=FootPose(0, *feet[0]),
                      start_right=FootPose(1, *feet[1]))


@pytest.mark.parametrize("heuristic", ["euclidean_step", "geodesic"])
def test_compiled_and_python_astar_return_the_brute_force_optimum(small_world, heuristic):
    """The numba core (default for A* on 2D maps) and the Python core agree with the
    brute-force Dijkstra, with the consistent euclidean_step and the geodesic heuristic."""
    planner, _, optimal = small_world
    request = PlanRequest(**{**REQUEST.__dict__, "planner": "astar", "heuristic": heuristic})
    costs = {}
    try:
        for compiled in (True, False):
            planner.params.search.compiled = compiled
            result = planner.plan(request)
            assert result.success and result.epsilon == 1.0, result.message
            costs[compiled] = (result.cost, result.expansions)
    finally:
        planner.params.search.compiled = True
    assert costs[True][0] == pytest.approx(optimal, abs=1e-9)
    assert costs[False][0] == pytest.approx(optimal, abs=1e-9)


def test_geodesic_heuristic_is_admissible_along_an_optimal_plan(small_world, brute_force):
    """h <= the remaining cost on every state of an optimal plan, and at least euclidean_step
    (on this short request the grid bound's offsets leave euclidean_step the larger one)."""
    planner, _, optimal = small_world
    request = PlanRequest(**{**REQUEST.__dict__, "planner": "astar", "heuristic": "geodesic"})
    problem, _ = planner.prepare(request)
    result = planner.plan(request)
    search_path = brute_force(problem)[1]
    assert search_path[-1] == GOAL
    g = 0.0
    for a, b in zip(search_path, search_path[1:], strict=False):
        remaining = optimal - g
        assert problem.heuristic(a) <= remaining + 1e-9
        g += dict(problem.successors(a))[b]
    assert g == pytest.approx(optimal, abs=1e-9) and result.cost == pytest.approx(optimal)
    euclid, _ = planner.prepare(PlanRequest(**{**REQUEST.__dict__,
                                               "heuristic": "euclidean_step"}))
    start = min(problem.heuristic(k) for k in START_KEYS.values())
    assert start >= min(euclid.heuristic(k) for k in START_KEYS.values())


def test_compiled_core_takes_only_maps_whose_keys_fit_its_records():
    """The records' parent field is 32-bit: a map of 4,096 x 4,096 cells at 64 yaw bins has
    2^31 state keys and goes to the Python core; one row less fits."""
    from types import SimpleNamespace

    from nao_footstep_planner import compiled_search

    def problem(rows: int) -> SimpleNamespace:
        return SimpleNamespace(terrain=SimpleNamespace(shape=(rows, 4096)), bins=64)

    assert not compiled_search.fits(problem(4096))
    assert compiled_search.fits(problem(4095))
    with pytest.raises(ValueError, match="32-bit"):  # and a direct caller is refused
        compiled_search.CompiledSearch(problem(4096), "dijkstra", 1.0, math.inf, 10)


def test_replanning_from_planned_steps_uses_their_lattice_tables(small_world, plan_checker):
    """Start feet on lattice poses (two steps of a plan) take the lattice step tables, whose
    sweeps leave out the stance footprint, after the exact footprint test; the plan from
    there is valid and no dearer than the rest of the first plan."""
    from nao_footstep_planner.geometry import LEFT

    planner, grid, _ = small_world
    first = planner.plan(REQUEST)
    assert first.success, first.message
    a, b = first.steps[3], first.steps[4]
    left, right = (a, b) if a.side == LEFT else (b, a)
    request = PlanRequest(left.pose, right.pose, REQUEST.goal, heuristic="euclidean_step",
                          time_limit=120.0)
    problem, _ = planner.prepare(request)
    expander = planner.expanders["2d"]
    for side, key in START_KEYS.items():
        table, _ = problem._start_tables[key]
        b_side = planner.lattice.angle_bin((left if side == LEFT else right).theta)
        assert table is expander.compiled(side, b_side)
    again = planner.plan(request)
    assert again.success, again.message
    plan_checker(again, planner.params, grid)
    assert again.cost <= first.cost


class ToyGraph:
    """A small explicit graph: ``edges[key] = [(successor, cost, h(successor))]``."""

    def __init__(self, edges: dict, delay_at: int | None = None, delay: float = 0.0) -> None:
        self.edges, self.delay_at, self.delay = edges, delay_at, delay

    def expand(self, key):
        if key == self.delay_at:
            time.sleep(self.delay)
        return self.edges[key]

    def heuristic(self, key) -> float:
        return 0.0


# S -> A (1) -> GOAL (100); S -> B (0.1) -> GOAL (0.5): the optimum is 0.6, via B
TRAP = {0: [(1, 1.0, 0.0), (2, 0.1, 0.5)], 1: [(GOAL, 100.0, 0.0)], 2: [(GOAL, 0.5, 0.0)]}


def test_an_interrupted_pass_reports_a_bound_that_holds():
    # ε 3 expands A first and finds the 101 path; the time runs out while A is expanded
    result = anytime_search(ToyGraph(TRAP, delay_at=1, delay=0.05), [0], initial_epsilon=3.0,
                            final_epsilon=1.0, time_limit=0.02)
    assert result.stop_reason == "time_limit"
    for solution in result.solutions:  # the bound of a cut pass is not ε: 101 / 0.6 here
        assert solution.cost <= solution.epsilon * 0.6 + 1e-9, solution
    # an expansion limit leaves no state closed and unexpanded: B is still pending
    limited = anytime_search(ToyGraph(TRAP), [0], initial_epsilon=3.0, final_epsilon=1.0,
                             max_expansions=3)
    for solution in limited.solutions:
        assert solution.cost <= solution.epsilon * 0.6 + 1e-9, solution
    assert limited.solutions[-1].cost == pytest.approx(0.6)


def test_a_star_reopens_closed_states_under_an_inconsistent_admissible_heuristic():
    # h(B) = 3 is admissible (B's cost-to-go is 3.5) but not consistent (B -> C costs 0.5,
    # h(C) = 0): C is first closed via A (g 3), then improved via B (g 2.5)
    edges = {0: [(1, 1.0, 0.0), (2, 2.0, 3.0)], 1: [(3, 2.0, 0.0)], 2: [(3, 0.5, 0.0)],
             3: [(GOAL, 3.0, 0.0)]}
    result = anytime_search(ToyGraph(edges), [0], 1.0, 1.0)
    assert result.stop_reason == "optimal"
    assert result.solutions[-1].cost == pytest.approx(5.5)
    assert result.solutions[-1].path == [0, 2, 3, GOAL]
