"""The footstep planner: request validation, the lattice search problem, and plans.

:class:`FootstepPlanner` holds the lattice (tables reused across requests) and the latest maps;
:meth:`FootstepPlanner.plan` validates a :class:`PlanRequest` and answers with a
:class:`PlanResult` whose ``message`` names the reason of any failure (it never raises for bad
input). Poses of requests and results are in the map's frame; the search runs in the map's grid
frame (:mod:`nao_footstep_planner.terrain`).
"""

from __future__ import annotations

import gc
import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from nao_footstep_planner import compiled_search, geodesic, precompile, tunnel
from nao_footstep_planner.collision import FootstepChecker
from nao_footstep_planner.expansion import CompiledTable, Expander
from nao_footstep_planner.geometry import (
    LEFT,
    RIGHT,
    compose,
    rectangles_apart,
    relative_pose,
    wrap,
)
from nao_footstep_planner.heuristics import Heuristic, coarse_graph, make_heuristic
from nao_footstep_planner.lattice import Lattice
from nao_footstep_planner.params import HEURISTICS, PLANNERS, PlannerParams
from nao_footstep_planner.search import GOAL, SearchResult, anytime_search, gc_paused
from nao_footstep_planner.terrain import PAD, MapSource, Terrain2D, TerrainHeight, lattice_size

Pose = tuple[float, float, float]
COMPILED_HEURISTICS = ("euclidean", "euclidean_step", "geodesic", "dijkstra")
ADMISSIBLE_HEURISTICS = ("euclidean", "euclidean_step", "geodesic")
START_KEYS = {LEFT: -2, RIGHT: -3}  # start state: the given foot is the stance foot
SIDE_NAMES = {LEFT: "left", RIGHT: "right"}


@dataclass(frozen=True)
class FootPose:
    """A sole pose: ``side`` (LEFT/RIGHT), x, y [m], yaw θ [rad], height z [m]."""

    side: int
    x: float
    y: float
    theta: float
    z: float = 0.0

    @property
    def pose(self) -> Pose:
        return self.x, self.y, self.theta


@dataclass(frozen=True)
class PlanRequest:
    """Start soles and goal (feet centre: midpoint of the soles, yaw of the feet), map frame."""

    start_left: Pose
    start_right: Pose
    goal: Pose
    planner: str = ""  # "" = params.search.planner
    time_limit: float = 0.0  # s; <= 0 = params.search.time_limit
    initial_epsilon: float = 0.0  # <= 0 = params.search.initial_epsilon
    heuristic: str = ""  # "" = params.search.heuristic
    terrain: str = ""  # "" = params.collision.terrain
    record_expanded: bool = False


@dataclass
class PlanResult:
    success: bool
    message: str = ""
    steps: list[FootPose] = field(default_factory=list)  # map frame, in execution order
    start_left: FootPose | None = None
    start_right: FootPose | None = None
    cost: float = math.inf
    epsilon: float = math.inf  # the bound of the last pass (a proof with admissible heuristics)
    planning_time: float = 0.0  # s, including the set-up (heuristic, start/goal checks)
    expansions: int = 0
    planner: str = ""
    heuristic: str = ""
    terrain: str = ""
    # every solution found, as (s since the request, cost, ε bound)
    solutions: list[tuple[float, float, float]] = field(default_factory=list)
    expanded: list[FootPose] = field(default_factory=list)  # if record_expanded (map frame)


class RequestError(ValueError):
    """A request that can not be planned; the message says why."""


def goal_feet(goal: Pose, separation: float) -> tuple[Pose, Pose]:
    """(left, right) sole poses of a feet-centre goal."""
    return (compose(goal, (0.0, separation / 2, 0.0)),
            compose(goal, (0.0, -separation / 2, 0.0)))


