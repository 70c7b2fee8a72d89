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
