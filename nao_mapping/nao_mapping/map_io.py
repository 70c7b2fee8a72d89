"""Map files: occupancy grids as nav2's map_server reads them, height maps in the same style.

**Occupancy map** (nav2 ``map_server`` format, ``docs/maps.md``)::

    image: office.png          # PNG or PGM, relative to the YAML file
    resolution: 0.02           # m/cell
    origin: [x, y, yaw]        # pose of the lower-left pixel's corner [m, m, rad]
    negate: 0                  # 1: white = occupied
    occupied_thresh: 0.65      # occupancy probability above which a cell is occupied
    free_thresh: 0.196         # ... below which it is free
    mode: trinary              # trinary | scale | raw

Per pixel with grey level ``shade`` in [0, 1] (colour channels averaged):
``p = shade if negate else 1 - shade``; *trinary*: 100 if p > occupied_thresh, 0 if
p < free_thresh, else -1; *scale*: like trinary, but in between the value is
``round(100 (p - free) / (occupied - free))`` and a pixel with alpha < 1 is unknown; *raw*: the
value is ``round(255 shade)`` if it lies in [0, 100], else -1. Image row 0 is the top of the map
(highest y), so it becomes the grid's last row.

**Height map** (this stack's extension, same conventions)::

    image: office_height.png   # 16-bit grey PNG/PGM, or a float32 .npy array
    resolution: 0.01
    origin: [x, y, yaw]
    height_offset: -0.0001     # m; height = height_offset + value * height_scale
    height_scale: 0.0001       # m per sample unit (0.1 mm: 6.5 m range in 16 bits)
    unknown_value: 0           # sample value of unknown cells (NaN heights)

A ``.npy`` image holds the heights [m] directly (float, NaN = unknown, row 0 = top, like the
images); ``height_offset``/``height_scale``/``unknown_value`` are then ignored.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from nao_mapping.image_io import ImageError, read_image, write_pgm, write_png

MODES = ("trinary", "scale", "raw")
FREE, OCCUPIED, UNKNOWN = 0, 100, -1
TRINARY_OCCUPIED, TRINARY_FREE = 0.65, 0.196  # thresholds written with trinary images
HEIGHT_SCALE = 1e-4  # m per sample unit written by save_height_map


class MapFileError(ValueError):
    """A map YAML or its image is missing, malformed or inconsistent."""


@dataclass(frozen=True)
class GridInfo:
    """Grid geometry: ``resolution`` [m/cell] and ``origin`` (x [m], y [m], yaw [rad]) of the
    corner of cell (0, 0), as in nav_msgs/MapMetaData."""

    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class OccupancyMap:
    """``data[row, col]`` int8 in {-1, 0..100} (nav_msgs/OccupancyGrid layout: row 0 at the
    origin, row = +y)."""

    data: np.ndarray
    info: GridInfo


@dataclass(frozen=True)
class HeightMapData:
    """``heights[row, col]`` float32 [m], NaN = unknown; same layout as :class:`OccupancyMap`."""

    heights: np.ndarray
    info: GridInfo


def resolve_path(name: str | Path) -> Path:
    """A file path, or ``package://<pkg>/<path>`` looked up in the Python package ``<pkg>``."""
    text = str(name)
    if not text.startswith("package://"):
        return Path(text)
    package, _, relative = text[len("package://"):].partition("/")
    try:
        return Path(str(files(package).joinpath(relative)))
    except (ModuleNotFoundError, ValueError, TypeError):  # TypeError: a module, not a package
        raise MapFileError(f"cannot resolve '{text}': no Python package '{package}'") from None


# --- YAML helpers -----------------------------------------------------------------------------
def _read_yaml(path: Path) -> dict[str, Any]:
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as error:
        raise MapFileError(f"cannot read map file '{path}': {error.strerror or error}") from None
    except UnicodeDecodeError:
        raise MapFileError(f"'{path}' is not a text (YAML) file; give the map's YAML, not "
                           "its image") from None
    except yaml.YAMLError as error:
        raise MapFileError(f"'{path}' is not valid YAML: {error}") from None
    if not isinstance(data, dict):
        raise MapFileError(f"'{path}': a map file is a YAML mapping")
    return data


def _number(data: dict, key: str, path: Path, default: float | None = None) -> float:
    if key not in data:
        if default is None:
            raise MapFileError(f"'{path}': missing key '{key}'")
        return default
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value):
        raise MapFileError(f"'{path}': '{key}' must be a finite number, got {value!r:.40}")
    return float(value)


FLOAT32_TINY = float(np.finfo(np.float32).tiny)  # smallest normal float32
FLOAT32_MAX = float(np.finfo(np.float32).max)


