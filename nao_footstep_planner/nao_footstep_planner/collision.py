"""Collision and terrain checks of footsteps on a :mod:`~nao_footstep_planner.terrain` grid.

**Landing** (where a sole is put down):

- 2D: the sole rectangle grown by ``collision.margin`` must not touch a blocked cell. As in
  the anchor, the distance map answers most queries with one look-up (free when the distance at
  the rectangle's centre exceeds its circumradius, blocked when it is below its inradius); the
  rest test the rectangle's cells. The search itself uses the finer disc covers of
  :mod:`~nao_footstep_planner.cell_cover` (same answers, fewer cell tests).
- Height map: every cell under the sole is known, the height spread under it is at most
  ``terrain.planarity``; the sole then rests at the highest of those heights.

**Transition** (the step from the stance sole to the landing sole), ``collision.swept_check``:
the area covered by the legs during the step is the convex hull of the two (margin-grown) soles.
Each step's hull is rasterized once per table entry (relative to the stance cell) together with
its **inverse height map** (IHM): the lowest point of the robot above the stance sole over each
cell, ``min(swing_height, ihm_slope * distance to the landing sole)``.

- 2D: every hull cell must be free (an obstacle of unknown height can not be stepped over).
  The cells under the two grown soles lie in the two footprints, which the search has found
  free before it tests a sweep, so its sweep covers (:meth:`FootstepChecker.fill_covers`,
  built for all candidate steps of a table at once) hold only the hull cells outside them.
- Height map: the step is safe iff ``h(u, v) <= min(max(z_stance, z_landing) + swing_height,
  z_landing + IHM(u, v)) + tolerance`` for all hull cells (the seed's whole-body check, with
  the swing foot coming down onto the landing sole's own height: on flat ground
  ``IHM + z_stance >= h``), so thin low bars under the swing are fine and a step up onto a
  platform is not blocked by the platform around the landing sole; the landing height must
  also stay within ``step_up`` / ``step_down`` of the stance sole (1 µm allowed for the
  float32 heights of a map).
"""

from __future__ import annotations

import math

import numpy as np

from nao_footstep_planner.cell_cover import TILE, CellCover, CellSet, cover_cells, differences
from nao_footstep_planner.geometry import FootShape, convex_signed_distances
from nao_footstep_planner.lattice import Lattice, StepTable
from nao_footstep_planner.params import PlannerParams
from nao_footstep_planner.sweeps import hull_covers, polygon_covers, step_sweeps
from nao_footstep_planner.terrain import Terrain2D, TerrainHeight

QUICK_RADIUS = 0.2  # m: hulls up to this radius use the max-filter pre-test on height maps
HEIGHT_ROUNDING = 1e-6  # m: float32 rounding of map heights allowed in the step-height limits


