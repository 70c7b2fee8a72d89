"""A compiled (numba) A*, weighted A* and ARA* on the 2D lattice: the same graph as
:class:`~nao_footstep_planner.planner.FootstepProblem` with
:class:`~nao_footstep_planner.expansion.Expander`, at 3-6 µs per expansion (the Python core:
25-50 µs).

The Python core (:mod:`~nao_footstep_planner.search`) stays the reference and runs everything
else (the rtr heuristic, height maps, recorded expansions, the aborting local planner). Here:

- **Tables** (:class:`PackedTables`): every compiled step table of a map width flattened into
  arrays (candidates' key / cell offsets, costs, yaw bins, landing and sweep covers; the
  actions' candidate groups), built once per width and cached with the tables.
- **Search state**: one 16-byte record per state key ``2 * (cell * bins + b) + side``
  (:data:`NODE`: g, 0 = not reached, every lattice state's g being positive; parent + 4; the
  pass in which the state was closed; flags: landing free / blocked, in INCONS), so that a
  successor costs one cache line, and the goal-step cost (0 unknown, -1 none) beside it.
  Both are lazily mapped anonymous memory (:func:`lazy_zeros`), so only the explored part of
  the 30 M keys costs memory.
- **OPEN**: a binary heap of (f, g, key) rows, f = g + ε h, ties towards larger g (= smaller
  h, as the Python core), lazy deletion.
- **Clear stances**: when the distance map at a stance's cell exceeds its table's reach (the
  farthest cell of any candidate's landing or sweep cover, about 0.4 m), every candidate is
  free without a test (most expansions away from walls).
- **Passes** (ARA*'s ImprovePath, :class:`CompiledSearch`): with ε > 1 a closed state whose g
  improves goes into INCONS; between passes OPEN ∪ INCONS is re-keyed with the next ε
  (:func:`rebuild_open`), and the pass number advances, which opens every closed state. With
  ε = 1 such a state is re-opened instead, so A* stays optimal with an admissible heuristic
  that is not exactly consistent (:mod:`~nao_footstep_planner.geodesic`).
- **Heuristics** euclidean, euclidean_step, geodesic and dijkstra, evaluated in the kernel
  with the same formulas as their Python versions (the dijkstra one on the same coarse
  distance field).
- The continuous **goal step** of a state is computed in Python (the exact
  ``FootstepProblem._goal_cost``) when such a state is first about to be expanded: the kernel
  returns, and resumes (also every ``CHUNK`` expansions, so the caller can read the clock).

``@njit(cache=True)``: the machine code is cached in ``__pycache__``;
:func:`warm_up` compiles (or loads) it.
"""

from __future__ import annotations

import math
import mmap
import time

import numpy as np
from numba import njit

from nao_footstep_planner.cell_cover import SLACK
from nao_footstep_planner.expansion import Expander
from nao_footstep_planner.search import GOAL, SearchResult, anytime_passes

