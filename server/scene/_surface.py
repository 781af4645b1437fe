"""Geometry of the 3-D scene: the grid as a field of boxes, pure numpy.

World coordinates: one grid cell is one world unit, +z up. Cell ``(row, col)`` has its
centre at ``x = col + 0.5``, ``y = height - row - 0.5``, so row 0 is the far edge seen
from the default camera (as on the 2-D page, where row 0 is the top).

Large grids are shown downsampled by an integer ``factor``: display block ``(i, j)``
covers cells ``[i*f, (i+1)*f) x [j*f, (j+1)*f)``. A block is an obstacle when most of its
cells are; its LTA is the largest LTA of its free cells and it is active when any of its
cells is active; its cost (a session's cost layer, docs/design.md §10.4) is the largest cost of its
free cells.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np

MAX_DISPLAY_SIDE = 128
"""Longest side of the displayed field [blocks]; keeps an update small enough for 10/s."""
Z_PER_TOGGLE = 0.3
"""Height of one LTA toggle [world units = cells]."""
FLOOR_HEIGHT = 0.15
"""Height of a free cell whose LTA is 0 [world units]."""
OBSTACLE_HEIGHT = 3.0
"""Height of an obstacle block [world units] (times the factor on downsampled grids)."""

OBSTACLE_RGB = np.array([38, 38, 46], dtype=np.uint8)
FRONT_RGB = np.array([255, 236, 64], dtype=np.uint8)
ACTIVE_LIGHTEN = 0.2  # an active (firing) block is its height colour mixed with white
# Height colour map (low -> high), interpolated linearly: deep blue .. teal .. orange .. red.
_RAMP = np.array(
    [[48, 62, 150], [36, 130, 190], [40, 180, 150], [150, 205, 80], [245, 160, 40], [220, 60, 40]],
    dtype=np.float64,
)


# Terrain colours of the cost layer (as on the page: moss .. ochre .. rust on a log scale of
# cost 1 .. 254, blocked maroon), mixed into the surface's height colour where a cost > 1.
_COST_RAMP = np.array(
    [[44, 66, 46], [96, 112, 44], [158, 128, 40], [178, 84, 38], [150, 40, 48]], dtype=np.float64
)
COST_MAX = 254.0
COST_BLOCKED_RGB = np.array([70, 16, 26], dtype=np.float64)
TERRAIN_MIX = 0.55  # the share of the terrain colour on a cost block


def display_factor(shape: tuple[int, int], *, max_side: int = MAX_DISPLAY_SIDE) -> int:
    """Block size that brings the longest side of ``shape`` down to ``max_side``.

    >>> display_factor((100, 100)), display_factor((300, 129)), display_factor((1, 1))
    (1, 3, 1)
    """
    if max_side < 1:
        raise ValueError(f"max_side must be >= 1, got {max_side}")
    return max(1, math.ceil(max(shape) / max_side))


def _reduce(a: np.ndarray, factor: int, fill, ufunc) -> np.ndarray:
    """``ufunc`` (np.maximum / np.add) over each factor x factor block of ``a``, edge
    blocks padded with ``fill``; two contiguous passes (rows, then columns), fast on big
    grids."""
    h, w = a.shape
    hd, wd = -(-h // factor), -(-w // factor)
    if factor == 1:
        return a.copy()
    if hd * factor != h or wd * factor != w:
        padded = np.full((hd * factor, wd * factor), fill, dtype=a.dtype)
        padded[:h, :w] = a
        a = padded
    rows = ufunc.reduce(a.reshape(hd, factor, wd * factor), axis=1)
    return ufunc.reduce(rows.reshape(hd, wd, factor), axis=2)


def block_obstacle(free: np.ndarray, factor: int) -> np.ndarray:
    """bool (Hd, Wd): blocks where at least half of the real cells are obstacles."""
    free = np.asarray(free, dtype=bool)
    cells = _reduce(np.ones(free.shape, dtype=np.int64), factor, 0, np.add)
    blocked = _reduce((~free).astype(np.int64), factor, 0, np.add)
    return 2 * blocked >= cells


def block_any(mask: np.ndarray, factor: int) -> np.ndarray:
    """bool (Hd, Wd): blocks holding at least one True cell."""
    return _reduce(np.asarray(mask, dtype=np.uint8), factor, 0, np.maximum).astype(bool)


def frame_blocks(frame: bytes, factor: int) -> tuple[tuple[int, int], np.ndarray]:
    """``(shape, active blocks)`` of a binary STA frame (docs/design.md §7.3) without a bool copy
    of the full grid: the block reduction runs on the unpacked bits."""
    magic, _tick, h, w = struct.unpack_from("<4sIHH", frame)
    if magic != b"STA1":
        raise ValueError(f"frame: magic {magic!r} is not b'STA1'")
    if factor % 8 == 0 and w % 8 == 0:  # big grids: OR whole bytes, never unpack
        return (h, w), _packed_blocks(frame, h, w, factor)
    bits = np.unpackbits(
        np.frombuffer(frame, dtype=np.uint8, offset=12), count=h * w, bitorder="little"
    )
    return (h, w), _reduce(bits.reshape(h, w), factor, 0, np.maximum).astype(bool)


def _packed_blocks(frame: bytes, h: int, w: int, factor: int) -> np.ndarray:
    """bool (Hd, Wd): blocks with an active cell, read off the frame's packed bytes (rows
    of ``w / 8`` bytes; a block row is ``factor / 8`` whole bytes): a bitwise OR over each
    block's bytes, 8 cells at a time."""
    packed = np.frombuffer(frame, dtype=np.uint8, count=h * w // 8, offset=12).reshape(h, w // 8)
    hd, wd, fb = -(-h // factor), -(-w // factor), factor // 8
    if hd * factor != h or wd * fb != w // 8:
        padded = np.zeros((hd * factor, wd * fb), dtype=np.uint8)
        padded[:h, : w // 8] = packed
        packed = padded
    rows = np.bitwise_or.reduce(packed.reshape(hd, factor, wd * fb), axis=1)
    return np.bitwise_or.reduce(rows.reshape(hd, wd, fb), axis=2) != 0


def block_lta(lta: np.ndarray, free: np.ndarray, factor: int, *, overwrite: bool = False):
    """float64 (Hd, Wd): the largest LTA of each block's free cells (0 if none).

    ``overwrite=True`` lets it reuse ``lta``'s memory (for a copy the caller owns).
    """
    lta = np.array(lta, dtype=np.float64, copy=not overwrite)
    lta[~np.asarray(free, dtype=bool)] = 0.0
    np.maximum(lta, 0.0, out=lta)
    return _reduce(lta, factor, 0.0, np.maximum)


def block_cost(cost: np.ndarray | None, free: np.ndarray, factor: int) -> np.ndarray | None:
    """float64 (Hd, Wd): the largest cost of each block's free cells (1 if none; ``inf``
    for a blocked one), or None without a cost layer."""
    if cost is None:
        return None
    values = np.where(np.asarray(free, dtype=bool), np.asarray(cost, dtype=np.float64), 1.0)
    return _reduce(values, factor, 1.0, np.maximum)


def terrain_colours(cost_blocks: np.ndarray) -> np.ndarray:
    """float64 (Hd*Wd, 3): the terrain colour of each block's cost (log scale, 1 .. 254)."""
    v = np.asarray(cost_blocks, dtype=np.float64).ravel()
    finite = np.isfinite(v)
    t = np.log(np.clip(np.where(finite, v, 1.0), 1.0, COST_MAX)) / math.log(COST_MAX)
    pos = t * (len(_COST_RAMP) - 1)
    lo = np.clip(np.floor(pos).astype(int), 0, len(_COST_RAMP) - 2)
    frac = (pos - lo)[:, None]
    rgb = _COST_RAMP[lo] * (1.0 - frac) + _COST_RAMP[lo + 1] * frac
    rgb[~finite] = COST_BLOCKED_RGB
    return rgb


@dataclass(frozen=True)
class Layout:
    """Where the boxes of one grid shape go (one box per display block)."""

    height: int
    width: int
    factor: int

    @classmethod
    def for_shape(cls, shape: tuple[int, int], *, max_side: int = MAX_DISPLAY_SIDE) -> Layout:
        return cls(int(shape[0]), int(shape[1]), display_factor(shape, max_side=max_side))

    @property
    def display_shape(self) -> tuple[int, int]:
        f = self.factor
        return -(-self.height // f), -(-self.width // f)

    def block_centres(self) -> np.ndarray:
        """float32 (Hd*Wd, 2): x, y of every block centre, row-major."""
        hd, wd = self.display_shape
        f = self.factor
        i, j = np.meshgrid(np.arange(hd), np.arange(wd), indexing="ij")
        x = np.minimum((j + 1) * f, self.width) + j * f
        y = np.minimum((i + 1) * f, self.height) + i * f
        return np.stack([x.ravel() / 2.0, self.height - y.ravel() / 2.0], axis=1).astype(np.float32)

    def block_sizes(self) -> np.ndarray:
        """float32 (Hd*Wd, 2): x and y extent of every block (edge blocks may be short)."""
        hd, wd = self.display_shape
        f = self.factor
        i, j = np.meshgrid(np.arange(hd), np.arange(wd), indexing="ij")
        sx = np.minimum((j + 1) * f, self.width) - j * f
        sy = np.minimum((i + 1) * f, self.height) - i * f
        return np.stack([sx.ravel(), sy.ravel()], axis=1).astype(np.float32)

    def cell_xy(self, cell) -> tuple[float, float]:
        """World x, y of the centre of grid cell ``(row, col)``."""
        r, c = int(cell[0]), int(cell[1])
        return c + 0.5, self.height - r - 0.5

    def cell_at(self, x: float, y: float) -> tuple[int, int] | None:
        """Grid cell ``(row, col)`` under world point ``(x, y)``, or None off the grid."""
        c = math.floor(x)
        r = math.floor(self.height - y)
        if 0 <= r < self.height and 0 <= c < self.width:
            return r, c
        return None

    def block_of(self, cell) -> tuple[int, int]:
        return int(cell[0]) // self.factor, int(cell[1]) // self.factor


def block_tops(lta_blocks: np.ndarray, obstacle_blocks: np.ndarray, factor: int) -> np.ndarray:
    """float64 (Hd, Wd): height of each box's top [world units]."""
    tops = FLOOR_HEIGHT + Z_PER_TOGGLE * np.asarray(lta_blocks, dtype=np.float64)
    return np.where(obstacle_blocks, OBSTACLE_HEIGHT * factor, tops)


def height_colours(lta_blocks: np.ndarray) -> np.ndarray:
    """uint8 (Hd*Wd, 3): colour ramp by LTA, normalised to the largest LTA shown."""
    v = np.asarray(lta_blocks, dtype=np.float64).ravel()
    top = v.max() if v.size else 0.0
    t = v / top if top > 0 else np.zeros_like(v)
    pos = t * (len(_RAMP) - 1)
    lo = np.clip(np.floor(pos).astype(int), 0, len(_RAMP) - 2)
    frac = (pos - lo)[:, None]
    rgb = _RAMP[lo] * (1.0 - frac) + _RAMP[lo + 1] * frac
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)


def box_colours(
    lta_blocks: np.ndarray,
    obstacle_blocks: np.ndarray,
    active_blocks: np.ndarray | None = None,
    front_blocks: np.ndarray | None = None,
    cost_blocks: np.ndarray | None = None,
) -> np.ndarray:
    """uint8 (Hd*Wd, 3): the height ramp, blocks of cost > 1 mixed with their terrain
    colour; active (oscillating) blocks lightened, the wavefront (blocks active for the
    first time) bright yellow, obstacles dark."""
    rgb = height_colours(lta_blocks)
    if cost_blocks is not None:
        dear = ~(np.asarray(cost_blocks, dtype=np.float64).ravel() <= 1.0)
        if dear.any():
            terrain = terrain_colours(np.asarray(cost_blocks).ravel()[dear])
            mixed = rgb[dear] * (1.0 - TERRAIN_MIX) + terrain * TERRAIN_MIX
            rgb[dear] = np.clip(np.rint(mixed), 0, 255).astype(np.uint8)
    if active_blocks is not None:
        on = np.asarray(active_blocks, dtype=bool).ravel()
        rgb[on] = (rgb[on] * (1.0 - ACTIVE_LIGHTEN) + 255.0 * ACTIVE_LIGHTEN).astype(np.uint8)
    if front_blocks is not None:
        rgb[np.asarray(front_blocks, dtype=bool).ravel()] = FRONT_RGB
    rgb[np.asarray(obstacle_blocks, dtype=bool).ravel()] = OBSTACLE_RGB
    return rgb


def ray_to_cell(
    layout: Layout,
    tops: np.ndarray,
    origin,
    direction,
    *,
    step: float = 0.25,
) -> tuple[int, int] | None:
    """The grid cell a ray first hits: box tops ``tops`` (Hd, Wd), else the ground z = 0.

    Marches along the ray in steps of ``step`` cells (scaled by the display factor) and
    returns the first sample that lies inside a box or below ground; None if the ray
    misses the grid.
    """
    o = np.asarray(origin, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    norm = np.linalg.norm(d)
    if norm == 0 or not np.all(np.isfinite(o)) or not np.all(np.isfinite(d)):
        return None
    d = d / norm
    # Clip the ray to the slab above the grid: 0 <= x <= W, 0 <= y <= H, 0 <= z <= zmax.
    zmax = float(np.max(tops)) if tops.size else 0.0
    lo = np.array([0.0, 0.0, 0.0])
    hi = np.array([layout.width, layout.height, zmax + 1e-6])
    t0, t1 = 0.0, np.inf
    for axis in range(3):
        if abs(d[axis]) < 1e-12:
            if not lo[axis] <= o[axis] <= hi[axis]:
                return None
            continue
        a = (lo[axis] - o[axis]) / d[axis]
        b = (hi[axis] - o[axis]) / d[axis]
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    if t0 > t1:
        return None
    ts = np.arange(t0, t1 + step * layout.factor, step * layout.factor)
    pts = o[None, :] + ts[:, None] * d[None, :]
    cols = np.clip(np.floor(pts[:, 0]).astype(int), 0, layout.width - 1)
    rows = np.clip(np.floor(layout.height - pts[:, 1]).astype(int), 0, layout.height - 1)
    under = pts[:, 2] <= tops[rows // layout.factor, cols // layout.factor]
    under |= pts[:, 2] <= 0.0
    hits = np.flatnonzero(under)
    if hits.size == 0:
        return None
    k = hits[0]
    return int(rows[k]), int(cols[k])


def segment_cells(a, b) -> list[tuple[int, int]]:
    """Cells on the straight segment from cell ``a`` to cell ``b`` (both included).

    Used to fill the gaps between two drag samples so a fast stroke paints a line.

    >>> segment_cells((0, 0), (2, 3))
    [(0, 0), (1, 1), (1, 2), (2, 3)]
    """
    (r0, c0), (r1, c1) = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
    n = max(abs(r1 - r0), abs(c1 - c0))
    if n == 0:
        return [(r0, c0)]
    out: list[tuple[int, int]] = []
    for k in range(n + 1):
        cell = (round(r0 + (r1 - r0) * k / n), round(c0 + (c1 - c0) * k / n))
        if not out or out[-1] != cell:
            out.append(cell)
    return out
