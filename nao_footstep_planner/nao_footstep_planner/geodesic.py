"""The ``geodesic`` heuristic: an admissible lower bound that knows the feet alternate and the
obstacles, for A* (ε = 1) that proves optimality.

**Virtual centre.** A state's foot F at pose (p, θ) gets the point ``c = p + R(θ) w_F``, with
``w_F = (wx, -σ δ)`` in F's sole frame (σ = +1 left, -1 right: δ points towards the other foot).
For every reachable step (stance S -> landing L: (dx, dy, dθ) in S's frame) the centres move by
``Δc = (dx, dy) + R(dθ) w_L - w_S``, and the step costs ``‖(dx, dy)‖ + step_cost``. The
**rate** ``ρ = min over steps of cost / ‖Δc‖`` is computed from the lattice's step tables
(every entry of every yaw bin: the lattice steps exactly) and from a dense sampling of the
continuous reachable set (the final steps onto the goal soles are continuous), less 0.1 %;
``(wx, δ)`` is chosen to maximize it. With the NAO set ρ is 1.45 (the foot origin itself,
``w = 0``, gives only ``1 + step_cost / longest step`` = 1.06): walking moves a foot sideways by
at least 0.09 m per step, the centre much less. Any plan from a state to the goal then costs
at least ρ times the length of the polyline of its centres.

**Obstacles.** ``c`` lies in F's margin-grown sole, at least ``r`` (its distance to that
rectangle's edges) inside; a step's swept hull (the hull of both grown soles) holds no blocked
cell (every lattice cell within half a cell diagonal of the hull is tested free), so by
convexity the disc of radius ``r`` around every point of the segment between two consecutive
centres is free: the centre polyline is a path with clearance ``r`` from the blocked cells.
Its length is at least the geodesic distance ``G(c)`` (clearance ``r``) from ``c`` to the goal
feet centre ``g`` minus ``e = ‖c_goal - g‖`` (the goal soles' virtual centres are symmetric
about ``g``, and the segment between them has clearance ``r`` too).

**The grid bound of G.** A 16-connected Dijkstra (moves (1, 0), (1, 1), (2, 1) and their
symmetries, Euclidean edge lengths) from the node nearest to ``g`` on every lattice
cell centre (spacing ``H``), over the nodes within 1.5 H of an ``r``-clear point (free cells
whose centre clearance is at least ``r - 1.5 H``, blocked ones at most 1.5 H deep inside an
obstacle): the node nearest to a point is within 0.71 H of it, and a 16-connected grid path
between two nodes stays within about 0.75 H of their segment. An ``r``-clear
polyline of ``k`` straight pieces is followed by grid paths between the nodes nearest to its
vertices, of length at most
``F (length + k √2 H)``, ``F = 1 / cos(atan(1/2) / 2) = 1.0275`` (the 16-neighbourhood's worst
direction). So ``G(c) >= (D(node of c) - (K + 1) √2 F H) / F`` for geodesics of at most ``K``
pieces (arcs around corners split into pieces whose chords stay within the kept nodes);
``K = geodesic_pieces`` (default 6) is the assumption of this bound: it is not proved for
every map, and it is measured on the benchmark maps (h <= the remaining cost of the optimal
plan on every state of it). h = ρ max(0, G(c) - e), combined (max) with ``euclidean_step``.

Consistency: ``h(s) - h(s') <= ρ (G(c) - G(c')) <= ρ ‖c - c'‖ <= cost(s, s')`` for the exact
``G``; the grid bound can break it by its rounding, so the search re-opens closed states when
it finds a cheaper path (:mod:`~nao_footstep_planner.compiled_search`), which keeps A*
optimal with an admissible heuristic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from nao_footstep_planner.geometry import RIGHT, side_sign
from nao_footstep_planner.lattice import Lattice
from nao_footstep_planner.terrain import Terrain2D

STENCIL = np.array([(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1),
                    (2, 1), (1, 2), (-1, 2), (-2, 1), (-2, -1), (-1, -2), (1, -2), (2, -1)],
                   np.int64)
STENCIL_FACTOR = 1.0 / math.cos(0.5 * math.atan(0.5))  # worst ratio grid path / straight line
DEVIATION = 1.5  # node spacings: snapping (0.71) plus the grid path's offset from a segment
RATE_SAFETY = 1e-3  # relative: the continuous reachable set is sampled, not solved exactly


@dataclass(frozen=True)
class CentreBound:
    """The virtual centre offset and its rate (see the module docstring)."""

    wx: float  # m, forward in the sole frame
    delta: float  # m, towards the other foot
    rate: float  # cost per metre of centre displacement, a lower bound over all steps
    clearance: float  # m, r: the centre's distance to its grown sole's edges


def _rates(steps: np.ndarray, step_cost: float, wx: float, delta: float) -> float:
    """min cost / ‖Δc‖ over left-foot steps (dx, dy, dθ) from a right stance."""
    dx, dy, dt = steps.T
    c, s = np.cos(dt), np.sin(dt)
    mx = dx + c * wx + s * delta - wx  # w_L = (wx, -delta) rotated by dθ, minus w_R
    my = dy + s * wx - c * delta - delta
    moved = np.hypot(mx, my)
    cost = np.hypot(dx, dy) + step_cost
    with np.errstate(divide="ignore"):
        return float(np.min(np.where(moved > 1e-12, cost / moved, np.inf)))


def continuous_steps(lattice: Lattice, spacing: float = 0.002,
                     angle_spacing: float = 0.01) -> np.ndarray:
    """A dense sampling (dx, dy, dθ) of the continuous reachable steps of the left foot."""
    reach = lattice.reach
    poly = reach.polygon
    xs = np.arange(poly[:, 0].min(), poly[:, 0].max() + 1e-9, spacing)
    ys = np.arange(poly[:, 1].min(), poly[:, 1].max() + 1e-9, spacing)
    ts = np.linspace(reach.theta_min, reach.theta_max,
                     max(2, int(math.ceil((reach.theta_max - reach.theta_min) / angle_spacing))
                         + 1))
    gx, gy, gt = (a.ravel() for a in np.meshgrid(xs, ys, ts, indexing="ij"))
    keep = reach.feasible(gx, gy, gt, 1 - RIGHT)
    return np.column_stack([gx[keep], gy[keep], gt[keep]])


def centre_bound(lattice: Lattice, margin: float) -> CentreBound:
    """The offset (wx, δ) of largest rate (then largest clearance) on a 1 cm grid, with its
    rate over the lattice's steps and the sampled continuous steps (cached on the lattice)."""
    cached = lattice.compiled.get(("centre_bound", margin))
    if cached is not None:
        return cached
    lattice.warm_up()
    steps = np.concatenate([lattice.table(RIGHT, b).steps for b in range(lattice.bins)])
    foot = lattice.params.foot
    x0, x1 = foot.x_back - margin, foot.x_front + margin
    best = None
    for delta in np.arange(0.0, foot.y_inner + margin + 1e-9, 0.01):
        for wx in np.arange(x0, x1 + 1e-9, 0.01):
            clearance = min(wx - x0, x1 - wx, foot.y_inner + margin - delta,
                            foot.y_outer + margin + delta)
            rate = _rates(steps, lattice.step_cost, wx, delta)
            score = (round(rate, 4), clearance)
            if best is None or score > best[0]:
                best = (score, float(wx), float(delta), float(clearance))
    _, wx, delta, clearance = best
    dense = continuous_steps(lattice)
    rate = min(_rates(steps, lattice.step_cost, wx, delta),
               _rates(dense, lattice.step_cost, wx, delta)) * (1.0 - RATE_SAFETY)
    found = lattice.compiled[("centre_bound", margin)] = CentreBound(wx, delta, rate,
                                                                      max(0.0, clearance))
    return found


