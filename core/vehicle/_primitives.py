"""Motion primitives: the moves of the heading lattice, built as a state lattice.

A lattice state is a cell and a heading bin: the pose at the cell's centre with heading
``theta_i = 2 pi i / headings`` (bin ``i`` holds the headings within half a bin of it).  A
primitive joins a state to another state exactly, so sequences of primitives stay on the
lattice and are feasible for the car (Pivtoraiko & Kelly, "Generating near minimal spanning
control sets for constrained motion planning in discrete state spaces", IROS 2005;
Pivtoraiko, Knepper & Kelly, J. Field Robotics 2009).

**How the set is built.** For each start bin ``i`` and each heading change ``delta`` of the
control set (0, and +-1, 2, 4, ... bins up to a quarter turn), the primitive is the
shortest Dubins curve (straight segments and arcs of exactly the minimum turning radius,
:mod:`._dubins`) from ``(0, 0, theta_i)`` to a lattice state ``(dx, dy, theta_{i+delta})``
whose curve turns by at most ``|delta|`` bins plus one bin in all (no loops, no wiggles
beyond one bin); among those end cells (within a window of ``1.5 r + 12`` cells) the
shortest curve wins, ties to the nearer cell, then the smaller ``dx``, then ``dy``.  So a
straight move along a heading that no short grid vector follows (5 degrees, say) becomes
the shortest gentle S-curve to a lattice point near that ray, ``(11, 1)`` cells at a radius
of 20 cells.  The curvature is ``1 / r`` on arcs and 0 on straights, never more.

**Symmetry.** ``headings`` is a multiple of 4, so the grid's quarter turns map bins to bins
and cells to cells: the primitives of bins ``0 .. headings / 8`` are built as above, those up
to a quarter turn are their mirror images in the diagonal ``x = y`` (a left turn mirrors to a
right turn), and the rest are those turned by 90, 180 and 270 degrees.  The set is therefore
exactly symmetric under the lattice's rotations and the diagonal mirror.

**Reverse.** A car reversing with heading ``theta`` traces the curve a forward car with
heading ``theta + pi`` drives; the reverse primitives of bin ``i`` are the forward
primitives of bin ``i + headings / 2``, their poses turned back by ``pi``.  A rectangle
centred on the pose is symmetric under that half turn and under the diagonal mirror, so
mirrored and reversed primitives carry the mirrored (or the same) cells; a polygon need
not be, so every primitive of a polygon footprint has its cells swept from its own poses.

**Swept cells.** The poses along each primitive are sampled every ``step`` of arc length
(``(k, 3)``, start and end included).  Between two samples a pose is within ``step / 2`` of
arc length of one, so every point of the footprint (at most ``rho`` from the pose, ``rho``
half the rectangle's diagonal) is within ``margin = step / 2 * (1 + rho / turning_radius)``
of where it is at that sample (a translation of at most ``step / 2`` and a rotation of at most
``step / (2 r)``).  The swept cells are the cells a rectangle grown by ``margin`` on every
side touches at some sample (separating-axis test, :mod:`._geometry`; a polygon footprint is
tested against the cell squares grown by ``margin``): if they are all free,
no pose of the primitive puts the footprint on a blocked cell.  They are stored as runs
along grid rows, relative to the start cell, the same for every start cell of the bin.
"""

from __future__ import annotations

import dataclasses
import functools
import heapq
import math
from dataclasses import dataclass

import numba
import numpy as np

from ._dubins import WORDS, dubins_shortest, sample_curve
from ._geometry import cell_runs, shape_cells

SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True, eq=False)
class Primitive:
    """One move of the lattice, in cells (``x`` right, ``y`` up) relative to its start cell.

    Attributes
    ----------
    start, end : int -- heading bins at the start and at the end
    dx, dy : int -- the end cell minus the start cell [cells]
    length : float -- arc length [cells]
    reverse : bool -- driven backwards
    word : str -- the Dubins word of the forward curve (``"LSR"``, ...)
    params : (3,) float -- the word's segment lengths over the radius (0 for a segment the
        curve does not need: a straight move is ``"LSL"`` with ``t = q = 0``)
    poses : (k, 3) float64 -- samples ``x, y`` [cells] and ``theta`` [rad, continuous] from
        the start pose (first) to the end pose (last)
    cells : (m, 2) int64 -- the swept cells ``(cx, cy)`` (module docstring)
    hops : int -- the fewest 8-connected cell steps along the cells the pose's centre visits
    octile : float -- the shortest 8-connected walk (diagonal steps sqrt 2) along the cells
        the pose's centre visits [cells]: the A* 2-D bound's yardstick (``core.vehicle``)
    """

    start: int
    end: int
    dx: int
    dy: int
    length: float
    reverse: bool
    word: str
    params: tuple
    poses: np.ndarray
    cells: np.ndarray
    hops: int
    octile: float

    @property
    def label(self) -> str:
        """The word without its empty segments (``"S"`` for a straight move)."""
        kept = [c for c, u in zip(self.word, self.params, strict=True) if u > 1e-12]
        return "".join(kept) or "S"


