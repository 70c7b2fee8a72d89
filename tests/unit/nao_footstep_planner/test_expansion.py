"""The fast successor generation against plain references: disc covers and row runs against
cell-by-cell tests, batched sweeps against per-step geometry, the compiled expansion against a
straightforward adaptive expansion, the Dijkstra heuristic's narrow-passage cost, and the
garbage collector pause of the search."""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest

from nao_footstep_planner.cell_cover import cells_free, row_prefix
from nao_footstep_planner.collision import FootstepChecker
from nao_footstep_planner.geometry import LEFT, RIGHT, convex_hull, convex_signed_distances
from nao_footstep_planner.heuristics import DistanceField
from nao_footstep_planner.lattice import Lattice
from nao_footstep_planner.params import CollisionParams, PlannerParams
from nao_footstep_planner.planner import FootstepPlanner, PlanRequest
from nao_footstep_planner.search import GOAL, anytime_search
from nao_footstep_planner.sweeps import hull_covers
from nao_footstep_planner.terrain import MapSource, Terrain2D

CELL = 0.01


def sole_margin_params() -> PlannerParams:
    """The defaults with a 1 cm sole margin instead of the 0.1 m body margin: these maps are
    drawn so that obstacles fall both inside and outside the footprints and sweeps."""
    return PlannerParams(collision=CollisionParams(margin=0.01))


@pytest.fixture(scope="module")
def lattice():
    return Lattice(sole_margin_params())


@pytest.fixture(scope="module")
def probe(lattice):
    terrain = Terrain2D(MapSource(np.zeros((1, 1), np.int8), 1.0), CELL)
    return FootstepChecker(terrain, lattice, lattice.params)


def landing_of(table, entry):
    dix, diy, b, _ = table.rows[entry]
    return dix * CELL, diy * CELL, b


def hull_cells(checker, table, entry) -> set[tuple[int, int]]:
    """Cells (col, row) whose centres lie within half a cell diagonal of the step's hull."""
    x, y, b = landing_of(table, entry)
    corners = np.vstack([checker.grown.corners(table.stance_offset, table.stance_side),
                         checker.grown.corners((x, y, checker.lattice.angle(b)),
                                               1 - table.stance_side)])
    hull = convex_hull(corners)
    ii, jj = np.meshgrid(np.arange(-40, 41), np.arange(-40, 41))
    centres = np.column_stack([ii.ravel(), jj.ravel()]) * CELL
    inside = convex_signed_distances(hull, centres) >= -CELL * math.sqrt(0.5) - 1e-12
    return set(zip(ii.ravel()[inside].tolist(), jj.ravel()[inside].tolist(), strict=True))


@pytest.mark.parametrize(("side", "b"), [(RIGHT, 0), (LEFT, 9), (RIGHT, 37)])
def test_hull_covers_hold_exactly_the_hull_cells(lattice, probe, side, b):
    table = lattice.table(side, b)
    entries = table.candidates()[::7]
    landings = [(x, y, lattice.angle(tb)) for x, y, tb in
                (landing_of(table, e) for e in entries)]
    covers = hull_covers(probe.grown, CELL, 0.05, table.stance_offset, side, landings)
    for entry, cover in zip(entries, covers, strict=True):
        exact = hull_cells(probe, table, entry)
        runs = {(c, r) for r, first, last in cover.runs.tolist() for c in range(first, last + 1)}
        assert runs == exact
        ec, er, radius = cover.enclosing
        assert max(math.hypot(c - ec, r - er) for c, r in exact) * CELL <= radius + 1e-12
        for c, r in exact:  # every cell lies in some tile disc
            assert any(math.hypot(c - tc, r - tr) * CELL <= rad + 1e-12
                       for tc, tr, rad, _ in cover.tiles.tolist())
        for tc, tr, _, depth in cover.tiles.tolist():  # cells nearer than depth are in the set
            near = {(c, r) for c in range(int(tc) - 25, int(tc) + 26)
                    for r in range(int(tr) - 25, int(tr) + 26)
                    if math.hypot(c - tc, r - tr) * CELL < depth}
            assert near <= exact


@pytest.mark.parametrize(("side", "b"), [(RIGHT, 0), (LEFT, 9), (RIGHT, 37)])
def test_sweep_covers_leave_out_exactly_the_two_footprints(lattice, probe, side, b):
    """A table's sweep covers hold the hull cells outside the stance's and the landing's
    footprints (which the search has found free before it tests a sweep), and every such
    cell lies in a tile disc; an empty rest is always free."""
    table = lattice.table(side, b)
    entries = table.candidates()
    probe.fill_covers(table, entries)
    stance = probe.footprint(table.stance_offset, side)
    stance_cells = set(zip(stance.cols.tolist(), stance.rows.tolist(), strict=True))
    sizes = []
    for entry in entries[::5]:
        x, y, tb = landing_of(table, entry)
        landing = probe.footprint((x, y, lattice.angle(tb)), 1 - side)
        landing_cells = set(zip(landing.cols.tolist(), landing.rows.tolist(), strict=True))
        expected = hull_cells(probe, table, entry) - stance_cells - landing_cells
        cover = table.covers[entry]
        got = {(c, r) for r, first, last in cover.runs.tolist() for c in range(first, last + 1)}
        assert got == expected
        sizes.append(len(got))
        ec, er, radius = cover.enclosing
        if not got:
            assert radius < 0
            continue
        assert max(math.hypot(c - ec, r - er) for c, r in got) * CELL <= radius + 1e-12
        for c, r in got:
            assert any(math.hypot(c - tc, r - tr) * CELL <= rad + 1e-12
                       for tc, tr, rad, _ in cover.tiles.tolist())
    assert max(sizes) > 0


