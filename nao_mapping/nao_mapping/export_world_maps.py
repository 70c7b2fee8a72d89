"""Export a simulator world's exact ground-truth maps in the map-server format.

Writes ``<name>.yaml`` + ``<name>.png`` (occupancy, nav2 trinary) and ``<name>_height.yaml`` +
``<name>_height.png`` (16-bit height map) from ``nao_sim.world.occupancy_grid`` and
``height_map``, so the planner sees exactly the geometry the simulator collides with.

Usage::

    python -m nao_mapping.export_world_maps office clutter --out nao_mapping/nao_mapping/maps

``nao_sim`` is imported only here (lazily), so the map server itself does not need the
simulator.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from nao_common.cli_args import non_negative_number, positive_number
from nao_mapping.map_io import (
    GridInfo,
    HeightMapData,
    OccupancyMap,
    save_height_map,
    save_occupancy_map,
)

DEFAULT_RESOLUTION = 0.02  # m/cell of the occupancy map
DEFAULT_HEIGHT_RESOLUTION = 0.01  # m/cell of the height map
DEFAULT_MARGIN = 0.5  # m of free floor around the world's geoms


def world_maps(world_name: str, resolution: float = DEFAULT_RESOLUTION,
               height_resolution: float = DEFAULT_HEIGHT_RESOLUTION,
               margin: float = DEFAULT_MARGIN,
               min_height: float = 0.0) -> tuple[OccupancyMap, HeightMapData]:
    """Ground-truth occupancy (cells covered by a geom taller than ``min_height`` [m]) and
    height map of a shipped world name or world YAML path, over the world's bounds plus
    ``margin`` [m]."""
    from nao_sim import world as sim_world

    world = sim_world.load_world(world_name)
    # bounds rounded outwards to whole decimetres, so origins are round numbers
    x0, y0, x1, y1 = world.bounds(margin)
    bounds = (math.floor(x0 * 10) / 10, math.floor(y0 * 10) / 10,
              math.ceil(x1 * 10) / 10, math.ceil(y1 * 10) / 10)
    grid = sim_world.occupancy_grid(world, resolution, bounds, min_height)
    heights = sim_world.height_map(world, height_resolution, bounds)
    return (OccupancyMap(grid.data, GridInfo(resolution, (*grid.origin, 0.0))),
            HeightMapData(heights.data, GridInfo(height_resolution, (*heights.origin, 0.0))))


def export_world(world_name: str, out_dir: str | Path, **options: float) -> list[Path]:
    """Write both maps of one world into ``out_dir``; returns the YAML paths."""
    grid, heights = world_maps(world_name, **options)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stem = Path(world_name).stem
    occupancy_yaml, height_yaml = out / f"{stem}.yaml", out / f"{stem}_height.yaml"
    save_occupancy_map(grid, occupancy_yaml)
    save_height_map(heights, height_yaml)
    return [occupancy_yaml, height_yaml]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="export_world_maps", description=__doc__.split("\n")[0])
    parser.add_argument("worlds", nargs="+", help="world names (nao_sim/worlds) or YAML paths")
    parser.add_argument("--out", default=".", help="output directory")
    parser.add_argument("--resolution", type=positive_number, default=DEFAULT_RESOLUTION,
                        help="occupancy map resolution [m/cell]")
    parser.add_argument("--height-resolution", type=positive_number,
                        default=DEFAULT_HEIGHT_RESOLUTION,
                        help="height map resolution [m/cell]")
    parser.add_argument("--margin", type=non_negative_number, default=DEFAULT_MARGIN,
                        help="free floor around the geoms [m]")
    parser.add_argument("--min-height", type=non_negative_number, default=0.0,
                        help="geoms not taller than this [m] are left out of the occupancy map")
    args = parser.parse_args(argv)
    from nao_sim.world import WorldError

    try:
        for name in args.worlds:
            paths = export_world(name, args.out, resolution=args.resolution,
                                 height_resolution=args.height_resolution, margin=args.margin,
                                 min_height=args.min_height)
            print(" ".join(str(p) for p in paths))
    except (WorldError, OSError) as error:
        print(f"export_world_maps: error: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
