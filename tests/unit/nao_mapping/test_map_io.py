"""Map files: PNG/PGM images, nav2-style occupancy maps (trinary/scale/raw, negate, origin,
row order), height maps (16-bit PNG and .npy), errors, and the shipped world maps."""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest
import yaml

from nao_mapping.image_io import ImageError, read_image, write_pgm, write_png
from nao_mapping.map_io import (
    GridInfo,
    HeightMapData,
    MapFileError,
    OccupancyMap,
    load_height_map,
    load_occupancy_map,
    resolve_path,
    save_height_map,
    save_occupancy_map,
)


def encode_png(rows: np.ndarray, filters: list[int], colour_type: int = 0) -> bytes:
    """A reference PNG encoder (8-bit), with the given filter type per row."""
    height = rows.shape[0]
    bpp = 1 if rows.ndim == 2 else rows.shape[2]
    lines = rows.reshape(height, -1).astype(np.int32)
    out = bytearray()
    prior = np.zeros(lines.shape[1], np.int32)
    for line, kind in zip(lines, filters, strict=True):
        left = np.concatenate([np.zeros(bpp, np.int32), line[:-bpp]])
        corner = np.concatenate([np.zeros(bpp, np.int32), prior[:-bpp]])
        if kind == 0:
            pred = np.zeros_like(line)
        elif kind == 1:
            pred = left
        elif kind == 2:
            pred = prior
        elif kind == 3:
            pred = (left + prior) // 2
        else:
            p = left + prior - corner
            pa, pb, pc = abs(p - left), abs(p - prior), abs(p - corner)
            pred = np.where((pa <= pb) & (pa <= pc), left, np.where(pb <= pc, prior, corner))
        out.append(kind)
        out += ((line - pred) & 0xFF).astype(np.uint8).tobytes()
        prior = line

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", rows.shape[1], height, 8, colour_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(bytes(out))) + chunk(b"IEND", b""))


def test_png_reader_undoes_every_filter(tmp_path):
    rng = np.random.default_rng(1)
    grey = rng.integers(0, 256, (10, 13), dtype=np.uint8)
    (tmp_path / "g.png").write_bytes(encode_png(grey, [0, 1, 2, 3, 4, 4, 3, 2, 1, 0]))
    image = read_image(tmp_path / "g.png")
    assert np.array_equal(image.samples[..., 0], grey) and image.maxval == 255
    rgb = rng.integers(0, 256, (5, 7, 3), dtype=np.uint8)
    (tmp_path / "c.png").write_bytes(encode_png(rgb, [4, 3, 1, 2, 0], colour_type=2))
    assert np.array_equal(read_image(tmp_path / "c.png").samples, rgb)


def test_png_and_pgm_round_trips(tmp_path):
    rng = np.random.default_rng(2)
    grey = rng.integers(0, 256, (9, 11)).astype(np.uint8)
    alpha = rng.integers(0, 256, (9, 11)).astype(np.uint8)
    write_png(tmp_path / "a.png", grey, alpha)
    image = read_image(tmp_path / "a.png")
    assert image.has_alpha and image.maxval == 255
    assert np.array_equal(image.samples[..., 0], grey)
    assert np.array_equal(image.samples[..., 1], alpha)
    for dtype, top in ((np.uint8, 255), (np.uint16, 65535)):
        grey = rng.integers(0, top + 1, (9, 11)).astype(dtype)
        write_png(tmp_path / "g.png", grey)
        image = read_image(tmp_path / "g.png")
        assert not image.has_alpha and image.maxval == top
        assert np.array_equal(image.samples[..., 0], grey)
        write_pgm(tmp_path / "a.pgm", grey)
        assert np.array_equal(read_image(tmp_path / "a.pgm").samples[..., 0], grey)
    (tmp_path / "ascii.pgm").write_text("P2\n# comment\n3 2\n9\n0 1 2\n3 4 9\n")
    ascii_image = read_image(tmp_path / "ascii.pgm")
    assert ascii_image.grey == pytest.approx(np.array([[0, 1, 2], [3, 4, 9]]) / 9, abs=1 / 255)


def test_unreadable_images_are_clear_errors(tmp_path):
    (tmp_path / "junk.png").write_bytes(b"not an image")
    with pytest.raises(ImageError, match="cannot read image"):
        read_image(tmp_path / "junk.png")
    with pytest.raises(ImageError, match="no such file"):
        read_image(tmp_path / "missing.png")
    with pytest.raises(ImageError, match="8-bit"):
        write_png(tmp_path / "x.png", np.zeros((2, 2), np.uint16), np.zeros((2, 2), np.uint16))


def write_map(tmp_path, grey: np.ndarray, **entries) -> str:
    write_png(tmp_path / "m.png", grey.astype(np.uint8))
    data = {"image": "m.png", "resolution": 0.05, "origin": [1.0, -2.0, 0.5]} | entries
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(data))
    return str(tmp_path / "m.yaml")


