"""The swept area of steps, computed for many steps from one stance at once.

:func:`step_sweeps` gives the cell sets used on height maps: the sweep of a step is the
convex hull of the two margin-grown soles (stance and landing), rasterized to the lattice
cells whose centres lie within half a cell diagonal of the hull, without the cells under the
two exact soles; each cell carries its inverse-height-map
clearance ``min(swing_height, ihm_slope * distance to the exact landing sole)`` [m] (see
:mod:`~nao_footstep_planner.collision`). Every step's numbers are the same as if it were
computed alone (same floating-point operations, vectorized over the steps): only the Python
and NumPy call overhead is shared.

:func:`hull_covers` gives the 2D test of the same hulls as a
:class:`~nao_footstep_planner.cell_cover.CellCover`, straight from the hull polygons: row runs
from each row's interval between the hull's half-planes, and square tiles that may touch the
hull with their centres' depths (distances to the grown hull's boundary). It keeps the cells
under the two soles: in 2D those lie in the (separately checked, free) footprints anyway.
"""

from __future__ import annotations

import math

import numpy as np

from nao_footstep_planner.cell_cover import CellCover, CellSet
from nao_footstep_planner.geometry import FootShape, hull_chain

Pose = tuple[float, float, float]


def _corners(shape: FootShape, poses: list[Pose], side: int) -> np.ndarray:
    """Sole corners (N, 4, 2), as :meth:`FootShape.corners` per pose."""
    local = shape.local_corners(side)
    c = np.array([math.cos(p[2]) for p in poses])[:, None]
    s = np.array([math.sin(p[2]) for p in poses])[:, None]
    x = np.array([p[0] for p in poses])[:, None]
    y = np.array([p[1] for p in poses])[:, None]
    return np.stack([x + c * local[:, 0] - s * local[:, 1],
                     y + s * local[:, 0] + c * local[:, 1]], axis=-1)


def _hulls(stance: np.ndarray, landings: np.ndarray) -> list[np.ndarray]:
    """Convex hulls of the stance corners (4, 2) with each landing's corners (N, 4, 2), as
    :func:`~nao_footstep_planner.geometry.convex_hull` of their union."""
    both = np.concatenate([np.broadcast_to(stance, landings.shape), landings], axis=1)
    return [np.array(hull_chain(points)) for points in np.round(both, 12).tolist()]


