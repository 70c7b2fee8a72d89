"""Heuristics: estimates of the cost from a foot state to the goal.

The search reaches the goal from a state whose foot F is at ``p`` by stepping the other foot O
onto its goal pose ``g_O`` and then F onto ``g_F`` (cost ``tail`` = ‖g_F - g_O‖ + step_cost).
With ``d = max(0, ‖p - c‖ - s/2)`` (``c``: the goal feet centre, ``s``: the goal separation;
``d`` is at most the distance from ``p`` to either goal sole) and ``k = 1 + step_cost / r_max``
(``r_max``: the longest step of the reachability map, so every step costs at least ``k`` times
its length):

- ``euclidean``: ``d + tail``. Admissible and consistent (one distance function for both feet,
  so alternating feet do not break consistency, which plain A* without re-expansions needs).
- ``euclidean_step``: ``k d + tail`` (the anchor's distance + distance / max step * step cost).
  Admissible and consistent.
- ``dijkstra``: ``max(w max(D - s/2, ‖p - g_F‖), t |θ_g - θ|) + tail``, in steps rather
  than metres: ``w`` is the cost per metre of the best straight forward walking (the maximal
  forward step's cost over its length, 1.63 for the NAO set, against 1.06 for ``k``), ``D``
  the 2D path length from ``p`` to the goal centre on a coarse 8-connected grid (scipy
  csgraph) over the cells a sole origin can occupy (``clearance``: the sole's inner half width
  plus the margin), made longer through passages narrower than the robot
  (:class:`DistanceField`), interpolated bilinearly; ``g_F`` is the goal pose of the state's
  own foot (so the last steps aim each foot at its own goal) and ``t`` the cost per radian of
  the cheapest turning step (0.23), so that near the goal a foot facing the wrong way is not a
  plateau. It is **not admissible** (seed: "generally not admissible"): walking charged at the
  forward rate is not a lower bound (turning gaits move a foot further per cost over a few
  steps) and the grid path is not the shortest path; the benchmark measures by how much it
  underestimates and overestimates. States the 2D search can not reach get +inf (pruned).
- ``geodesic``: ``max(euclidean_step, ρ G)``, the cost rate of a virtual point between the
  feet times a grid bound of its obstacle-aware path length (2D maps; see
  :mod:`~nao_footstep_planner.geodesic`). Admissible (under that module's stated assumption);
  the search re-opens states where its grid rounding breaks consistency.
- ``rtr``: rotate-translate-rotate: turn towards the goal, walk, turn to the goal yaw, priced
  with the best forward and turning step costs of the action set (Missura & Bennewitz use an
  obstacle-aware variant). Not admissible; fast guidance for the local planner.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from nao_footstep_planner.geodesic import centre_of, geodesic_field
from nao_footstep_planner.geometry import LEFT, RIGHT, wrap
from nao_footstep_planner.lattice import Lattice
from nao_footstep_planner.terrain import Terrain2D, TerrainHeight

Pose = tuple[float, float, float]
Heuristic = Callable[[float, float, float, int], float]
# A heuristic may carry ``position_only = True`` (it ignores the yaw: callers cache it per cell)
# or ``parts = (f(x, y, side), g(theta))`` with h = max(f, g) (callers cache f per cell).


def step_factor(lattice: Lattice) -> float:
    """``k``: every step costs at least ``k`` times its length."""
    return 1.0 + lattice.step_cost / lattice.reach.max_reach


def make_heuristic(name: str, goal: tuple[Pose, Pose], lattice: Lattice,
                   terrain: Terrain2D | TerrainHeight | None = None,
                   dijkstra_resolution: float = 0.05,
                   clearance: float = 0.04, max_rise: float = 0.04, body: float = 0.0,
                   narrow_penalty: float = 0.0, margin: float = 0.0,
                   window: tuple[int, int, int, int] | None = None) -> Heuristic:
    """A heuristic ``h(x, y, θ, side)`` for states of foot ``side`` at grid-frame (x, y, θ).

    ``goal`` is (left goal pose, right goal pose). ``terrain`` is needed by ``dijkstra``;
    ``clearance`` [m] is its hard inflation, ``body`` [m] and ``narrow_penalty`` its soft one
    (:class:`DistanceField`), ``max_rise`` [m] the height jump that counts as a wall on height
    maps; ``margin`` [m] the collision margin of the soles and ``window`` the cells its bound
    is for (geodesic: :func:`~nao_footstep_planner.geodesic.geodesic_field`).
    """
    k = step_factor(lattice)
    half = 0.5 * math.hypot(goal[0][0] - goal[1][0], goal[0][1] - goal[1][1])
    tail = 2 * half + lattice.step_cost
    cx, cy = 0.5 * (goal[0][0] + goal[1][0]), 0.5 * (goal[0][1] + goal[1][1])
    if name == "euclidean":
        def euclidean(x: float, y: float, theta: float, side: int) -> float:
            return max(0.0, math.hypot(x - cx, y - cy) - half) + tail
        euclidean.position_only = True
        return euclidean
    if name == "euclidean_step":
        def euclidean_step(x: float, y: float, theta: float, side: int) -> float:
            return k * max(0.0, math.hypot(x - cx, y - cy) - half) + tail
        euclidean_step.position_only = True
        return euclidean_step
    if name == "geodesic":
        if not isinstance(terrain, Terrain2D):
            raise ValueError("the geodesic heuristic needs a 2D map")
        field = geodesic_field(terrain, lattice, margin, (cx, cy, 0.0), half, window=window)
        bound, rate = field.bound, field.bound.rate

        def geodesic(x: float, y: float, theta: float, side: int) -> float:
            px, py = centre_of(bound, x, y, theta, side)
            d = field.distance(px, py)
            if d == math.inf:
                return math.inf
            return max(k * max(0.0, math.hypot(x - cx, y - cy) - half) + tail, rate * d)
        geodesic.field = field
        return geodesic
    if name == "dijkstra":
        if terrain is None:
            raise ValueError("the dijkstra heuristic needs a map")
        field = DistanceField(terrain, (cx, cy, 0.0), dijkstra_resolution, clearance, max_rise,
                              body, narrow_penalty)
        walk, turn = rtr_rates(lattice)
        goal_yaw = goal[0][2]

        def walking(x: float, y: float, side: int) -> float:
            own = goal[side]
            return walk * max(field.distance(x, y) - half,
                              math.hypot(x - own[0], y - own[1])) + tail

        def turning(theta: float) -> float:
            return turn * abs(wrap(goal_yaw - theta)) + tail

        def path_cost(x: float, y: float, theta: float, side: int) -> float:
            return max(walking(x, y, side), turning(theta))
        path_cost.parts = (walking, turning)
        # what the compiled core needs to evaluate the same function
        path_cost.distance_field, path_cost.rates, path_cost.goal_yaw = field, (walk, turn), \
            goal_yaw
        return path_cost
    if name == "rtr":
        walk, turn = rtr_rates(lattice)
        targets = {LEFT: goal[RIGHT], RIGHT: goal[LEFT]}  # foot F at p: O goes next

        def rtr(x: float, y: float, theta: float, side: int) -> float:
            g = targets[side]
            dx, dy = g[0] - x, g[1] - y
            d = math.hypot(dx, dy)
            if d < 0.05:
                return turn * abs(wrap(g[2] - theta)) + walk * d + tail
            bearing = math.atan2(dy, dx)
            return (turn * (abs(wrap(bearing - theta)) + abs(wrap(g[2] - bearing)))
                    + walk * d + tail)
        return rtr
    raise ValueError(f"unknown heuristic '{name}'")


def rtr_rates(lattice: Lattice) -> tuple[float, float]:
    """(cost per metre of straight forward walking, cost per radian of turning), the best
    ratios over the reachable steps of a right stance foot at yaw 0."""
    table = lattice.table(RIGHT, 0)
    steps, costs = table.steps, table.costs
    forward = (steps[:, 0] > 1e-6) & (np.abs(steps[:, 2]) < 1e-6)
    walk = float(np.min(costs[forward] / steps[forward, 0])) if forward.any() else 1.0
    turning = np.abs(steps[:, 2]) > 1e-6
    turn = float(np.min(costs[turning] / np.abs(steps[turning, 2]))) if turning.any() else 1.0
    return walk, turn


class CoarseGraph:
    """The weighted 8-connected coarse grid of :class:`DistanceField` for one map (cached on
    the terrain: it depends on the map and the parameters, not on the goal)."""

    def __init__(self, terrain: Terrain2D | TerrainHeight, resolution: float, clearance: float,
                 max_rise: float, body: float, narrow_penalty: float) -> None:
        walls = (terrain.distance if isinstance(terrain, Terrain2D)
                 else terrain.wall_distance(max_rise))
        self.factor = f = max(1, int(round(resolution / terrain.cell)))
        rows, cols = walls.shape
        rows_c, cols_c = -(-rows // f), -(-cols // f)
        padded = np.zeros((rows_c * f, cols_c * f), np.float32)
        padded[:rows, :cols] = walls
        self.open = padded.reshape(rows_c, f, cols_c, f).max(axis=3).max(axis=1)
        self.passable = self.open >= clearance
        self.res = f * terrain.cell
        self.shape = (rows_c, cols_c)
        if body > clearance and narrow_penalty > 0:
            narrow = np.clip((body - self.open) / (body - clearance), 0.0, 1.0)
            self.weight = 1.0 + narrow_penalty * narrow
        else:
            self.weight = np.ones(self.shape)
        self.graph = self._graph(self.passable)

    def _graph(self, free: np.ndarray):
        rows, cols = free.shape
        r, c = np.nonzero(free)
        heads, tails, weights = [], [], []
        for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
            r2, c2 = r + dr, c + dc
            ok = (r2 < rows) & (c2 >= 0) & (c2 < cols)
            ok[ok] = free[r2[ok], c2[ok]]
            heads.append(r[ok] * cols + c[ok])
            tails.append(r2[ok] * cols + c2[ok])
            mean = 0.5 * (self.weight[r[ok], c[ok]] + self.weight[r2[ok], c2[ok]])
            weights.append(self.res * math.hypot(dr, dc) * mean)
        h, t, w = np.concatenate(heads), np.concatenate(tails), np.concatenate(weights)
        both = (np.concatenate([w, w]), (np.concatenate([h, t]), np.concatenate([t, h])))
        return coo_matrix(both, shape=(rows * cols, rows * cols)).tocsr()  # both directions

    def distances(self, source: int) -> np.ndarray:
        """Path lengths from every coarse cell to cell ``source`` (which counts as passable)."""
        graph = self.graph
        if not self.passable.flat[source]:
            free = self.passable.copy()
            free.flat[source] = True
            graph = self._graph(free)
        return dijkstra(graph, directed=True, indices=source).reshape(self.shape)


def coarse_graph(terrain: Terrain2D | TerrainHeight, resolution: float, clearance: float,
                 max_rise: float, body: float, narrow_penalty: float) -> CoarseGraph:
    """The (cached) :class:`CoarseGraph` of a map and parameters."""
    key = ("coarse_graph", resolution, clearance, max_rise, body, narrow_penalty)
    found = terrain.cache.get(key)
    if found is None:
        found = terrain.cache[key] = CoarseGraph(terrain, resolution, clearance, max_rise, body,
                                                 narrow_penalty)
    return found


class DistanceField:
    """2D shortest-path lengths [m] to a goal point on a coarse 8-connected grid, weighted by
    clearance.

    A lattice cell is passable if its centre is at least ``clearance`` [m] from the nearest
    wall (blocked cell, or height jump above ``max_rise`` on height maps); a coarse cell is
    passable if one of its lattice cells is, with the clearance of its most open lattice cell.
    Moving through a coarse cell costs its length times ``1 + narrow_penalty * s``, with ``s``
    rising linearly from 0 at clearance ``body`` [m] to 1 at ``clearance``: passages narrower
    than the robot stay open but look long, so the field routes around gaps only one foot
    fits through instead of into them.
    """

    def __init__(self, terrain: Terrain2D | TerrainHeight, goal: Pose, resolution: float,
                 clearance: float, max_rise: float, body: float = 0.0,
                 narrow_penalty: float = 0.0) -> None:
        coarse = coarse_graph(terrain, resolution, clearance, max_rise, body, narrow_penalty)
        self.terrain = terrain
        self.factor, self.res, self.shape = coarse.factor, coarse.res, coarse.shape
        gx, gy = terrain.index(goal[0], goal[1])
        self.values = coarse.distances((gy // self.factor) * self.shape[1] + gx // self.factor)
        self._flat = self.values.ravel().tolist()

    def distance(self, x: float, y: float) -> float:
        """Path length [m] from grid-frame (x, y) to the goal (+inf if unreachable), bilinear
        between coarse cell centres where all four neighbours are reachable."""
        t = self.terrain
        u = (x / t.cell + t.pad) / self.factor - 0.5
        v = (y / t.cell + t.pad) / self.factor - 0.5
        c0, r0 = math.floor(u), math.floor(v)
        rows, cols = self.shape
        flat = self._flat
        if not (0 <= r0 < rows - 1 and 0 <= c0 < cols - 1):
            r, c = round(v), round(u)
            return flat[r * cols + c] if 0 <= r < rows and 0 <= c < cols else math.inf
        a, b = u - c0, v - r0
        i = r0 * cols + c0
        q00, q01, q10, q11 = flat[i], flat[i + 1], flat[i + cols], flat[i + cols + 1]
        if q00 == math.inf or q01 == math.inf or q10 == math.inf or q11 == math.inf:
            return (q00, q01, q10, q11)[2 * round(b) + round(a)]
        return (1 - b) * ((1 - a) * q00 + a * q01) + b * ((1 - a) * q10 + a * q11)