def test_occupancy_modes_like_nav2(tmp_path):
    # image row 0 is the top of the map; shades: black, white, 205 grey, mid grey
    grey = np.array([[0, 254, 205, 128], [255, 0, 0, 0]])
    grid = load_occupancy_map(write_map(tmp_path, grey))
    assert grid.info == GridInfo(0.05, (1.0, -2.0, 0.5))
    assert grid.data.tolist() == [[0, 100, 100, 100], [100, 0, -1, -1]]  # rows flipped
    negated = load_occupancy_map(write_map(tmp_path, grey, negate=1))
    assert negated.data[1].tolist() == [0, 100, 100, -1]
    scale = load_occupancy_map(write_map(tmp_path, grey, mode="scale", free_thresh=0.1,
                                         occupied_thresh=0.9))
    p = 1 - 128 / 255
    assert scale.data[1, 3] == round(100 * (p - 0.1) / 0.8)
    raw = load_occupancy_map(write_map(tmp_path, np.array([[0, 50, 100, 101, 255]]),
                                       mode="raw"))
    assert raw.data.tolist() == [[0, 50, 100, -1, -1]]


def test_occupancy_round_trip_keeps_unknown(tmp_path):
    data = np.array([[0, 100, -1], [100, 0, 0]], np.int8)
    grid = OccupancyMap(data, GridInfo(0.02, (-3.0, 4.0, 0.0)))
    for image_format in ("png", "pgm"):
        save_occupancy_map(grid, tmp_path / f"r_{image_format}.yaml", image_format)
        loaded = load_occupancy_map(tmp_path / f"r_{image_format}.yaml")
        assert np.array_equal(loaded.data, data) and loaded.info == grid.info


def test_height_map_round_trips(tmp_path):
    heights = np.array([[0.0, 0.02, np.nan], [0.061, -0.01, 1.5]], np.float32)
    source = HeightMapData(heights, GridInfo(0.01, (0.5, 0.25, 0.0)))
    save_height_map(source, tmp_path / "h.yaml")
    loaded = load_height_map(tmp_path / "h.yaml")
    assert np.isnan(loaded.heights[0, 2]) and loaded.info == source.info
    known = np.isfinite(heights)
    assert np.allclose(loaded.heights[known], heights[known], atol=6e-5)
    assert read_image(tmp_path / "h.png").maxval == 65535
    save_height_map(source, tmp_path / "n.yaml", "npy")
    exact = load_height_map(tmp_path / "n.yaml")
    assert np.array_equal(exact.heights, heights, equal_nan=True)


@pytest.mark.parametrize(("entries", "message"), [
    ({"resolution": -1}, "'resolution' must be positive"),
    ({"origin": [0, 0]}, "'origin' must be a list [x, y, yaw]"),
    ({"mode": "binary"}, "'mode' must be one of trinary, scale, raw"),
    ({"image": "missing.png"}, "cannot read image"),
    ({"free_thresh": 0.9, "occupied_thresh": 0.1}, "free_thresh <= occupied_thresh"),
    ({"resolution": 1e-300}, "does not fit the map message's float32"),
    ({"resolution": 1e300}, "does not fit the map message's float32"),
])
def test_bad_map_files_say_what_is_wrong(tmp_path, entries, message):
    path = write_map(tmp_path, np.zeros((2, 2)), **entries)
    with pytest.raises(MapFileError, match=message.replace("[", r"\[")):
        load_occupancy_map(path)
    (tmp_path / "bad.yaml").write_text("image: [unclosed")
    with pytest.raises(MapFileError, match="not valid YAML"):
        load_occupancy_map(tmp_path / "bad.yaml")


@pytest.mark.parametrize("world", ["office", "clutter"])
def test_shipped_maps_are_the_exported_ground_truth(world):
    from nao_mapping.export_world_maps import world_maps

    grid = load_occupancy_map(resolve_path(f"package://nao_mapping/maps/{world}.yaml"))
    heights = load_height_map(resolve_path(f"package://nao_mapping/maps/{world}_height.yaml"))
    expected_grid, expected_heights = world_maps(world)
    assert np.array_equal(grid.data, expected_grid.data)
    assert np.allclose(grid.info.origin, expected_grid.info.origin)
    assert np.allclose(heights.heights, expected_heights.heights, atol=6e-5)
    assert (grid.data == 100).any() and heights.heights.max() > 0.0


def test_an_image_given_as_the_map_file_and_a_module_uri_are_clear_errors(tmp_path):
    write_png(tmp_path / "map.png", np.zeros((2, 2), np.uint8))
    with pytest.raises(MapFileError, match="is not a text \\(YAML\\) file"):
        load_occupancy_map(tmp_path / "map.png")
    with pytest.raises(MapFileError, match="no Python package 'os'"):
        resolve_path("package://os/x.yaml")


def test_trinary_mode_averages_opacity_in_like_nav2(tmp_path):
    """nav2's map_io averages alpha with the three colour channels in trinary mode: an opaque
    205 pixel reads free, a transparent 254 pixel unknown; scale mode keeps alpha apart."""
    grey = np.array([[205, 254, 0]], np.uint8)
    write_png(tmp_path / "m.png", grey, np.array([[255, 0, 255]], np.uint8))
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(
        {"image": "m.png", "resolution": 0.05, "origin": [0, 0, 0],
         "occupied_thresh": 0.65, "free_thresh": 0.196}))
    assert load_occupancy_map(tmp_path / "m.yaml").data.tolist() == [[0, -1, 100]]