def _finite(value: int | float) -> bool:
    """math.isfinite, False for an int too large for a float (instead of OverflowError)."""
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def _info(data: dict, path: Path) -> GridInfo:
    resolution = _number(data, "resolution", path)
    if resolution <= 0:
        raise MapFileError(f"'{path}': 'resolution' must be positive")
    if not FLOAT32_TINY <= resolution <= FLOAT32_MAX:  # MapMetaData.resolution is a float32
        raise MapFileError(f"'{path}': 'resolution' {resolution:g} m does not fit the map "
                           "message's float32 (it would arrive as 0 or inf)")
    origin = data.get("origin")
    if (not isinstance(origin, (list, tuple)) or len(origin) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                       and _finite(v) for v in origin)):
        raise MapFileError(f"'{path}': 'origin' must be a list [x, y, yaw] of finite numbers")
    return GridInfo(resolution, tuple(float(v) for v in origin))


def _image_path(data: dict, path: Path) -> Path:
    image = data.get("image")
    if not isinstance(image, str) or not image:
        raise MapFileError(f"'{path}': missing key 'image'")
    image_path = Path(image)
    return image_path if image_path.is_absolute() else path.parent / image_path


def _write_yaml(path: Path, entries: dict[str, Any]) -> None:
    path.write_text(yaml.safe_dump(entries, sort_keys=False, default_flow_style=None))


# --- occupancy maps ---------------------------------------------------------------------------
def load_occupancy_map(yaml_path: str | Path) -> OccupancyMap:
    """Load a nav2-style map (YAML + image) into an :class:`OccupancyMap`."""
    path = Path(yaml_path)
    data = _read_yaml(path)
    info = _info(data, path)
    negate = data.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise MapFileError(f"'{path}': 'negate' must be 0 or 1")
    occupied = _number(data, "occupied_thresh", path, TRINARY_OCCUPIED)
    free = _number(data, "free_thresh", path, TRINARY_FREE)
    if not 0.0 <= free <= occupied <= 1.0:
        raise MapFileError(f"'{path}': need 0 <= free_thresh <= occupied_thresh <= 1")
    mode = data.get("mode", "trinary")
    if mode not in MODES:
        raise MapFileError(f"'{path}': 'mode' must be one of {', '.join(MODES)}, got {mode!r}")
    try:
        image = read_image(_image_path(data, path))
    except ImageError as error:
        raise MapFileError(str(error)) from None
    shade = image.grey
    if mode == "trinary" and image.has_alpha:
        # nav2 (map_io.cpp) averages the opacity in with the three colour channels here
        shade = (3.0 * shade + image.alpha) / 4.0
    p = shade if negate else 1.0 - shade
    cells = np.full(shade.shape, UNKNOWN, np.int16)
    if mode == "raw":
        value = np.rint(shade * 255)
        inside = (value >= FREE) & (value <= OCCUPIED)
        cells[inside] = value[inside]
    else:
        cells[p > occupied] = OCCUPIED
        cells[p < free] = FREE
        if mode == "scale":
            between = (p >= free) & (p <= occupied)
            span = max(occupied - free, 1e-12)
            cells[between] = np.rint(100.0 * (p[between] - free) / span)
            cells[image.alpha < 1.0] = UNKNOWN
    return OccupancyMap(cells[::-1].astype(np.int8), info)


def save_occupancy_map(grid: OccupancyMap, yaml_path: str | Path, image_format: str = "png",
                       free_thresh: float = 0.25, occupied_thresh: float = 0.65) -> Path:
    """Save like nav2's map_saver in trinary mode: cells <= rint(free_thresh * 100) -> 254
    (free), else >= rint(occupied_thresh * 100) -> 0 (occupied), anything else (incl. -1) ->
    205 (unknown).
    The YAML gets the fixed thresholds 0.65 / 0.196 that separate those three grey levels
    (as nav2's saver does since navigation2#5278: 205 must not read back as free).

    Returns the image path (``<yaml stem>.png`` or ``.pgm`` beside the YAML).
    """
    path = Path(yaml_path)
    if not (_finite(free_thresh) and _finite(occupied_thresh)
            and 0.0 <= free_thresh <= occupied_thresh <= 1.0):
        raise MapFileError(f"need 0 <= free_thresh <= occupied_thresh <= 1, got {free_thresh}, "
                           f"{occupied_thresh}")
    free, occupied = round(free_thresh * 100), round(occupied_thresh * 100)  # nav2: rint
    cells = np.asarray(grid.data, np.int16)[::-1]
    grey = np.full(cells.shape, 205, np.uint8)
    known = (cells >= 0) & (cells <= 100)
    grey[known & (cells >= occupied)] = 0
    grey[known & (cells <= free)] = 254  # nav2 tests free first
    image = path.with_suffix(f".{image_format}")
    (write_png if image_format == "png" else write_pgm)(image, grey)
    _write_yaml(path, {"image": image.name, "mode": "trinary",
                       "resolution": float(grid.info.resolution),
                       "origin": [float(v) for v in grid.info.origin], "negate": 0,
                       "occupied_thresh": TRINARY_OCCUPIED, "free_thresh": TRINARY_FREE})
    return image


