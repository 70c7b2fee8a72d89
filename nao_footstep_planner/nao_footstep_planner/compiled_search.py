"""A compiled (numba) A* / weighted A* on the 2D lattice: the same graph as
:class:`~nao_footstep_planner.planner.FootstepProblem` with
:class:`~nao_footstep_planner.expansion.Expander`, at about a microsecond per expansion.

The Python core (:mod:`~nao_footstep_planner.search`) stays the reference and runs everything
else (ARA*, the dijkstra and rtr heuristics, height maps, recorded expansions). Here:

- **Tables** (:class:`PackedTables`): every compiled step table of a map width flattened into
  arrays (candidates' key / cell offsets, costs, yaw bins, landing and sweep covers; the
  actions' candidate groups), built once per width and cached with the tables.
- **Search state** in flat arrays indexed by the state key ``2 * (cell * bins + b) + side``:
  g (0 = not reached; every lattice state's g is positive), parent + 4, flags (landing
  free / blocked, closed) and the goal-step cost (0 unknown, -1 none). ``np.zeros`` maps the
  pages lazily, so only the explored part of the 30 M keys costs memory.
- **OPEN**: a binary heap of (f, g, key), ties towards larger g (= smaller h, as the Python
  core), lazy deletion. A closed state whose g improves is re-opened (A* stays optimal with
  an admissible heuristic that is not exactly consistent, see
  :mod:`~nao_footstep_planner.geodesic`).
- **Heuristics** euclidean, euclidean_step and geodesic, evaluated in the kernel with the
  same formulas as their Python versions.
- The continuous **goal step** of a state is computed in Python (the exact
  ``FootstepProblem._goal_cost``) when such a state is first about to be expanded: the kernel
  returns, and resumes (also every ``CHUNK`` expansions, so the caller can read the clock).

``@njit(cache=True)``: the machine code is cached in ``__pycache__``;
:func:`warm_up` compiles (or loads) it.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

from nao_footstep_planner.expansion import Expander
from nao_footstep_planner.search import GOAL, SearchResult, Solution

CHUNK = 20000  # expansions between two returns to Python (clock and expansion limit)
NEED_GOAL, YIELD, FOUND, EXHAUSTED = 1, 2, 3, 4
CLOSED = 4  # flag bit; bits 0-1: landing 1 free, 2 blocked


class PackedTables:
    """The compiled tables of one map width as flat arrays (see the module docstring)."""

    def __init__(self, expander: Expander) -> None:
        bins = expander.bins
        cover_index: dict[int, int] = {}
        covers = []

        def cover_id(cover) -> int:
            found = cover_index.get(id(cover))
            if found is None:
                found = cover_index[id(cover)] = len(covers)
                covers.append(cover)
            return found

        cand_start, cand_count, group_start, group_count = [], [], [], []
        key_off, cell_off, costs, land, sweep = [], [], [], [], []
        member_start, member_count, members = [], [], []
        for side in (0, 1):
            for b in range(bins):
                ct = expander.compiled(side, b)
                first = len(key_off)
                cand_start.append(first)
                cand_count.append(len(ct.entries))
                key_off += ct.key_offsets
                cell_off += ct.cell_offsets
                costs += ct.costs
                land += [cover_id(c) for c in ct.landing]
                sweep += [cover_id(c) for c in ct.sweeps]
                group_start.append(len(member_start))
                group_count.append(len(ct.groups))
                for group in ct.groups:
                    member_start.append(len(members))
                    member_count.append(len(group))
                    members += [first + c for c in group]
        i64 = np.int64
        self.tables = (np.array(cand_start, i64), np.array(cand_count, i64),
                       np.array(group_start, i64), np.array(group_count, i64),
                       np.array(member_start, i64), np.array(member_count, i64),
                       np.array(members, i64), np.array(key_off, i64), np.array(cell_off, i64),
                       np.array(costs, np.float64), np.array(land, i64), np.array(sweep, i64))
        tile_start, tile_count, run_start, run_count = [], [], [], []
        tiles, runs = [], []
        for c in covers:
            tile_start.append(len(tiles))
            tile_count.append(len(c.tiles))
            tiles += c.tiles
            run_start.append(len(runs))
            run_count.append(len(c.runs))
            runs += c.runs
        tiles_a = np.array(tiles, np.float64).reshape(-1, 3)
        runs_a = np.array(runs, i64).reshape(-1, 2)
        self.covers = (np.array([c.centre for c in covers], i64),
                       np.array([c.radius for c in covers], np.float64),
                       np.array(tile_start, i64), np.array(tile_count, i64),
                       np.ascontiguousarray(tiles_a[:, 0]).astype(i64),
                       np.ascontiguousarray(tiles_a[:, 1]), np.ascontiguousarray(tiles_a[:, 2]),
                       np.array(run_start, i64), np.array(run_count, i64),
                       np.ascontiguousarray(runs_a[:, 0]), np.ascontiguousarray(runs_a[:, 1]))
        self.n_candidates = len(key_off)


def packed_tables(expander: Expander) -> PackedTables:
    """The (cached) :class:`PackedTables` of an expander's map width."""
    shared = expander.lattice.compiled[(expander.width, expander.terrain.kind)]
    found = shared.get("packed")
    if found is None:
        found = shared["packed"] = PackedTables(expander)
    return found


