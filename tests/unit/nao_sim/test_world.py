"""Worlds: every shipped world loads and compiles with the robot; the ground-truth maps are
exact for known geometry; malformed worlds are rejected with a clear error."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nao_description.resources import scene_path
from nao_sim.world import (
    WorldError,
    add_to_spec,
    height_map,
    load_world,
    occupancy_grid,
    parse_world,
    world_names,
)

EXPECTED_WORLDS = {"empty", "office", "clutter", "steps", "table"}


def test_shipped_worlds_are_listed():
    assert EXPECTED_WORLDS <= set(world_names())


@pytest.mark.parametrize("name", sorted(EXPECTED_WORLDS))
def test_world_compiles_with_the_robot(name):
    world = load_world(name)
    spec = mujoco.MjSpec.from_file(str(scene_path()))
    add_to_spec(spec, world)
    model = spec.compile()
    for geom in world.geoms:
        assert model.geom(geom.name).id >= 0


def test_height_map_of_a_box_and_a_rotated_box():
    world = parse_world({"name": "t", "geoms": [
        {"name": "box", "type": "box", "pos": [1.0, 0.0, 0.02], "size": [0.1, 0.2, 0.02]},
        {"name": "rot", "type": "box", "pos": [-1.0, 0.0, 0.05], "size": [0.3, 0.05, 0.05],
         "yaw": math.pi / 2},
    ]})
    grid = height_map(world, resolution=0.01, bounds=(-2.0, -1.0, 2.0, 1.0))
    x, y = grid.cell_centres()
    box = (np.abs(x - 1.0) < 0.1) & (np.abs(y) < 0.2)
    rotated = (np.abs(x + 1.0) < 0.05) & (np.abs(y) < 0.3)
    assert np.allclose(grid.data[box], 0.04)
    assert np.allclose(grid.data[rotated], 0.10)
    assert np.allclose(grid.data[~box & ~rotated], 0.0)
    # 20 x 40 cells for the box, 10 x 60 for the rotated one
    assert box.sum() == 800 and rotated.sum() == 600


def test_occupancy_grid_marks_tall_geoms_only():
    world = load_world("clutter")
    grid = occupancy_grid(world, resolution=0.02, min_height=0.03)
    heights = height_map(world, resolution=0.02)
    assert grid.data.shape == heights.data.shape
    assert set(np.unique(grid.data)) <= {0, 100}
    assert np.array_equal(grid.data == 100, heights.data > 0.03)
    # the 4 cm bar is an obstacle at this threshold, the 1 cm bar is not
    x, y = grid.cell_centres()
    assert grid.data[(np.abs(x - 2.4) < 0.01) & (np.abs(y) < 0.5)].min() == 100
    assert grid.data[(np.abs(x - 0.6) < 0.01) & (np.abs(y) < 0.5)].max() == 0


@pytest.mark.parametrize("bad, reason", [
    ({"geoms": []}, "name"),
    ({"name": "w", "extra": 1}, "unknown keys"),
    ({"name": "w", "geoms": [{"type": "sphere", "pos": [0, 0, 0], "size": [1]}]}, "type"),
    ({"name": "w", "geoms": [{"type": "box", "pos": [0, 0], "size": [1, 1, 1]}]}, "pos"),
    ({"name": "w", "geoms": [{"type": "box", "pos": [0, 0, 0], "size": [1, -1, 1]}]}, "positive"),
    ({"name": "w", "geoms": [{"type": "box", "pos": [0, 0, "x"], "size": [1, 1, 1]}]}, "numbers"),
    ({"name": "w", "spawn": [1, 2]}, "spawn must be a mapping"),
    ({"name": "w", "spawn": {"x": [1]}}, "spawn must be numbers"),
    ({"name": "w", "spawn": {"yaw": float("nan")}}, "spawn must be finite"),
    ({"name": "w", "spawn": {"z": 1.0}}, "spawn: unknown keys"),
    ({"name": "w", "geoms": [{"pos": [0, 0, 0], "size": [1, 1, 1], "yaw": [1]}]},
     "geom 0 yaw must be numbers"),
    ({"name": "w", "geoms": [{"pos": [0, 0, 0], "size": [1, 1, 1], "yaw": float("inf")}]},
     "geom 0 yaw must be finite"),
    ({"name": "w", "geoms": 5}, "geoms must be a list"),
    ({"name": "w", "geoms": [{"pos": [0, 0, 0], "size": [1, 1, 1], "rgba": [1, 0, 0, 2]}]},
     r"rgba values must lie in \[0, 1\]"),
    ({"name": None}, "name must be a non-empty string"),
    ({"name": "w", "spawn": {"yaw": True}}, "spawn must be numbers, not booleans"),
    ({"name": "w", "geoms": [{"name": 3, "pos": [0, 0, 0], "size": [1, 1, 1]}]},
     "geom 0: name must be a string"),
])
def test_malformed_worlds_are_rejected(bad, reason):
    with pytest.raises(WorldError, match=reason):
        parse_world(bad)


def test_a_world_file_that_is_not_text_names_the_world(tmp_path):
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"name: w\n\xff\xfe\x00")
    with pytest.raises(WorldError, match="cannot read world '.*binary.yaml'"):
        load_world(str(path))


def test_unknown_world_name():
    with pytest.raises(WorldError, match="unknown world 'moon'"):
        load_world("moon")


def test_spawn_keys_are_optional():
    assert parse_world({"name": "w", "spawn": {"y": 0.5}}).spawn == (0.0, 0.5, 0.0)
    assert parse_world({"name": "w"}).spawn == (0.0, 0.0, 0.0)
