"""Reading and writing any map format: `MapData`, format detection, `read_map`,
`encode_map`, `write_map` (private; the public names are re-exported by `core.maps`)."""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import check_free, check_free_2d
from ._common import DEFAULT_MAX_CELLS, DEFAULT_MAX_TEXT_BYTES
from ._image import (
    DEFAULT_MAX_IMAGE_BYTES,
    IMAGE_SUFFIXES,
    encode_image_map,
    read_image_map,
)
from ._movingai import (
    format_movingai_map,
    read_movingai_map,
)
from ._ros import (
    cell_to_world,
    read_ros_costmap,
    read_ros_map,
    ros_files,
    world_to_cell,
    write_ros_map,
)
from ._text import (
    BLOCKED_CHARS,
    FREE_CHARS,
    format_text_map,
    read_text_map,
)
from ._voxel import (
    NPY_MAGIC,
    encode_npy_map,
    format_voxel_map,
    read_npy_map,
    read_voxel_map,
)

READ_FORMATS = ("txt", "image", "ros", "movingai", "npy", "3dmap")
WRITE_FORMATS = ("txt", "png", "pgm", "bmp", "ros", "movingai", "npy", "3dmap")
#: The axes each writable format holds (``None``: any ndim >= 1).
FORMAT_NDIM: dict[str, tuple[int, ...] | None] = {
    "txt": (2, 3),
    "png": (2,),
    "pgm": (2,),
    "bmp": (2,),
    "ros": (2,),
    "movingai": (2,),
    "npy": None,
    "3dmap": (3,),
}
#: File extension -> writable format.
WRITE_SUFFIXES = {
    ".txt": "txt",
    ".map": "movingai",
    ".yaml": "ros",
    ".yml": "ros",
    ".png": "png",
    ".pgm": "pgm",
    ".bmp": "bmp",
    ".npy": "npy",
    ".3dmap": "3dmap",
}


@dataclass(frozen=True, eq=False)
class MapData:
    """A map read from a file: the grid plus what the file said about the world.

    Attributes
    ----------
    free : bool, True = free: (H, W) as (row, col) with (0, 0) top-left for the 2-D
        formats; any ndim for ``npy``; (D, H, W) for a ``txt`` of slices; (X, Y, Z) for
        ``3dmap``.
    format : the format read, one of `READ_FORMATS`.
    resolution : cell size [m/cell] (ROS maps), else None.
    origin : (x [m], y [m], yaw [rad]) of the lower-left cell's corner (ROS maps), else None.
    unknown : bool (H, W) cells that were neither free nor occupied (ROS maps), else None.
    meta : other parameters of the file (ROS thresholds, mode, negate, image name, ...).
    costmap : uint8 (H, W) nav2 costs (ROS maps read with ``costmap=True``), else None;
        then ``free`` is ``costmap < 253`` (unknown 255 as ``unknown_free`` says).
    """

    free: np.ndarray
    format: str
    resolution: float | None = None
    origin: tuple[float, float, float] | None = None
    unknown: np.ndarray | None = None
    meta: dict = field(default_factory=dict)
    costmap: np.ndarray | None = None

    @property
    def shape(self) -> tuple[int, ...]:
        return self.free.shape

    @property
    def has_world(self) -> bool:
        """Whether the map knows its world frame (resolution and origin)."""
        return self.resolution is not None and self.origin is not None

    def _world(self) -> dict:
        if not self.has_world:
            raise ValueError(
                f"this {self.format} map has no world frame (resolution and origin "
                "come with ROS maps)"
            )
        return {"resolution": self.resolution, "origin": self.origin, "height": self.shape[0]}

    def cell_to_world(self, cells) -> np.ndarray:
        """World (x, y) [m] of cell centres; see `core.maps.cell_to_world`."""
        return cell_to_world(cells, **self._world())

    def world_to_cell(self, xy) -> np.ndarray:
        """(row, col) of the cells containing world points; see `core.maps.world_to_cell`."""
        return world_to_cell(xy, **self._world())

    def to_meta(self) -> dict:
        """JSON-ready metadata (format, resolution, origin and the file's other parameters)."""
        out = {"format": self.format, **self.meta}
        if self.resolution is not None:
            out["resolution"] = float(self.resolution)
        if self.origin is not None:
            out["origin"] = [float(v) for v in self.origin]
        if self.unknown is not None:
            out["unknown_cells"] = int(self.unknown.sum())
        if self.costmap is not None:
            out["costmap"] = True
        return out


_SUFFIX_FORMATS = {
    ".txt": "txt",
    ".map": "movingai",
    ".yaml": "ros",
    ".yml": "ros",
    ".npy": "npy",
    ".3dmap": "3dmap",
    **dict.fromkeys(IMAGE_SUFFIXES, "image"),
}


