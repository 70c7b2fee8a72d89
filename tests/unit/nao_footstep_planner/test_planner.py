"""Footstep planning acceptance on synthetic maps: maximal forward steps on an empty map, a
wall with a gap, stepping over a low bar with the height map (vs. the 2D planner), and bad
requests answered with reasons. Every returned plan goes through an independent checker."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from nao_footstep_planner.params import (
    NAO_ACTIONS,
    ActionParams,
    CollisionParams,
    LatticeParams,
    PlannerParams,
)
from nao_footstep_planner.planner import FootstepPlanner, PlanRequest
from nao_footstep_planner.terrain import MapSource

START_L, START_R = (0.0, 0.05, 0.0), (0.0, -0.05, 0.0)


def empty_planner(params: PlannerParams | None = None):
    planner = FootstepPlanner(params)
    grid = np.zeros((200, 400), np.int8)
    planner.set_occupancy_grid(MapSource(grid, 0.01, (-0.5, -1.0, 0.0)))
    return planner, grid


def test_straight_plan_uses_the_maximal_forward_step(plan_checker):
    planner, grid = empty_planner()
    result = planner.plan(PlanRequest(START_L, START_R, (2.0, 0.0, 0.0),
                                      planner="weighted_astar"))
    plan_checker(result, planner.params, grid, 0.01, (-0.5, -1.0))
    max_x = max(planner.params.reachability.polygon_x)
    forward = [s for s in result.steps[1:-2]]
    feet = {0: result.start_left, 1: result.start_right}
    advances = []
    for step in result.steps:
        advances.append(step.x - feet[1 - step.side].x)
        feet[step.side] = step
    # all steps but the first and the two final (goal-aligning) ones are maximal forward steps
    assert forward and all(abs(a - max_x) < 1e-9 for a in advances[1:-2]), advances
    assert len(result.steps) <= math.ceil(2.0 / max_x) + 3
    last_two = result.steps[-2:]
    centre = (0.5 * (last_two[0].x + last_two[1].x), 0.5 * (last_two[0].y + last_two[1].y))
    assert math.hypot(centre[0] - 2.0, centre[1]) < 1e-9
    assert result.cost > 0 and result.epsilon >= 1.0 and result.expansions > 0
    assert result.planning_time > 0 and result.planner == "weighted_astar"


def wall_with_gap() -> tuple[np.ndarray, tuple[float, float]]:
    grid = np.zeros((300, 300), np.int8)  # 3 x 3 m at 1 cm, origin (0, 0)
    grid[:, 145:155] = 100  # wall at x in [1.45, 1.55]
    grid[160:200, 145:155] = 0  # gap y in [1.6, 2.0]
    return grid, (0.0, 0.0)


def test_plan_goes_through_the_gap(plan_checker):
    grid, origin = wall_with_gap()
    planner = FootstepPlanner()
    planner.set_occupancy_grid(MapSource(grid, 0.01, (*origin, 0.0)))
    result = planner.plan(PlanRequest((0.5, 1.05, 0.0), (0.5, 0.95, 0.0), (2.5, 1.0, 0.0),
                                      planner="weighted_astar", heuristic="dijkstra",
                                      time_limit=20.0))
    plan_checker(result, planner.params, grid, 0.01, origin)
    in_wall_band = [s for s in result.steps if 1.4 < s.x < 1.6]  # soles overlapping x = 1.5
    assert in_wall_band and all(1.55 < s.y < 2.05 for s in in_wall_band), in_wall_band
    assert result.steps[-1].x > 2.4


def corridor_with_bar(bar_height: float) -> tuple[np.ndarray, float]:
    """1.3 x 0.6 m corridor (2 cm cells): 0.3 m walls along y = 0 and 0.6, a 2 cm wide bar of
    ``bar_height`` across it at x = 0.65 m."""
    heights = np.zeros((30, 65), np.float32)
    heights[0, :] = heights[-1, :] = 0.3
    heights[:, 32] = bar_height  # x in [0.64, 0.66]
    return heights, 0.02


def long_step_params(**lattice) -> PlannerParams:
    """A long-legged variant: steps up to 0.22 m forward (the NAO's 0.08 m can not clear any
    bar: its swing foot never gets past the stance toe), on a coarse lattice."""
    params = PlannerParams()
    params.lattice = LatticeParams(**({"cell_size": 0.02, "angle_bins": 16} | lattice))
    params.reachability = dataclasses.replace(
        params.reachability, polygon_x=(-0.04, 0.22, 0.22, 0.0, -0.04),
        polygon_y=(0.09, 0.09, 0.12, 0.16, 0.13), theta_min=-0.4, theta_max=0.4)
    params.actions = ActionParams(steps=(0.2, 0.1, 0.0, 0.1, 0.1, 0.0, 0.0, 0.1, 0.0,
                                         0.0, 0.14, 0.0, 0.0, 0.1, 0.4, 0.0, 0.1, -0.4))
    params.search = dataclasses.replace(params.search, heuristic="euclidean_step")
    params.collision = CollisionParams(margin=0.01)  # the 0.6 m corridor: a sole margin only
    return params


def bar_request() -> PlanRequest:
    return PlanRequest((0.2, 0.35, 0.0), (0.2, 0.25, 0.0), (1.1, 0.3, 0.0),
                       planner="weighted_astar", initial_epsilon=2.0, time_limit=60.0)


def test_height_map_planner_steps_over_a_low_bar_the_2d_planner_can_not_pass(plan_checker):
    heights, res = corridor_with_bar(0.02)
    params = long_step_params()
    planner = FootstepPlanner(params)
    planner.set_height_map(MapSource(heights, res))
    over = planner.plan(dataclasses.replace(bar_request(), terrain="height_map"))
    assert over.success, over.message
    plan_checker(over, params)  # step range; soles checked against the heights below
    for step in over.steps:
        cells = sole_cells(step, params, res)
        assert np.all(heights[cells[:, 1], cells[:, 0]] == 0.0), f"{step} stands on the bar"
    xs = [s.x for s in over.steps]
    assert min(xs) < 0.6 and max(xs) > 0.7  # it got across
    # the 2D planner (bar = obstacle of unknown height) must go around; there is no way around
    occupancy = np.where(heights > 0.0, 100, 0).astype(np.int8)
    planner.set_occupancy_grid(MapSource(occupancy, res))
    flat = planner.plan(dataclasses.replace(bar_request(), terrain="2d"))
    assert not flat.success and "no path" in flat.message, flat.message


def sole_cells(step, params, res) -> np.ndarray:
    f = params.foot
    y0, y1 = (-f.y_inner, f.y_outer) if step.side == 0 else (-f.y_outer, f.y_inner)
    inner = 1e-6  # touching a cell's border is not standing on it
    u, v = np.meshgrid(np.linspace(f.x_back + inner, f.x_front - inner, 80),
                       np.linspace(y0 + inner, y1 - inner, 50))
    c, s = math.cos(step.theta), math.sin(step.theta)
    x = step.x + c * u.ravel() - s * v.ravel()
    y = step.y + s * u.ravel() + c * v.ravel()
    return np.unique(np.column_stack([np.floor(x / res), np.floor(y / res)]).astype(int), axis=0)


@pytest.mark.parametrize("rise", [0.02, 0.025])
def test_height_map_planner_steps_up_onto_a_platform(plan_checker, rise):
    """A platform ``rise`` high from x = 0.64 m (2 cm cells): within step_up (2.5 cm, a float32
    map's 0.02500000037 included), the feet climb it. The swing comes down onto the landing
    sole's own height: the platform around the landing sole does not block the step."""
    heights, res = corridor_with_bar(0.0)
    heights[1:-1, 32:] = rise
    params = long_step_params()
    planner = FootstepPlanner(params)
    planner.set_height_map(MapSource(heights, res))
    result = planner.plan(dataclasses.replace(bar_request(), terrain="height_map"))
    assert result.success, result.message
    plan_checker(result, params)
    last = {step.side: step for step in result.steps}
    assert all(step.x > 0.7 for step in last.values())  # both feet on the platform
    for step in result.steps:  # every sole flat on one level: the floor or the platform
        under = heights[tuple(sole_cells(step, params, res)[:, ::-1].T)]
        assert np.ptp(under) == 0.0, f"{step} straddles the platform's edge"
    # one step higher than step_up is refused
    heights[1:-1, 32:] = 0.03
    planner.set_height_map(MapSource(heights, res))
    high = planner.plan(dataclasses.replace(bar_request(), terrain="height_map"))
    assert not high.success


def test_height_map_footprint_holds_every_cell_the_sole_overlaps():
    planner = FootstepPlanner()
    planner.set_height_map(MapSource(np.zeros((100, 100), np.float32), 0.01))
    checker = planner.checkers["height_map"]
    rng = np.random.default_rng(2)
    for trial in range(60):
        pose = (*rng.uniform(-0.005, 0.005, 2), rng.uniform(-math.pi, math.pi))
        side = trial % 2
        footprint = checker.footprint(pose, side)
        cells = set(zip(footprint.cols.tolist(), footprint.rows.tolist(), strict=True))
        a, b, _, d = checker.exact.corners(pose, side)
        u = rng.uniform(0.0, 1.0, (20000, 2))
        inside = a + u[:, :1] * (b - a) + u[:, 1:] * (d - a)  # points of the sole
        touched = set(map(tuple, np.round(inside / 0.01).astype(int).tolist()))
        assert touched <= cells, (pose, side, touched - cells)


def test_nao_steps_can_not_clear_a_bar_across_the_corridor():
    """A documented limit: with the NAO step range (0.08 m forward) a foot can not get past
    the other foot's toe, so no plan crosses a bar that spans the corridor."""
    heights, res = corridor_with_bar(0.01)
    params = long_step_params()
    params.reachability = PlannerParams().reachability
    params.actions = ActionParams(steps=NAO_ACTIONS)
    planner = FootstepPlanner(params)
    planner.set_height_map(MapSource(heights, res))
    result = planner.plan(dataclasses.replace(bar_request(), terrain="height_map"))
    assert not result.success and "no path" in result.message


@pytest.mark.parametrize(("change", "reason"), [
    ({"goal": (math.nan, 0.0, 0.0)}, "goal pose is not finite"),
    ({"start_left": (0.0, math.inf, 0.0)}, "start_left pose is not finite"),
    ({"planner": "dstar"}, "unknown planner 'dstar'"),
    ({"initial_epsilon": 0.5}, "initial_epsilon must be >= 1"),
    ({"goal": (9.0, 0.0, 0.0)}, "goal left foot at (9.000, 0.050) is outside the map"),
    ({"start_left": (-0.6, 0.05, 0.0), "start_right": (-0.6, -0.05, 0.0)},
     "start left foot at (-0.600, 0.050) is outside the map"),
    ({"goal": (1.0, 0.5, 0.0)}, "goal left foot at (1.000, 0.550) is in collision"),
    ({"start_right": (0.0, 0.05, 0.0)}, "start soles overlap"),
    ({"start_left": (0.0, -0.03, 0.0), "start_right": (0.0, 0.03, 0.0)},
     "the left sole is right of the right one (start_left and start_right swapped?)"),
    ({"goal": (2.0, 0.0, 0.0), "time_limit": 1e-6, "planner": "astar",
      "heuristic": "euclidean"},  # a limit the set-up alone uses up, on any host
     "no plan found within the time limit"),
])
def test_bad_requests_name_the_reason(change, reason):
    planner, grid = empty_planner()
    grid[140:170, 140:170] = 100  # a block around (1.0, 0.55)
    planner.set_occupancy_grid(MapSource(grid, 0.01, (-0.5, -1.0, 0.0)))
    request = dataclasses.replace(PlanRequest(START_L, START_R, (1.0, 0.0, 0.0),
                                              planner="weighted_astar"), **change)
    result = planner.plan(request)
    assert not result.success
    assert reason in result.message, result.message


def test_no_map_and_enclosed_goal():
    planner = FootstepPlanner()
    result = planner.plan(PlanRequest(START_L, START_R, (1.0, 0.0, 0.0)))
    assert not result.success and "no map received yet" in result.message
    grid = np.zeros((70, 70), np.int8)  # 0.7 x 0.7 m
    grid[35:70, 35:70] = 100
    grid[40:65, 40:65] = 0  # a free room inside a closed box
    params = PlannerParams(lattice=LatticeParams(cell_size=0.02, angle_bins=16),
                           collision=CollisionParams(margin=0.01))  # a sole margin in the room
    planner = FootstepPlanner(params)
    planner.set_occupancy_grid(MapSource(grid, 0.01))
    result = planner.plan(PlanRequest((0.15, 0.2, 0.0), (0.15, 0.1, 0.0), (0.52, 0.52, 0.0),
                                      planner="astar", heuristic="euclidean_step",
                                      time_limit=60.0))
    assert not result.success and "no path" in result.message, result.message


def test_rotated_map_origin(plan_checker):
    """A map whose origin is rotated: the plan is in the map frame, and reaches the goal."""
    planner = FootstepPlanner()
    yaw = 0.5
    grid = np.zeros((150, 250), np.int8)
    planner.set_occupancy_grid(MapSource(grid, 0.01, (0.0, 0.0, yaw)))
    c, s = math.cos(yaw), math.sin(yaw)

    def at(u, v, t=0.0):
        return c * u - s * v, s * u + c * v, yaw + t

    result = planner.plan(PlanRequest(at(0.4, 0.8), at(0.4, 0.7), at(1.6, 0.75),
                                      planner="weighted_astar"))
    assert result.success, result.message
    last = result.steps[-2:]
    centre = (0.5 * (last[0].x + last[1].x), 0.5 * (last[0].y + last[1].y))
    goal = at(1.6, 0.75)
    assert math.hypot(centre[0] - goal[0], centre[1] - goal[1]) < 1e-6
    assert abs(math.remainder(last[0].theta - yaw, 2 * math.pi)) < 1e-6


def test_a_wall_thinner_than_a_lattice_cell_on_a_finer_map_is_kept():
    """A 5 mm map with a one-cell (5 mm) wall across it: the 1 cm lattice must not sample it
    away (each lattice cell is blocked if any map cell under it is)."""
    grid = np.zeros((400, 600), np.int8)  # 3 x 2 m at 5 mm
    grid[:, 300] = 100  # x in [1.5, 1.505]
    planner = FootstepPlanner()
    planner.set_occupancy_grid(MapSource(grid, 0.005))
    result = planner.plan(PlanRequest((0.5, 1.05, 0.0), (0.5, 0.95, 0.0), (2.5, 1.0, 0.0),
                                      planner="weighted_astar", time_limit=20.0))
    assert not result.success and "no path" in result.message, result.message
    # nothing expanded: said as such (it read "all 0 states reachable ... were expanded")
    assert result.expansions == 0 and "walled off" in result.message, result.message
    grid[160:240, 300] = 0  # a 0.4 m gap: now a plan exists, and it uses the gap
    planner.set_occupancy_grid(MapSource(grid, 0.005))
    result = planner.plan(PlanRequest((0.5, 1.05, 0.0), (0.5, 0.95, 0.0), (2.5, 1.0, 0.0),
                                      planner="weighted_astar", time_limit=20.0))
    assert result.success, result.message
    near_wall = [s for s in result.steps if abs(s.x - 1.5) < 0.1]
    assert near_wall and all(0.8 < s.y < 1.2 for s in near_wall), near_wall


@pytest.mark.parametrize(("start_left", "start_right"), [
    ((0.0, 0.6, 0.0), (0.0, -0.6, 0.0)),  # feet 1.2 m apart
    ((0.0, 0.05, 0.0), (0.0, -0.05, math.pi)),  # right foot turned around
    ((0.3, 0.05, 0.0), (0.0, -0.05, 0.0)),  # left foot 0.3 m ahead
])
def test_a_start_that_is_not_a_stance_is_refused(start_left, start_right):
    planner, _ = empty_planner()
    result = planner.plan(PlanRequest(start_left, start_right, (1.0, 0.0, 0.0),
                                      planner="weighted_astar"))
    assert not result.success and "start feet are not a stance" in result.message, \
        result.message


def test_a_start_slightly_off_the_step_range_is_planned_from():
    """Measured feet are not lattice steps: the left foot 0.1 m ahead (2.2 cm beyond the
    step range's 0.08 m at that width) and turned out by 0.3 rad."""
    planner, _ = empty_planner()
    result = planner.plan(PlanRequest((0.1, 0.05, 0.3), (0.0, -0.05, 0.0), (1.0, 0.0, 0.0),
                                      planner="weighted_astar"))
    assert result.success, result.message


def test_a_large_collision_margin_near_the_map_edge_is_a_clear_answer():
    """The blocked border grows with the margin (it was 48 cells whatever the margin)."""
    params = PlannerParams(collision=CollisionParams(margin=0.6))
    planner = FootstepPlanner(params)
    planner.set_occupancy_grid(MapSource(np.zeros((300, 300), np.int8), 0.01))
    result = planner.plan(PlanRequest((1.5, 2.95, 0.0), (1.5, 2.85, 0.0), (1.5, 1.5, 0.0),
                                      planner="weighted_astar"))
    assert not result.success and "is in collision" in result.message, result.message


def test_outside_a_rotated_map_names_its_bounding_box():
    planner = FootstepPlanner()
    planner.set_occupancy_grid(MapSource(np.zeros((300, 200), np.int8), 0.01,
                                         (0.0, 0.0, math.pi / 2)))
    result = planner.plan(PlanRequest((-1.0, 1.05, 0.0), (-1.0, 0.95, 0.0), (-1.0, 9.0, 0.0),
                                      planner="weighted_astar"))
    assert not result.success
    assert "is outside the map [-3.00, 0.00] x [0.00, 2.00]" in result.message, result.message


def test_more_actions_than_the_compiled_search_holds_are_refused():
    steps = [0.0, 0.1, 0.0] * 65  # 65 actions: the kernel keeps 64 successors per expansion
    with pytest.raises(ValueError, match="at most 64"):
        PlannerParams(actions=ActionParams(steps=tuple(steps))).validate()
    PlannerParams(actions=ActionParams(steps=tuple(steps[:64 * 3]))).validate()


def test_a_map_beyond_the_cell_budget_is_refused_and_the_old_map_stays():
    planner, _ = empty_planner(PlannerParams(lattice=LatticeParams(max_cells=200_000)))
    kept = planner.terrains["2d"]
    with pytest.raises(ValueError, match="lattice.max_cells"):
        planner.set_occupancy_grid(MapSource(np.zeros((100, 100), np.int8), 0.05))  # 5 x 5 m
    assert planner.terrains["2d"] is kept
    assert planner.plan(PlanRequest(START_L, START_R, (0.8, 0.0, 0.0))).success


def test_a_map_that_fails_while_it_is_set_leaves_the_old_one(monkeypatch):
    planner, _ = empty_planner()
    kept = (planner.terrains["2d"], planner.checkers["2d"], planner.expanders["2d"])

    def fail(kind):
        raise MemoryError("no room")
    monkeypatch.setattr(planner, "_prepare_map", fail)
    with pytest.raises(MemoryError):
        planner.set_occupancy_grid(MapSource(np.zeros((300, 300), np.int8), 0.01))
    assert (planner.terrains["2d"], planner.checkers["2d"], planner.expanders["2d"]) == kept
    monkeypatch.undo()
    assert planner.plan(PlanRequest(START_L, START_R, (0.8, 0.0, 0.0))).success  # still usable


def test_maps_of_new_widths_replace_the_compiled_tables_of_the_old_width():
    planner, _ = empty_planner()
    for cols in (300, 350, 400):
        planner.set_occupancy_grid(MapSource(np.zeros((200, cols), np.int8), 0.01,
                                             (-0.5, -1.0, 0.0)))
    widths = [width for width, kind in planner.lattice.compiled if kind == "2d"]
    assert widths == [planner.expanders["2d"].width]  # a growing map does not pile them up
    assert planner.plan(PlanRequest(START_L, START_R, (1.0, 0.0, 0.0))).success