# --- height maps ------------------------------------------------------------------------------
def load_height_map(yaml_path: str | Path) -> HeightMapData:
    """Load a height map (YAML + 16-bit image or .npy) into a :class:`HeightMapData`."""
    path = Path(yaml_path)
    data = _read_yaml(path)
    info = _info(data, path)
    image_path = _image_path(data, path)
    if image_path.suffix == ".npy":
        try:
            heights = np.load(image_path, allow_pickle=False)
        except (OSError, ValueError, EOFError) as error:
            raise MapFileError(f"cannot read height array '{image_path}': "
                               f"{error or 'empty file'}") from None
        if (not isinstance(heights, np.ndarray) or heights.ndim != 2
                or not np.issubdtype(heights.dtype, np.floating)):
            raise MapFileError(f"'{image_path}': a height array is a 2-D float array (.npy)")
        if heights.size == 0:
            raise MapFileError(f"'{image_path}': the height array is empty")
        if np.isinf(heights).any():
            raise MapFileError(f"'{image_path}': heights must be finite (NaN: unknown), found "
                               f"{int(np.isinf(heights).sum())} infinite")
        heights = heights.astype(np.float32)
    else:
        try:
            image = read_image(image_path)
        except ImageError as error:
            raise MapFileError(str(error)) from None
        if image.samples.shape[-1] != 1:
            raise MapFileError(f"'{image_path}': a height image must be single-channel grey")
        if image.file_maxval is not None:
            raise MapFileError(f"'{image_path}': a height PGM needs maxval 255 or 65535, not "
                               f"{image.file_maxval} (its samples would be rescaled)")
        scale = _number(data, "height_scale", path)
        offset = _number(data, "height_offset", path, 0.0)
        unknown = data.get("unknown_value", None)
        if scale <= 0:
            raise MapFileError(f"'{path}': 'height_scale' must be positive")
        if unknown is not None and (isinstance(unknown, bool) or not isinstance(unknown, int)
                                    or not 0 <= unknown <= image.maxval):
            raise MapFileError(f"'{path}': 'unknown_value' must be an integer sample value in "
                               f"[0, {image.maxval}], got {unknown!r:.40}")
        values = image.samples[..., 0].astype(np.float64)
        heights = offset + values * scale
        if unknown is not None:
            heights[values == unknown] = np.nan
        known = heights[~np.isnan(heights)]
        if known.size and np.abs(known).max() > FLOAT32_MAX:
            raise MapFileError(f"'{path}': height_offset + sample x height_scale leaves the "
                               "float32 range (heights must be finite)")
        heights = heights.astype(np.float32)
    return HeightMapData(heights[::-1].copy(), info)


def save_height_map(height_map: HeightMapData, yaml_path: str | Path,
                    image_format: str = "png") -> Path:
    """Save a height map as a 16-bit grey PNG/PGM (0.1 mm steps, or coarser if the height range
    exceeds 6.5 m; 0 = unknown) or, with ``image_format="npy"``, as a float32 array.

    Returns the image path.
    """
    path = Path(yaml_path)
    heights = np.asarray(height_map.heights, np.float64)[::-1]
    entries: dict[str, Any] = {"resolution": float(height_map.info.resolution),
                               "origin": [float(v) for v in height_map.info.origin]}
    image = path.with_suffix(f".{image_format}")
    if image_format == "npy":
        np.save(image, heights.astype(np.float32))
        _write_yaml(path, {"image": image.name, **entries})
        return image
    known = np.isfinite(heights)
    low = float(heights[known].min()) if known.any() else 0.0
    high = float(heights[known].max()) if known.any() else 0.0
    scale = max(HEIGHT_SCALE, (high - low) / 65534.0)
    offset = low - scale  # the lowest height becomes sample 1; 0 means unknown
    samples = np.zeros(heights.shape, np.uint16)
    samples[known] = np.clip(np.rint((heights[known] - offset) / scale), 1, 65535)
    (write_png if image_format == "png" else write_pgm)(image, samples)
    _write_yaml(path, {"image": image.name, **entries, "height_offset": offset,
                       "height_scale": scale, "unknown_value": 0})
    return image