def detect_format(path: str | os.PathLike, head: bytes | None = None) -> str:
    """Which reader a file needs (one of `READ_FORMATS`), by extension, else by content.

    ``head`` is the file's first bytes (read from ``path`` when not given).
    """
    path = Path(path)
    name = path.name.lower()
    if name.endswith(".scen"):
        raise ValueError(f"{path.name}: is a MovingAI scenario list, not a map (use the .map)")
    fmt = _SUFFIX_FORMATS.get(path.suffix.lower())
    if fmt is not None:
        return fmt
    if head is None:
        with open(path, "rb") as fh:
            head = fh.read(512)
    if head.startswith(NPY_MAGIC):
        return "npy"
    if head.startswith(b"\x89PNG") or head[:2] == b"BM" or re.match(rb"P[1-6]\s", head):
        return "image"
    text = head.decode("utf-8", "replace")
    if re.match(r"\s*(rev_)?voxel[ \t]+\d+", text):
        return "3dmap"
    if re.match(r"\s*type\s+\S+", text) or re.match(r"\s*height\s+\d+", text):
        return "movingai"
    if re.search(r"^\s*image\s*:", text, re.MULTILINE):
        return "ros"
    first = text.strip().splitlines()[0] if text.strip() else ""
    if first and set(first.rstrip()) <= FREE_CHARS | BLOCKED_CHARS:
        return "txt"
    raise ValueError(
        f"{path.name}: cannot tell the map format (expected a .png/.pgm/.bmp "
        "image, a MovingAI .map or .3dmap, a ROS .yaml, a numpy .npy or a .txt of "
        "'.'/'#' rows)"
    )


def read_map(
    path: str | os.PathLike,
    *,
    format: str | None = None,
    threshold: float = 0.5,
    negate: bool = False,
    unknown_free: bool = False,
    image_root=...,
    max_cells: int | None = DEFAULT_MAX_CELLS,
    max_bytes: int | None = DEFAULT_MAX_IMAGE_BYTES,
    costmap: bool = False,
) -> MapData:
    """Read a map file of any supported format.

    Parameters
    ----------
    path : the file (for ROS maps, the YAML).
    format : one of `READ_FORMATS`; detected from the file when None.
    threshold, negate : for plain images (occupied when p > threshold; dark is occupied
        unless ``negate``). ROS maps take theirs from the YAML.
    unknown_free : ROS maps: treat unknown cells as free (default blocked).
    image_root : ROS maps: the image must lie inside this directory (default: the YAML's
        directory; None = anywhere).
    max_cells, max_bytes : size limits, checked before decoding.
    costmap : ROS maps: read the image's pixel values as nav2 costs (``MapData.costmap``)
        instead of classifying occupancy.

    Raises
    ------
    ValueError naming the file and the problem.
    """
    path = Path(path)
    if not path.exists():
        raise ValueError(f"{path.name}: no such file")
    fmt = detect_format(path) if format is None else format
    if fmt == "txt":
        return MapData(read_text_map(path, max_cells=max_cells), "txt")
    if fmt == "movingai":
        return MapData(read_movingai_map(path, max_cells=max_cells), "movingai")
    if fmt == "npy":
        return MapData(read_npy_map(path, max_cells=max_cells), "npy")
    if fmt == "3dmap":
        text_bytes = max(max_bytes or 0, DEFAULT_MAX_TEXT_BYTES)
        return MapData(read_voxel_map(path, max_cells=max_cells, max_bytes=text_bytes), "3dmap")
    if fmt == "image":
        free = read_image_map(
            path, threshold=threshold, negate=negate, max_cells=max_cells, max_bytes=max_bytes
        )
        return MapData(free, "image", meta={"threshold": float(threshold), "negate": bool(negate)})
    if fmt == "ros" and costmap:
        return _read_costmap(path, unknown_free, image_root, max_cells, max_bytes)
    if fmt == "ros":
        free, unknown, params = read_ros_map(
            path,
            unknown_free=unknown_free,
            image_root=image_root,
            max_cells=max_cells,
            max_bytes=max_bytes,
        )
        meta = {k: params[k] for k in ("image", "negate", "occupied_thresh", "free_thresh", "mode")}
        meta["unknown_free"] = bool(unknown_free)
        return MapData(
            free,
            "ros",
            resolution=params["resolution"],
            origin=tuple(params["origin"]),
            unknown=unknown,
            meta=meta,
        )
    raise ValueError(f"format must be one of {', '.join(READ_FORMATS)}, got {fmt!r}")


