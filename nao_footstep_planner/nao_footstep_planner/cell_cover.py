"""Cell sets of footprints and sweeps, and their fast tests against a 2D obstacle grid.

A footprint or sweep is a set S of lattice cells relative to a base cell. Whether S contains a
blocked cell is decided, for most placements, by a few look-ups in the distance map D (metres
from each cell centre to the nearest blocked cell centre), as the anchor does with its
circumcircle/incircle tests, but with several discs (a :class:`CellCover`):

- **free** if D at the centre cell of the enclosing disc exceeds the disc's radius (at least the
  largest distance from that cell to a cell of S), or else if that holds for every *tile* disc
  (the tiles together contain S);
- **blocked** if, at some tile centre, D is below the tile's depth (at most the distance from
  the tile centre to the nearest cell centre outside S): the nearest blocked cell then lies in
  S;
- **exactly** as soon as a tile is neither (from S as row runs [first, last] and per-row prefix
  sums of the blocked grid: a run holds a blocked cell iff the prefix sum grows over it).

Tiles are tried deepest first, so obstacles inside S are usually found before a boundary tile
sends the test to the exact path.

The three answers equal the cell-by-cell test; the discs only make it cheaper. Offsets are kept
as (dcol, drow) and turned into flat indices for one map width by :meth:`CellCover.flat`.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass

import numpy as np

SLACK = 1e-6  # m: float32 distance-map rounding is far below this
TILE = 0.05  # m: side of the tiles of the disc covers


@dataclass(frozen=True)
class CellSet:
    """Cells relative to a base cell, with a circle (centre cell, radius [m]) containing all of
    their centres, and per cell the IHM clearance [m] (sweeps only)."""

    rows: np.ndarray
    cols: np.ndarray
    centre: tuple[int, int]  # (dix, diy)
    radius: float
    clearance: np.ndarray | None = None


@dataclass(frozen=True)
class CellCover:
    """Disc tests and row runs of one cell set; offsets (dcol, drow) relative to the base
    cell, radii and depths in metres."""

    enclosing: tuple[int, int, float]  # (dcol, drow, radius)
    tiles: np.ndarray  # (T, 4): dcol, drow, radius, depth; deepest first
    runs: np.ndarray  # (R, 3): drow, first dcol, last dcol of each run of S

    def flat(self, width: int) -> FlatCover:
        """The same tests as flat indices into arrays of row length ``width``."""
        return flatten([self], width)[0]


@dataclass(frozen=True)
class FlatCover:
    """:class:`CellCover` for one map width (see :func:`cells_free`): tiles (offset, radius,
    depth) and runs (offset of the cell before the run, offset of its last cell)."""

    centre: int
    radius: float
    tiles: tuple[tuple[int, float, float], ...]
    runs: tuple[tuple[int, int], ...]


def flatten(covers: list[CellCover], width: int) -> list[FlatCover]:
    """:meth:`CellCover.flat` of many covers at once."""
    tiles = np.concatenate([c.tiles for c in covers]) if covers else np.zeros((0, 4))
    runs = np.concatenate([c.runs for c in covers]) if covers else np.zeros((0, 3), int)
    offsets = (tiles[:, 1].astype(np.int64) * width + tiles[:, 0].astype(np.int64)).tolist()
    tile_list = list(zip(offsets, (tiles[:, 2] + SLACK).tolist(), (tiles[:, 3] - SLACK).tolist(),
                         strict=True))
    row = runs[:, 0].astype(np.int64) * width
    run_list = list(zip((row + runs[:, 1] - 1).tolist(), (row + runs[:, 2]).tolist(),
                        strict=True))
    out, t, r = [], 0, 0
    for c in covers:
        ec, er, radius = c.enclosing
        nt, nr = len(c.tiles), len(c.runs)
        out.append(FlatCover(er * width + ec, radius + SLACK, tuple(tile_list[t:t + nt]),
                             tuple(run_list[r:r + nr])))
        t, r = t + nt, r + nr
    return out


def cover_cells(cover: CellCover) -> tuple[np.ndarray, np.ndarray]:
    """(dcol, drow) of every cell of a cover's set, from its row runs, row by row."""
    runs = np.asarray(cover.runs, np.int64).reshape(-1, 3)
    count = runs[:, 2] - runs[:, 1] + 1
    cols = np.repeat(runs[:, 1], count) + np.arange(int(count.sum())) - np.repeat(
        np.cumsum(count) - count, count)
    return cols, np.repeat(runs[:, 0], count)


