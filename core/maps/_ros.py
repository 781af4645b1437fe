"""ROS ``map_server`` maps: a YAML file plus an occupancy image, and world <-> cell coordinates.

YAML keys (as ``map_saver`` writes them)::

    image: map.pgm                 # relative to the YAML file
    resolution: 0.050000           # [m/cell]
    origin: [-10.0, -5.0, 0.0]     # pose (x [m], y [m], yaw [rad]) of the lower-left pixel
    negate: 0
    occupied_thresh: 0.65
    free_thresh: 0.196
    mode: trinary                  # optional: trinary (default) | scale | raw

Pixel value v gives p = (255 - v) / 255 (v / 255 when ``negate``); p > occupied_thresh is
occupied, p < free_thresh is free, anything else unknown (``scale`` mode also makes
transparent pixels unknown; ``raw`` mode reads v itself as the occupancy in percent,
0..100, and anything above 100 as unknown). Unknown cells are blocked unless
``unknown_free``.

Row 0 of the grid is the image's top row, so the world y axis points up the rows:
cell (row, col) has its centre at
``origin + R(yaw) @ ((col + 0.5) * resolution, (height - row - 0.5) * resolution)``.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._validate import check_free_2d
from ._common import DEFAULT_MAX_CELLS, decode_text, read_bytes, shown
from ._image import DEFAULT_MAX_IMAGE_BYTES, encode_grey, occupancy, read_image

ROS_MODES = ("trinary", "scale", "raw")
#: What map_saver writes for free, occupied and unknown cells.
PGM_FREE, PGM_OCCUPIED, PGM_UNKNOWN = 254, 0, 205
DEFAULT_OCCUPIED_THRESH = 0.65
DEFAULT_FREE_THRESH = 0.196
MAX_YAML_BYTES = 64 * 1024
MAX_YAML_DEPTH = 16
_DECIMAL = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def cell_to_world(cells, *, resolution: float, origin: Sequence[float], height: int) -> np.ndarray:
    """World coordinates [m] of cell centres.

    Parameters
    ----------
    cells : (row, col) or an (k, 2) array of them; row 0 is the image's top row.
    resolution : cell size [m/cell].
    origin : (x, y) or (x, y, yaw) of the lower-left pixel's corner [m, m, rad].
    height : number of grid rows.

    Returns
    -------
    float64 array of the same leading shape as ``cells`` with (x, y) in the last axis.

    >>> cell_to_world((1, 0), resolution=0.5, origin=(10.0, 20.0, 0.0), height=2).tolist()
    [10.25, 20.25]
    """
    cells = np.asarray(cells, dtype=np.float64)
    if cells.shape[-1:] != (2,):
        raise ValueError(f"cells must have (row, col) in the last axis, got shape {cells.shape}")
    res, ox, oy, yaw = _frame(resolution, origin)
    u = (cells[..., 1] + 0.5) * res
    v = (height - cells[..., 0] - 0.5) * res
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([ox + c * u - s * v, oy + s * u + c * v], axis=-1)


def world_to_cell(xy, *, resolution: float, origin: Sequence[float], height: int) -> np.ndarray:
    """The (row, col) of the cell containing each world point (x, y) [m].

    Inverse of `cell_to_world` (a cell's centre maps back to that cell). Points outside the
    map give rows/cols outside ``[0, height)`` / ``[0, width)``; callers check bounds.

    >>> world_to_cell((10.25, 20.25), resolution=0.5, origin=(10.0, 20.0, 0.0), height=2).tolist()
    [1, 0]
    """
    xy = np.asarray(xy, dtype=np.float64)
    if xy.shape[-1:] != (2,):
        raise ValueError(f"xy must have (x, y) in the last axis, got shape {xy.shape}")
    res, ox, oy, yaw = _frame(resolution, origin)
    dx, dy = xy[..., 0] - ox, xy[..., 1] - oy
    c, s = math.cos(yaw), math.sin(yaw)
    u, v = c * dx + s * dy, -s * dx + c * dy
    col = np.floor(u / res)
    row = height - 1 - np.floor(v / res)
    return np.stack([row, col], axis=-1).astype(np.int64)


def _frame(resolution, origin) -> tuple[float, float, float, float]:
    res = float(resolution)
    if not (math.isfinite(res) and res > 0):
        raise ValueError(f"resolution must be a positive number, got {shown(resolution)}")
    origin = [float(v) for v in origin]
    if len(origin) not in (2, 3):
        raise ValueError(f"origin must be (x, y) or (x, y, yaw), got {shown(origin)}")
    yaw = origin[2] if len(origin) == 3 else 0.0
    return res, origin[0], origin[1], yaw


def parse_ros_yaml(text: str, *, name: str) -> dict:
    """Validated map_server YAML parameters (``yaml.safe_load``; errors name the key)."""
    import yaml

    depth = deepest = 0
    for ch in text:  # map_server YAML is flat; refuse deep flow nesting before parsing it
        if ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth -= 1
    if deepest > MAX_YAML_DEPTH:
        raise ValueError(f"{name}: not valid map YAML (nested {deepest} levels deep)")
    try:
        _refuse_aliases(yaml, text, name=name)
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ValueError(f"{name}: not valid YAML{where}") from None
    except RecursionError:
        raise ValueError(f"{name}: not valid YAML (nested too deeply)") from None
    if not isinstance(doc, dict):
        raise ValueError(
            f"{name}: expected a YAML mapping with 'image', 'resolution', 'origin', ..."
        )
    for key in ("image", "resolution", "origin"):
        if key not in doc:
            raise ValueError(f"{name}: missing required key '{key}'")
    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise ValueError(f"{name}: image must be a file name, got {shown(image)}")
    resolution = _number(doc["resolution"], name=name, key="resolution")
    if not resolution > 0:
        raise ValueError(f"{name}: resolution must be > 0, got {resolution:g}")
    origin = doc["origin"]
    if not isinstance(origin, list | tuple) or len(origin) not in (2, 3):
        raise ValueError(f"{name}: origin must be a list [x, y, yaw], got {shown(origin)}")
    origin = [_number(v, name=name, key="origin") for v in origin]
    if len(origin) == 2:
        origin.append(0.0)
    negate = doc.get("negate", 0)
    if isinstance(negate, bool) or negate in (0, 1):
        negate = bool(negate)
    else:
        raise ValueError(f"{name}: negate must be 0 or 1, got {shown(negate)}")
    occ = _number(
        doc.get("occupied_thresh", DEFAULT_OCCUPIED_THRESH), name=name, key="occupied_thresh"
    )
    if not 0.0 < occ <= 1.0:
        raise ValueError(f"{name}: occupied_thresh must be in (0, 1], got {occ:g}")
    free = _number(doc.get("free_thresh", DEFAULT_FREE_THRESH), name=name, key="free_thresh")
    if not 0.0 <= free < 1.0:
        raise ValueError(f"{name}: free_thresh must be in [0, 1), got {free:g}")
    if free > occ:
        raise ValueError(
            f"{name}: free_thresh ({free:g}) must not exceed occupied_thresh ({occ:g})"
        )
    mode = doc.get("mode", "trinary")
    if mode not in ROS_MODES:
        raise ValueError(f"{name}: mode must be one of {', '.join(ROS_MODES)}, got {shown(mode)}")
    return {
        "image": image.strip(),
        "resolution": resolution,
        "origin": origin,
        "negate": negate,
        "occupied_thresh": occ,
        "free_thresh": free,
        "mode": mode,
    }


def _refuse_aliases(yaml, text: str, *, name: str) -> None:
    """map_server YAML needs no anchors (``&a``) or aliases (``*a``); refusing them before
    composing keeps a few hundred bytes from expanding into gigabytes (an alias bomb)."""
    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
            raise ValueError(f"{name}: YAML anchors and aliases (& and *) are not allowed")


def _number(value, *, name: str, key: str) -> float:
    if isinstance(value, str) and _DECIMAL.fullmatch(value.strip()):
        value = float(value)  # PyYAML reads 5e-2 as text (YAML 1.1); map_server a number
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{name}: {key} must be a number, got {shown(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}: {key} must be finite, got {shown(value)}")
    return value


def resolve_image(yaml_path: Path, image: str, *, root: Path | None) -> Path:
    """The image file a YAML names, relative to the YAML; refused if it leaves ``root``.

    A name no file system can hold (a NUL byte, a part over 255 bytes) is a ``ValueError``
    like any other bad value, never the ``OSError`` the system call would raise.
    """
    if "\x00" in image:
        raise ValueError(f"{yaml_path.name}: image file name {shown(image)} is not usable")
    if any(len(part.encode("utf-8", "surrogatepass")) > 255 for part in image.split("/")):
        raise ValueError(f"{yaml_path.name}: image file name is longer than 255 characters")
    try:
        target = (yaml_path.parent / image).resolve()
    except OSError as exc:
        raise ValueError(
            f"{yaml_path.name}: image file {shown(image)} cannot be read ({exc.strerror})"
        ) from None
    if root is not None:
        root = Path(root).resolve()
        if not target.is_relative_to(root):
            raise ValueError(
                f"{yaml_path.name}: image {shown(image)} is outside the map's directory"
            )
    try:
        found = target.is_file()
    except OSError as exc:  # e.g. a path too long as a whole (ENAMETOOLONG)
        raise ValueError(
            f"{yaml_path.name}: image file {shown(image)} cannot be read ({exc.strerror})"
        ) from None
    if not found:
        raise ValueError(f"{yaml_path.name}: image file {shown(image)} not found")
    return target


def classify(
    grey: np.ndarray, alpha: np.ndarray | None, params: dict
) -> tuple[np.ndarray, np.ndarray]:
    """(occupied, unknown) bool masks of the image, as map_server classifies pixels."""
    occ_t, free_t = params["occupied_thresh"], params["free_thresh"]
    if params["mode"] == "raw":
        value = np.rint(grey)
        valid = value <= 100
        p = np.where(valid, value / 100.0, 0.0)
    else:
        p = occupancy(grey, negate=params["negate"])
        valid = np.ones(grey.shape, dtype=bool)
    occupied = valid & (p > occ_t)
    free = valid & (p < free_t)
    if params["mode"] == "scale" and alpha is not None:
        opaque = alpha >= 1.0
        occupied &= opaque
        free &= opaque
    return occupied, ~(occupied | free)


def read_ros_map(
    yaml_path: str | os.PathLike,
    *,
    unknown_free: bool = False,
    image_root: str | os.PathLike | None = ...,
    max_cells: int | None = DEFAULT_MAX_CELLS,
    max_bytes: int | None = DEFAULT_MAX_IMAGE_BYTES,
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Grid, unknown mask and parameters of a ROS map_server map.

    Parameters
    ----------
    yaml_path : the map's YAML file.
    unknown_free : treat unknown cells as free (default: blocked).
    image_root : the image must lie inside this directory (default: the YAML's own
        directory; None = anywhere).
    max_cells, max_bytes : refuse larger images (checked before decoding).

    Returns
    -------
    free : bool (H, W), True = free, row 0 = the image's top row.
    unknown : bool (H, W), cells that are neither free nor occupied.
    params : the YAML's parameters (``image``, ``resolution``, ``origin`` [x, y, yaw],
        ``negate``, ``occupied_thresh``, ``free_thresh``, ``mode``).
    """
    yaml_path = Path(yaml_path)
    name = yaml_path.name
    data = read_bytes(yaml_path, max_bytes=MAX_YAML_BYTES)
    params = parse_ros_yaml(decode_text(data, name=name), name=name)
    root = yaml_path.parent if image_root is ... else image_root
    image_path = resolve_image(yaml_path, params["image"], root=root)
    grey, alpha = read_image(image_path, max_cells=max_cells, max_bytes=max_bytes)
    occupied, unknown = classify(grey, alpha, params)
    free = ~occupied & ~unknown
    if unknown_free:
        free |= unknown
    return free, unknown, params


def format_ros_yaml(
    *,
    image: str,
    resolution: float,
    origin: Sequence[float],
    negate: bool = False,
    occupied_thresh: float = DEFAULT_OCCUPIED_THRESH,
    free_thresh: float = DEFAULT_FREE_THRESH,
    mode: str | None = None,
    comment: str | None = None,
) -> str:
    """YAML text in map_saver's layout (``comment``: a ``#`` line on top)."""
    if "\n" in image or ":" in image or image.strip() != image or not image:
        raise ValueError(f"image must be a plain file name, got {shown(image)}")
    res, ox, oy, yaw = _frame(resolution, origin)
    lines = [f"# {comment}"] if comment else []
    lines += [
        f"image: {image}",
        f"resolution: {res:.6f}" if res >= 1e-6 else f"resolution: {res!r}",
        f"origin: [{ox:.6f}, {oy:.6f}, {yaw:.6f}]",
        f"negate: {int(bool(negate))}",
        f"occupied_thresh: {occupied_thresh:g}",
        f"free_thresh: {free_thresh:g}",
    ]
    if mode is not None:
        lines.append(f"mode: {mode}")
    return "\n".join(lines) + "\n"


def encode_ros_pgm(free: np.ndarray, *, unknown: np.ndarray | None = None) -> bytes:
    """P5 PGM bytes as map_saver writes them: 254 free, 0 occupied, 205 unknown."""
    free = check_free_2d(free)
    grey = np.where(free, PGM_FREE, PGM_OCCUPIED).astype(np.uint8)
    if unknown is not None:
        unknown = np.asarray(unknown, dtype=bool)
        if unknown.shape != free.shape:
            raise ValueError(
                f"unknown must have the grid's shape {free.shape}, got {unknown.shape}"
            )
        grey[unknown] = PGM_UNKNOWN
    return encode_grey(grey, fmt="pgm")


#: The YAML of a costmap PGM (pixel = nav2 cost) reads as the right obstacle map in a plain
#: map_server too: with negate, p = v / 255, so 0..252 are free and 253..255 occupied.
COSTMAP_YAML = {"negate": True, "occupied_thresh": 0.99, "free_thresh": 0.99}
COSTMAP_COMMENT = (
    "neurofield costmap: each pixel is a nav2 cost (0 free .. 252, 253 inscribed, "
    "254 lethal, 255 unknown); read it with costmap=True"
)


def read_ros_costmap(
    yaml_path: str | os.PathLike,
    *,
    image_root: str | os.PathLike | None = ...,
    max_cells: int | None = DEFAULT_MAX_CELLS,
    max_bytes: int | None = DEFAULT_MAX_IMAGE_BYTES,
) -> tuple[np.ndarray, dict]:
    """A costmap saved as a map_server map: the pixel values themselves, read as nav2
    costs (uint8 (H, W); 0 free .. 252, 253 inscribed, 254 lethal, 255 unknown), and the
    YAML's parameters.  The thresholds and ``negate`` are not applied (that is what reading
    values, not occupancy, means); colour images are averaged to grey first."""
    yaml_path = Path(yaml_path)
    name = yaml_path.name
    data = read_bytes(yaml_path, max_bytes=MAX_YAML_BYTES)
    params = parse_ros_yaml(decode_text(data, name=name), name=name)
    root = yaml_path.parent if image_root is ... else image_root
    image_path = resolve_image(yaml_path, params["image"], root=root)
    grey, _alpha = read_image(image_path, max_cells=max_cells, max_bytes=max_bytes)
    return np.clip(np.rint(grey), 0, 255).astype(np.uint8), params


def encode_ros_costmap_pgm(costmap: np.ndarray) -> bytes:
    """P5 PGM bytes holding nav2 costmap values as they are (2-D uint8)."""
    arr = np.asarray(costmap)
    if arr.ndim != 2 or not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"costmap must be a 2-D integer array, got {arr.dtype} {arr.shape}")
    if arr.size and (arr.min() < 0 or arr.max() > 255):
        raise ValueError("costmap values must be in 0..255")
    return encode_grey(arr.astype(np.uint8), fmt="pgm")


