"""Occupancy images (PNG, PGM, BMP, ...): decoding with size checks, thresholding, writing.

An image pixel's grey value v (colour channels averaged, alpha ignored) gives the
occupancy probability p = (255 - v) / 255, or v / 255 with ``negate``: dark is occupied
unless negated. Row 0 of the grid is the image's top row.
"""

from __future__ import annotations

import io
import os
import warnings
import zlib
from pathlib import Path

import numpy as np

from .._validate import check_free_2d
from ._common import DEFAULT_MAX_CELLS, MapTooLarge, check_cells, read_bytes, shown

#: Largest image file the readers accept by default [bytes].
DEFAULT_MAX_IMAGE_BYTES = 64 * 1024 * 1024
IMAGE_SUFFIXES = {
    ".png": "PNG",
    ".pgm": "PPM",
    ".ppm": "PPM",
    ".pbm": "PPM",
    ".pnm": "PPM",
    ".bmp": "BMP",
}


#: The only Pillow formats decoded (PGM is Pillow's "PPM"): a GIF, TIFF, ICO or PostScript
#: file never reaches its plugin, whatever its name says.
IMAGE_FORMATS = ("PNG", "PPM", "BMP")
_PNG_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}  # colour type -> samples per pixel
_ADAM7 = ((0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2))
_ADAM7 += ((0, 1, 1, 2),)  # (x0, y0, dx, dy) of the 7 interlace passes


def _formats_for(name: str) -> tuple[str, ...]:
    fmt = IMAGE_SUFFIXES.get(Path(name).suffix.lower())
    return (fmt,) if fmt is not None else IMAGE_FORMATS


def _check_bmp_header(data: bytes, *, name: str) -> None:
    """Pillow reads a BMP's width as unsigned: a negative one looks like a huge image."""
    if data[:2] == b"BM" and len(data) >= 26 and int.from_bytes(data[14:18], "little") >= 40:
        width = int.from_bytes(data[18:22], "little", signed=True)
        if width <= 0:
            raise ValueError(f"{name}: not a valid BMP (width {width})")


