"""Worlds: primitive geometry around the robot, from YAML files in ``nao_sim/worlds/``.

A world is a list of boxes and upright cylinders on the floor (yaw rotations only). The same
description is added to the MuJoCo scene of ``nao_description`` (:func:`add_to_spec`) and
rasterized into ground-truth maps (:func:`occupancy_grid`, :func:`height_map`), so the maps
the tests compare against are exact, not sampled from the simulation.

World YAML::

    name: clutter
    description: ...
    spawn: {x: 0.0, y: 0.0, yaw: 0.0}      # robot start pose in the world [m, rad] (optional)
    geoms:
      - {name: bar, type: box, pos: [x, y, z], size: [hx, hy, hz], yaw: 0.0, rgba: [r, g, b, a]}
      - {name: can, type: cylinder, pos: [x, y, z], size: [radius, half_height]}

``pos`` is the geom centre [m] in the world frame, ``size`` is MuJoCo's: half extents for a box,
radius and half height for a cylinder.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import yaml

GEOM_TYPES = {"box": mujoco.mjtGeom.mjGEOM_BOX, "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER}
DEFAULT_RGBA = (0.7, 0.7, 0.7, 1.0)
WORLD_GEOM_GROUP = 0  # world geoms: group 0 (robot visual geoms are group 2, collision 3)


class WorldError(ValueError):
    """Unknown world or malformed world file."""


@dataclass(frozen=True)
class Geom:
    """One primitive: ``box`` (size = half extents) or ``cylinder`` (size = radius, half height)."""

    name: str
    type: str
    pos: tuple[float, float, float]
    size: tuple[float, ...]
    yaw: float = 0.0
    rgba: tuple[float, float, float, float] = DEFAULT_RGBA

    @property
    def top(self) -> float:
        """Height of the geom's top face [m]."""
        return self.pos[2] + self.size[-1]

    def covers(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Mask of the points (x, y) [m] that lie inside the geom's footprint."""
        dx, dy = x - self.pos[0], y - self.pos[1]
        if self.type == "cylinder":
            return dx * dx + dy * dy <= self.size[0] ** 2
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        u, v = c * dx + s * dy, -s * dx + c * dy
        return (np.abs(u) <= self.size[0]) & (np.abs(v) <= self.size[1])

    def footprint_radius(self) -> float:
        return self.size[0] if self.type == "cylinder" else math.hypot(self.size[0], self.size[1])


@dataclass(frozen=True)
class World:
    name: str
    description: str = ""
    spawn: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x [m], y [m], yaw [rad]
    geoms: tuple[Geom, ...] = field(default_factory=tuple)

    def bounds(self, margin: float = 0.5) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) [m] covering every geom and the spawn, plus margin."""
        xs, ys = [self.spawn[0]], [self.spawn[1]]
        for g in self.geoms:
            r = g.footprint_radius()
            xs += [g.pos[0] - r, g.pos[0] + r]
            ys += [g.pos[1] - r, g.pos[1] + r]
        return min(xs) - margin, min(ys) - margin, max(xs) + margin, max(ys) + margin


def world_names() -> list[str]:
    """Names of the worlds shipped with the package."""
    return sorted(p.name[:-5] for p in files("nao_sim").joinpath("worlds").iterdir()
                  if p.name.endswith(".yaml"))


def load_world(name_or_path: str) -> World:
    """Load a shipped world by name (``empty``, ``office``, ...) or a world YAML file by path."""
    path = Path(name_or_path)
    if not path.suffix:
        if name_or_path not in world_names():
            raise WorldError(f"unknown world '{name_or_path}' (known: {', '.join(world_names())})")
        path = Path(str(files("nao_sim").joinpath("worlds", f"{name_or_path}.yaml")))
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as error:
        raise WorldError(f"cannot read world '{name_or_path}': {error}") from None
    return parse_world(data, source=str(path))


def _floats(value: Any, count: int | tuple[int, ...], what: str) -> tuple[float, ...]:
    counts = (count,) if isinstance(count, int) else count
    if not isinstance(value, (list, tuple)) or len(value) not in counts:
        raise WorldError(f"{what} must be a list of {' or '.join(map(str, counts))} numbers")
    if any(isinstance(v, bool) for v in value):
        raise WorldError(f"{what} must be numbers, not booleans")
    try:
        numbers = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise WorldError(f"{what} must be numbers") from None
    if not all(math.isfinite(v) for v in numbers):
        raise WorldError(f"{what} must be finite")
    return numbers


def _spawn(value: Any, what: str) -> tuple[float, float, float]:
    """The spawn pose (x [m], y [m], yaw [rad]) of a ``{x, y, yaw}`` mapping (keys optional)."""
    if value is None:
        value = {}
    if not isinstance(value, dict):
        raise WorldError(f"{what} must be a mapping with x, y, yaw")
    unknown = set(value) - {"x", "y", "yaw"}
    if unknown:
        raise WorldError(f"{what}: unknown keys {sorted(unknown)}")
    x, y, yaw = (value.get(k, 0.0) for k in ("x", "y", "yaw"))
    return _floats([x, y, yaw], 3, what)  # type: ignore[return-value]


def parse_world(data: Any, source: str = "<world>") -> World:
    """Validate a world mapping (as read from YAML)."""
    if not isinstance(data, dict) or "name" not in data:
        raise WorldError(f"{source}: a world is a mapping with at least 'name'")
    unknown = set(data) - {"name", "description", "spawn", "geoms"}
    if unknown:
        raise WorldError(f"{source}: unknown keys {sorted(unknown)}")
    if not isinstance(data["name"], str) or not data["name"]:
        raise WorldError(f"{source}: name must be a non-empty string")
    spawn_pose = _spawn(data.get("spawn"), f"{source}: spawn")
    geoms = []
    items = data.get("geoms") or []
    if not isinstance(items, list):
        raise WorldError(f"{source}: geoms must be a list of geom mappings")
    for index, item in enumerate(items):
        what = f"{source}: geom {index}"
        if not isinstance(item, dict):
            raise WorldError(f"{what} must be a mapping")
        unknown = set(item) - {"name", "type", "pos", "size", "yaw", "rgba"}
        if unknown:
            raise WorldError(f"{what}: unknown keys {sorted(unknown)}")
        if not isinstance(item.get("name", ""), str):
            raise WorldError(f"{what}: name must be a string")
        kind = item.get("type", "box")
        if kind not in GEOM_TYPES:
            raise WorldError(f"{what}: type must be one of {sorted(GEOM_TYPES)}")
        size = _floats(item.get("size"), 3 if kind == "box" else 2, f"{what} size")
        if min(size) <= 0:
            raise WorldError(f"{what}: sizes must be positive")
        rgba = _floats(item.get("rgba", DEFAULT_RGBA), 4, f"{what} rgba")
        if not all(0.0 <= c <= 1.0 for c in rgba):
            raise WorldError(f"{what}: rgba values must lie in [0, 1]")
        geoms.append(Geom(
            name=str(item.get("name", f"geom_{index}")), type=kind,
            pos=_floats(item.get("pos"), 3, f"{what} pos"), size=size,
            yaw=_floats([item.get("yaw", 0.0)], 1, f"{what} yaw")[0], rgba=rgba))
    names = [g.name for g in geoms]
    if len(set(names)) != len(names):
        raise WorldError(f"{source}: geom names must be unique")
    return World(name=str(data["name"]), description=str(data.get("description", "")).strip(),
                 spawn=spawn_pose, geoms=tuple(geoms))


def add_to_spec(spec: mujoco.MjSpec, world: World) -> None:
    """Add the world's geoms (static, in the world body) to a MuJoCo model spec."""
    for g in world.geoms:
        spec.worldbody.add_geom(
            name=g.name, type=GEOM_TYPES[g.type], pos=list(g.pos), size=list(g.size) + [0.0] * (
                3 - len(g.size)),
            quat=[math.cos(g.yaw / 2), 0.0, 0.0, math.sin(g.yaw / 2)], rgba=list(g.rgba),
            group=WORLD_GEOM_GROUP)