class FootstepChecker:
    """Landing and transition checks on one terrain, with caches per lattice pose/step."""

    def __init__(self, terrain: Terrain2D | TerrainHeight, lattice: Lattice,
                 params: PlannerParams) -> None:
        self.terrain = terrain
        self.lattice = lattice
        self.params = params
        self.is_2d = terrain.kind == "2d"
        self.cell = lattice.cell
        self.half_diag = self.cell * math.sqrt(0.5)
        margin = params.collision.margin
        self.exact = FootShape.from_params(params.foot)
        self.grown = FootShape.from_params(params.foot, margin)
        self.swept = params.collision.swept_check
        tp = params.terrain
        self.planarity, self.step_up, self.step_down = tp.planarity, tp.step_up, tp.step_down
        self.tolerance = tp.tolerance
        self.swing_height = tp.swing_height
        self.landings: dict[int, float | None] = {}  # by state key (see planner)
        self._footprints: dict[tuple[int, int], CellSet] = {}
        self._footprint_covers: dict[tuple[int, int], CellCover] | None = None
        self._quick = int(math.ceil(QUICK_RADIUS / self.cell))
        self._hmax: np.ndarray | None = None

    # --- cell sets ----------------------------------------------------------------------------
    def _cells_in(self, polygon: np.ndarray, inflate: float) -> tuple[np.ndarray, np.ndarray,
                                                                      np.ndarray]:
        """(cols, rows, centres) of the cells (relative to the base cell) whose centres lie
        within ``polygon`` grown by ``inflate`` [m]."""
        c = self.cell
        lo = np.floor((polygon.min(axis=0) - inflate) / c).astype(int) - 1
        hi = np.ceil((polygon.max(axis=0) + inflate) / c).astype(int) + 1
        ii, jj = np.meshgrid(np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1))
        ii, jj = ii.ravel(), jj.ravel()
        centres = np.column_stack([ii * c, jj * c])
        keep = convex_signed_distances(polygon, centres) >= -inflate - 1e-12
        return ii[keep], jj[keep], centres[keep]

    def _cells_overlapping(self, polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                               np.ndarray]:
        """(cols, rows, centres) of the cells (relative to the base cell) that overlap the
        convex counter-clockwise ``polygon`` by more than 1 µm: by separating axes, a cell's
        square (half width c/2) meets it iff its centre is within c/2 (|n_x| + |n_y|) of every
        edge line (unit normal n) and within c/2 of the polygon's bounding box."""
        c, half = self.cell, 0.5 * self.cell
        lo = np.floor((polygon.min(axis=0) - half) / c).astype(int) - 1
        hi = np.ceil((polygon.max(axis=0) + half) / c).astype(int) + 1
        ii, jj = np.meshgrid(np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1))
        ii, jj = ii.ravel(), jj.ravel()
        centres = np.column_stack([ii * c, jj * c])
        edges = np.roll(polygon, -1, axis=0) - polygon
        normals = np.column_stack([-edges[:, 1], edges[:, 0]])
        normals /= np.hypot(normals[:, :1], normals[:, 1:])
        depth = ((centres[:, None, :] - polygon[None]) * normals[None]).sum(axis=2)  # >= 0 in
        reach = half * np.abs(normals).sum(axis=1)  # the square's extent along each normal
        touch = 1e-6  # m: a cell that only touches the sole (an aligned edge on its border)
        keep = np.all(depth > -reach + touch, axis=1)
        keep &= np.all((centres > polygon.min(axis=0) - half + touch)
                       & (centres < polygon.max(axis=0) + half - touch), axis=1)
        return ii[keep], jj[keep], centres[keep]

    def _cell_set(self, cols, rows, centres, anchor: np.ndarray, clearance=None) -> CellSet:
        c = self.cell
        ci, cj = int(round(anchor[0] / c)), int(round(anchor[1] / c))
        if len(centres):
            radius = float(np.max(np.hypot(centres[:, 0] - ci * c, centres[:, 1] - cj * c)))
        else:
            radius = 0.0
        return CellSet(rows.astype(np.intp), cols.astype(np.intp), (ci, cj),
                       radius + self.half_diag, clearance)

    def footprint(self, pose: tuple[float, float, float], side: int) -> CellSet:
        """Cells under a sole at ``pose`` relative to the base cell centre: the margin-grown
        sole plus half a cell diagonal (2D), or the cells that overlap the exact sole (height
        map, :meth:`_cells_overlapping`; at least the one under its centre)."""
        shape = self.grown if self.is_2d else self.exact
        corners = shape.corners(pose, side)
        ox, oy = shape.centre_offset(side)
        cs, sn = math.cos(pose[2]), math.sin(pose[2])
        anchor = np.array([pose[0] + cs * ox - sn * oy, pose[1] + sn * ox + cs * oy])
        if self.is_2d:
            cols, rows, centres = self._cells_in(corners, self.half_diag)
        else:
            cols, rows, centres = self._cells_overlapping(corners)
        if not len(cols):
            cols = np.array([int(round(anchor[0] / self.cell))])
            rows = np.array([int(round(anchor[1] / self.cell))])
            centres = np.column_stack([cols, rows]) * self.cell
        return self._cell_set(cols, rows, centres, anchor)

    def sweep(self, stance: tuple[float, float, float], stance_side: int,
              landing: tuple[float, float, float]) -> CellSet:
        """Hull cells of a step (poses relative to the stance's base cell centre) without the
        cells under the two exact soles, with their IHM clearance."""
        return self.sweeps(stance, stance_side, [landing])[0]

    def sweeps(self, stance: tuple[float, float, float], stance_side: int,
               landings: list[tuple[float, float, float]]) -> list[CellSet]:
        """:meth:`sweep` for many landings from one stance (much faster than one by one)."""
        tp = self.params.terrain
        return step_sweeps(self.grown, self.exact, self.cell, tp.swing_height, tp.ihm_slope,
                           stance, stance_side, landings)

    def table_sweeps(self, table: StepTable, entries: list[int]) -> list[CellSet]:
        """The sweeps of several table entries."""
        return self.sweeps(table.stance_offset, table.stance_side,
                           self._landings(table, entries))

    def fill_sweeps(self, table: StepTable, entries: list[int]) -> None:
        """Compute the missing ``table.sweeps`` of ``entries`` (height maps), in one batch."""
        missing = [e for e in entries if e not in table.sweeps]
        table.sweeps.update(zip(missing, self.table_sweeps(table, missing), strict=True))

    def fill_covers(self, table: StepTable, entries: list[int]) -> None:
        """Compute the missing ``table.covers`` of ``entries``, in one batch: the 2D covers of
        their hulls (:func:`~nao_footstep_planner.sweeps.hull_covers`) without the cells of the
        landing footprint and, for a lattice stance, of the stance footprint.

        The search tests a step's sweep only after its landing footprint was found free (with
        the very footprint cover subtracted here), from a stance whose footprint is free (a
        lattice state is reached only by a free landing), so the cells under the two grown
        soles need no second test. What is left of a hull is a few slivers (2-110 cells of
        about 1,700), for a sideways step often none. The tables of continuous start stances,
        built per request and used for one expansion, keep their whole hulls (cheaper to
        build)."""
        missing = [e for e in entries if e not in table.covers]
        covers = hull_covers(self.grown, self.cell, TILE, table.stance_offset,
                             table.stance_side, self._landings(table, missing))
        fx, fy, theta = table.stance_offset
        b = self.lattice.angle_bin(theta)
        if not (fx == 0.0 and fy == 0.0 and self.lattice.angle(b) == theta):
            table.covers.update(zip(missing, covers, strict=True))
            return
        footprints = self.footprint_covers()
        swing = 1 - table.stance_side
        stance = (footprints[(b, table.stance_side)], 0, 0)
        removed = []
        for e in missing:
            dix, diy, tb, _ = table.rows[e]
            removed.append([(footprints[(tb, swing)], dix, diy), stance])
        table.covers.update(zip(missing, differences(covers, removed, self.cell, TILE),
                                strict=True))

    def footprint_covers(self) -> dict[tuple[int, int], CellCover]:
        """2D covers of the margin-grown sole (plus half a cell diagonal) of every yaw bin and
        side, by (bin, side): the same cells as :meth:`footprint` (computed once)."""
        if self._footprint_covers is not None:
            return self._footprint_covers
        keys, polygons, anchors = [], [], []
        for side in (0, 1):
            ox, oy = self.grown.centre_offset(side)
            for b in range(self.lattice.bins):
                theta = self.lattice.angle(b)
                cs, sn = math.cos(theta), math.sin(theta)
                keys.append((b, side))
                polygons.append(self.grown.corners((0.0, 0.0, theta), side))
                anchors.append((round((cs * ox - sn * oy) / self.cell),
                                round((sn * ox + cs * oy) / self.cell)))
        covers = polygon_covers(polygons, np.array(anchors, int), self.cell, TILE)
        self._footprint_covers = dict(zip(keys, covers, strict=True))
        return self._footprint_covers

    def _landings(self, table: StepTable, entries: list[int]) -> list[tuple[float, float,
                                                                            float]]:
        out = []
        for entry in entries:
            dix, diy, b, _ = table.rows[entry]
            out.append((dix * self.cell, diy * self.cell, self.lattice.angle(b)))
        return out

    # --- landing ------------------------------------------------------------------------------
    def landing(self, ix: int, iy: int, b: int, side: int, key: int) -> float | None:
        """Sole height [m] of a lattice pose (0 in 2D), or None if the sole can not go there;
        cached under the state ``key``."""
        if key in self.landings:
            return self.landings[key]
        cells = self._footprints.get((b, side))
        if cells is None:
            cells = self.footprint((0.0, 0.0, self.lattice.angle(b)), side)
            self._footprints[(b, side)] = cells
        z = self._land(ix, iy, cells)[0]
        self.landings[key] = z
        return z

    def landing_pose(self, pose: tuple[float, float, float], side: int) -> tuple[float | None,
                                                                                 str]:
        """Height of a sole at a continuous grid-frame ``pose``, or (None, reason)."""
        t = self.terrain
        if not t.inside(pose[0], pose[1]):
            return None, "outside the map"
        ix, iy = t.index(pose[0], pose[1])
        cx, cy = t.centre(ix, iy)
        local = (pose[0] - cx, pose[1] - cy, pose[2])
        if self.is_2d:  # the cells of footprint(), as row runs
            corners = self.grown.corners(local, side)
            if not self._clear(ix, iy, corners) and self._runs_blocked(ix, iy, corners):
                return None, "in collision (occupied, unknown or off-map cells under the foot)"
            return 0.0, ""
        return self._land(ix, iy, self.footprint(local, side))

    def _land(self, ix: int, iy: int, cells: CellSet) -> tuple[float | None, str]:
        t = self.terrain
        ci, cj = cells.centre
        if self.is_2d:
            d = float(t.distance[iy + cj, ix + ci])
            if d >= cells.radius:
                return 0.0, ""
            if d + self.half_diag < self.grown.inradius or t.blocked[iy, ix] or t.blocked[
                    iy + cells.rows, ix + cells.cols].any():
                return None, "in collision (occupied, unknown or off-map cells under the foot)"
            return 0.0, ""
        h = t.heights[iy + cells.rows, ix + cells.cols]
        if t.unknown[iy + cells.rows, ix + cells.cols].any() or not np.isfinite(h).all():
            return None, "on unknown or off-map cells of the height map"
        low, high = float(h.min()), float(h.max())
        if high - low > self.planarity:
            return None, (f"not on planar ground (height spread {high - low:.3f} m > "
                          f"{self.planarity} m)")
        return high, ""

    # --- transitions --------------------------------------------------------------------------
    def height_step_ok(self, z_stance: float, z_landing: float) -> bool:
        rise = z_landing - z_stance  # (a 2.5 cm step of a float32 map is 0.02500000037 m)
        return -self.step_down - HEIGHT_ROUNDING <= rise <= self.step_up + HEIGHT_ROUNDING

    def transition_ok(self, ix: int, iy: int, z_stance: float, cells: CellSet,
                      z_landing: float | None = None) -> bool:
        """Whether the sweep ``cells`` of a step from the stance base cell (ix, iy) onto a
        landing sole at height ``z_landing`` (default: the stance's) is free."""
        if not self.swept:
            return True
        if z_landing is None:
            z_landing = z_stance
        t = self.terrain
        ci, cj = cells.centre
        if self.is_2d:
            if t.distance[iy + cj, ix + ci] >= cells.radius:
                return True
            return not t.blocked[iy + cells.rows, ix + cells.cols].any()
        if cells.radius <= QUICK_RADIUS:
            if self._hmax is None:
                self._hmax = t.max_filter(self._quick)
            if self._hmax[iy + cj, ix + ci] - min(z_stance, z_landing) <= self.tolerance:
                return True
        h = t.heights[iy + cells.rows, ix + cells.cols]
        apex = max(z_stance, z_landing) + self.swing_height
        return not np.any(h > np.minimum(apex, z_landing + cells.clearance) + self.tolerance)

    def transition_poses(self, stance: tuple[float, float, float], stance_side: int,
                         z_stance: float, landing: tuple[float, float, float],
                         z_landing: float | None = None) -> bool:
        """Sweep check between two continuous grid-frame poses."""
        if not self.swept:
            return True
        t = self.terrain
        ix, iy = t.index(stance[0], stance[1])
        cx, cy = t.centre(ix, iy)
        stance = (stance[0] - cx, stance[1] - cy, stance[2])
        landing = (landing[0] - cx, landing[1] - cy, landing[2])
        if self.is_2d:  # all hull cells (the search leaves out those under the soles)
            corners = np.vstack([self.grown.corners(stance, stance_side),
                                 self.grown.corners(landing, 1 - stance_side)])
            if self._clear(ix, iy, corners):
                return True
            cover = hull_covers(self.grown, self.cell, TILE, stance, stance_side, [landing])[0]
            return not self._runs_blocked(ix, iy, cover=cover)
        return self.transition_ok(ix, iy, z_stance, self.sweep(stance, stance_side, landing),
                                  z_landing)

    def _clear(self, ix: int, iy: int, points: np.ndarray) -> bool:
        """Whether the distance map alone shows free every cell within half a cell diagonal
        of the convex hull of ``points`` (N, 2) [m, relative to the centre of cell (ix, iy)]
        (2D; the anchor's circumcircle test): with ``a`` the cell nearest the points' mean, all
        those cells' centres lie within ``r = max_k ‖p_k - a‖ + half diagonal`` of ``a``'s
        centre (the farthest point of a convex polygon is a vertex), so they are free if the
        nearest blocked cell centre is farther than ``r``."""
        c = self.cell
        ai, aj = (int(v) for v in np.rint(points.mean(axis=0) / c))
        r = float(np.max(np.hypot(points[:, 0] - ai * c, points[:, 1] - aj * c)))
        distance = self.terrain.distance
        row, col = iy + aj, ix + ai
        if not (0 <= row < distance.shape[0] and 0 <= col < distance.shape[1]):
            return False
        return float(distance[row, col]) > r + self.half_diag + 1e-6  # float32 distances

    def _runs_blocked(self, ix: int, iy: int, polygon: np.ndarray | None = None,
                      cover: CellCover | None = None) -> bool:
        """Whether a cell within half a cell diagonal of ``polygon`` (or of ``cover``'s set),
        relative to cell (ix, iy), is blocked (2D)."""
        if cover is None:
            centre = np.rint(polygon.mean(axis=0) / self.cell).astype(int)
            cover = polygon_covers([polygon], centre[None], self.cell, TILE)[0]
        cols, rows = cover_cells(cover)
        return bool(self.terrain.blocked[iy + rows, ix + cols].any())