def control_set(headings: int) -> tuple[int, ...]:
    """The heading changes (bins) of every start bin: 0 and +-1, 2, 4, ... up to a quarter
    turn.

    >>> control_set(16)
    (0, -1, 1, -2, 2, -4, 4)
    >>> len(control_set(72))
    11
    """
    out = [0]
    k = 1
    while k <= headings // 4:
        out += [-k, k]
        k *= 2
    return tuple(out)


@numba.njit(cache=True, nogil=True)
def _best_target(th0, th1, r, window, max_turn):
    """The end cell of the shortest gentle Dubins curve from ``(0, 0, th0)`` to some
    ``(dx, dy, th1)``: ``(dx, dy, word, t, p, q, length)`` (``word = -1``: none)."""
    best_len = math.inf
    best_d2 = 1 << 62
    bdx, bdy, bw = 0, 0, -1
    bt, bp, bq = 0.0, 0.0, 0.0
    for dx in range(-window, window + 1):
        for dy in range(-window, window + 1):
            if (dx == 0 and dy == 0) or math.hypot(dx, dy) > best_len + 1e-9:
                continue  # a Dubins curve is never shorter than the straight line
            w, t, p, q, length = dubins_shortest(0.0, 0.0, th0, float(dx), float(dy), th1, r)
            if w < 0:
                continue
            turn = t + q + (p if w >= 4 else 0.0)
            if turn > max_turn + 1e-9:
                continue
            d2 = dx * dx + dy * dy
            better = length < best_len - 1e-9
            if not better and abs(length - best_len) <= 1e-9:
                better = d2 < best_d2 or (d2 == best_d2 and (dx, dy) < (bdx, bdy))
            if better:
                best_len, best_d2 = length, d2
                bdx, bdy, bw, bt, bp, bq = dx, dy, w, t, p, q
    return bdx, bdy, bw, bt, bp, bq, best_len


def _walk(poses: np.ndarray, diagonal: float) -> float:
    """The shortest 8-connected walk (straight steps 1, diagonal steps ``diagonal``: 1 for
    the chebyshev metric's hops, sqrt 2 for the octile metric) from the first to the last
    pose's cell through the cells the sampled centre visits (consecutive samples are < 1
    cell apart, so they chain)."""
    cells = np.unique(np.round(poses[:, :2]).astype(np.int64), axis=0)
    inside = {tuple(c) for c in cells}
    start = tuple(np.round(poses[0, :2]).astype(np.int64))
    goal = tuple(np.round(poses[-1, :2]).astype(np.int64))
    dist = {start: 0.0}
    queue = [(0.0, start)]
    while queue:
        d, (cx, cy) = heapq.heappop(queue)
        if d > dist[(cx, cy)]:
            continue
        if (cx, cy) == goal:
            return d
        for ax in (-1, 0, 1):
            for ay in (-1, 0, 1):
                n = (cx + ax, cy + ay)
                nd = d + (diagonal if ax and ay else 1.0)
                if n != (cx, cy) and n in inside and nd < dist.get(n, math.inf):
                    dist[n] = nd
                    heapq.heappush(queue, (nd, n))
    raise AssertionError("the sampled centre's cells do not chain")  # sampling < 1 cell


def _forward(i, delta, headings, r, shape, step) -> Primitive | None:
    bin_width = 2.0 * math.pi / headings
    th0 = i * bin_width
    th1 = (i + delta) * bin_width
    window = math.ceil(1.5 * r) + 12
    dx, dy, w, t, p, q, length = _best_target(th0, th1, r, window, (abs(delta) + 1) * bin_width)
    if w < 0:
        return None
    poses = sample_curve((0.0, 0.0, th0), w, (t, p, q), r, step)
    poses[-1] = (dx, dy, th0 + (th1 - th0))  # the exact lattice state (sampling rounds)
    return Primitive(
        start=i % headings,
        end=(i + delta) % headings,
        dx=dx,
        dy=dy,
        length=float(length),
        reverse=False,
        word=WORDS[w],
        params=(float(t), float(p), float(q)),
        poses=poses,
        cells=shape_cells(poses, shape),
        hops=round(_walk(poses, 1.0)),
        octile=_walk(poses, SQRT2),
    )