def _edges(polygons: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and unit inward normals (N, K, 2) of counter-clockwise convex polygons, padded
    to the same K by repeating the last edge (which leaves the minimum over edges alone)."""
    sizes = np.array([len(p) for p in polygons])
    k = int(sizes.max())
    index = np.minimum(np.arange(k), sizes[:, None] - 1)  # (N, K): vertex of each edge
    following = np.where(index + 1 < sizes[:, None], index + 1, 0)
    flat = np.concatenate(polygons)
    start = (np.cumsum(sizes) - sizes)[:, None]
    vertices, ends = flat[start + index], flat[start + following]
    edges = ends - vertices
    normals = np.stack([-edges[..., 1], edges[..., 0]], axis=-1)
    normals /= np.hypot(normals[..., :1], normals[..., 1:])
    return vertices, normals


def _signed(points: np.ndarray, owner: np.ndarray, vertices: np.ndarray,
            normals: np.ndarray) -> np.ndarray:
    """Per point (M, 2) of polygon ``owner[m]`` (non-decreasing): min over its edges of the
    signed distance (>= 0 inside), as
    :func:`~nao_footstep_planner.geometry.convex_signed_distances`."""
    counts = np.bincount(owner, minlength=len(vertices))
    px, py = points[:, 0], points[:, 1]
    out = np.full(len(points), np.inf)
    for k in range(vertices.shape[1]):
        vx, vy, nx, ny = (np.repeat(a, counts) for a in (vertices[:, k, 0], vertices[:, k, 1],
                                                          normals[:, k, 0], normals[:, k, 1]))
        np.minimum(out, (px - vx) * nx + (py - vy) * ny, out=out)
    return out


def _row_candidates(hulls: list[np.ndarray], vertices: np.ndarray, normals: np.ndarray,
                    cell: float, inflate: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(owner, col, row) of a superset of the cells whose centres lie within each hull grown
    by ``inflate``, in row-major order per hull: per cell row, the x interval allowed by the
    hull's half-planes, widened by a cell on each side and clipped to the bounding box."""
    lo = np.array([np.floor((h.min(axis=0) - inflate) / cell) for h in hulls]).astype(int) - 1
    hi = np.array([np.ceil((h.max(axis=0) + inflate) / cell) for h in hulls]).astype(int) + 1
    rows = hi[:, 1] - lo[:, 1] + 1
    row_owner = np.repeat(np.arange(len(hulls)), rows)
    j = lo[row_owner, 1] + np.arange(int(rows.sum())) - np.repeat(np.cumsum(rows) - rows, rows)
    nx, ny = normals[row_owner, :, 0], normals[row_owner, :, 1]
    vx, vy = vertices[row_owner, :, 0], vertices[row_owner, :, 1]
    # n . (p - v) >= -inflate  <=>  nx * x >= nx * vx - ny * (y - vy) - inflate
    rhs = nx * vx - ny * (j[:, None] * cell - vy) - inflate
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = rhs / nx
    lower = np.max(np.where(nx > 1e-9, bound, -np.inf), axis=1)
    upper = np.min(np.where(nx < -1e-9, bound, np.inf), axis=1)
    first = np.maximum(lo[row_owner, 0], np.floor(np.maximum(lower, -1e6) / cell) - 1)
    last = np.minimum(hi[row_owner, 0], np.ceil(np.minimum(upper, 1e6) / cell) + 1)
    first, last = first.astype(int), last.astype(int)
    count = np.maximum(last - first + 1, 0)
    owner = np.repeat(row_owner, count)
    ii = np.repeat(first, count) + np.arange(int(count.sum())) - np.repeat(
        np.cumsum(count) - count, count)
    return owner, ii, np.repeat(j, count)


def step_sweeps(grown: FootShape, exact: FootShape, cell: float, swing_height: float,
                ihm_slope: float, stance: Pose, stance_side: int,
                landings: list[Pose]) -> list[CellSet]:
    """The sweeps of the steps from ``stance`` to each of ``landings`` (poses relative to the
    stance's base cell centre [m, rad])."""
    if not landings:
        return []
    swing = 1 - stance_side
    half_diag = cell * math.sqrt(0.5)
    stance_grown = grown.corners(stance, stance_side)
    landing_grown = _corners(grown, landings, swing)
    hulls = _hulls(stance_grown, landing_grown)
    vertices, normals = _edges(hulls)
    owner, ii, jj = _row_candidates(hulls, vertices, normals, cell, half_diag)
    centres = np.column_stack([ii * cell, jj * cell])
    keep = _signed(centres, owner, vertices, normals) >= -half_diag - 1e-12
    owner, ii, jj, centres = owner[keep], ii[keep], jj[keep], centres[keep]
    stance_exact = exact.corners(stance, stance_side)
    landing_exact = _corners(exact, landings, swing)
    zeros = np.zeros(len(centres), np.intp)
    under = ((_signed(centres, zeros, *_edges([stance_exact])) >= 0)
             | (_signed(centres, owner, *_edges(list(landing_exact))) >= 0))
    owner, ii, jj, centres = owner[~under], ii[~under], jj[~under], centres[~under]
    # IHM clearance: distance from each cell centre to the exact landing sole (0 inside)
    cs = np.array([math.cos(p[2]) for p in landings])[owner]
    sn = np.array([math.sin(p[2]) for p in landings])[owner]
    ex = centres[:, 0] - np.array([p[0] for p in landings])[owner]
    ey = centres[:, 1] - np.array([p[1] for p in landings])[owner]
    u, v = cs * ex + sn * ey, -sn * ex + cs * ey
    y0, y1 = exact.y_range(swing)
    du = np.maximum(np.maximum(exact.x_back - u, u - exact.x_front), 0.0)
    dv = np.maximum(np.maximum(y0 - v, v - y1), 0.0)
    clearance = np.minimum(swing_height, ihm_slope * np.hypot(du, dv))
    stance_mean = stance_grown.mean(axis=0)
    bounds = np.searchsorted(owner, np.arange(len(landings) + 1))
    out = []
    for i, corners in enumerate(landing_grown):
        anchor = 0.5 * (stance_mean + corners.mean(axis=0))
        ci, cj = int(round(anchor[0] / cell)), int(round(anchor[1] / cell))
        a, b = bounds[i], bounds[i + 1]
        if b > a:
            radius = float(np.max(np.hypot(centres[a:b, 0] - ci * cell,
                                           centres[a:b, 1] - cj * cell)))
        else:
            radius = 0.0
        out.append(CellSet(jj[a:b].astype(np.intp), ii[a:b].astype(np.intp), (ci, cj),
                           radius + half_diag, clearance[a:b]))
    return out


def _ragged(starts: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(group, value) for groups g = 0.. with values starts[g] .. starts[g] + counts[g] - 1."""
    group = np.repeat(np.arange(len(counts)), counts)
    value = (np.repeat(starts, counts) + np.arange(int(counts.sum()))
             - np.repeat(np.cumsum(counts) - counts, counts))
    return group, value


def hull_covers(grown: FootShape, cell: float, tile: float, stance: Pose, stance_side: int,
                landings: list[Pose]) -> list[CellCover]:
    """2D covers of the hulls of the margin-grown soles of the steps from ``stance`` to each of
    ``landings`` (poses relative to the stance's base cell centre): the cells whose centres lie
    within half a cell diagonal of the hull; enclosing discs centred between the two soles."""
    if not landings:
        return []
    stance_grown = grown.corners(stance, stance_side)
    landing_grown = _corners(grown, landings, 1 - stance_side)
    anchors = np.rint((0.5 * (stance_grown.mean(axis=0) + landing_grown.mean(axis=1))) / cell)
    return polygon_covers(_hulls(stance_grown, landing_grown), anchors.astype(int), cell, tile)


def polygon_covers(polygons: list[np.ndarray], anchors: np.ndarray, cell: float,
                   tile: float) -> list[CellCover]:
    """Covers of the cells whose centres lie within half a cell diagonal of each convex,
    counter-clockwise polygon [m, relative to the base cell centre]; ``anchors`` (N, 2) are
    the enclosing discs' centre cells."""
    tau = cell * math.sqrt(0.5)
    vertices, normals = _edges(polygons)
    n = len(polygons)
    lo = np.array([np.floor((h.min(axis=0) - tau) / cell) for h in polygons]).astype(int)
    hi = np.array([np.ceil((h.max(axis=0) + tau) / cell) for h in polygons]).astype(int)
    # row runs: n . (p - v) >= -tau  <=>  nx * x >= nx * vx - ny * (y - vy) - tau
    owner, j = _ragged(lo[:, 1], hi[:, 1] - lo[:, 1] + 1)
    nx, ny = normals[owner, :, 0], normals[owner, :, 1]
    vx, vy = vertices[owner, :, 0], vertices[owner, :, 1]
    across = ny * (j[:, None] * cell - vy)
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = (nx * vx - across - tau) / nx
    level = np.abs(nx) <= 1e-9  # (nearly) horizontal edges only bound the rows
    lower = np.max(np.where(nx > 1e-9, bound, -np.inf), axis=1)
    upper = np.min(np.where(nx < -1e-9, bound, np.inf), axis=1)
    first = np.maximum(lo[owner, 0], np.ceil(np.maximum(lower, -1e6) / cell)).astype(int)
    last = np.minimum(hi[owner, 0], np.floor(np.minimum(upper, 1e6) / cell)).astype(int)
    keep = (first <= last) & ~np.any(level & (across < -tau), axis=1)
    owner, j, first, last = owner[keep], j[keep], first[keep], last[keep]
    # tiles: squares of side t cells centred on multiples of t
    t = max(1, int(round(tile / cell))) | 1
    reach = (t // 2) * math.sqrt(2.0) * cell  # tile centre to its farthest cell
    a0, a1 = np.floor_divide(lo, t), -np.floor_divide(-hi, t)
    span = a1 - a0 + 1
    tile_owner, local = _ragged(np.zeros(n, int), span[:, 0] * span[:, 1])
    tc = (a0[tile_owner, 0] + local % span[tile_owner, 0]) * t
    tr = (a0[tile_owner, 1] + local // span[tile_owner, 0]) * t
    centres = np.column_stack([tc * cell, tr * cell])
    depth = _signed(centres, tile_owner, vertices, normals) + tau
    touch = depth >= -reach - 1e-9
    ci, cj = anchors[:, 0], anchors[:, 1]
    far = np.maximum(np.hypot(first - ci[owner], j - cj[owner]),
                     np.hypot(last - ci[owner], j - cj[owner])) * cell
    radius = np.full(n, -1.0)
    np.maximum.at(radius, owner, far)
    row_bounds = np.searchsorted(owner, np.arange(n + 1)).tolist()
    runs = np.column_stack([j, first, last])
    keep = np.flatnonzero(touch)
    keep = keep[np.lexsort((-depth[keep], tile_owner[keep]))]  # per hull, deepest first
    tiles = np.column_stack([tc[keep], tr[keep], np.full(len(keep), reach), depth[keep]])
    tile_bounds = np.searchsorted(tile_owner[keep], np.arange(n + 1)).tolist()
    enclosing = list(zip(ci.tolist(), cj.tolist(), radius.tolist(), strict=True))
    out = []
    for i in range(n):
        out.append(CellCover(enclosing[i], tiles[tile_bounds[i]:tile_bounds[i + 1]],
                             runs[row_bounds[i]:row_bounds[i + 1]]))
    return out