CHUNK = 2000  # expansions between two returns to Python (clock and expansion limit): ~10 ms
NEED_GOAL, YIELD, FOUND, EXHAUSTED = 1, 2, 3, 4
INCONS = 4  # flag bit: the key is in the INCONS list; bits 0-1: landing 1 free, 2 blocked
MEMBER = 8  # flag bit, only inside :func:`rebuild_open`
DIJKSTRA = 1.0  # hp[15]: the dijkstra heuristic (0: euclidean, euclidean_step, geodesic)
HP_TURNING = 24  # hp[24 + b]: the dijkstra heuristic's turning term of yaw bin b
# one search state's record: g (0 = not reached), parent key + 4, the pass that closed it, flags
# (16 bytes: the few records a successor touches share a cache line)
NODE = np.dtype([("g", "f8"), ("parent", "i4"), ("closed", "u2"), ("flags", "u1"),
                 ("spare", "u1")])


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
        dix, diy, to_bin = [], [], []
        member_start, member_count, members = [], [], []
        # per table: the largest distance from the stance cell centre to a cell of any of its
        # candidates' landing or sweep covers [m]: farther from every blocked cell, all free
        footprints, cell = expander.checker.footprint_covers(), expander.lattice.cell
        reach = []
        for side in (0, 1):
            for b in range(bins):
                ct = expander.compiled(side, b)
                first = len(key_off)
                cand_start.append(first)
                cand_count.append(len(ct.entries))
                key_off += ct.key_offsets
                cell_off += ct.cell_offsets
                costs += ct.costs
                far = 0.0
                for e in ct.entries:
                    to_x, to_y, tb, _ = ct.table.rows[e]
                    dix.append(to_x)
                    diy.append(to_y)
                    to_bin.append(tb)
                    ec, er, radius = footprints[(tb, ct.swing)].enclosing
                    far = max(far, math.hypot(to_x + ec, to_y + er) * cell + radius)
                    ec, er, radius = ct.table.covers[e].enclosing
                    far = max(far, math.hypot(ec, er) * cell + radius)
                reach.append(far + SLACK)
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
                       np.array(costs, np.float64), np.array(land, i64), np.array(sweep, i64),
                       np.array(dix, i64), np.array(diy, i64), np.array(to_bin, i64))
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
        self.reach = np.array(reach)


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
    side = key % 2
    rest = key // 2
    b = rest % int(hp[0])
    c = rest // int(hp[0])
    w = int(hp[1])
    return _heuristic_at(c % w, c // w, b, side, hp, cos_b, sin_b, field, field_cols)


@njit(cache=True, inline="always")
def _heuristic_at(ix, iy, b, side, hp, cos_b, sin_b, field, field_cols) -> float:
    """h of the state in padded cell (ix, iy), yaw bin b, foot side."""
    (pad, cell, cx, cy, half, tail, k, rate, wx, delta, step, offset,
     factor) = (hp[2], hp[3], hp[4], hp[5], hp[6], hp[7], hp[8], hp[9], hp[10],
                hp[11], hp[12], hp[13], hp[14])
    x = (ix - pad + 0.5) * cell
    y = (iy - pad + 0.5) * cell
    if hp[15] == DIJKSTRA:
        return _dijkstra_value(x, y, b, side, hp, cos_b, sin_b, field, field_cols)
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
def _dijkstra_value(x, y, b, side, hp, cos_b, sin_b, field, field_cols) -> float:
    """The ``dijkstra`` heuristic (:func:`~nao_footstep_planner.heuristics.make_heuristic`):
    ``max(w max(D - s/2, ‖p - g_F‖), t |θ_g - θ|) + tail`` with ``D`` interpolated bilinearly
    in the coarse distance field (``field``, row-major, ``field_cols`` wide) as
    :meth:`~nao_footstep_planner.heuristics.DistanceField.distance` does."""
    pad, cell, half, tail = hp[2], hp[3], hp[6], hp[7]  # the terrain's padding and cell
    walk, factor = hp[16], hp[23]
    own_x, own_y = (hp[19], hp[20]) if side == 0 else (hp[21], hp[22])
    u = (x / cell + pad) / factor - 0.5
    v = (y / cell + pad) / factor - 0.5
    c0, r0 = int(math.floor(u)), int(math.floor(v))
    rows = len(field) // field_cols
    cols = field_cols
    if not (0 <= r0 < rows - 1 and 0 <= c0 < cols - 1):
        r, c = int(round(v)), int(round(u))
        d = field[r * cols + c] if 0 <= r < rows and 0 <= c < cols else np.inf
    else:
        a, bb = u - c0, v - r0
        i = r0 * cols + c0
        q00, q01, q10, q11 = field[i], field[i + 1], field[i + cols], field[i + cols + 1]
        if q00 == np.inf or q01 == np.inf or q10 == np.inf or q11 == np.inf:
            j = 2 * int(round(bb)) + int(round(a))
            d = q00 if j == 0 else (q01 if j == 1 else (q10 if j == 2 else q11))
        else:
            d = (1 - bb) * ((1 - a) * q00 + a * q01) + bb * ((1 - a) * q10 + a * q11)
    if d == np.inf:
        return np.inf
    walking = walk * max(d - half, math.hypot(x - own_x, y - own_y)) + tail
    return max(walking, hp[HP_TURNING + b])


@njit(cache=True, inline="always")
def _add_once(chosen, n, m) -> int:
    """Append candidate ``m`` to ``chosen[:n]`` unless it is there (actions can share an
    alternative); the new count."""
    for j in range(n):
        if chosen[j] == m:
            return n
    chosen[n] = m
    return n + 1


@njit(cache=True, inline="always")
def _push(heap, size, f, g, key):
    i = size
    while i > 0:
        parent = (i - 1) // 2
        pf, pg = heap[parent, 0], heap[parent, 1]
        if pf < f or (pf == f and pg >= g):
            break
        heap[i, 0], heap[i, 1], heap[i, 2] = pf, pg, heap[parent, 2]
        i = parent
    heap[i, 0], heap[i, 1], heap[i, 2] = f, g, key
    return size + 1


@njit(cache=True, inline="always")
def _pop(heap, size):
    size -= 1
    if size > 0:
        lf, lg, lk = heap[size, 0], heap[size, 1], heap[size, 2]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            if child + 1 < size:
                f1, g1 = heap[child, 0], heap[child, 1]
                f2, g2 = heap[child + 1, 0], heap[child + 1, 1]
                if f2 < f1 or (f2 == f1 and g2 > g1):
                    child += 1
            cf, cg = heap[child, 0], heap[child, 1]
            if lf < cf or (lf == cf and lg >= cg):
                break
            heap[i, 0], heap[i, 1], heap[i, 2] = cf, cg, heap[child, 2]
            i = child
        heap[i, 0], heap[i, 1], heap[i, 2] = lf, lg, lk
    return size


@njit(cache=True)
def push_seed(key, g_seed, parent_code, eps, state, hp, cos_b, sin_b, field, field_cols):
    """Put a successor of a start stance into OPEN (``parent_code``: start key + 4)."""
    nodes, goal_cost, heap, ints, floats, incons = state
    h = heuristic_value(key, hp, cos_b, sin_b, field, field_cols)
    if h == np.inf:
        return
    node = nodes[key]
    if node.g == 0.0 or g_seed < node.g:
        node.g = g_seed
        node.parent = parent_code
        node.flags = (node.flags & 3) | 1  # a start successor's landing is free
        ints[0] = _push(heap, ints[0], g_seed + eps * h, g_seed, key)


@njit(cache=True)
def search_kernel(tables, covers, dist, prefix, swept, state, hp, cos_b, sin_b, field,
                  field_cols, goal_hp, max_expansions, scratch_ok, scratch_stamp, reach,
                  tunnel):
    """Run one weighted A* pass (ε = floats[1], pass number ints[4]) until FOUND, EXHAUSTED,
    YIELD (CHUNK expansions or the expansion limit) or NEED_GOAL (ints[2]: the key whose goal
    step Python must compute); -1 / -2: the caller grows the heap / the INCONS list.

    A state is closed in this pass iff ``nodes[key].closed == ints[4]``. When a closed state's
    g improves it is re-opened if ints[6] is 1 (A*: optimal also with a heuristic that is only
    admissible) and otherwise put into INCONS (ARA*'s ImprovePath). A non-empty ``tunnel``
    (bool per ``key // 2``) drops the successors it does not mark."""
    (cand_start, cand_count, group_start, group_count, member_start, member_count, members,
     key_off, cell_off, costs, land, sweep, dix, diy, to_bin) = tables
    nodes, goal_cost, heap, ints, floats, incons = state
    current = ints[4]
    reopen = ints[6] == 1
    bins = int(hp[0])
    w = int(hp[1])
    pad, cell = hp[2], hp[3]
    eps = floats[1]
    gx_l, gy_l, gx_r, gy_r, tail_l, tail_r, max_reach = (goal_hp[0], goal_hp[1], goal_hp[2],
                                                         goal_hp[3], goal_hp[4], goal_hp[5],
                                                         goal_hp[6])
    chunk_end = ints[1] + CHUNK
    chosen = np.empty(64, np.int64)  # one successor per action: params.MAX_ACTIONS
    tunnelled = len(tunnel) > 0
    while ints[0] > 0:
        if ints[0] + 64 > len(heap):
            return -1  # the caller grows the heap and resumes
        if ints[5] + 64 > len(incons):
            return -2
        f, gs, s = heap[0, 0], heap[0, 1], int(heap[0, 2])
        here = nodes[s]
        if gs > here.g or (here.closed == current and gs == here.g):
            ints[0] = _pop(heap, ints[0])  # stale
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
        ints[0] = _pop(heap, ints[0])
        here.closed = current
        ints[1] += 1
        if goal_cost[s] > 0.0 and gs + goal_cost[s] < floats[0]:
            floats[0] = gs + goal_cost[s]
            ints[3] = s
        t = side * bins + b
        base = 2 * c * bins
        ix, iy = c % w, c // w
        stamp = ints[1]
        clear = dist[c] > reach[t]  # every landing and sweep of this stance is free
        n_out = 0
        for gi in range(group_start[t], group_start[t] + group_count[t]):
            if clear:  # every candidate is free: each action's nominal entry
                m = members[member_start[gi]]
                n_out = _add_once(chosen, n_out, m)
                continue
            for mi in range(member_start[gi], member_start[gi] + member_count[gi]):
                m = members[mi]
                if scratch_stamp[m] == stamp:
                    ok = scratch_ok[m]
                else:
                    key = base + key_off[m]
                    node = nodes[key]
                    fl = node.flags & 3
                    if fl == 0:
                        target = c + cell_off[m]
                        fp = land[m]
                        free = _cells_free(dist, prefix, target, fp, covers)
                        fl = 1 if free else 2
                        node.flags = (node.flags & ~np.uint8(3)) | fl
                    if fl == 2:
                        ok = False
                    elif swept:
                        ok = _cells_free(dist, prefix, c, sweep[m], covers)
                    else:
                        ok = True
                    scratch_stamp[m] = stamp
                    scratch_ok[m] = ok
                if ok:
                    n_out = _add_once(chosen, n_out, m)
                    break
        for j in range(n_out):
            m = chosen[j]
            key = base + key_off[m]
            if tunnelled and not tunnel[key >> 1]:
                continue
            node = nodes[key]
            ng = gs + costs[m]
            if node.g != 0.0 and ng >= node.g:
                continue
            h = _heuristic_at(ix + dix[m], iy + diy[m], to_bin[m], 1 - side, hp, cos_b, sin_b,
                              field, field_cols)
            if h == np.inf:
                continue
            node.g = ng
            node.parent = s + 4
            if node.closed == current:
                if not reopen:
                    if not node.flags & INCONS:
                        node.flags |= INCONS
                        incons[ints[5]] = key
                        ints[5] += 1
                    continue
                node.closed = 0  # re-open
            ints[0] = _push(heap, ints[0], ng + eps * h, ng, key)
    return FOUND if floats[0] < np.inf else EXHAUSTED


@njit(cache=True)
def rebuild_open(state, eps, write, hp, cos_b, sin_b, field, field_cols, out):
    """OPEN ∪ INCONS of the finished pass: returns (min of g + h over them, their number).

    With ``write``: the members go into the heap ``out`` with the keys g + ε h of the next
    pass (ε = ``eps``), INCONS is emptied and the pass number advances (which opens every
    closed state again)."""
    nodes, goal_cost, heap, ints, floats, incons = state
    current = ints[4]
    lowest = np.inf
    n = 0
    for part in range(2):
        count = ints[0] if part == 0 else ints[5]
        for i in range(count):
            if part == 0:
                key, gs = int(heap[i, 2]), heap[i, 1]
                if gs > nodes[key].g or nodes[key].closed == current:
                    continue  # stale, or expanded in the pass
            else:
                key = incons[i]
                gs = nodes[key].g
            node = nodes[key]
            if node.flags & MEMBER:
                continue
            node.flags |= MEMBER
            h = heuristic_value(key, hp, cos_b, sin_b, field, field_cols)
            if h == np.inf:
                continue
            lowest = min(lowest, gs + h)
            if write:
                n = _push(out, n, gs + eps * h, gs, key)
            else:
                n += 1
    for part in range(2):  # clear the marks
        count = ints[0] if part == 0 else ints[5]
        for i in range(count):
            key = int(heap[i, 2]) if part == 0 else incons[i]
            node = nodes[key]
            node.flags &= ~np.uint8(MEMBER | (INCONS if write else 0))
    if write:
        ints[0] = n
        ints[5] = 0
        ints[4] = current + 1
        floats[1] = eps
    return lowest, n


# --- Python side ------------------------------------------------------------------------------
def heuristic_params(problem, name: str, field=None) -> tuple[np.ndarray, np.ndarray, int]:
    """(hp, field values flat, field columns) of a heuristic for :func:`heuristic_value`;
    ``field``: the geodesic heuristic's :class:`~nao_footstep_planner.geodesic.GeodesicField`
    (the dijkstra heuristic's field is taken from ``problem.h``)."""
    lattice, terrain = problem.lattice, problem.terrain
    goals = problem.goals
    half = 0.5 * math.hypot(goals[0][0] - goals[1][0], goals[0][1] - goals[1][1])
    cx, cy = 0.5 * (goals[0][0] + goals[1][0]), 0.5 * (goals[0][1] + goals[1][1])
    k = 1.0 if name == "euclidean" else 1.0 + lattice.step_cost / lattice.reach.max_reach
    hp = [lattice.bins, problem.cols, terrain.pad, lattice.cell, cx, cy, half,
          2 * half + lattice.step_cost, k]
    extra = [0.0] * 8
    values, cols = np.zeros(1), 1
    if name == "dijkstra":
        h = problem.h
        distance = h.distance_field
        hp += [0.0, 0.0, 0.0, 1.0, 0.0, 1.0, DIJKSTRA]
        extra = [*h.rates, h.goal_yaw, goals[0][0], goals[0][1], goals[1][0], goals[1][1],
                 distance.factor]
        values = np.ascontiguousarray(distance.values.ravel(), np.float64)
        cols = distance.shape[1]
    elif field is None:
        hp += [0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0]
    else:
        from nao_footstep_planner.geodesic import STENCIL_FACTOR
        bound = field.bound
        hp += [bound.rate, bound.wx, bound.delta, field.step, field.offset, STENCIL_FACTOR, 0.0]
        values = np.ascontiguousarray(field.values.ravel(), np.float64)
        cols = field.values.shape[1]
    turning = [0.0] * lattice.bins
    if name == "dijkstra":  # tail + turn |θ_g - θ| per yaw bin, as DijkstraHeuristic
        cos_b, sin_b = angle_tables(lattice)
        turn, goal_yaw, tail = extra[1], extra[2], hp[7]
        turning = [turn * abs((goal_yaw - math.atan2(s, c) + math.pi) % (2 * math.pi) - math.pi)
                   + tail for c, s in zip(cos_b.tolist(), sin_b.tolist(), strict=True)]
    return np.array(hp + extra + turning, np.float64), values, cols


def fits(problem) -> bool:
    """Whether a problem's state keys fit the records' 32-bit parent field (maps up to about
    4,000 x 4,000 cells at 64 yaw bins); larger ones run in the Python core."""
    return state_count(problem) + 4 < 2**31


def state_count(problem) -> int:
    return 2 * problem.terrain.shape[0] * problem.terrain.shape[1] * problem.bins


def lazy_zeros(n: int, dtype) -> np.ndarray:
    """A zeroed array in anonymous memory mapped lazily in 4 KB pages.

    ``np.zeros`` of a large array asks the kernel for transparent huge pages
    (``madvise(MADV_HUGEPAGE)``); with the kernel's default ``defrag = madvise`` each first
    touch then compacts and zeroes 2 MB synchronously: a first request touching a few hundred
    pages of these arrays took 0.39 s instead of 25 ms (measured on the wall-gap map)."""
    itemsize = np.dtype(dtype).itemsize
    return np.frombuffer(mmap.mmap(-1, max(1, n) * itemsize), dtype, count=n)


def angle_tables(lattice) -> tuple[np.ndarray, np.ndarray]:
    angles = [lattice.angle(b) for b in range(lattice.bins)]
    return (np.array([math.cos(a) for a in angles]), np.array([math.sin(a) for a in angles]))


class CompiledSearch:
    """The search state of one request in the compiled core, and its passes.

    A :class:`~nao_footstep_planner.search.PassCore`: :meth:`improve_path` runs one pass at
    the current ε; :meth:`next_pass` moves OPEN ∪ INCONS into the next pass's heap.
    :func:`compiled_arastar` runs them through
    :func:`~nao_footstep_planner.search.anytime_passes` (one pass for A* and weighted A*)."""

    def __init__(self, problem, heuristic_name: str, epsilon: float, deadline: float,
                 max_expansions: int, field=None, tunnel: np.ndarray | None = None) -> None:
        """``tunnel``: None, or a bool per ``cell * bins + b`` (both feet): beyond the start
        stances' successors (all of them), the search generates only the states it marks
        (:mod:`~nao_footstep_planner.tunnel`)."""
        from nao_footstep_planner.planner import START_KEYS

        self.problem = problem
        self.deadline, self.max_expansions = deadline, max_expansions
        # a pass stops after ``patience`` s without a cheaper solution ("stalled"), and once
        # a solution is cheaper than ``stop_below`` ("improved")
        self.patience, self.stop_below = math.inf, -math.inf
        self.pass_over = False  # the pass has ended ("") and the next one not begun
        self._cheapest, self._cheaper_at = math.inf, time.perf_counter()
        if not fits(problem):
            raise ValueError("the map has too many states for the compiled core's 32-bit "
                             "parent field: plan in the Python core")
        reopen = epsilon <= 1.0
        expander = problem.expander
        self.packed = packed_tables(expander)
        size = state_count(problem)
        capacity = 1 << 20
        self.state = [lazy_zeros(size, NODE), lazy_zeros(size, np.float64),
                      np.empty((capacity, 3)),
                      np.array([0, 0, -1, -1, 1, 0, int(reopen)], np.int64),
                      np.array([np.inf, epsilon]), np.empty(1 << 16, np.int64)]
        self.hp, self.values, self.cols = heuristic_params(problem, heuristic_name, field)
        self.cos_b, self.sin_b = angle_tables(problem.lattice)
        goals, tails = problem.goals, problem.tail_cost
        self.goal_hp = np.array([goals[0][0], goals[0][1], goals[1][0], goals[1][1],
                                 tails.get(0, -1.0), tails.get(1, -1.0), problem.max_reach])
        self.ints, self.floats = self.state[3], self.state[4]
        self.goal_from_start = None
        self.tunnel = np.zeros(0, np.bool_) if tunnel is None else tunnel
        for start in START_KEYS.values():
            for k, cost, _ in problem.expand(start):
                if k == GOAL:
                    if cost < self.floats[0]:
                        self.floats[0], self.goal_from_start = cost, start
                    continue
                push_seed(k, cost, start + 4, epsilon, tuple(self.state), self.hp, self.cos_b,
                          self.sin_b, self.values, self.cols)
        self.distance = np.frombuffer(expander.distance, np.float32)
        self.prefix = np.frombuffer(expander.prefix, np.int32)
        self.scratch_ok = np.zeros(self.packed.n_candidates, np.bool_)
        self.scratch_stamp = np.full(self.packed.n_candidates, -1, np.int64)

    @property
    def expansions(self) -> int:
        return int(self.ints[1])

    @property
    def g_goal(self) -> float:
        return float(self.floats[0])

    def improve_path(self) -> str:
        """One pass until the goal would be expanded next (""), OPEN is empty ("exhausted"),
        the time / expansion limit ("time_limit" / "expansion_limit"), ``patience`` s
        without a cheaper solution ("stalled"), or a solution cheaper than ``stop_below``
        ("improved"); the last four are checked every CHUNK expansions."""
        problem, state = self.problem, self.state
        deadline, max_expansions = self.deadline, self.max_expansions
        while True:
            code = search_kernel(self.packed.tables, self.packed.covers, self.distance,
                                 self.prefix, problem.expander.swept, tuple(state), self.hp,
                                 self.cos_b, self.sin_b, self.values, self.cols, self.goal_hp,
                                 max_expansions, self.scratch_ok, self.scratch_stamp,
                                 self.packed.reach, self.tunnel)
            if code == NEED_GOAL:
                s = int(self.ints[2])
                ix, iy, b, side = problem.unpack(s)
                x, y = problem.terrain.centre(ix, iy)
                cost = problem._goal_cost((x, y, problem.lattice.angle(b)), side, 0.0)
                state[1][s] = -1.0 if cost is None else cost
                # near the goal these returns can come more often than CHUNK expansions
                if time.perf_counter() > deadline:
                    return "time_limit"
            elif code in (-1, -2):  # grow the heap (2) or INCONS (5)
                i = 2 if code == -1 else 5
                grown = np.empty((2 * len(state[i]),) + state[i].shape[1:], state[i].dtype)
                grown[:len(state[i])] = state[i]
                state[i] = grown
            elif code == YIELD:
                if self.ints[1] >= max_expansions:
                    return "expansion_limit"
                now = time.perf_counter()
                if now > deadline:
                    return "time_limit"
                if self.g_goal < self.stop_below:
                    return "improved"
                if self._stalled(now):
                    return "stalled"
            elif code == FOUND:
                self.pass_over = True
                return ""
            else:
                self.pass_over = self.g_goal < math.inf
                return "" if self.pass_over else "exhausted"

    def _stalled(self, now: float) -> bool:
        """Whether there is a solution and none cheaper came for ``patience`` s."""
        if self.g_goal < self._cheapest:
            self._cheapest, self._cheaper_at = self.g_goal, now
            return False
        return self._cheapest < math.inf and now - self._cheaper_at > self.patience

    def lowest_pending(self) -> float:
        """min over OPEN ∪ INCONS of g + h (the denominator of ARA*'s bound)."""
        return rebuild_open(tuple(self.state), 1.0, False, self.hp, self.cos_b, self.sin_b,
                            self.values, self.cols, np.empty((1, 3)))[0]

    def next_pass(self, epsilon: float) -> None:
        """Start the next pass at ``epsilon`` from OPEN ∪ INCONS (re-opening closed states
        instead of INCONS at ε = 1)."""
        state = self.state
        n = int(self.ints[0] + self.ints[5]) + 64
        out = np.empty((n, 3))
        rebuild_open(tuple(state), epsilon, True, self.hp, self.cos_b, self.sin_b, self.values,
                     self.cols, out)
        state[2] = out
        self.ints[6] = int(epsilon <= 1.0)
        self.pass_over = False

    def path(self) -> list[int]:
        """Keys from a start key to GOAL of the best solution found so far."""
        last = int(self.ints[3])
        if last < 0:
            return [self.goal_from_start, GOAL]
        path = [last, GOAL]
        parent = self.state[0]["parent"]
        while True:
            code = int(parent[path[0]]) - 4
            path.insert(0, code)
            if code < 0:
                return path


def compiled_arastar(problem, heuristic_name: str, initial_epsilon: float,
                     final_epsilon: float = 1.0, epsilon_decrement: float = 0.5,
                     epsilon_factor: float = 1.0, time_limit: float = math.inf,
                     max_expansions: int = 10**9, field=None) -> SearchResult:
    """ARA* on the compiled kernels (``initial_epsilon == final_epsilon``: one weighted A*
    pass, A* at 1; ``field``: the geodesic heuristic's
    :class:`~nao_footstep_planner.geodesic.GeodesicField`, None for the others):
    :func:`~nao_footstep_planner.search.anytime_passes`
    (the schedule, bounds and stop reasons of the Python core) over a
    :class:`CompiledSearch`. Passes with ε > 1 collect improved closed states in INCONS; the
    pass at ε = 1 re-opens them (A*), so that it stays optimal with a heuristic that is
    admissible but not consistent (geodesic)."""
    started = time.perf_counter()
    eps = max(1.0, initial_epsilon)
    final_epsilon = max(1.0, min(final_epsilon, eps))
    search = CompiledSearch(problem, heuristic_name, eps, started + time_limit, max_expansions,
                            field)
    return anytime_passes(search, eps, final_epsilon, epsilon_decrement, epsilon_factor,
                          started + time_limit, started)


_warm = False


def warm_up() -> None:
    """Compile (or load from the cache) the kernels on a tiny problem, once per process."""
    global _warm
    if _warm:
        return
    hp = np.zeros(HP_TURNING + 4)
    hp[:15] = [4, 8, 2, 0.01, 0, 0, 0.05, 0.11, 1.0, 0, 0, 0, 1, 0, 1]
    cs = np.ones(4)
    heuristic_value(10, hp, cs, cs, np.zeros(1), 1)
    hp[15], hp[23] = DIJKSTRA, 1.0
    heuristic_value(10, hp, cs, cs, np.zeros(4), 2)
    hp[15] = 0.0
    i64 = np.int64
    z = np.zeros(1, i64)
    zf = np.zeros(1)
    tables = (z, z, z, z, z, z, z, z, z, zf, z, z, z, z, z)
    covers = (z, zf, z, z, z, zf, zf, z, z, z, z)
    state = (np.zeros(8, NODE), np.zeros(8), np.empty((8, 3)),
             np.array([0, 0, -1, -1, 1, 0, 1], i64), np.array([np.inf, 1.0]),
             np.empty(8, i64))
    push_seed(2, 0.1, 2, 1.0, state, hp, cs, cs, np.zeros(1), 1)
    search_kernel(tables, covers, np.zeros(1, np.float32), np.zeros(1, np.int32), True, state,
                  hp, cs, cs, np.zeros(1), 1, np.zeros(7), 0, np.zeros(1, np.bool_),
                  np.zeros(1, i64), np.zeros(1), np.zeros(0, np.bool_))
    rebuild_open(state, 1.0, False, hp, cs, cs, np.zeros(1), 1, np.empty((1, 3)))
    rebuild_open(state, 1.0, True, hp, cs, cs, np.zeros(1), 1, np.empty((8, 3)))
    _warm = True
