"""Maps resampled onto the footstep lattice: a 2D obstacle grid with its distance map, or a
height map.

Planning happens in the map's *grid frame* (origin at the corner of cell (0, 0), axes along the
grid), so the map's origin yaw is handled once, by :meth:`PlanningGrid.to_grid` and
:meth:`PlanningGrid.to_map`. Lattice cell (ix, iy) of the padded arrays has its centre at grid
coordinates ((ix - pad + 0.5) c, (iy - pad + 0.5) c); ``pad`` cells of border count as outside
the map (blocked), so checks near the edge never index out of the arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

PAD = 48  # cells of blocked border around the map, at least (the planner asks for more when
# a sole grown by its margin, or a sweep, could reach further: FootstepPlanner.pad)


@dataclass(frozen=True)
class MapSource:
    """A map as received: ``data[row, col]`` (row = +y), resolution [m/cell], origin (x, y, yaw)
    of the corner of cell (0, 0)."""

    data: np.ndarray
    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)


def lattice_size(source: MapSource, cell: float) -> tuple[int, int]:
    """(rows, cols) of lattice cells of ``cell`` [m] covering the map, without the border."""
    rows, cols = source.data.shape
    return (int(math.ceil(rows * source.resolution / cell - 1e-9)),
            int(math.ceil(cols * source.resolution / cell - 1e-9)))


class PlanningGrid:
    """Geometry shared by both terrain kinds."""

    def __init__(self, source: MapSource, cell: float, pad: int = PAD) -> None:
        self.cell = cell
        self.pad = pad
        self.origin = source.origin
        self.resolution = source.resolution
        rows, cols = source.data.shape
        self.size = (cols * source.resolution, rows * source.resolution)  # m (x, y)
        self.rows, self.cols = lattice_size(source, cell)
        self.shape = (self.rows + 2 * pad, self.cols + 2 * pad)
        self._cos, self._sin = math.cos(source.origin[2]), math.sin(source.origin[2])
        self.cache: dict = {}  # per-map results of other modules (e.g. the heuristic's graph)

    # --- frames -------------------------------------------------------------------------------
    def to_grid(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        """Map-frame pose -> grid-frame pose."""
        ex, ey = pose[0] - self.origin[0], pose[1] - self.origin[1]
        return (self._cos * ex + self._sin * ey, -self._sin * ex + self._cos * ey,
                pose[2] - self.origin[2])

    def to_map(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        """Grid-frame pose -> map-frame pose."""
        x, y = pose[0], pose[1]
        return (self.origin[0] + self._cos * x - self._sin * y,
                self.origin[1] + self._sin * x + self._cos * y,
                math.remainder(pose[2] + self.origin[2], 2 * math.pi))

    def index(self, x: float, y: float) -> tuple[int, int]:
        """Padded lattice cell (ix, iy) containing grid-frame point (x, y) [m]."""
        return (int(math.floor(x / self.cell)) + self.pad,
                int(math.floor(y / self.cell)) + self.pad)

    def centre(self, ix: int, iy: int) -> tuple[float, float]:
        """Grid-frame centre [m] of padded cell (ix, iy)."""
        return (ix - self.pad + 0.5) * self.cell, (iy - self.pad + 0.5) * self.cell

    def inside(self, x: float, y: float) -> bool:
        """Whether grid-frame point (x, y) [m] lies on the map."""
        return 0.0 <= x < self.size[0] and 0.0 <= y < self.size[1]

    def map_bounds(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) [m] of the map in the grid frame."""
        return 0.0, 0.0, self.size[0], self.size[1]

    def _resample(self, data: np.ndarray, fill) -> np.ndarray:
        """Conservative resampling of ``data`` onto the padded lattice, ``fill`` outside: each
        lattice cell takes the maximum over the map cells it overlaps (blocked if any of them
        is, the highest height), so an obstacle thinner than a lattice cell on a finer map is
        kept, not sampled away. On a map whose cells are a whole multiple of the lattice's
        this is the map cell under the lattice cell's centre. A lattice cell that reaches past
        the map's edge (a map not a whole number of lattice cells long) is ``fill``: its part
        off the map is unknown."""
        out = np.full(self.shape, fill, dtype=data.dtype)
        col_start, col_end = self._overlaps(self.cols, data.shape[1])
        row_start, row_end = self._overlaps(self.rows, data.shape[0])
        inner = data[np.ix_(row_start, col_start)]
        for dr in range(int(np.max(row_end - row_start))):
            rows = np.minimum(row_start + dr, row_end - 1)
            for dc in range(int(np.max(col_end - col_start))):
                if dr or dc:
                    cols = np.minimum(col_start + dc, col_end - 1)
                    inner = np.maximum(inner, data[np.ix_(rows, cols)])
        ratio = self.cell / self.resolution
        past_cols = (np.arange(1, self.cols + 1) * ratio > data.shape[1] + 1e-9)
        past_rows = (np.arange(1, self.rows + 1) * ratio > data.shape[0] + 1e-9)
        inner[:, past_cols] = fill
        inner[past_rows, :] = fill
        p = self.pad
        out[p:p + self.rows, p:p + self.cols] = inner
        return out

    def _overlaps(self, count: int, size: int) -> tuple[np.ndarray, np.ndarray]:
        """[start, end) map-cell index ranges overlapped by lattice cells 0..count-1 along one
        axis of a map ``size`` cells long (1e-9 of a cell of slack for rounding)."""
        ratio = self.cell / self.resolution
        j = np.arange(count)
        start = np.clip(np.floor(j * ratio + 1e-9).astype(int), 0, size - 1)
        end = np.clip(np.ceil((j + 1) * ratio - 1e-9).astype(int), start + 1, size)
        return start, end