@njit(cache=True)
def grid_dijkstra(allowed: np.ndarray, source: int, stencil: np.ndarray,
                  spacing: float) -> np.ndarray:
    """Shortest 16-connected path lengths [m] from node ``source`` over the ``allowed``
    nodes (2D bool array, node spacing ``spacing``); +inf where not reached."""
    rows, cols = allowed.shape
    n = rows * cols
    dist = np.full(n, np.inf)
    done = np.zeros(n, np.bool_)
    lengths = np.empty(len(stencil))
    for k in range(len(stencil)):
        lengths[k] = spacing * math.sqrt(stencil[k, 0] ** 2 + stencil[k, 1] ** 2)
    heap_d = np.empty(16 * n + 16)
    heap_i = np.empty(16 * n + 16, np.int64)
    size = 0
    dist[source] = 0.0
    heap_d[0], heap_i[0] = 0.0, source
    size = 1
    while size > 0:
        d, u = heap_d[0], heap_i[0]
        size -= 1
        if size > 0:  # sift the last entry down from the root
            ld, li = heap_d[size], heap_i[size]
            i = 0
            while True:
                child = 2 * i + 1
                if child >= size:
                    break
                if child + 1 < size and heap_d[child + 1] < heap_d[child]:
                    child += 1
                if heap_d[child] >= ld:
                    break
                heap_d[i], heap_i[i] = heap_d[child], heap_i[child]
                i = child
            heap_d[i], heap_i[i] = ld, li
        if done[u]:
            continue
        done[u] = True
        r, c = u // cols, u % cols
        for k in range(len(stencil)):
            r2, c2 = r + stencil[k, 1], c + stencil[k, 0]
            if r2 < 0 or r2 >= rows or c2 < 0 or c2 >= cols or not allowed[r2, c2]:
                continue
            v = r2 * cols + c2
            nd = d + lengths[k]
            if nd < dist[v]:
                dist[v] = nd
                i = size  # sift up
                size += 1
                while i > 0:
                    parent = (i - 1) // 2
                    if heap_d[parent] <= nd:
                        break
                    heap_d[i], heap_i[i] = heap_d[parent], heap_i[parent]
                    i = parent
                heap_d[i], heap_i[i] = nd, v
    return dist