def test_cells_free_equals_the_cell_by_cell_test(lattice, probe):
    rng = np.random.default_rng(3)
    grid = (rng.random((160, 160)) < 0.004).astype(np.int8) * 100  # scattered single cells
    terrain = Terrain2D(MapSource(grid, CELL), CELL)
    distance = terrain.distance.ravel().tolist()
    prefix = row_prefix(terrain.blocked)
    table = lattice.table(RIGHT, 5)
    entries = table.candidates()[:40]
    probe.fill_covers(table, entries)
    width = terrain.shape[1]
    outcomes = set()
    for entry in entries:
        cover = table.covers[entry]
        flat = cover.flat(width)
        cells = [(c, r) for r, first, last in cover.runs.tolist() for c in range(first, last + 1)]
        for ix, iy in rng.integers(60, 196, size=(25, 2)).tolist():
            expected = not any(terrain.blocked[iy + r, ix + c] for c, r in cells)
            assert cells_free(distance, prefix, iy * width + ix, flat) == expected
            outcomes.add(expected)
    assert outcomes == {True, False}


def blocked_near(terrain, ix: int, iy: int, polygon: np.ndarray) -> bool:
    """Whether a blocked cell's centre lies within half a cell diagonal of ``polygon`` (m,
    relative to the centre of cell (ix, iy)), cell by cell."""
    ii, jj = np.meshgrid(np.arange(-40, 41), np.arange(-40, 41))
    centres = np.column_stack([ii.ravel(), jj.ravel()]) * CELL
    near = convex_signed_distances(polygon, centres) >= -CELL * math.sqrt(0.5) - 1e-12
    return bool(terrain.blocked[iy + jj.ravel()[near], ix + ii.ravel()[near]].any())


def test_continuous_pose_checks_equal_the_cell_by_cell_test(lattice):
    """The start and goal checks (continuous poses) answer from the distance map where it
    shows the sole or the sweep clear, and scan their cells otherwise: both ways give the
    cell-by-cell answer."""
    rng = np.random.default_rng(11)
    grid = (rng.random((200, 200)) < 0.0008).astype(np.int8) * 100
    terrain = Terrain2D(MapSource(grid, CELL), CELL)
    checker = FootstepChecker(terrain, lattice, lattice.params)
    quick, outcomes = 0, set()
    for _ in range(300):
        x, y = rng.uniform(0.3, 1.7, size=2)
        theta = rng.uniform(-math.pi, math.pi)
        side = int(rng.integers(2))
        ix, iy = terrain.index(x, y)
        cx, cy = terrain.centre(ix, iy)
        local = (x - cx, y - cy, theta)
        sole = checker.grown.corners(local, side)
        quick += checker._clear(ix, iy, sole)
        expected = not blocked_near(terrain, ix, iy, sole)
        assert (checker.landing_pose((x, y, theta), side)[0] is not None) == expected
        outcomes.add(expected)
        # a sweep to a landing beside the stance sole, turned a little
        c, s = math.cos(theta), math.sin(theta)
        dx, dy = rng.uniform(-0.04, 0.08), (1 if side == 0 else -1) * rng.uniform(0.1, 0.15)
        landing = (x + c * dx - s * dy, y + s * dx + c * dy, theta + rng.uniform(-0.15, 0.15))
        hull = convex_hull(np.vstack([sole, checker.grown.corners(
            (landing[0] - cx, landing[1] - cy, landing[2]), 1 - side)]))
        free = not blocked_near(terrain, ix, iy, hull)
        assert checker.transition_poses((x, y, theta), side, 0.0, landing) == free
        outcomes.add(("sweep", free))
    assert outcomes == {True, False, ("sweep", True), ("sweep", False)}
    assert 30 < quick < 270  # both ways were taken