class Terrain2D(PlanningGrid):
    """Obstacle grid from an OccupancyGrid and its Euclidean distance map.

    ``blocked[iy, ix]``: occupied (value >= ``occupied_threshold``), unknown (-1) when
    ``unknown_is_obstacle``, or outside the map. ``distance[iy, ix]``: metres from the cell centre
    to the nearest blocked cell centre (scipy.ndimage.distance_transform_edt).
    """

    kind = "2d"

    def __init__(self, source: MapSource, cell: float, occupied_threshold: int = 50,
                 unknown_is_obstacle: bool = True, pad: int = PAD) -> None:
        super().__init__(source, cell, pad)
        values = np.asarray(source.data, np.int16)
        blocked = values >= occupied_threshold
        if unknown_is_obstacle:
            blocked |= values < 0
        self.blocked = self._resample(blocked, True)
        self.distance = (ndimage.distance_transform_edt(~self.blocked) * cell).astype(np.float32)


class TerrainHeight(PlanningGrid):
    """Height map [m] on the lattice; unknown cells are +inf (``unknown_is_obstacle``) or -inf
    (never in the way; the landing check still rejects them), outside the map +inf."""

    kind = "height_map"

    def __init__(self, source: MapSource, cell: float, unknown_is_obstacle: bool = True,
                 pad: int = PAD) -> None:
        super().__init__(source, cell, pad)
        heights = np.asarray(source.data, np.float64)
        unknown = ~np.isfinite(heights)
        self.unknown = self._resample(unknown, True)
        filled = np.where(unknown, np.inf if unknown_is_obstacle else -np.inf, heights)
        self.heights = self._resample(filled, np.inf)
        self._max_filters: dict[int, np.ndarray] = {}

    def max_filter(self, radius_cells: int) -> np.ndarray:
        """Maximum height over the square of half-width ``radius_cells`` around each cell."""
        found = self._max_filters.get(radius_cells)
        if found is None:
            found = ndimage.maximum_filter(self.heights, size=2 * radius_cells + 1,
                                           mode="nearest")
            self._max_filters[radius_cells] = found
        return found

    def wall_distance(self, max_rise: float) -> np.ndarray:
        """Distance [m] from each cell centre to the nearest cell where the height jumps by
        more than ``max_rise`` [m] between neighbours, or that is blocked (+inf)."""
        finite = np.isfinite(self.heights)
        h = np.where(finite, self.heights, 0.0)
        spread = ndimage.maximum_filter(h, size=3) - ndimage.minimum_filter(h, size=3)
        wall = (spread > max_rise) | (self.heights == np.inf)
        return ndimage.distance_transform_edt(~wall) * self.cell