class FootstepProblem:
    """The lattice search graph of one request (implements search.SearchProblem).

    Keys: ``2 * ((iy * cols + ix) * bins + b) + side`` for lattice states (see
    :mod:`~nao_footstep_planner.expansion`); ``START_KEYS`` for the two start stances
    (continuous poses); ``search.GOAL``. ``cache_successors`` keeps every expanded state's
    successor list (ARA* expands states again in later passes).
    """

    def __init__(self, lattice: Lattice, expander: Expander, heuristic: Heuristic,
                 starts: dict[int, Pose], start_z: dict[int, float],
                 goals: dict[int, Pose], goal_z: dict[int, float],
                 cache_successors: bool = True) -> None:
        self.lattice, self.expander, self.h = lattice, expander, heuristic
        self.checker = checker = expander.checker
        self.terrain = checker.terrain
        self.cols = expander.width
        self.bins = lattice.bins
        self.starts, self.start_z = starts, start_z
        self.goals, self.goal_z = goals, goal_z
        self.reach = lattice.reach
        self.max_reach = lattice.reach.max_reach + 1e-9
        self.step_cost = lattice.step_cost
        self.cache_successors = cache_successors
        self.flat = checker.is_2d
        self.position_only = getattr(heuristic, "position_only", False)
        parts = getattr(heuristic, "parts", None)
        self._position_part = parts[0] if parts else None
        self._yaw_part = ([parts[1](lattice.angle(b)) for b in range(lattice.bins)] if parts
                          else None)
        # the final step: other foot O onto its goal, then F onto its goal (stance O)
        self.tail_cost: dict[int, float] = {}
        for side in (LEFT, RIGHT):
            other = 1 - side
            step = relative_pose(goals[other], goals[side])
            ok = (self.reach.is_feasible(step, side)
                  and (checker.is_2d or checker.height_step_ok(goal_z[other], goal_z[side]))
                  and checker.transition_poses(goals[other], other, goal_z[other], goals[side],
                                               goal_z[side]))
            if ok:
                self.tail_cost[side] = math.hypot(step[0], step[1]) + self.step_cost
        self._start_tables: dict[int, tuple[CompiledTable, int]] = {}
        self._successors: dict[int, list[tuple[int, float, float]]] = {}
        self._h: dict[int, float] = {}
        for side, pose in starts.items():
            ix, iy = self.terrain.index(pose[0], pose[1])
            cx, cy = self.terrain.centre(ix, iy)
            offset = (pose[0] - cx, pose[1] - cy, pose[2])
            b = lattice.angle_bin(pose[2])
            on_lattice = max(abs(offset[0]), abs(offset[1]),
                             abs(wrap(pose[2] - lattice.angle(b)))) < 1e-9
            # a lattice pose (e.g. a planned step); in 2D its table's sweeps leave out the
            # stance footprint, so that exact footprint must be free too (it differs from
            # the start check's only in a cell on its boundary, if ever)
            if on_lattice and (not expander.is_2d
                               or expander.footprint_free(expander.cell(ix, iy), b, side)):
                compiled = expander.compiled(side, b)
            else:
                compiled = expander.compile(lattice.build_table(side, offset, near_actions=True),
                                            eager=False)
            self._start_tables[START_KEYS[side]] = (compiled, expander.cell(ix, iy))

    # --- keys -------------------------------------------------------------------------------
    def key(self, ix: int, iy: int, b: int, side: int) -> int:
        return 2 * ((iy * self.cols + ix) * self.bins + b) + side

    def unpack(self, key: int) -> tuple[int, int, int, int]:
        rest, side = divmod(key, 2)
        rest, b = divmod(rest, self.bins)
        iy, ix = divmod(rest, self.cols)
        return ix, iy, b, side

    def foot_pose(self, key: int) -> FootPose:
        """Grid-frame pose of a state the search reached (starts included)."""
        for side, start_key in START_KEYS.items():
            if key == start_key:
                return FootPose(side, *self.starts[side], self.start_z[side])
        ix, iy, b, side = self.unpack(key)
        x, y = self.terrain.centre(ix, iy)
        # a state on a path (or expanded) was reached by a free landing; on a 2D map a free
        # sole rests at 0 (looking it up cost 0.2 ms per step for the compiled core's plans,
        # whose landing results are not in the checker's cache)
        z = 0.0 if self.checker.is_2d else self.checker.landing(ix, iy, b, side, key)
        return FootPose(side, x, y, self.lattice.angle(b), z)

    # --- SearchProblem ----------------------------------------------------------------------
    def heuristic(self, key: int) -> float:
        if key < 0:
            p = self.foot_pose(key)
            return self.h(p.x, p.y, p.theta, p.side)
        rest, side = divmod(key, 2)
        cell, b = divmod(rest, self.bins)
        return self._heuristic(key, cell, b, side)

    def _heuristic(self, key: int, cell: int, b: int, side: int) -> float:
        """h of a lattice state, cached per state, or per cell and side if h ignores the yaw
        (``position_only``) or is the max of a position part and a yaw part (``parts``)."""
        if self._yaw_part is not None:
            slot = 2 * cell + side
            value = self._h.get(slot)
            if value is None:
                iy, ix = divmod(cell, self.cols)
                value = self._h[slot] = self._position_part(*self.terrain.centre(ix, iy), side)
            return max(value, self._yaw_part[b])
        slot = 2 * cell + side if self.position_only else key
        value = self._h.get(slot)
        if value is None:
            iy, ix = divmod(cell, self.cols)
            x, y = self.terrain.centre(ix, iy)
            value = self._h[slot] = self.h(x, y, self.lattice.angle(b), side)
        return value

    def successors(self, key: int) -> list[tuple[int, float]]:
        """(successor key, step cost) pairs of a state (GOAL included when reachable)."""
        return [(k, cost) for k, cost, _ in self.expand(key)]

    def expand(self, key: int) -> list[tuple[int, float, float]]:
        """(successor key, step cost, successor heuristic) of a state; successors whose
        heuristic is infinite (unreachable in the heuristic's 2D search) are left out."""
        found = self._successors.get(key)
        if found is not None:
            return found
        if key < 0:
            ct, cell = self._start_tables[key]
            side = ct.table.stance_side
            z = self.start_z[side]
            stance = self.starts[side]
        else:
            rest, side = divmod(key, 2)
            cell, b = divmod(rest, self.bins)
            iy, ix = divmod(cell, self.cols)
            ct = self.expander.compiled(side, b)
            z = 0.0 if self.flat else self.checker.landing(ix, iy, b, side, key)
            x, y = self.terrain.centre(ix, iy)
            stance = (x, y, self.lattice.angle(b))
        base = 2 * cell * self.bins
        costs, key_offsets, cell_offsets, bins = ct.costs, ct.key_offsets, ct.cell_offsets, ct.bins
        swing = 1 - side
        h_cache, h_of, yaw_part = self._h, self._heuristic, self._yaw_part
        position_only = self.position_only or yaw_part is not None
        out = []
        for c in self.expander.expand(cell, z, ct):
            k = base + key_offsets[c]
            h = h_cache.get(2 * (cell + cell_offsets[c]) + swing if position_only else k)
            if h is None:
                h = h_of(k, cell + cell_offsets[c], bins[c], swing)
            elif yaw_part is not None:
                h = max(h, yaw_part[bins[c]])
            if h < math.inf:
                out.append((k, costs[c], h))
        goal_cost = self._goal_cost(stance, side, z)
        if goal_cost is not None:
            out.append((GOAL, goal_cost, 0.0))
        if self.cache_successors:
            self._successors[key] = out
        return out

    def _goal_cost(self, stance: Pose, side: int, z: float) -> float | None:
        tail = self.tail_cost.get(side)
        if tail is None:
            return None
        other = 1 - side
        target = self.goals[other]
        if math.hypot(target[0] - stance[0], target[1] - stance[1]) > self.max_reach:
            return None
        step = relative_pose(stance, target)
        if not self.reach.is_feasible(step, other):
            return None
        checker = self.checker
        if not checker.is_2d and not checker.height_step_ok(z, self.goal_z[other]):
            return None
        if not checker.transition_poses(stance, side, z, target, self.goal_z[other]):
            return None
        return math.hypot(step[0], step[1]) + self.step_cost + tail

    # --- plans --------------------------------------------------------------------------------
    def path_poses(self, path: list[int]) -> list[FootPose]:
        """Grid-frame sole poses of a search path, starting with the start stance, ending with
        both goal soles if the path reaches GOAL."""
        poses = [self.foot_pose(k) for k in path if k != GOAL]
        if path and path[-1] == GOAL:
            last = poses[-1].side
            for side in (1 - last, last):
                poses.append(FootPose(side, *self.goals[side], self.goal_z[side]))
        return poses