def test_batched_sweeps_equal_the_geometry_of_single_steps(lattice, probe):
    """Sweeps (height maps) computed for a whole table at once: the hull cells without the
    cells under the exact soles, with the IHM clearance, as the definition says."""
    table = lattice.table(LEFT, 20)
    entries = table.candidates()[::11]
    sweeps = probe.table_sweeps(table, entries)
    tp = lattice.params.terrain
    for entry, sweep in zip(entries, sweeps, strict=True):
        x, y, b = landing_of(table, entry)
        landing = (x, y, lattice.angle(b))
        stance_sole = probe.exact.corners(table.stance_offset, LEFT)
        landing_sole = probe.exact.corners(landing, RIGHT)
        expected = {(c, r) for c, r in hull_cells(probe, table, entry)
                    if convex_signed_distances(stance_sole, np.array([[c * CELL, r * CELL]]))[0] < 0
                    and convex_signed_distances(landing_sole,
                                                np.array([[c * CELL, r * CELL]]))[0] < 0}
        got = list(zip(sweep.cols.tolist(), sweep.rows.tolist(), strict=True))
        assert set(got) == expected and len(got) == len(expected)
        centres = np.array(got, float) * CELL
        outside = -convex_signed_distances(landing_sole, centres)  # > 0 outside the sole
        assert np.all(sweep.clearance <= tp.swing_height + 1e-12)
        # the clearance grows with the distance to the landing sole, up to the swing height
        assert np.all(sweep.clearance >= np.minimum(tp.swing_height,
                                                    tp.ihm_slope * outside) - 1e-9)


def reference_successors(problem, key: int) -> set[int]:
    """Adaptive expansion written plainly: per action, the nominal entry or the first viable
    alternative; viable = landing footprint and hull cell-by-cell free."""
    lattice, checker = problem.lattice, problem.checker
    ix, iy, b, side = problem.unpack(key)
    table = lattice.table(side, b)
    blocked = checker.terrain.blocked
    out = set()
    for i, nominal in enumerate(table.nominal):
        for entry in [nominal] + table.alternatives[i]:
            dix, diy, tb, _ = table.rows[entry]
            foot = checker.footprint((0.0, 0.0, lattice.angle(tb)), 1 - side)
            if blocked[iy + diy + foot.rows, ix + dix + foot.cols].any():
                continue
            if any(blocked[iy + r, ix + c] for c, r in hull_cells(checker, table, entry)):
                continue
            out.add(problem.key(ix + dix, iy + diy, tb, 1 - side))
            break
    return out


def test_compiled_expansion_equals_the_plain_adaptive_expansion():
    grid = np.zeros((150, 150), np.int8)
    grid[40:110, 70:74] = 100  # a thin wall
    grid[20:35, 20:50] = 100
    rng = np.random.default_rng(5)
    grid[rng.random(grid.shape) < 0.002] = 100
    grid[55:85, 15:45] = grid[55:85, 105:135] = 0  # free start and goal
    planner = FootstepPlanner(sole_margin_params())
    planner.set_occupancy_grid(MapSource(grid, CELL))
    problem, _ = planner.prepare(PlanRequest((0.3, 0.75, 0.0), (0.3, 0.65, 0.0),
                                             (1.2, 0.7, 0.0), heuristic="euclidean"))
    pad = problem.terrain.pad
    checked = differing_from_nominal = 0
    for ix, iy in rng.integers(pad + 30, pad + 120, size=(40, 2)).tolist():
        for b, side in ((int(rng.integers(64)), LEFT), (int(rng.integers(64)), RIGHT)):
            key = problem.key(ix, iy, b, side)
            if problem.checker.landing(ix, iy, b, side, key) is None:
                continue  # not a state the search could reach
            fast = {k for k, _, _ in problem.expand(key) if k != GOAL}
            assert fast == reference_successors(problem, key)
            checked += 1
            differing_from_nominal += len(fast) < 12
    assert checked > 40 and differing_from_nominal > 3  # collisions and fall-backs were hit


def test_dijkstra_field_goes_around_passages_narrower_than_the_robot():
    grid = np.zeros((200, 300), np.int8)
    grid[:, 148:152] = 100  # a wall across the map at x = 1.5 m ...
    grid[92:104, 148:152] = 0  # ... with a 12 cm slit (one sole fits) on the straight line ...
    grid[140:175, 148:152] = 0  # ... and a 35 cm door 0.6 m to the side
    terrain = Terrain2D(MapSource(grid, CELL), CELL)
    start, goal = (0.5, 0.98), (2.5, 0.98, 0.0)
    free = DistanceField(terrain, goal, 0.05, 0.049, 0.04)
    careful = DistanceField(terrain, goal, 0.05, 0.049, 0.04, body=0.11, narrow_penalty=10.0)
    assert free.distance(*start) == pytest.approx(2.0, abs=0.15)  # straight through the slit
    door = 2 * math.hypot(1.0, 0.6)  # via the door
    assert careful.distance(*start) == pytest.approx(door, rel=0.08)


class Probe:
    """A three-state chain that records whether the garbage collector ran during expand."""

    def __init__(self) -> None:
        self.gc_enabled: list[bool] = []

    def heuristic(self, key: int) -> float:
        return 0.0

    def expand(self, key: int):
        self.gc_enabled.append(gc.isenabled())
        return [(GOAL, 1.0, 0.0)] if key == 1 else [(key + 1, 1.0, 0.0)]


def test_search_pauses_the_garbage_collector_and_restores_it():
    probe = Probe()
    assert gc.isenabled()
    result = anytime_search(probe, [0])
    assert result.solution.cost == 2.0 and probe.gc_enabled == [False, False]
    assert gc.isenabled()
