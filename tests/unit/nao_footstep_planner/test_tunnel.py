"""Tunnel refinement (nao_footstep_planner.tunnel) on a small lattice: the tunnel marks exactly
the states near a plan; a tunnel pass returns the optimum over its tunnel (checked by a brute-
force search over the same successors restricted to it); refinement only lowers the cost and
its bounds hold; ARA* with refinement still ends at the optimum."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest

from nao_footstep_planner import compiled_search, tunnel
from nao_footstep_planner.params import CollisionParams, LatticeParams, PlannerParams
from nao_footstep_planner.planner import FootstepPlanner, PlanRequest
from nao_footstep_planner.search import GOAL, SearchResult, anytime_passes
from nao_footstep_planner.terrain import MapSource

REQUEST = PlanRequest((0.15, 0.25, 0.0), (0.15, 0.15, 0.0), (1.05, 0.3, 0.0),
                      heuristic="euclidean_step", time_limit=60.0)


@pytest.fixture(scope="module")
def world():
    """1.2 x 0.8 m at 1 cm, a wall across with a gap, on a 2 cm lattice with 16 yaw bins."""
    grid = np.zeros((80, 120), np.int8)
    grid[:, 58:62] = 100
    grid[45:75, 58:62] = 0
    params = PlannerParams(lattice=LatticeParams(cell_size=0.02, angle_bins=16),
                           collision=CollisionParams(margin=0.01))
    planner = FootstepPlanner(params)
    planner.set_occupancy_grid(MapSource(grid, 0.01))
    problem, settings = planner.prepare(REQUEST)
    return planner, grid, problem, settings


@pytest.fixture(scope="module")
def restricted_optimum(brute_force):
    """The optimum over the mask's states (None: all), by brute force."""
    return lambda problem, mask: brute_force(problem, mask)[0]


def first_plan(problem, epsilon: float = 3.0):
    """A weighted A* plan (compiled core), far from the optimum."""
    return compiled_search.compiled_arastar(problem, "euclidean_step", epsilon, epsilon,
                                            time_limit=30.0).solution