@dataclass
class GeodesicField:
    """The per-request part of the heuristic: the grid bound of G on the terrain, and the
    numbers h needs (all grid-frame metres)."""

    bound: CentreBound
    values: np.ndarray  # (rows, cols) lower bounds of G at the nodes [m], +inf unreachable
    step: int  # lattice cells per node
    pad: int  # the terrain's padding cells
    cell: float  # m, lattice cell
    offset: float  # m, (K + 1) √2 F H + e, subtracted from the node value before / F
    goal: tuple[float, float]  # the goal feet centre

    def distance(self, x: float, y: float) -> float:
        """Lower bound [m] of the centre polyline length from point (x, y) to the goal."""
        col = math.floor((x / self.cell + self.pad - 0.5) / self.step + 0.5)
        row = math.floor((y / self.cell + self.pad - 0.5) / self.step + 0.5)
        rows, cols = self.values.shape
        if not (0 <= row < rows and 0 <= col < cols):
            return math.inf
        return max(0.0, (float(self.values[row, col]) - self.offset) / STENCIL_FACTOR)


def geodesic_field(terrain: Terrain2D, lattice: Lattice, margin: float,
                   goal: tuple[float, float, float], goal_half: float, pieces: int = 6,
                   step: int = 1,
                   window: tuple[int, int, int, int] | None = None) -> GeodesicField:
    """The grid bound of G for a goal feet centre ``goal`` (grid frame) with its soles
    ``goal_half`` [m] either side.

    ``window`` (row0, row1, col0, col1: padded lattice cells, end exclusive; ``step`` 1): the
    bound only for centre polylines inside that rectangle, +inf outside it. The rectangle is
    convex, so the polyline between centres inside it stays inside: for those plans it is a
    lower bound of G within the window, at least G, and costs the Dijkstra over the window
    only (the tunnel refinement's passes, whose states all have their centres in one)."""
    bound = centre_bound(lattice, margin)
    spacing = step * lattice.cell
    slack = DEVIATION * spacing
    rows, cols = terrain.blocked.shape
    r0, r1, c0, c1 = window if window is not None else (0, rows, 0, cols)
    if window is not None and (step != 1 or not (0 <= r0 < r1 <= rows and 0 <= c0 < c1 <= cols)):
        raise ValueError(f"window {window} must lie in the {rows} x {cols} cells (step 1)")
    # the depth inside obstacles is only compared with the slack: a margin of that many cells
    # around the window makes it exact there
    grow = math.ceil(slack / lattice.cell) + 2
    g0, h0 = max(0, r0 - grow), max(0, c0 - grow)
    around = terrain.blocked[g0:min(rows, r1 + grow), h0:min(cols, c1 + grow)]
    depth = ndimage.distance_transform_edt(around)[r0 - g0:r1 - g0, c0 - h0:c1 - h0]
    allowed = np.where(terrain.blocked[r0:r1, c0:c1], depth * lattice.cell <= slack,
                       terrain.distance[r0:r1, c0:c1] >= bound.clearance - slack)[::step, ::step]
    allowed = np.ascontiguousarray(allowed)
    ix, iy = terrain.index(goal[0], goal[1])
    row = min(max(iy - r0, 0) // step, allowed.shape[0] - 1)
    col = min(max(ix - c0, 0) // step, allowed.shape[1] - 1)
    allowed[row, col] = True
    inside = grid_dijkstra(allowed, row * allowed.shape[1] + col, STENCIL, spacing)
    if window is None:
        values = inside.reshape(allowed.shape)
    else:
        values = np.full((rows, cols), np.inf)
        values[r0:r1, c0:c1] = inside.reshape(allowed.shape)
    e = math.hypot(bound.wx, goal_half - bound.delta)
    offset = (pieces + 1) * math.sqrt(2.0) * STENCIL_FACTOR * spacing + e * STENCIL_FACTOR
    return GeodesicField(bound, values, step, terrain.pad, lattice.cell, offset,
                         (goal[0], goal[1]))


def warm_up() -> None:
    """Compile (or load from the cache) :func:`grid_dijkstra`."""
    grid_dijkstra(np.ones((2, 2), np.bool_), 0, STENCIL, 1.0)


def centre_of(bound: CentreBound, x: float, y: float, theta: float,
              side: int) -> tuple[float, float]:
    """The virtual centre of a sole at (x, y, θ) of ``side``."""
    wy = -side_sign(side) * bound.delta
    c, s = math.cos(theta), math.sin(theta)
    return x + c * bound.wx - s * wy, y + s * bound.wx + c * wy
