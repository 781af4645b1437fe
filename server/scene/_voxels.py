"""Geometry of a 3-D session in the scene: voxels, pure numpy (no viser here).

A 3-D session's cells are ``(z, row, col)``: axis 0 is up (as ``core.random_building``
stacks its storeys), the floor plan ``(row, col)`` lies as a 2-D session's does (x = col,
y = rows - row, so row 0 is at the back). What is drawn of a volume cut at ``top`` (the
slice control: show z <= top):

- the obstacles' surface: blocked voxels at z <= top with a face that can be seen (towards
  a free voxel, the volume's boundary, or the cut above z = top), dark, lighter higher up;
- the wavefront: voxels active for the first time since the reset (the shell the wave
  expands as), at z <= top;
- the cut: the free voxels of slice z = top as thin tiles, coloured by their LTA (the 2-D
  scene's ramp; never reached: pale grey).

Volumes over `MAX_VOXEL_BLOCKS` cells are shown in cubic blocks of ``factor`` cells a
side (a block is an obstacle when any of its cells is, active when any is; its LTA is
its cells' largest).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from neurofield.server.scene import _surface

MAX_VOXEL_BLOCKS = 150_000
OBSTACLE_LOW_RGB = np.array([38, 40, 48], dtype=np.float64)
OBSTACLE_HIGH_RGB = np.array([92, 96, 110], dtype=np.float64)
UNREACHED_RGB = (222, 222, 228)
CUT_THICKNESS = 0.15  # of a block's side


def voxel_factor(shape, *, max_blocks: int = MAX_VOXEL_BLOCKS) -> int:
    """Side of the display blocks: the smallest with at most ``max_blocks`` blocks.

    >>> voxel_factor((12, 32, 40)), voxel_factor((64, 64, 64)), voxel_factor((128,) * 3)
    (1, 2, 3)
    """
    f = 1
    while math.prod(-(-int(n) // f) for n in shape) > max_blocks:
        f += 1
    return f


def _blocks(a: np.ndarray, factor: int, fill, reduce) -> np.ndarray:
    if factor == 1:
        return a.copy()
    d, h, w = a.shape
    pd, ph, pw = -(-d // factor) * factor, -(-h // factor) * factor, -(-w // factor) * factor
    padded = np.full((pd, ph, pw), fill, dtype=a.dtype)
    padded[:d, :h, :w] = a
    view = padded.reshape(pd // factor, factor, ph // factor, factor, pw // factor, factor)
    return reduce(view, axis=(1, 3, 5))


def block_any(mask: np.ndarray, factor: int) -> np.ndarray:
    """bool blocks: any cell of the block set."""
    return _blocks(np.asarray(mask, dtype=bool), factor, False, np.any)


def block_max(values: np.ndarray, factor: int) -> np.ndarray:
    """float blocks: the largest value of the block's cells."""
    return _blocks(np.asarray(values, dtype=np.float64), factor, 0.0, np.max)