# --- kernels ----------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _cells_free(dist, prefix, base, k, covers) -> bool:
    (centre, radius, tile_start, tile_count, tile_off, tile_rad, tile_depth, run_start,
     run_count, run_before, run_last) = covers
    if dist[base + centre[k]] > radius[k]:
        return True
    for t in range(tile_start[k], tile_start[k] + tile_count[k]):
        d = dist[base + tile_off[t]]
        if d < tile_depth[t]:
            return False
        if d <= tile_rad[t]:
            for r in range(run_start[k], run_start[k] + run_count[k]):
                if prefix[base + run_last[r]] != prefix[base + run_before[r]]:
                    return False
            return True
    return True


@njit(cache=True)
def heuristic_value(key, hp, cos_b, sin_b, field, field_cols) -> float:
    """h of a lattice state key; ``hp`` as built by :func:`heuristic_params`."""
    (bins, width, pad, cell, cx, cy, half, tail, k, rate, wx, delta, step, offset,
     factor) = (hp[0], hp[1], hp[2], hp[3], hp[4], hp[5], hp[6], hp[7], hp[8], hp[9], hp[10],
                hp[11], hp[12], hp[13], hp[14])
    side = key % 2
    rest = key // 2
    b = rest % int(bins)
    c = rest // int(bins)
    w = int(width)
    x = (c % w - pad + 0.5) * cell
    y = (c // w - pad + 0.5) * cell
    h = k * max(0.0, math.hypot(x - cx, y - cy) - half) + tail
    if rate > 0.0:
        wy = -delta if side == 0 else delta
        px = x + cos_b[b] * wx - sin_b[b] * wy
        py = y + sin_b[b] * wx + cos_b[b] * wy
        col = int(math.floor((px / cell + pad - 0.5) / step + 0.5))
        row = int(math.floor((py / cell + pad - 0.5) / step + 0.5))
        rows = len(field) // field_cols
        if row < 0 or row >= rows or col < 0 or col >= field_cols:
            return np.inf
        v = field[row * field_cols + col]
        if v == np.inf:
            return np.inf
        h = max(h, rate * max(0.0, (v - offset) / factor))
    return h


@njit(cache=True, inline="always")
def _push(heap_f, heap_g, heap_k, size, f, g, key):
    i = size
    while i > 0:
        parent = (i - 1) // 2
        pf, pg = heap_f[parent], heap_g[parent]
        if pf < f or (pf == f and pg >= g):
            break
        heap_f[i], heap_g[i], heap_k[i] = pf, pg, heap_k[parent]
        i = parent
    heap_f[i], heap_g[i], heap_k[i] = f, g, key
    return size + 1


@njit(cache=True, inline="always")
def _pop(heap_f, heap_g, heap_k, size):
    size -= 1
    if size > 0:
        lf, lg, lk = heap_f[size], heap_g[size], heap_k[size]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            if child + 1 < size:
                f1, g1, f2, g2 = heap_f[child], heap_g[child], heap_f[child + 1], heap_g[child + 1]
                if f2 < f1 or (f2 == f1 and g2 > g1):
                    child += 1
            cf, cg = heap_f[child], heap_g[child]
            if lf < cf or (lf == cf and lg >= cg):
                break
            heap_f[i], heap_g[i], heap_k[i] = cf, cg, heap_k[child]
            i = child
        heap_f[i], heap_g[i], heap_k[i] = lf, lg, lk
    return size


@njit(cache=True)
def push_seed(key, g_seed, parent_code, eps, state, hp, cos_b, sin_b, field, field_cols):
    """Put a successor of a start stance into OPEN (``parent_code``: start key + 4)."""
    g, parent, flags, goal_cost, heap_f, heap_g, heap_k, ints, floats = state
    h = heuristic_value(key, hp, cos_b, sin_b, field, field_cols)
    if h == np.inf:
        return
    if g[key] == 0.0 or g_seed < g[key]:
        g[key] = g_seed
        parent[key] = parent_code
        flags[key] = (flags[key] & 3) | 1  # a start successor's landing is free
        ints[0] = _push(heap_f, heap_g, heap_k, ints[0], g_seed + eps * h, g_seed, key)


@njit(cache=True)
def search_kernel(tables, covers, dist, prefix, swept, state, hp, cos_b, sin_b, field,
                  field_cols, goal_hp, max_expansions, scratch_ok, scratch_stamp):
    """Run A* (ε = floats[1]) until FOUND, EXHAUSTED, YIELD (CHUNK expansions or the
    expansion limit) or NEED_GOAL (ints[2]: the key whose goal step Python must compute)."""
    (cand_start, cand_count, group_start, group_count, member_start, member_count, members,
     key_off, cell_off, costs, land, sweep) = tables
    g, parent, flags, goal_cost, heap_f, heap_g, heap_k, ints, floats = state
    bins = int(hp[0])
    w = int(hp[1])
    pad, cell = hp[2], hp[3]
    eps = floats[1]
    gx_l, gy_l, gx_r, gy_r, tail_l, tail_r, max_reach = (goal_hp[0], goal_hp[1], goal_hp[2],
                                                         goal_hp[3], goal_hp[4], goal_hp[5],
                                                         goal_hp[6])
    chunk_end = ints[1] + CHUNK
    chosen = np.empty(64, np.int64)
    while ints[0] > 0:
        if ints[0] + 64 > len(heap_f):
            return -1  # the caller grows the heap and resumes
        f, gs, s = heap_f[0], heap_g[0], heap_k[0]
        if gs > g[s] or (flags[s] & CLOSED and gs == g[s]):
            ints[0] = _pop(heap_f, heap_g, heap_k, ints[0])  # stale
            continue
        if floats[0] <= f:
            return FOUND
        side = s % 2
        rest = s // 2
        b = rest % bins
        c = rest // bins
        if goal_cost[s] == 0.0:  # goal step unknown: a cheap necessary test first
            x = (c % w - pad + 0.5) * cell
            y = (c // w - pad + 0.5) * cell
            if side == 0:
                near = tail_l >= 0.0 and math.hypot(gx_r - x, gy_r - y) <= max_reach
            else:
                near = tail_r >= 0.0 and math.hypot(gx_l - x, gy_l - y) <= max_reach
            if near:
                ints[2] = s
                return NEED_GOAL
            goal_cost[s] = -1.0
        if ints[1] >= chunk_end or ints[1] >= max_expansions:
            return YIELD
        ints[0] = _pop(heap_f, heap_g, heap_k, ints[0])
        flags[s] |= CLOSED
        ints[1] += 1
        if goal_cost[s] > 0.0 and gs + goal_cost[s] < floats[0]:
            floats[0] = gs + goal_cost[s]
            ints[3] = s
        t = side * bins + b
        base = 2 * c * bins
        stamp = ints[1]
        n_out = 0
        for gi in range(group_start[t], group_start[t] + group_count[t]):
            for mi in range(member_start[gi], member_start[gi] + member_count[gi]):
                m = members[mi]
                if scratch_stamp[m] == stamp:
                    ok = scratch_ok[m]
                else:
                    key = base + key_off[m]
                    fl = flags[key] & 3
                    if fl == 0:
                        target = c + cell_off[m]
                        fp = land[m]
                        free = _cells_free(dist, prefix, target, fp, covers)
                        fl = 1 if free else 2
                        flags[key] = (flags[key] & ~np.uint8(3)) | fl
                    if fl == 2:
                        ok = False
                    elif swept:
                        ok = _cells_free(dist, prefix, c, sweep[m], covers)
                    else:
                        ok = True
                    scratch_stamp[m] = stamp
                    scratch_ok[m] = ok
                if ok:
                    seen = False
                    for j in range(n_out):
                        if chosen[j] == m:
                            seen = True
                    if not seen:
                        chosen[n_out] = m
                        n_out += 1
                    break
        for j in range(n_out):
            m = chosen[j]
            key = base + key_off[m]
            ng = gs + costs[m]
            if g[key] != 0.0 and ng >= g[key]:
                continue
            h = heuristic_value(key, hp, cos_b, sin_b, field, field_cols)
            if h == np.inf:
                continue
            g[key] = ng
            parent[key] = s + 4
            flags[key] &= ~np.uint8(CLOSED)  # re-open
            ints[0] = _push(heap_f, heap_g, heap_k, ints[0], ng + eps * h, ng, key)
    return FOUND if floats[0] < np.inf else EXHAUSTED


# --- Python side ------------------------------------------------------------------------------
def heuristic_params(problem, name: str, field=None) -> tuple[np.ndarray, np.ndarray]:
    """(hp, field values flat) of a heuristic for :func:`heuristic_value`."""
    lattice, terrain = problem.lattice, problem.terrain
    goals = problem.goals
    half = 0.5 * math.hypot(goals[0][0] - goals[1][0], goals[0][1] - goals[1][1])
    cx, cy = 0.5 * (goals[0][0] + goals[1][0]), 0.5 * (goals[0][1] + goals[1][1])
    k = 1.0 if name == "euclidean" else 1.0 + lattice.step_cost / lattice.reach.max_reach
    hp = [lattice.bins, problem.cols, terrain.pad, lattice.cell, cx, cy, half,
          2 * half + lattice.step_cost, k]
    if field is None:
        hp += [0.0, 0.0, 0.0, 1.0, 0.0, 1.0]
        values = np.zeros(1)
    else:
        from nao_footstep_planner.geodesic import STENCIL_FACTOR
        bound = field.bound
        hp += [bound.rate, bound.wx, bound.delta, field.step, field.offset, STENCIL_FACTOR]
        values = np.ascontiguousarray(field.values.ravel(), np.float64)
    return np.array(hp, np.float64), values


def angle_tables(lattice) -> tuple[np.ndarray, np.ndarray]:
    angles = [lattice.angle(b) for b in range(lattice.bins)]
    return (np.array([math.cos(a) for a in angles]), np.array([math.sin(a) for a in angles]))


def compiled_astar(problem, heuristic_name: str, epsilon: float = 1.0,
                   time_limit: float = math.inf, max_expansions: int = 10**9,
                   field=None) -> SearchResult:
    """A* (ε = 1) or weighted A* on a 2D :class:`FootstepProblem` with the compiled kernel;
    ``field``: the :class:`~nao_footstep_planner.geodesic.GeodesicField` of the geodesic
    heuristic (None for euclidean / euclidean_step)."""
    from nao_footstep_planner.planner import START_KEYS

    started = time.perf_counter()
    expander = problem.expander
    packed = packed_tables(expander)
    size = 2 * problem.terrain.shape[0] * problem.terrain.shape[1] * problem.bins
    capacity = 1 << 20
    state = [np.zeros(size), np.zeros(size, np.int64), np.zeros(size, np.uint8),
             np.zeros(size), np.empty(capacity), np.empty(capacity),
             np.empty(capacity, np.int64), np.array([0, 0, -1, -1], np.int64),
             np.array([np.inf, epsilon])]
    hp, values = heuristic_params(problem, heuristic_name, field)
    cos_b, sin_b = angle_tables(problem.lattice)
    cols = field.values.shape[1] if field is not None else 1
    goals = problem.goals
    tails = problem.tail_cost
    goal_hp = np.array([goals[0][0], goals[0][1], goals[1][0], goals[1][1],
                        tails.get(0, -1.0), tails.get(1, -1.0), problem.max_reach])
    ints, floats = state[7], state[8]
    goal_from_start = None
    for start in START_KEYS.values():
        for k, cost, _ in problem.expand(start):
            if k == GOAL:
                if cost < floats[0]:
                    floats[0], goal_from_start = cost, start
                continue
            push_seed(k, cost, start + 4, epsilon, tuple(state), hp, cos_b, sin_b, values, cols)
    distance = np.frombuffer(expander.distance, np.float32)
    prefix = np.frombuffer(expander.prefix, np.int32)
    scratch_ok = np.zeros(packed.n_candidates, np.bool_)
    scratch_stamp = np.full(packed.n_candidates, -1, np.int64)
    deadline = started + time_limit
    result = SearchResult()
    while True:
        code = search_kernel(packed.tables, packed.covers, distance, prefix, expander.swept,
                             tuple(state), hp, cos_b, sin_b, values, cols, goal_hp,
                             max_expansions, scratch_ok, scratch_stamp)
        if code == NEED_GOAL:
            s = int(ints[2])
            ix, iy, b, side = problem.unpack(s)
            x, y = problem.terrain.centre(ix, iy)
            cost = problem._goal_cost((x, y, problem.lattice.angle(b)), side, 0.0)
            state[3][s] = -1.0 if cost is None else cost
            continue
        if code == -1:  # grow the heap
            for i in (4, 5, 6):
                grown = np.empty(2 * len(state[i]), state[i].dtype)
                grown[:len(state[i])] = state[i]
                state[i] = grown
            continue
        if code == YIELD:
            if ints[1] >= max_expansions:
                result.stop_reason = "expansion_limit"
                break
            if time.perf_counter() > deadline:
                result.stop_reason = "time_limit"
                break
            continue
        result.stop_reason = ("optimal" if epsilon <= 1.0 else "epsilon_reached") \
            if code == FOUND else "exhausted"
        break
    result.expansions = int(ints[1])
    result.elapsed = time.perf_counter() - started
    g_goal = float(floats[0])
    if code == FOUND and g_goal < math.inf:
        last = int(ints[3])
        if last < 0:
            path = [goal_from_start, GOAL]
        else:
            path = [last, GOAL]
            parent = state[1]
            while True:
                code_p = int(parent[path[0]]) - 4
                path.insert(0, code_p)
                if code_p < 0:
                    break
        result.solutions.append(Solution(path, g_goal, max(1.0, epsilon), result.elapsed,
                                         result.expansions))
    return result


def warm_up() -> None:
    """Compile (or load from the cache) the kernels on a tiny problem."""
    hp = np.array([4, 8, 2, 0.01, 0, 0, 0.05, 0.11, 1.0, 0, 0, 0, 1, 0, 1], np.float64)
    cs = np.ones(4)
    heuristic_value(10, hp, cs, cs, np.zeros(1), 1)
    i64 = np.int64
    z = np.zeros(1, i64)
    zf = np.zeros(1)
    tables = (z, z, z, z, z, z, z, z, z, zf, z, z)
    covers = (z, zf, z, z, z, zf, zf, z, z, z, z)
    state = (np.zeros(8), np.zeros(8, i64), np.zeros(8, np.uint8), np.zeros(8), np.empty(8),
             np.empty(8), np.empty(8, i64), np.array([0, 0, -1, -1], i64),
             np.array([np.inf, 1.0]))
    push_seed(2, 0.1, 2, 1.0, state, hp, cs, cs, np.zeros(1), 1)
    search_kernel(tables, covers, np.zeros(1, np.float32), np.zeros(1, np.int32), True, state,
                  hp, cs, cs, np.zeros(1), 1, np.zeros(7), 0, np.zeros(1, np.bool_),
                  np.zeros(1, i64))