class FootstepPlanner:
    """Plans footsteps on the latest occupancy grid and/or height map."""

    def __init__(self, params: PlannerParams | None = None) -> None:
        self.params = params or PlannerParams()
        self.params.validate()
        self.lattice = Lattice(self.params)
        self.terrains: dict[str, Terrain2D | TerrainHeight] = {}
        self.checkers: dict[str, FootstepChecker] = {}
        self.expanders: dict[str, Expander] = {}
        self.warm = False  # after warm_up, a new map's width gets all its tables compiled

    def warm_up(self) -> None:
        """Build every step table and the 2D sweep covers of all its candidate steps (nominal
        and alternatives) now (5-7 s) instead of during the first requests. Both
        depend on the parameters only; height-map sweeps are built per table on first use.
        From then on, each new map also gets its width-dependent tables (once per width, about
        0.1 s) and the dijkstra heuristic's coarse graph built when it is set. The objects
        alive afterwards are moved out of the garbage collector's reach (``gc.freeze``): they
        live as long as the planner, and scanning them made every collection slow."""
        self.lattice.warm_up()
        precompile.precompile()  # the numba kernels: loaded from their cache, or compiled
        geodesic.centre_bound(self.lattice, self.params.collision.margin)
        probe = FootstepChecker(Terrain2D(MapSource(np.zeros((1, 1), np.int8), 1.0),
                                          self.lattice.cell, pad=self.pad), self.lattice,
                                self.params)
        adaptive = self.params.actions.adaptive
        with gc_paused():
            for table in self.lattice.tables():
                probe.fill_covers(table, table.candidates(adaptive))
            self.warm = True
        gc.freeze()  # the tables live as long as the planner: keep them out of collections
        for kind in self.terrains:
            self._prepare_map(kind)

    @property
    def pad(self) -> int:
        """Cells of blocked border the maps get: enough for a sole grown by the collision
        margin, and for the sweep of the longest step, at the map's edge (at least ``PAD``)."""
        corners = self.lattice.reach.shape.corners((0.0, 0.0, 0.0), LEFT)
        radius = float(np.max(np.hypot(corners[:, 0], corners[:, 1])))
        reach = radius + self.lattice.reach.max_reach + self.params.collision.margin
        return max(PAD, math.ceil(reach / self.lattice.cell) + 2)

    def set_occupancy_grid(self, source: MapSource) -> None:
        """Use a new occupancy grid (values -1, 0..100) for 2D planning (raises ValueError
        for a map beyond ``lattice.max_cells``; the previous map then stays)."""
        self._check_size(source)
        cp = self.params.collision
        self._use("2d", Terrain2D(source, self.lattice.cell, cp.occupied_threshold,
                                  cp.unknown_is_obstacle, self.pad))

    def set_height_map(self, source: MapSource) -> None:
        """Use a new height map (heights [m], NaN unknown) for height-map planning (raises
        ValueError for a map beyond ``lattice.max_cells``; the previous map then stays)."""
        self._check_size(source)
        self._use("height_map", TerrainHeight(source, self.lattice.cell,
                                              self.params.collision.unknown_is_obstacle,
                                              self.pad))

    def _check_size(self, source: MapSource) -> None:
        rows, cols = source.data.shape
        cell, pad = self.lattice.cell, self.pad
        lattice_rows, lattice_cols = lattice_size(source, cell)
        cells = (lattice_rows + 2 * pad) * (lattice_cols + 2 * pad)  # PlanningGrid.shape
        limit = self.params.lattice.max_cells
        if cells > limit:
            raise ValueError(f"map of {cols * source.resolution:.1f} x "
                             f"{rows * source.resolution:.1f} m is {cells / 1e6:.0f} M lattice "
                             f"cells of {cell:g} m, more than lattice.max_cells "
                             f"({limit / 1e6:g} M): crop it or plan on a coarser lattice")

    def _use(self, kind: str, terrain: Terrain2D | TerrainHeight) -> None:
        """Switch ``kind`` to ``terrain`` with its checker and expander, all or nothing."""
        checker = FootstepChecker(terrain, self.lattice, self.params)
        expander = Expander(checker)
        before = (self.terrains.get(kind), self.checkers.get(kind), self.expanders.get(kind))
        self.terrains[kind], self.checkers[kind], self.expanders[kind] = terrain, checker, \
            expander
        try:
            self._prepare_map(kind)
        except BaseException:
            for table, old in zip((self.terrains, self.checkers, self.expanders), before,
                                  strict=True):
                if old is None:
                    table.pop(kind, None)
                else:
                    table[kind] = old
            raise
        # one map per kind at a time: the tables of its other widths go (a growing map would
        # pile them up), once the new map is in use (a failed one keeps the old map's)
        compiled = self.lattice.compiled
        for stale in [k for k in compiled if k[1] == kind and k[0] != expander.width]:
            del compiled[stale]

    def terrain_kind(self, requested: str = "") -> str:
        """The terrain a request uses (raises RequestError if its map is missing)."""
        kind = requested or self.params.collision.terrain
        if kind == "auto":
            kind = "height_map" if "height_map" in self.terrains else "2d"
        if kind not in ("2d", "height_map"):
            raise RequestError(f"unknown terrain '{kind}' (known: auto, 2d, height_map)")
        if kind not in self.terrains:
            topic = "/map" if kind == "2d" else "/height_map"
            waiting = "no map received yet" if not self.terrains else f"no {kind} map"
            raise RequestError(f"{waiting} (waiting for {topic})")
        return kind

    # --- planning -----------------------------------------------------------------------------
    def plan(self, request: PlanRequest) -> PlanResult:
        """Validate and plan; failures come back as ``success=False`` with the reason."""
        with gc_paused():
            return self._plan(request)

    def _plan(self, request: PlanRequest) -> PlanResult:
        if self.params.search.compiled and "2d" in self.expanders:
            # outside the time limit: compile or load the kernels (once per process, 2-15 s)
            # and pack the map width's step tables (once per width; warm_up does both early)
            compiled_search.warm_up()
            compiled_search.packed_tables(self.expanders["2d"])
        started = time.perf_counter()
        try:
            problem, settings = self.prepare(request)
        except RequestError as error:
            return PlanResult(False, str(error), planning_time=time.perf_counter() - started)
        planner, eps0, limit = settings["planner"], settings["epsilon"], settings["time_limit"]
        final = 1.0 if planner != "weighted_astar" else eps0
        setup = time.perf_counter() - started
        remaining = max(0.0, limit - setup)
        if self._compiled(settings, request) and compiled_search.fits(problem):
            sp = self.params.search
            field = getattr(problem.h, "field", None)
            if planner == "arastar" and sp.tunnel_radius > 0:
                search = tunnel.arastar_with_tunnel(
                    problem, settings["heuristic"], eps0, sp.epsilon_decrement,
                    sp.epsilon_factor, remaining, sp.max_expansions, field,
                    (lambda path: field) if field is not None else
                    (lambda path: self._geodesic_field(problem, path)),
                    sp.tunnel_patience, sp.tunnel_slice, sp.tunnel_share, sp.tunnel_radius,
                    sp.tunnel_yaw_bins,
                    admissible=settings["heuristic"] in ADMISSIBLE_HEURISTICS)
            else:  # A* (ε 1) and weighted A* (final = ε0) are ARA* with a single pass
                search = compiled_search.compiled_arastar(
                    problem, settings["heuristic"], eps0, final,
                    epsilon_decrement=sp.epsilon_decrement, epsilon_factor=sp.epsilon_factor,
                    time_limit=remaining, max_expansions=sp.max_expansions, field=field)
            return self.result(problem, search, settings, time.perf_counter() - started, setup)
        search = anytime_search(problem, list(START_KEYS.values()), initial_epsilon=eps0,
                                final_epsilon=final,
                                epsilon_decrement=self.params.search.epsilon_decrement,
                                epsilon_factor=self.params.search.epsilon_factor,
                                time_limit=remaining,
                                max_expansions=self.params.search.max_expansions,
                                record_expanded=request.record_expanded)
        return self.result(problem, search, settings, time.perf_counter() - started, setup)

    def _geodesic_field(self, problem: FootstepProblem,
                        path: list[int] | None = None) -> geodesic.GeodesicField:
        """The geodesic heuristic's field of a problem's goal; with a ``path``, for a tunnel
        pass around it: over the window of the cells within the tunnel radius, the farthest
        step and a sole's virtual-centre offset of the path (every state of the tunnel and
        every successor of the start stances has its centre in there)."""
        margin = self.params.collision.margin
        window = None
        if path is not None:
            bound = geodesic.centre_bound(self.lattice, margin)
            reach = (self.params.search.tunnel_radius + problem.max_reach
                     + math.hypot(bound.wx, bound.delta) + 2 * self.lattice.cell)
            window = tunnel.tunnel_window(problem, path, reach)
        heuristic = make_heuristic("geodesic", (problem.goals[LEFT], problem.goals[RIGHT]),
                                   self.lattice, problem.terrain, margin=margin, window=window)
        return heuristic.field

    def _compiled(self, settings: dict, request: PlanRequest) -> bool:
        """Whether a request runs in the compiled core (2D, a heuristic it knows, no recorded
        expansions)."""
        return (self.params.search.compiled and settings["terrain"] == "2d"
                and settings["heuristic"] in COMPILED_HEURISTICS and not request.record_expanded)

    def goal_stance_free(self, goal: Pose, terrain: str = "") -> bool:
        """Whether both soles of the goal stance of a feet-centre ``goal`` (map frame) can be
        put down: :meth:`prepare`'s goal landing checks alone (raises RequestError without a
        map)."""
        kind = self.terrain_kind(terrain)
        grid_goal = self.terrains[kind].to_grid(goal)
        feet = goal_feet(grid_goal, self.params.foot.separation)
        return all(self.checkers[kind].landing_pose(pose, side)[0] is not None
                   for side, pose in enumerate(feet))

    def prepare(self, request: PlanRequest) -> tuple[FootstepProblem, dict]:
        """Check a request and build its search problem (raises RequestError)."""
        sp = self.params.search
        for name, pose in (("start_left", request.start_left),
                           ("start_right", request.start_right), ("goal", request.goal)):
            if len(pose) != 3 or not all(math.isfinite(v) for v in pose):
                raise RequestError(f"{name} pose is not finite (NaN or inf, or a zero-length "
                                   f"orientation quaternion): {pose}")
        planner = request.planner or sp.planner
        if planner not in PLANNERS:
            raise RequestError(f"unknown planner '{planner}' (known: {', '.join(PLANNERS)})")
        heuristic_name = request.heuristic or sp.heuristic
        if heuristic_name not in HEURISTICS:
            raise RequestError(f"unknown heuristic '{heuristic_name}' "
                               f"(known: {', '.join(HEURISTICS)})")
        if not math.isfinite(request.initial_epsilon) or not math.isfinite(request.time_limit):
            raise RequestError("initial_epsilon and time_limit must be finite")
        eps0 = request.initial_epsilon if request.initial_epsilon > 0 else sp.initial_epsilon
        if eps0 < 1.0:
            raise RequestError(f"initial_epsilon must be >= 1, got {eps0}")
        if planner == "astar":
            eps0 = 1.0
        limit = request.time_limit if request.time_limit > 0 else sp.time_limit
        kind = self.terrain_kind(request.terrain)
        if heuristic_name == "geodesic" and kind != "2d":
            raise RequestError("the geodesic heuristic needs a 2D map (terrain 2d)")
        terrain, checker = self.terrains[kind], self.checkers[kind]
        starts = {LEFT: terrain.to_grid(request.start_left),
                  RIGHT: terrain.to_grid(request.start_right)}
        goals = dict(enumerate(goal_feet(terrain.to_grid(request.goal),
                                         self.params.foot.separation)))
        shape = self.lattice.reach.shape
        if not rectangles_apart(shape.corners(starts[LEFT], LEFT)[None],
                                shape.corners(starts[RIGHT], RIGHT)[None], 0.0)[0]:
            swapped = relative_pose(starts[RIGHT], starts[LEFT])[1] < 0.0
            raise RequestError("start soles overlap" + (
                ": the left sole is right of the right one (start_left and start_right "
                "swapped?)" if swapped else ": give start_left/start_right (sole poses) or set "
                "use_current_feet"))
        self._check_start_stance(starts)
        start_z = {side: self._foot_height(checker, f"start {SIDE_NAMES[side]} foot", pose, side)
                   for side, pose in starts.items()}
        goal_z = {side: self._foot_height(checker, f"goal {SIDE_NAMES[side]} foot", pose, side)
                  for side, pose in goals.items()}
        heuristic = make_heuristic(heuristic_name, (goals[LEFT], goals[RIGHT]), self.lattice,
                                   terrain, **self._dijkstra_settings(),
                                   margin=self.params.collision.margin)
        problem = FootstepProblem(self.lattice, self.expanders[kind], heuristic, starts, start_z,
                                  goals, goal_z)
        if not problem.tail_cost:
            raise RequestError("goal stance is not feasible: the two goal soles are not one "
                               "reachable, collision-free step apart")
        settings = {"planner": planner, "epsilon": eps0, "time_limit": limit,
                    "heuristic": heuristic_name, "terrain": kind}
        return problem, settings

    def _check_start_stance(self, starts: dict[int, Pose]) -> None:
        """The start feet must be a stance the robot stands in: one foot within the step range
        of the other (either way), up to ``reachability.start_tolerance`` m and
        ``start_yaw_tolerance`` rad; otherwise the first step would be a leap."""
        rp, reach = self.params.reachability, self.lattice.reach
        excess = {side: reach.excess(relative_pose(starts[1 - side], starts[side]), side)
                  for side in (LEFT, RIGHT)}
        if any(d <= rp.start_tolerance and t <= rp.start_yaw_tolerance
               for d, t in excess.values()):
            return
        dx, dy, dt = relative_pose(starts[RIGHT], starts[LEFT])
        d, t = min(excess.values())
        raise RequestError(
            f"start feet are not a stance: the left sole is at ({dx:.3f}, {dy:.3f}, {dt:.2f}) "
            f"from the right one, {d:.3f} m / {t:.2f} rad outside the step range (tolerance "
            f"{rp.start_tolerance:g} m / {rp.start_yaw_tolerance:g} rad); bring the feet "
            "together first (a closing step), or give start_left/start_right")

    def _dijkstra_settings(self) -> dict:
        """The dijkstra heuristic's 2D grid: ``dijkstra_resolution``, the sole origin's
        clearance (inner half width plus margin), the robot's (half the width of the two soles
        side by side, plus margin) and the height jump that counts as a wall."""
        sp, margin, foot = self.params.search, self.params.collision.margin, self.params.foot
        return {"dijkstra_resolution": sp.dijkstra_resolution,
                "clearance": margin + foot.y_inner, "max_rise": self.params.terrain.swing_height,
                "body": margin + foot.y_outer + 0.5 * foot.separation,
                "narrow_penalty": sp.dijkstra_narrow_penalty}

    def _prepare_map(self, kind: str) -> None:
        """After warm_up: a new map's width-dependent tables and the dijkstra heuristic's
        coarse graph, built when the map arrives rather than in its first request."""
        if not self.warm:
            return
        with gc_paused():
            if kind == "2d":
                self.expanders[kind].compile_all()
                compiled_search.packed_tables(self.expanders[kind])
            settings = self._dijkstra_settings()
            coarse_graph(self.terrains[kind], settings.pop("dijkstra_resolution"), **settings)
        gc.freeze()

    def _foot_height(self, checker: FootstepChecker, what: str, pose: Pose, side: int) -> float:
        z, reason = checker.landing_pose(pose, side)
        if z is None:
            x, y, _ = checker.terrain.to_map(pose)
            bounds = ""
            if reason == "outside the map":
                gx0, gy0, gx1, gy1 = checker.terrain.map_bounds()
                corners = [checker.terrain.to_map((gx, gy, 0.0)) for gx, gy in
                           ((gx0, gy0), (gx1, gy0), (gx0, gy1), (gx1, gy1))]
                xs, ys = [c[0] for c in corners], [c[1] for c in corners]
                bounds = (f" [{min(xs):.2f}, {max(xs):.2f}] x [{min(ys):.2f}, {max(ys):.2f}]"
                          + (" (a rotated map: its bounding box)" if checker.terrain.origin[2]
                             else ""))
            raise RequestError(f"{what} at ({x:.3f}, {y:.3f}) is {reason}{bounds}")
        return z

    def result(self, problem: FootstepProblem, search: SearchResult, settings: dict,
               elapsed: float, setup: float = 0.0) -> PlanResult:
        """Turn a search result into a map-frame :class:`PlanResult`; ``setup`` [s] is the
        time before the search started (solution times count from the request)."""
        terrain = problem.terrain
        base = PlanResult(False, planning_time=elapsed, expansions=search.expansions,
                          planner=settings["planner"], heuristic=settings["heuristic"],
                          terrain=settings["terrain"])
        base.start_left = self._to_map(terrain, FootPose(LEFT, *problem.starts[LEFT],
                                                         problem.start_z[LEFT]))
        base.start_right = self._to_map(terrain, FootPose(RIGHT, *problem.starts[RIGHT],
                                                          problem.start_z[RIGHT]))
        if search.expanded is not None:
            base.expanded = [self._to_map(terrain, problem.foot_pose(k))
                             for k in search.expanded]
        solution = search.solution
        if solution is None:
            if search.stop_reason == "exhausted" and search.expansions == 0:
                base.message = ("no path: no first step leads towards the goal (each one "
                                "collides, or the heuristic's 2D field has no way from the start "
                                "to the goal: the goal is walled off)")
            elif search.stop_reason == "exhausted":
                base.message = (f"no path: all {search.expansions} states reachable from the "
                                f"start were expanded without reaching the goal")
            else:
                base.message = (f"no plan found within the {search.stop_reason.replace('_', ' ')}"
                                f" ({search.expansions} states expanded in {elapsed:.3f} s)")
            return base
        poses = problem.path_poses(solution.path)
        base.success = True
        base.steps = [self._to_map(terrain, p) for p in poses[1:]]
        base.cost, base.epsilon = solution.cost, solution.epsilon
        base.solutions = [(setup + s.time, s.cost, s.epsilon) for s in search.solutions]
        return base

    @staticmethod
    def _to_map(terrain, pose: FootPose) -> FootPose:
        return replace(pose, **dict(zip(("x", "y", "theta"), terrain.to_map(pose.pose),
                                        strict=True)))