def _read_costmap(path, unknown_free, image_root, max_cells, max_bytes) -> MapData:
    values, params = read_ros_costmap(
        path, image_root=image_root, max_cells=max_cells, max_bytes=max_bytes
    )
    unknown = values == 255
    free = values < 253
    if unknown_free:
        free |= unknown
    meta = {k: params[k] for k in ("image", "negate", "occupied_thresh", "free_thresh", "mode")}
    meta["unknown_free"] = bool(unknown_free)
    return MapData(
        free,
        "ros",
        resolution=params["resolution"],
        origin=tuple(params["origin"]),
        unknown=unknown,
        meta=meta,
        costmap=values,
    )


def encode_map(
    free: np.ndarray,
    format: str,
    *,
    name: str = "map",
    resolution: float | None = None,
    origin: Sequence[float] | None = None,
    unknown: np.ndarray | None = None,
    costmap: np.ndarray | None = None,
) -> dict[str, bytes]:
    """The file(s) of a map in a format of `WRITE_FORMATS`, as ``{file name: bytes}``.

    ``ros`` gives two files (``<name>.yaml`` naming ``<name>.pgm``); resolution defaults to
    0.05 m/cell and origin to (0, 0, 0); with ``costmap`` the PGM holds its nav2 costs
    (see `core.maps.write_ros_map`). The others give one file ``<name>.<ext>``.
    ``free`` has the axes the format holds (`FORMAT_NDIM`: ``npy`` any, ``3dmap`` 3,
    ``txt`` 2 or 3, the rest 2).
    """
    if format not in FORMAT_NDIM:
        raise ValueError(f"format must be one of {', '.join(WRITE_FORMATS)}, got {format!r}")
    allowed = FORMAT_NDIM[format]
    shape = np.shape(free)
    if allowed is not None and len(shape) not in allowed:
        raise ValueError(
            f"format: {format} holds {' or '.join(f'{n}-D' for n in allowed)} maps, this one "
            f"is {len(shape)}-D (shape {list(shape)}); npy holds any"
        )
    if format == "npy":
        return {f"{name}.npy": encode_npy_map(free)}
    if format == "3dmap":
        return {f"{name}.3dmap": format_voxel_map(free).encode("ascii")}
    if format == "txt":
        return {f"{name}.txt": format_text_map(check_free(free)).encode("ascii")}
    free = check_free_2d(free)
    if format == "movingai":
        return {f"{name}.map": format_movingai_map(free).encode("ascii")}
    if format in ("png", "pgm", "bmp"):
        return {f"{name}.{format}": encode_image_map(free, fmt=format)}
    if format == "ros":
        yaml_text, pgm = ros_files(
            free,
            image=f"{name}.pgm",
            resolution=0.05 if resolution is None else resolution,
            origin=(0.0, 0.0, 0.0) if origin is None else origin,
            unknown=unknown,
            costmap=costmap,
        )
        return {f"{name}.yaml": yaml_text.encode("utf-8"), f"{name}.pgm": pgm}
    raise ValueError(f"format must be one of {', '.join(WRITE_FORMATS)}, got {format!r}")


def write_map(
    path: str | os.PathLike,
    free: np.ndarray | MapData,
    *,
    format: str | None = None,
    resolution: float | None = None,
    origin: Sequence[float] | None = None,
    unknown: np.ndarray | None = None,
    costmap: np.ndarray | None = None,
) -> list[Path]:
    """Write a map file (format from ``format`` or the extension); returns the files written.

    A `MapData` brings its own resolution, origin, unknown mask and costmap unless given
    here. For ``ros`` the path is the YAML and the PGM is written beside it (with a
    costmap, its values: see `core.maps.write_ros_map`).
    """
    path = Path(path)
    if isinstance(free, MapData):
        resolution = free.resolution if resolution is None else resolution
        origin = free.origin if origin is None else origin
        unknown = free.unknown if unknown is None else unknown
        costmap = free.costmap if costmap is None else costmap
        free = free.free
    if format is None:
        suffix = path.suffix.lower()
        format = WRITE_SUFFIXES.get(suffix)
        if format is None:
            raise ValueError(
                f"{path.name}: cannot tell the format from the extension "
                f"(use one of {', '.join(WRITE_FORMATS)})"
            )
    if format == "ros":
        image = write_ros_map(
            path,
            free,
            resolution=0.05 if resolution is None else resolution,
            origin=(0.0, 0.0, 0.0) if origin is None else origin,
            unknown=unknown,
            image=path.stem + ".pgm",
            costmap=costmap,
        )
        return [path, image]
    files = encode_map(free, format, name=path.stem)
    ((_, data),) = files.items()
    path.write_bytes(data)
    return [path]
