"""Grey-level images for map files, read and written with Pillow.

Reading accepts what Pillow reads (PNG of any bit depth and colour type, PGM ``P5``/``P2``,
and the other formats nav2's map_server users meet), detected from the file's content, not its
name. Writing: PNG (8-bit grey, optionally with alpha, or 16-bit grey) and binary PGM.

Images are numpy arrays ``[row, col, channel]``, row 0 at the top, as in the file;
:class:`Image` keeps the raw integer samples and their maximum value (255 or 65535), so
callers normalise with ``samples / maxval``. Pillow rescales ASCII PGMs with another maximum
to 8 bits.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import PIL.Image

_SIXTEEN_BIT_MODES = ("I;16", "I;16B", "I;16L", "I")


class ImageError(ValueError):
    """Unreadable, unsupported or malformed image file."""


@dataclass(frozen=True)
class Image:
    """Integer samples ``[row, col, channel]`` (row 0 = top) and their maximum value.

    ``channels`` is 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA); ``has_alpha`` tells whether
    the last channel is alpha.
    """

    samples: np.ndarray
    maxval: int
    has_alpha: bool
    # a PGM/PPM's own maximum when it is neither 255 nor 65535: Pillow rescaled its samples
    # to ``maxval`` (fine for grey levels, not for samples that count height steps)
    file_maxval: int | None = None

    @property
    def grey(self) -> np.ndarray:
        """Colour channels averaged to one grey level in [0, 1] per pixel ``[row, col]``."""
        colour = self.samples[..., :-1] if self.has_alpha else self.samples
        return colour.astype(np.float64).mean(axis=-1) / self.maxval

    @property
    def alpha(self) -> np.ndarray:
        """Opacity in [0, 1] per pixel (1 everywhere for images without alpha)."""
        if not self.has_alpha:
            return np.ones(self.samples.shape[:2])
        return self.samples[..., -1].astype(np.float64) / self.maxval


def read_image(path: str | Path) -> Image:
    """Read an image file into raw samples (palette and 1-bit images are expanded)."""
    try:
        with PIL.Image.open(path) as image:
            image.load()
    except FileNotFoundError:
        raise ImageError(f"cannot read image '{path}': no such file") from None
    except (OSError, ValueError, SyntaxError, PIL.Image.DecompressionBombError) as error:
        raise ImageError(f"cannot read image '{path}': {error}") from None
    file_maxval = _pnm_maxval(path) if image.format == "PPM" else None
    if file_maxval in (255, 65535):
        file_maxval = None
    if image.mode == "F":
        raise ImageError(f"cannot read image '{path}': floating-point samples are not a map "
                         "image (a height map in metres is a .npy file)")
    if image.mode in _SIXTEEN_BIT_MODES:
        wide = np.asarray(image)
        if wide.size and (wide.min() < 0 or wide.max() > 65535):
            raise ImageError(f"cannot read image '{path}': samples beyond 16 bits")
        return Image(wide.astype(np.uint16)[..., None], 65535, False, file_maxval)
    if image.mode == "P" or (image.mode in ("L", "RGB") and "transparency" in image.info):
        # a palette, or a tRNS colour key on grey / RGB: transparency as an alpha channel
        keyed = "transparency" in image.info
        image = image.convert(("LA" if image.mode == "L" else "RGBA") if keyed else "RGB")
    elif image.mode not in ("L", "LA", "RGB", "RGBA"):
        image = image.convert("RGBA" if "A" in image.mode else "L")
    samples = np.asarray(image)
    if samples.ndim == 2:
        samples = samples[..., None]
    return Image(samples, 255, image.mode.endswith("A"), file_maxval)


def _pnm_maxval(path: str | Path) -> int | None:
    """The maximum sample value in a PGM/PPM header (None for a bitmap or a bad header)."""
    try:
        with open(path, "rb") as file:
            head = file.read(4096)
    except OSError:
        return None
    tokens: list[bytes] = []
    for line in head.split(b"\n"):
        tokens += line.split(b"#", 1)[0].split()
        if len(tokens) >= 4:
            break
    if len(tokens) < 4 or tokens[0] not in (b"P2", b"P3", b"P5", b"P6"):
        return None
    try:
        return int(tokens[3])
    except ValueError:
        return None


def write_png(path: str | Path, grey: np.ndarray, alpha: np.ndarray | None = None) -> None:
    """Write a grey PNG: ``uint8`` (optionally with a ``uint8`` alpha plane) or ``uint16``."""
    grey = np.asarray(grey)
    if grey.ndim != 2 or grey.dtype not in (np.uint8, np.uint16):
        raise ImageError("write_png needs a 2-D uint8 or uint16 array")
    if alpha is not None:
        if grey.dtype != np.uint8:
            raise ImageError("write_png: alpha is supported with 8-bit grey only")
        pixels = np.stack([grey, np.asarray(alpha, dtype=np.uint8)], axis=-1)
        PIL.Image.fromarray(pixels, "LA").save(path, format="PNG")
    else:
        PIL.Image.fromarray(grey).save(path, format="PNG")


def write_pgm(path: str | Path, grey: np.ndarray) -> None:
    """Write a binary PGM (``P5``): 8-bit for ``uint8``, 16-bit for ``uint16``."""
    grey = np.asarray(grey)
    if grey.ndim != 2 or grey.dtype not in (np.uint8, np.uint16):
        raise ImageError("write_pgm needs a 2-D uint8 or uint16 array")
    PIL.Image.fromarray(grey).save(path, format="PPM")