def height_yaml(tmp_path, image: str, **entries) -> str:
    data = {"image": image, "resolution": 0.01, "origin": [0, 0, 0], "height_scale": 0.001}
    (tmp_path / "h.yaml").write_text(yaml.safe_dump(data | entries))
    return str(tmp_path / "h.yaml")


def test_bad_height_maps_say_what_is_wrong(tmp_path):
    write_png(tmp_path / "h.png", np.array([[0, 10]], np.uint16))
    for unknown in ("0", 0.5, 70000, True):
        with pytest.raises(MapFileError, match="'unknown_value' must be an integer"):
            load_height_map(height_yaml(tmp_path, "h.png", unknown_value=unknown))
    (tmp_path / "empty.npy").write_bytes(b"")
    with pytest.raises(MapFileError, match="cannot read height array"):
        load_height_map(height_yaml(tmp_path, "empty.npy"))
    np.savez(tmp_path / "archive.npz", h=np.zeros((2, 2)))
    (tmp_path / "archive.npz").rename(tmp_path / "archive.npy")
    with pytest.raises(MapFileError, match="2-D float array"):
        load_height_map(height_yaml(tmp_path, "archive.npy"))
    np.save(tmp_path / "inf.npy", np.array([[0.0, np.inf]], np.float32))
    with pytest.raises(MapFileError, match="must be finite"):
        load_height_map(height_yaml(tmp_path, "inf.npy"))
    # a 16-bit PGM whose maxval is not 65535: Pillow rescales it, the heights would be wrong
    (tmp_path / "m.pgm").write_bytes(b"P5\n2 1\n4095\n" + np.array([0, 100], ">u2").tobytes())
    with pytest.raises(MapFileError, match="maxval 255 or 65535"):
        load_height_map(height_yaml(tmp_path, "m.pgm"))
    import PIL.Image
    PIL.Image.fromarray(np.array([[0.5, 1.0]], np.float32)).save(tmp_path / "f.tiff")
    with pytest.raises(MapFileError, match="floating-point"):
        load_height_map(height_yaml(tmp_path, "f.tiff"))
    with pytest.raises(MapFileError, match="'resolution' must be a finite number"):
        load_height_map(height_yaml(tmp_path, "h.png", resolution=10 ** 400))
    np.save(tmp_path / "none.npy", np.zeros((0, 0), np.float32))
    with pytest.raises(MapFileError, match="the height array is empty"):
        load_height_map(height_yaml(tmp_path, "none.npy"))
    with pytest.raises(MapFileError, match="leaves the float32 range"):
        load_height_map(height_yaml(tmp_path, "h.png", height_scale=1e38))


def test_a_colour_key_transparency_reads_as_unknown(tmp_path):
    """A grey or RGB PNG with a tRNS colour key: the keyed pixels are transparent, so
    unknown (-1) in scale mode, as nav2's alpha rule says (they read as opaque, 100)."""
    import PIL.Image

    PIL.Image.fromarray(np.array([[0, 100, 254]], np.uint8), "L").save(
        tmp_path / "g.png", transparency=100)
    rgb = np.zeros((1, 2, 3), np.uint8)
    rgb[0, 1] = (10, 20, 30)
    PIL.Image.fromarray(rgb, "RGB").save(tmp_path / "c.png", transparency=(10, 20, 30))
    for image, expected in (("g.png", [[100, -1, 0]]), ("c.png", [[100, -1]])):
        (tmp_path / "k.yaml").write_text(yaml.safe_dump(
            {"image": image, "resolution": 0.05, "origin": [0, 0, 0], "mode": "scale",
             "occupied_thresh": 0.65, "free_thresh": 0.196}))
        assert load_occupancy_map(tmp_path / "k.yaml").data.tolist() == expected, image


def test_saver_rounds_its_thresholds_like_nav2(tmp_path):
    grid = OccupancyMap(np.array([[29, 30, 64, 65]], np.int8), GridInfo(0.05, (0, 0, 0)))
    save_occupancy_map(grid, tmp_path / "s.yaml", free_thresh=0.29, occupied_thresh=0.645)
    # rint(29.0) = 29 (0.29 * 100 is 28.999...), rint(64.5) = 64 (half to even)
    assert read_image(tmp_path / "s.png").samples[..., 0].tolist() == [[254, 205, 0, 0]]
    with pytest.raises(MapFileError, match="free_thresh <= occupied_thresh"):
        save_occupancy_map(grid, tmp_path / "t.yaml", free_thresh=0.7, occupied_thresh=0.6)


@pytest.mark.parametrize("option", [["--resolution", "0"], ["--resolution", "nan"],
                                    ["--height-resolution", "-0.02"], ["--min-height", "nan"]])
def test_the_exporter_refuses_bad_options(option, capsys):
    from nao_mapping.export_world_maps import main

    with pytest.raises(SystemExit) as exit_info:
        main(["office", *option])
    assert exit_info.value.code == 2 and "must be a finite number" in capsys.readouterr().err
