"""Reachability map and lattice tables, and the inverse height map of a step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_footstep_planner.collision import FootstepChecker
from nao_footstep_planner.geometry import LEFT, RIGHT
from nao_footstep_planner.lattice import Lattice
from nao_footstep_planner.params import PlannerParams
from nao_footstep_planner.reachability import Reachability
from nao_footstep_planner.terrain import MapSource, TerrainHeight


def feet_overlap_by_sampling(step, params: PlannerParams) -> bool:
    """Sample the left sole at ``step`` (relative to the right stance sole) on a 2 mm grid and
    test the samples against the right sole rectangle."""
    f = params.foot
    u, v = np.meshgrid(np.arange(f.x_back, f.x_front, 0.002),
                       np.arange(-f.y_inner, f.y_outer, 0.002))
    c, s = math.cos(step[2]), math.sin(step[2])
    x = step[0] + c * u.ravel() - s * v.ravel()
    y = step[1] + s * u.ravel() + c * v.ravel()
    inside = (x >= f.x_back) & (x <= f.x_front) & (y >= -f.y_outer) & (y <= f.y_inner)
    return bool(inside.any())


def test_every_table_step_is_feasible_and_every_action_is_represented():
    params = PlannerParams()
    lattice = Lattice(params)
    rp = params.reachability
    for b in (0, 5, 16, 37):
        table = lattice.table(RIGHT, b)  # left foot swings
        assert len(table) > 100
        for dx, dy, dt in table.steps:
            assert rp.theta_min - 1e-9 <= dt <= rp.theta_max + 1e-9
            assert min(rp.polygon_y) - 1e-9 <= dy <= max(rp.polygon_y) + 1e-9
            assert min(rp.polygon_x) - 1e-9 <= dx <= max(rp.polygon_x) + 1e-9
        picks = np.random.default_rng(b).choice(len(table), 40, replace=False)
        for k in picks:
            assert not feet_overlap_by_sampling(table.steps[k], params)
    table = lattice.table(RIGHT, 0)
    actions = np.asarray(params.actions.steps).reshape(-1, 3)
    for action, entry in zip(actions, table.nominal, strict=True):
        assert np.hypot(*(table.steps[entry][:2] - action[:2])) <= 0.0151  # within a cell
        turn = np.clip(action[2], rp.theta_min, rp.theta_max)  # (0.01, 0.13, -0.5): -0.15
        assert abs(table.steps[entry][2] - turn) <= lattice.bin_width


def test_tables_of_the_two_feet_are_mirror_images():
    lattice = Lattice(PlannerParams())
    left_swing = lattice.table(RIGHT, 0)
    right_swing = lattice.table(LEFT, 0)
    mirrored = {(round(x, 9), round(-y, 9), round(-t, 9)) for x, y, t in right_swing.steps}
    assert mirrored == {(round(x, 9), round(y, 9), round(t, 9)) for x, y, t in left_swing.steps}


def test_inverse_height_map_of_a_step():
    params = PlannerParams()
    lattice = Lattice(params)
    terrain = TerrainHeight(MapSource(np.zeros((50, 50), np.float32), 0.01), lattice.cell)
    checker = FootstepChecker(terrain, lattice, params)
    sweep = checker.sweep((0.0, 0.0, 0.0), RIGHT, (0.08, 0.09, 0.0))
    assert len(sweep.clearance) > 50
    tp = params.terrain
    assert sweep.clearance.max() == pytest.approx(tp.swing_height)
    assert sweep.clearance.min() < 0.02  # the swing comes down next to the landing sole
    # a 2 cm bar under the middle of the hull is in the way of this short step; 1 mm is not
    ix = iy = 25
    base = terrain.heights.copy()
    mid = (sweep.rows == 0) & (sweep.cols == 0)
    assert not mid.any()  # the stance sole's own cells are not part of the sweep
    terrain.heights[iy + sweep.rows, ix + sweep.cols] = 0.001
    assert checker.transition_ok(ix, iy, 0.0, sweep)
    terrain.heights[:] = base
    terrain.heights[iy + sweep.rows, ix + sweep.cols] = 0.02
    checker._hmax = None
    assert not checker.transition_ok(ix, iy, 0.0, sweep)


def test_excess_measures_how_far_a_step_is_outside_the_step_range():
    params = PlannerParams()
    reach = Reachability(params.reachability, params.foot)
    assert reach.excess((0.0, 0.1, 0.0), LEFT) == (0.0, 0.0)  # standing: inside
    assert reach.excess((0.0, -0.1, 0.0), RIGHT) == (0.0, 0.0)  # the mirror image
    # 0.1 m ahead at 0.1 m width: beyond the edge from (0.08, 0.09) to (0.07, 0.12)
    (dx_out, yaw_out) = reach.excess((0.1, 0.1, 0.0), LEFT)
    edge = np.array([0.07 - 0.08, 0.12 - 0.09])
    normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)  # outward
    assert dx_out == pytest.approx(float(np.dot([0.1 - 0.08, 0.1 - 0.09], normal)))
    assert yaw_out == 0.0
    assert reach.excess((0.1, -0.1, 0.0), RIGHT) == pytest.approx((dx_out, 0.0))
    # turning: beyond theta_max outward, beyond theta_min inward (signs mirror for the right)
    assert reach.excess((0.0, 0.1, reach.theta_max + 0.2), LEFT)[1] == pytest.approx(0.2)
    assert reach.excess((0.0, -0.1, -(reach.theta_max + 0.2)), RIGHT)[1] == pytest.approx(0.2)
    assert reach.excess((0.0, 0.1, reach.theta_min - 0.1), LEFT)[1] == pytest.approx(0.1)