def test_the_tunnel_marks_the_states_within_its_radius_and_yaw_bins(world):
    _, _, problem, _ = world
    plan = first_plan(problem)
    radius, yaw_bins = 0.05, 2
    mask = tunnel.tunnel_mask(problem, plan.path, radius, yaw_bins)
    rows, cols = problem.terrain.shape
    bins, cell = problem.bins, problem.lattice.cell
    iy, ix, b = np.meshgrid(np.arange(rows), np.arange(cols), np.arange(bins), indexing="ij")
    expected = np.zeros((rows, cols, bins), bool)
    for key in plan.path:
        if key < 0 or key == GOAL:
            continue
        px, py, pb, _ = problem.unpack(key)
        turn = np.abs((b - pb + bins // 2) % bins - bins // 2)
        expected |= (np.hypot(ix - px, iy - py) * cell <= radius + 1e-9) & (turn <= yaw_bins)
    assert np.array_equal(mask.reshape(rows, cols, bins), expected)
    assert expected.sum() > len(plan.path)


def test_a_tunnel_pass_returns_the_optimum_over_its_tunnel(world, restricted_optimum):
    planner, _, problem, _ = world
    plan = first_plan(problem)
    field = planner._geodesic_field(problem, plan.path)
    full = np.ones(problem.terrain.shape[0] * problem.cols * problem.bins, np.bool_)
    costs = []
    for mask in (tunnel.tunnel_mask(problem, plan.path, 0.02, 1), full):
        search = compiled_search.CompiledSearch(problem, "geodesic", 1.0,
                                                time.perf_counter() + 30.0, 10**8, field, mask)
        assert search.improve_path() == ""
        assert search.g_goal == pytest.approx(restricted_optimum(problem, mask), abs=1e-9)
        costs.append(search.g_goal)
    optimum = restricted_optimum(problem, None)
    assert costs[1] == pytest.approx(optimum, abs=1e-9)
    assert optimum < costs[0] < plan.cost  # the tunnel improves the plan, and it confines


def test_refinement_lowers_the_cost_to_an_optimum_within_its_own_tunnel(world, restricted_optimum,
                                                                        plan_checker):
    planner, grid, problem, settings = world
    optimum = restricted_optimum(problem, None)
    plan = first_plan(problem)
    assert plan.cost > optimum * 1.01  # weighted A* leaves work for the refinement
    radius, yaw_bins = 0.04, 1
    solutions, expansions, reason = tunnel.refine(
        problem, lambda path: planner._geodesic_field(problem, path), plan, radius, yaw_bins,
        time.perf_counter() + 60.0, 10**8, time.perf_counter())
    assert reason == "tunnel_optimal" and solutions and expansions > 0
    costs = [plan.cost] + [s.cost for s in solutions]
    assert all(b < a for a, b in zip(costs, costs[1:], strict=False)), costs
    previous = plan
    for solution in solutions:  # the weighted A* bound, scaled by the cost ratio
        assert solution.epsilon == pytest.approx(
            max(1.0, previous.epsilon * solution.cost / previous.cost), abs=1e-12)
        assert solution.cost <= solution.epsilon * optimum + 1e-9
        previous = solution
    last = solutions[-1]
    own = tunnel.tunnel_mask(problem, last.path, radius, yaw_bins)
    assert last.cost == pytest.approx(restricted_optimum(problem, own), abs=1e-9)
    result = planner.result(problem, SearchResult(solutions=[last]), settings, 0.0)
    plan_checker(result, planner.params, grid, 0.01, (0.0, 0.0))


@pytest.mark.parametrize("heuristic", ["euclidean_step", "dijkstra"])
def test_arastar_with_refinement_ends_at_the_optimum_with_bounds_that_hold(
        world, heuristic, monkeypatch, restricted_optimum):
    """No patience and slices longer than the request: ARA* stops at its first stall check,
    tunnel passes run to their ends, and ARA* resumes until it beats them or ends."""
    planner, _, problem, _ = world
    optimum = restricted_optimum(problem, None)
    passes = []
    mask = tunnel.tunnel_mask
    monkeypatch.setattr(tunnel, "tunnel_mask", lambda *args: passes.append(args) or mask(*args))
    sp = planner.params.search
    saved = dataclasses.replace(sp)
    sp.tunnel_patience, sp.tunnel_slice = 0.0, 1000.0
    try:
        result = planner.plan(dataclasses.replace(REQUEST, planner="arastar",
                                                  heuristic=heuristic, initial_epsilon=3.0))
    finally:
        planner.params.search = saved
    assert result.success, result.message
    assert result.cost == pytest.approx(optimum, abs=1e-9)
    costs = [c for _, c, _ in result.solutions]
    assert costs == sorted(costs, reverse=True) and len(costs) >= 2
    # with the inadmissible dijkstra heuristic ARA*'s end at ε = 1 is no proof: a pass follows;
    # with euclidean_step ARA* proves the optimum before its first stall check: none
    assert bool(passes) == (heuristic == "dijkstra")
    if heuristic == "euclidean_step":  # admissible: the bounds are proofs
        assert result.epsilon == 1.0
        for _, cost, epsilon in result.solutions:
            assert cost <= epsilon * optimum + 1e-9


def test_a_zero_radius_is_arastar_alone(world):
    planner = world[0]
    problem, _ = planner.prepare(dataclasses.replace(REQUEST, heuristic="dijkstra"))
    sp = planner.params.search
    saved = dataclasses.replace(sp)
    sp.tunnel_radius = 0.0
    try:
        alone = planner.plan(dataclasses.replace(REQUEST, planner="arastar",
                                                 heuristic="dijkstra"))
    finally:
        planner.params.search = saved
    reference = compiled_search.compiled_arastar(
        problem, "dijkstra", sp.initial_epsilon, 1.0, sp.epsilon_decrement, sp.epsilon_factor,
        time_limit=60.0)
    assert alone.cost == pytest.approx(reference.solution.cost, abs=1e-12)
    assert alone.expansions == reference.expansions


def test_bad_tunnel_parameters_are_refused():
    for change in ({"tunnel_slice": 0.0}, {"tunnel_radius": -0.1}, {"tunnel_yaw_bins": -1},
                   {"tunnel_patience": math.nan}, {"tunnel_share": 1.0}):
        params = PlannerParams()
        params.search = dataclasses.replace(params.search, **change)
        with pytest.raises(ValueError, match="tunnel"):
            params.validate()


def test_a_resumed_arastar_begins_the_next_pass_after_one_that_ended_at_its_deadline(world):
    """A slice that ends just after a pass: the next slice starts the next pass (without it,
    each slice would end the finished pass again and rescan OPEN, and never go on)."""
    planner = world[0]
    problem, _ = planner.prepare(dataclasses.replace(REQUEST, heuristic="dijkstra"))
    ara = compiled_search.CompiledSearch(problem, "dijkstra", 3.0, math.inf, 10**8)
    started = time.perf_counter()
    first = anytime_passes(ara, 3.0, 1.0, 0.1, 0.5, -math.inf, started)  # one pass, then stop
    assert first.stop_reason == "time_limit" and first.solutions and ara.pass_over
    ara.deadline = time.perf_counter()  # the slice is over as soon as the clock is read
    tunnel.resume(ara, 0.1, 0.5, started, ara.g_goal)
    assert float(ara.floats[1]) == pytest.approx(2.0)  # the schedule's next ε: 3 -> 2
    ara.deadline = time.perf_counter() + 30.0
    rest = tunnel.resume(ara, 0.1, 0.5, started, ara.g_goal)
    assert rest.stop_reason == "optimal" and float(ara.floats[1]) == 1.0


def test_arastar_and_tunnel_passes_in_short_turns_return_a_valid_plan(plan_checker, monkeypatch):
    """The production schedule with short turns (patience 0, 20 ms slices) on a 3 x 3 m map
    with a wall and a gap at the default lattice: passes run, the plan is valid, the costs
    fall, and the expansion cap holds."""
    grid = np.zeros((300, 300), np.int8)
    grid[:, 145:155] = 100
    grid[160:200, 145:155] = 0
    params = PlannerParams()
    params.search.tunnel_patience, params.search.tunnel_slice = 0.0, 0.02
    params.search.max_expansions = 300000
    planner = FootstepPlanner(params)
    planner.set_occupancy_grid(MapSource(grid, 0.01))
    passes = []
    mask = tunnel.tunnel_mask
    monkeypatch.setattr(tunnel, "tunnel_mask", lambda *args: passes.append(args) or mask(*args))
    result = planner.plan(PlanRequest((0.5, 1.05, 0.0), (0.5, 0.95, 0.0), (2.5, 1.0, 0.0),
                                      time_limit=30.0))
    plan_checker(result, params, grid, 0.01, (0.0, 0.0))
    assert passes and result.expansions <= params.search.max_expansions
    costs = [c for _, c, _ in result.solutions]
    assert costs == sorted(costs, reverse=True) and result.cost == costs[-1]
    times = [t for t, _, _ in result.solutions]
    assert times == sorted(times)