@dataclass(frozen=True)
class VoxelLayout:
    """Where the voxels of one 3-D grid shape go (one box per display block)."""

    depth: int
    height: int
    width: int
    factor: int

    @classmethod
    def for_shape(cls, shape, *, max_blocks: int = MAX_VOXEL_BLOCKS) -> VoxelLayout:
        d, h, w = (int(n) for n in shape)
        return cls(d, h, w, voxel_factor((d, h, w), max_blocks=max_blocks))

    @property
    def display_shape(self) -> tuple[int, int, int]:
        f = self.factor
        return -(-self.depth // f), -(-self.height // f), -(-self.width // f)

    def xyz(self, cells) -> np.ndarray:
        """float32 (n, 3): world x, y, z of cell centres ``(z, row, col)`` (fractional
        cells too: a robot between two cells)."""
        c = np.asarray(cells, dtype=np.float64).reshape(-1, 3)
        out = np.stack([c[:, 2] + 0.5, self.height - c[:, 1] - 0.5, c[:, 0] + 0.5], axis=1)
        return out.astype(np.float32)

    def block_xyz(self, blocks) -> np.ndarray:
        """float32 (n, 3): world centres of display blocks ``(bz, brow, bcol)``."""
        b = np.asarray(blocks, dtype=np.float64).reshape(-1, 3)
        f = self.factor
        centre = (b + 0.5) * f - 0.5  # the block's middle cell (fractional for even f)
        return self.xyz(centre)

    def block_top(self, top: int) -> int:
        """The display block row of cell slice ``top``."""
        return int(top) // self.factor


def obstacle_surface(blocked: np.ndarray, top: int) -> np.ndarray:
    """int (n, 3): the blocked blocks at z <= ``top`` with a face that can be seen.

    >>> solid = np.ones((3, 3, 3), dtype=bool)
    >>> len(obstacle_surface(solid, 2)), len(obstacle_surface(solid, 0))  # not the core
    (26, 9)
    """
    shown = np.asarray(blocked, dtype=bool).copy()
    shown[top + 1 :] = False  # cut away: its faces below become visible
    padded = np.pad(shown, 1, constant_values=False)
    inner = padded[1:-1, 1:-1, 1:-1]
    hidden = inner.copy()
    for axis in range(3):
        for step in (-1, 1):
            hidden &= np.roll(padded, step, axis=axis)[1:-1, 1:-1, 1:-1]
    return np.argwhere(inner & ~hidden)


def obstacle_colours(blocks: np.ndarray, depth_blocks: int) -> np.ndarray:
    """uint8 (n, 3): obstacles dark, lighter higher up (so storeys read apart)."""
    z = np.asarray(blocks, dtype=np.float64).reshape(-1, 3)[:, 0]
    t = (z / max(depth_blocks - 1, 1))[:, None]
    rgb = OBSTACLE_LOW_RGB * (1.0 - t) + OBSTACLE_HIGH_RGB * t
    return np.rint(rgb).astype(np.uint8)


def front_blocks(front: np.ndarray, top: int) -> np.ndarray:
    """int (n, 3): the wavefront's blocks at z <= ``top``."""
    shown = np.asarray(front, dtype=bool).copy()
    shown[top + 1 :] = False
    return np.argwhere(shown)


def cut_blocks(blocked: np.ndarray, top: int) -> np.ndarray:
    """int (n, 3): the free blocks of slice ``top`` (the cut's tiles)."""
    cols = np.argwhere(~np.asarray(blocked, dtype=bool)[top])
    return np.concatenate([np.full((len(cols), 1), top), cols], axis=1).astype(np.int64)


def cut_colours(lta_blocks: np.ndarray, tiles: np.ndarray) -> np.ndarray:
    """uint8 (n, 3): the tiles' LTA on the 2-D scene's ramp, normalised to the whole
    volume's largest LTA; tiles the wave never reached pale grey."""
    lta = np.asarray(lta_blocks, dtype=np.float64)
    top = float(lta.max()) if lta.size else 0.0
    values = lta[tuple(np.asarray(tiles, dtype=np.int64).reshape(-1, 3).T)]
    # the ramp of [values..., top], so every slice uses the same scale
    rgb = _surface.height_colours(np.append(values, top))[:-1]
    rgb[values <= 0] = UNREACHED_RGB
    return rgb


def pick_voxel(layout: VoxelLayout, blocked: np.ndarray, top: int, origin, direction):
    """What a click along the ray ``origin + t * direction`` (world units, t >= 0) points at
    in a volume cut at ``top``, as ``(kind, cell, previous)`` or None when it misses:

    - ``"obstacle"``: the first blocked voxel at z <= top the ray enters; ``previous`` is the
      free voxel it came from (None when the ray entered the volume into the obstacle);
    - ``"cut"``: the free voxel of slice ``top`` whose tile (lying on the voxel's floor) the
      ray reached first;
    - ``"floor"``: the voxel of slice 0 whose floor (the ground) the ray reached.

    Cells at z > top are cut away (empty). Cell ``(z, row, col)`` spans x in [col, col + 1],
    y in [rows - row - 1, rows - row], z in [z, z + 1] (`VoxelLayout.xyz`); ``blocked`` is
    indexed by cells. The walk visits the cells in the order the ray enters them
    (Amanatides & Woo).
    """
    o = np.asarray(origin, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    d = np.where(np.abs(d) < 1e-9, 0.0, d)  # a vanishing component: parallel to that axis
    depth, height, width = blocked.shape
    top = min(int(top), depth - 1)
    hi = (float(width), float(height), float(top + 1))  # the shown box, world x, y, z
    t0, t1 = 0.0, math.inf
    for a in range(3):
        if d[a] == 0.0:
            if not 0.0 <= o[a] <= hi[a]:
                return None
            continue
        ta, tb = (0.0 - o[a]) / d[a], (hi[a] - o[a]) / d[a]
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
    if t0 > t1:
        return None
    x, y, zw = o + d * t0
    cell = [
        min(max(math.floor(zw), 0), top),
        min(max(math.floor(height - y), 0), height - 1),
        min(max(math.floor(x), 0), width - 1),
    ]
    # world axis x moves the column (+), y the row (-), z the slice (+)
    axis_of = (2, 1, 0)
    step = (int(np.sign(d[0])), -int(np.sign(d[1])), int(np.sign(d[2])))

    def exit_t(a: int) -> float:
        if d[a] == 0.0:
            return math.inf
        z, r, c = cell
        edge = (c + (d[0] > 0), height - r - (d[1] < 0), z + (d[2] > 0))[a]
        return (edge - o[a]) / d[a]

    previous = None
    while True:
        here = tuple(cell)
        if blocked[here]:
            return "obstacle", here, previous
        a = min((2, 1, 0), key=exit_t)  # a tie: through the floor first (tiles, ground)
        if a == 2 and d[2] < 0 and here[0] == top:
            return "cut", here, None
        if a == 2 and d[2] < 0 and here[0] == 0:
            return "floor", here, None
        previous = here
        cell[axis_of[a]] += step[a]
        if not (0 <= cell[0] <= top and 0 <= cell[1] < height and 0 <= cell[2] < width):
            return None