def _check_png_complete(data: bytes, *, name: str) -> None:
    """Refuse a PNG whose image data ends before its last row (Pillow fills the rest), or
    that ends before its IEND chunk (cut short: even with every row there, refused)."""
    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        return
    pos, header, stream = 8, None, zlib.decompressobj()
    inflated = 0
    ended = False
    while pos + 8 <= len(data):
        length = int.from_bytes(data[pos : pos + 4], "big")
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR" and len(body) == 13:
            header = body
        elif kind == b"IDAT":
            try:
                while body:  # inflate in pieces: the size check must not allocate the image
                    inflated += len(stream.decompress(body, 1 << 20))
                    body = stream.unconsumed_tail
            except zlib.error:
                raise ValueError(f"{name}: image data is damaged (bad compressed data)") from None
        elif kind == b"IEND":
            ended = pos <= len(data)  # the whole chunk, its CRC included
            break
    if header is None:
        return  # Pillow has refused it already
    width, height = int.from_bytes(header[0:4], "big"), int.from_bytes(header[4:8], "big")
    depth, colour, interlace = header[8], header[9], header[12]
    bits = depth * _PNG_CHANNELS.get(colour, 1)
    passes = _ADAM7 if interlace else ((0, 0, 1, 1),)
    needed = 0
    for x0, y0, dx, dy in passes:
        w, h = -(-(width - x0) // dx), -(-(height - y0) // dy)
        if w > 0 and h > 0:
            needed += h * (1 + (w * bits + 7) // 8)
    if inflated < needed:
        raise ValueError(
            f"{name}: image data is truncated ({inflated} of {needed} bytes of pixel rows)"
        )
    if not ended:
        raise ValueError(f"{name}: the PNG ends before its IEND chunk (the file is cut short)")


def decode_image(
    data: bytes, *, name: str, max_cells: int | None = DEFAULT_MAX_CELLS
) -> tuple[np.ndarray, np.ndarray | None]:
    """Grey levels and alpha of an encoded PNG, PGM/PPM or BMP, checking its size before
    decoding. The format must be the one ``name``'s suffix says (any of `IMAGE_FORMATS`
    without a known suffix); a truncated image is refused, and so is a PNG without its
    final IEND chunk even when every pixel row is there.

    Returns
    -------
    grey : float64 (H, W) in [0, 255], the mean of the colour channels.
    alpha : float64 (H, W) in [0, 1], or None when the image has no alpha channel.
    """
    from PIL import Image, UnidentifiedImageError

    formats = _formats_for(name)
    _check_bmp_header(data, name=name)
    try:
        with warnings.catch_warnings():
            # Pillow warns (and later raises) on huge images inside open(): make both errors.
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            img = Image.open(io.BytesIO(data), formats=list(formats))
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise MapTooLarge(f"{name}: image is too large to decode safely") from None
    except UnidentifiedImageError:
        expected = " or ".join("PGM/PPM" if f == "PPM" else f for f in formats)
        raise ValueError(f"{name}: not a {expected} image") from None
    except MemoryError:
        raise MapTooLarge(f"{name}: image is too large to decode") from None
    except Exception as exc:  # Pillow's parsers raise many types on malformed headers
        raise ValueError(f"{name}: cannot read image header ({exc})") from None
    with img:
        width, height = img.size  # from the header only: nothing is decoded yet
        check_cells(height, width, name=name, max_cells=max_cells)
        try:
            img.load()
        except MemoryError:
            raise MapTooLarge(f"{name}: image is too large to decode") from None
        except Exception as exc:  # decoders raise OSError, SyntaxError, struct.error, ...
            raise ValueError(f"{name}: image data is damaged or truncated ({exc})") from None
        if img.format == "PNG":
            _check_png_complete(data, name=name)
        return _grey_and_alpha(img, name=name)


def _grey_and_alpha(img, *, name: str) -> tuple[np.ndarray, np.ndarray | None]:
    mode = img.mode
    if mode == "P":
        img = img.convert("RGBA" if "transparency" in img.info else "RGB")
        mode = img.mode
    elif mode == "PA":
        img = img.convert("RGBA")
        mode = img.mode
    if mode == "1":
        return np.asarray(img, dtype=np.float64) * 255.0, None
    if mode.startswith("I;16") or mode == "I":
        # 16-bit greyscale (e.g. PGM with maxval 65535): rescale to 0..255.
        arr = np.asarray(img).astype(np.float64)
        return np.clip(arr, 0, 65535) * (255.0 / 65535.0), None
    if mode == "F":
        return np.clip(np.asarray(img, dtype=np.float64), 0, 255), None
    if mode not in ("L", "LA", "RGB", "RGBA", "RGBX", "La", "RGBa"):
        try:
            img = img.convert("RGBA" if "A" in mode else "RGB")
        except (OSError, ValueError) as exc:
            raise ValueError(f"{name}: unsupported image mode {mode!r} ({exc})") from None
        mode = img.mode
    arr = np.asarray(img, dtype=np.float64)
    if arr.ndim == 2:
        return arr, None
    has_alpha = mode in ("LA", "RGBA", "La", "RGBa")
    colour = arr[..., :-1] if has_alpha else arr[..., :3]
    alpha = arr[..., -1] / 255.0 if has_alpha else None
    return colour.mean(axis=2), alpha


def read_image(
    path: str | os.PathLike,
    *,
    max_cells: int | None = DEFAULT_MAX_CELLS,
    max_bytes: int | None = DEFAULT_MAX_IMAGE_BYTES,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Grey levels (float64 (H, W), 0..255) and alpha (or None) of an image file."""
    path = Path(path)
    return decode_image(read_bytes(path, max_bytes=max_bytes), name=path.name, max_cells=max_cells)


def occupancy(grey: np.ndarray, *, negate: bool = False) -> np.ndarray:
    """Occupancy probability of each pixel: (255 - v) / 255, or v / 255 when negated."""
    return grey / 255.0 if negate else (255.0 - grey) / 255.0


def check_threshold(value, *, name: str, label: str = "threshold") -> float:
    """A probability threshold in [0, 1] as float, or ValueError naming it."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: {label} must be a number, got {shown(value)}") from None
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name}: {label} must be in [0, 1], got {value:g}")
    return value


def read_image_map(
    path: str | os.PathLike,
    *,
    threshold: float = 0.5,
    negate: bool = False,
    max_cells: int | None = DEFAULT_MAX_CELLS,
    max_bytes: int | None = DEFAULT_MAX_IMAGE_BYTES,
) -> np.ndarray:
    """Grid (bool H x W, True = free) from an occupancy image (PNG, PGM, BMP, ...).

    Parameters
    ----------
    path : the image file.
    threshold : a pixel is blocked when its occupancy probability is above this
        (default 0.5: darker than mid-grey is an obstacle).
    negate : bright pixels are obstacles instead of dark ones.
    max_cells, max_bytes : refuse larger images (checked before decoding).
    """
    path = Path(path)
    threshold = check_threshold(threshold, name=path.name)
    grey, _alpha = read_image(path, max_cells=max_cells, max_bytes=max_bytes)
    return occupancy(grey, negate=bool(negate)) <= threshold


def encode_grey(grey: np.ndarray, *, fmt: str) -> bytes:
    """Encode a uint8 (H, W) grey image as PNG, PGM (binary P5) or BMP bytes."""
    from PIL import Image

    fmt = fmt.lower()
    pil_format = {"png": "PNG", "pgm": "PPM", "bmp": "BMP"}.get(fmt)
    if pil_format is None:
        raise ValueError(f"fmt must be 'png', 'pgm' or 'bmp', got {fmt!r}")
    grey = np.ascontiguousarray(grey, dtype=np.uint8)
    buf = io.BytesIO()
    Image.fromarray(grey, mode="L").save(buf, format=pil_format)
    return buf.getvalue()


def encode_image_map(free: np.ndarray, *, fmt: str = "png") -> bytes:
    """Image bytes for a grid: white (255) free, black (0) blocked."""
    free = check_free_2d(free)
    return encode_grey(np.where(free, 255, 0).astype(np.uint8), fmt=fmt)


def write_image_map(path: str | os.PathLike, free: np.ndarray, *, fmt: str | None = None) -> None:
    """Write a grid as an image (format from ``fmt`` or the file's extension)."""
    path = Path(path)
    if fmt is None:
        fmt = path.suffix.lower().lstrip(".")
    path.write_bytes(encode_image_map(free, fmt=fmt))