@dataclass(frozen=True)
class GridMap:
    """A 2D grid over the world: ``data[row, col]`` is the cell whose lower corner is
    ``origin + (col, row) * resolution`` (nav_msgs/OccupancyGrid layout, row = y)."""

    data: np.ndarray
    resolution: float  # m/cell
    origin: tuple[float, float]  # (x, y) of the corner of cell (0, 0) [m]

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        rows, cols = self.data.shape
        x = self.origin[0] + (np.arange(cols) + 0.5) * self.resolution
        y = self.origin[1] + (np.arange(rows) + 0.5) * self.resolution
        return np.meshgrid(x, y)


def _grid(world: World, resolution: float,
          bounds: tuple[float, float, float, float] | None) -> tuple[np.ndarray, np.ndarray, tuple]:
    x_min, y_min, x_max, y_max = bounds or world.bounds()
    cols = max(1, int(math.ceil((x_max - x_min) / resolution)))
    rows = max(1, int(math.ceil((y_max - y_min) / resolution)))
    empty = GridMap(np.zeros((rows, cols)), resolution, (x_min, y_min))
    x, y = empty.cell_centres()
    return x, y, (x_min, y_min)


def height_map(world: World, resolution: float = 0.01,
               bounds: tuple[float, float, float, float] | None = None) -> GridMap:
    """Ground-truth height [m] of the top surface at each cell centre (floor = 0)."""
    x, y, origin = _grid(world, resolution, bounds)
    heights = np.zeros_like(x)
    for g in world.geoms:
        heights = np.where(g.covers(x, y), np.maximum(heights, g.top), heights)
    return GridMap(heights.astype(np.float32), resolution, origin)


def occupancy_grid(world: World, resolution: float = 0.02,
                   bounds: tuple[float, float, float, float] | None = None,
                   min_height: float = 0.0) -> GridMap:
    """Ground-truth occupancy: 100 where a geom taller than ``min_height`` [m] covers the cell
    centre, 0 elsewhere (nav_msgs/OccupancyGrid values)."""
    heights = height_map(world, resolution, bounds)
    return GridMap(np.where(heights.data > min_height, 100, 0).astype(np.int8),
                   resolution, heights.origin)