def _mirror(prim: Primitive, headings: int) -> Primitive:
    """The primitive's image in the diagonal ``x = y`` (bins ``i -> headings/4 - i``)."""
    quarter = headings // 4
    poses = np.stack([prim.poses[:, 1], prim.poses[:, 0], 0.5 * math.pi - prim.poses[:, 2]], 1)
    flip = {"L": "R", "R": "L", "S": "S"}
    return Primitive(
        start=(quarter - prim.start) % headings,
        end=(quarter - prim.end) % headings,
        dx=prim.dy,
        dy=prim.dx,
        length=prim.length,
        reverse=prim.reverse,
        word="".join(flip[c] for c in prim.word),
        params=prim.params,
        poses=poses,
        cells=prim.cells[:, ::-1].copy(),
        hops=prim.hops,
        octile=prim.octile,
    )


def _turn(prim: Primitive, k: int, headings: int) -> Primitive:
    """The primitive turned by ``k`` quarter turns about its start cell's centre."""
    x, y = prim.poses[:, 0], prim.poses[:, 1]
    cx, cy = prim.cells[:, 0], prim.cells[:, 1]
    dx, dy = prim.dx, prim.dy
    for _ in range(k % 4):
        x, y = -y, x
        cx, cy = -cy, cx
        dx, dy = -dy, dx
    shift = (k % 4) * (headings // 4)
    return Primitive(
        start=(prim.start + shift) % headings,
        end=(prim.end + shift) % headings,
        dx=dx,
        dy=dy,
        length=prim.length,
        reverse=prim.reverse,
        word=prim.word,
        params=prim.params,
        poses=np.stack([x, y, prim.poses[:, 2] + (k % 4) * 0.5 * math.pi], 1),
        cells=np.stack([cx, cy], 1),
        hops=prim.hops,
        octile=prim.octile,
    )


def _backwards(prim: Primitive, headings: int) -> Primitive:
    """The reverse primitive that traces ``prim``'s curve with the car facing back."""
    half = headings // 2
    poses = prim.poses.copy()
    poses[:, 2] -= math.pi
    return Primitive(
        start=(prim.start - half) % headings,
        end=(prim.end - half) % headings,
        dx=prim.dx,
        dy=prim.dy,
        length=prim.length,
        reverse=True,
        word=prim.word,
        params=prim.params,
        poses=poses,
        cells=prim.cells,
        hops=prim.hops,
        octile=prim.octile,
    )


@functools.lru_cache(maxsize=32)
def build_primitives(
    headings: int,
    radius: float,
    shape: tuple,
    step: float,
    reverse: bool,
) -> tuple[Primitive, ...]:
    """Every primitive of the lattice (module docstring), ordered by start bin, forward
    before reverse; lengths in cells (``radius``, the footprint ``shape`` of
    :func:`~._geometry.shape_cells` grown by the margin and ``step`` are in cells too)."""
    quarter = headings // 4
    eighth = headings // 8
    deltas = control_set(headings)
    base: dict[int, list[Primitive]] = {}
    for i in range(eighth + 1):
        own = [d for d in deltas if not (2 * i == quarter and d < 0)]
        base[i] = [
            p for d in own if (p := _forward(i, d, headings, radius, shape, step)) is not None
        ]
        if 2 * i == quarter:  # the diagonal bin is its own mirror: its right turns mirror
            base[i] += [_mirror(p, headings) for p in base[i] if p.end != p.start]
    for i in range(eighth + 1, quarter):
        base[i] = [_mirror(p, headings) for p in base[quarter - i]]
    forward = [_turn(p, k, headings) for k in range(4) for i in range(quarter) for p in base[i]]
    prims = forward + ([_backwards(p, headings) for p in forward] if reverse else [])
    if shape[0] != "rect":  # not symmetric: each primitive's own swept cells
        prims = [dataclasses.replace(p, cells=shape_cells(p.poses, shape)) for p in prims]
    prims.sort(key=lambda p: (p.start, p.reverse))
    return tuple(prims)


def footprint_cells(headings: int, shape: tuple) -> tuple[np.ndarray, ...]:
    """Per heading bin, the cells ``(cx, cy)`` the grown footprint ``shape`` at that bin's
    centre heading touches from the centre of cell ``(0, 0)`` (the state's own footprint)."""
    width = 2.0 * math.pi / headings
    return tuple(shape_cells([(0.0, 0.0, h * width)], shape) for h in range(headings))


def pack_runs(cell_sets) -> tuple[np.ndarray, np.ndarray]:
    """Cell sets as row runs for the kernels: ``(ptr (n + 1,), runs (k, 3))``, set ``j``'s
    runs ``runs[ptr[j]:ptr[j + 1]]`` (``d_row, first_col, last_col``)."""
    parts = [cell_runs(c) for c in cell_sets]
    ptr = np.zeros(len(parts) + 1, dtype=np.int64)
    ptr[1:] = np.cumsum([len(p) for p in parts])
    runs = np.concatenate(parts) if parts else np.zeros((0, 3), dtype=np.int64)
    return ptr, np.ascontiguousarray(runs, dtype=np.int64)