def write_ros_map(
    yaml_path: str | os.PathLike,
    free: np.ndarray,
    *,
    resolution: float = 0.05,
    origin: Sequence[float] = (0.0, 0.0, 0.0),
    unknown: np.ndarray | None = None,
    image: str | None = None,
    costmap: np.ndarray | None = None,
) -> Path:
    """Write a map_server map: ``<stem>.pgm`` (P5, 254/0/205) and the YAML next to it.

    With ``costmap`` the PGM holds its nav2 cost values instead (``read_ros_costmap``
    reads them back; a plain map_server reads 0..252 as free, 253..255 as occupied).
    Returns the image's path. The YAML names the image relative to itself, so the pair can
    be moved together.
    """
    yaml_path = Path(yaml_path)
    image = image or (yaml_path.name.rsplit(".", 1)[0] + ".pgm")
    text, pgm = ros_files(
        free, image=image, resolution=resolution, origin=origin, unknown=unknown, costmap=costmap
    )
    image_path = yaml_path.parent / image
    image_path.write_bytes(pgm)
    yaml_path.write_text(text, encoding="utf-8")
    return image_path


def ros_files(free, *, image, resolution, origin, unknown=None, costmap=None):
    """``(yaml text, pgm bytes)`` of a map_server map, or of a costmap (see
    `write_ros_map`)."""
    if costmap is None:
        text = format_ros_yaml(image=image, resolution=resolution, origin=origin)
        return text, encode_ros_pgm(free, unknown=unknown)
    costmap = np.asarray(costmap)
    if free is not None and np.asarray(free).shape != costmap.shape:
        raise ValueError(f"costmap must have the grid's shape {np.asarray(free).shape}")
    text = format_ros_yaml(
        image=image,
        resolution=resolution,
        origin=origin,
        comment=COSTMAP_COMMENT,
        **COSTMAP_YAML,
    )
    return text, encode_ros_costmap_pgm(costmap)
