"""Maps resampled onto the lattice: conservative (a lattice cell is blocked if any map cell it
overlaps is), checked against a brute-force overlap test."""

from __future__ import annotations

import numpy as np
import pytest

from nao_footstep_planner.terrain import MapSource, Terrain2D, TerrainHeight

CELL = 0.01


def brute_force_blocked(data: np.ndarray, resolution: float, cols: int, rows: int) -> np.ndarray:
    """Lattice cells whose square shares area with a blocked map cell, or reaches past the
    map's edge (that part is off the map: unknown)."""
    out = np.zeros((rows, cols), bool)
    tol = 1e-9
    width, height = data.shape[1] * resolution, data.shape[0] * resolution
    for i in range(cols):
        out[:, i] |= (i + 1) * CELL > width + tol
    for j in range(rows):
        out[j, :] |= (j + 1) * CELL > height + tol
    for r, c in np.argwhere(data):
        x0, x1 = c * resolution, (c + 1) * resolution
        y0, y1 = r * resolution, (r + 1) * resolution
        for i in range(cols):
            for j in range(rows):
                if (i * CELL < x1 - tol and (i + 1) * CELL > x0 + tol
                        and j * CELL < y1 - tol and (j + 1) * CELL > y0 + tol):
                    out[j, i] = True
    return out


@pytest.mark.parametrize("resolution", [0.003, 0.005, 0.0075, 0.01, 0.013, 0.02, 0.025, 0.05])
def test_blocked_cells_are_every_lattice_cell_touching_an_obstacle(resolution):
    rng = np.random.default_rng(int(resolution * 1e4))
    data = (rng.random((23, 31)) < 0.05).astype(np.int8) * 100  # sizes not multiples of CELL
    terrain = Terrain2D(MapSource(data, resolution), CELL)
    pad = terrain.pad
    inner = terrain.blocked[pad:pad + terrain.rows, pad:pad + terrain.cols]
    assert np.array_equal(inner, brute_force_blocked(data >= 50, resolution, terrain.cols,
                                                     terrain.rows))
    assert terrain.blocked[:pad].all() and terrain.blocked[:, :pad].all()  # the border


def test_a_map_of_whole_lattice_cells_keeps_the_cell_under_each_centre():
    data = np.zeros((10, 10), np.int8)
    data[3, 4] = 100
    terrain = Terrain2D(MapSource(data, 0.02), CELL)
    pad = terrain.pad
    blocked = np.argwhere(terrain.blocked[pad:pad + terrain.rows, pad:pad + terrain.cols])
    assert blocked.tolist() == [[6, 8], [6, 9], [7, 8], [7, 9]]  # the 2 x 2 lattice cells


def test_height_maps_take_the_highest_height_under_a_cell():
    heights = np.zeros((4, 4), np.float32)
    heights[1, 2] = 0.03  # one 5 mm cell
    heights[3, 0] = np.nan  # unknown
    terrain = TerrainHeight(MapSource(heights, 0.005), CELL)
    pad = terrain.pad
    inner = terrain.heights[pad:pad + terrain.rows, pad:pad + terrain.cols]
    assert inner.shape == (2, 2)
    assert inner[0, 1] == pytest.approx(0.03) and inner[0, 0] == 0.0
    assert inner[1, 0] == np.inf  # unknown counts as an obstacle by default
    assert terrain.unknown[pad + 1, pad] and not terrain.unknown[pad, pad]