def differences(covers: list[CellCover], removed: list[list[tuple[CellCover, int, int]]],
                cell: float, tile: float) -> list[CellCover]:
    """Per cover ``covers[i]``, the cover of its cells outside the covers of ``removed[i]``
    (each placed at (dcol, drow)), with the same enclosing disc centre, in one batch (on one
    boolean raster per cover, a window around the base cell).

    Its tiles are the squares of ``tile`` [m] (centred on multiples of their side, as in the
    hull covers) that hold a cell of the difference, with depth 0: a blocked cell is found by
    the row runs, a free set by the tiles' discs. An empty difference gets radius -1: it is
    always free."""
    n = len(covers)
    if n == 0:
        return []
    t = max(1, int(round(tile / cell))) | 1
    half = t // 2
    runs = np.concatenate([np.asarray(c.runs, np.int64).reshape(-1, 3) for c in covers])
    owner = np.repeat(np.arange(n), [len(c.runs) for c in covers])
    k = int(math.ceil(max(int(np.abs(runs).max(initial=0)) - half, 0) / t))
    w = k * t + half  # window -w..w: (2k + 1) tiles of t cells, centres at multiples of t
    size = 2 * w + 1
    steps = np.zeros((n, size, size + 1), np.int8)
    np.add.at(steps, (owner, runs[:, 0] + w, runs[:, 1] + w), 1)
    np.add.at(steps, (owner, runs[:, 0] + w, runs[:, 2] + w + 1), -1)
    mask = np.cumsum(steps, axis=2, dtype=np.int8)[:, :, :size] > 0
    rasters: dict[int, tuple[np.ndarray, int, int]] = {}  # id -> (free mask, col0, row0)
    for i, others in enumerate(removed):
        for other, dcol, drow in others:
            found = rasters.get(id(other))
            if found is None:
                col, row = cover_cells(other)
                keep = np.ones((row.max() - row.min() + 1, col.max() - col.min() + 1), bool)
                keep[row - row.min(), col - col.min()] = False
                found = rasters[id(other)] = (keep, int(col.min()), int(row.min()))
            keep, c0, r0 = found
            c0, r0 = c0 + dcol + w, r0 + drow + w
            c1, r1 = c0 + keep.shape[1], r0 + keep.shape[0]
            a0, b0 = max(c0, 0), max(r0, 0)
            a1, b1 = min(c1, size), min(r1, size)
            if a0 < a1 and b0 < b1:
                mask[i, b0:b1, a0:a1] &= keep[b0 - r0:b1 - r0, a0 - c0:a1 - c0]
    edges = np.diff(np.pad(mask, ((0, 0), (0, 0), (1, 1))).astype(np.int8), axis=2)
    run_owner, run_row, run_first = np.nonzero(edges == 1)  # owner- then row-major
    run_last = np.nonzero(edges == -1)[2] - 1
    all_runs = np.column_stack([run_row - w, run_first - w, run_last - w])
    run_bounds = np.searchsorted(run_owner, np.arange(n + 1))
    centre = np.array([c.enclosing[:2] for c in covers], np.int64)
    cell_owner, cell_row, cell_col = np.nonzero(mask)
    radius = np.full(n, -1.0)
    np.maximum.at(radius, cell_owner, np.hypot(cell_col - w - centre[cell_owner, 0],
                                               cell_row - w - centre[cell_owner, 1]) * cell)
    blocks = mask.reshape(n, 2 * k + 1, t, 2 * k + 1, t).any(axis=(2, 4))
    tile_owner, tile_row, tile_col = np.nonzero(blocks)
    tiles = np.column_stack([(tile_col - k) * t, (tile_row - k) * t,
                             np.full(len(tile_owner), half * math.sqrt(2.0) * cell),
                             np.zeros(len(tile_owner))]).astype(float)
    tile_bounds = np.searchsorted(tile_owner, np.arange(n + 1))
    return [CellCover((int(centre[i, 0]), int(centre[i, 1]), float(radius[i])),
                      tiles[tile_bounds[i]:tile_bounds[i + 1]],
                      all_runs[run_bounds[i]:run_bounds[i + 1]]) for i in range(n)]


def row_prefix(blocked: np.ndarray) -> array:
    """Flat per-row running count of blocked cells, for the exact test of :func:`cells_free`
    (runs never start in column 0: the terrain has a border of padding cells)."""
    return array("i", np.cumsum(blocked, axis=1, dtype=np.int32).ravel().tolist())


def cells_free(distance, prefix, base: int, cover: FlatCover) -> bool:
    """Whether no cell of ``cover`` placed at flat cell ``base`` is blocked. ``distance`` is
    the flat distance map (any sequence of floats [m]), ``prefix`` :func:`row_prefix`."""
    if distance[base + cover.centre] > cover.radius:
        return True
    for offset, radius, depth in cover.tiles:  # deepest first
        d = distance[base + offset]
        if d < depth:
            return False
        if d <= radius:
            for before, last in cover.runs:
                if prefix[base + last] != prefix[base + before]:
                    return False
            return True
    return True
