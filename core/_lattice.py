"""The grid as every engine sees it: N-D cells, periodic axes, Moore moves, flat offsets.

A cell is a tuple of ``ndim`` ints; its neighbourhood is the ``3**ndim - 1`` Moore cells,
in lexicographic order of the move (in 2-D: ``(-1, -1), (-1, 0), ..., (1, 1)``).  The
compiled engines work on one flat array per quantity, over the grid padded by one ring of
ghost cells, so a neighbour is ``p + offset[move]`` without bounds checks:

* on a non-periodic axis the ghosts are blocked (``pfree`` False);
* on a periodic axis a ghost holds a copy of the cell it wraps to (``pfree``), and
  ``canon`` maps it to that cell's own index, so labels are written only on real cells.

A periodic axis needs at least 3 cells: on a ring of 1 or 2 the moves +1 and -1 reach
the same cell (or the cell itself) and the neighbourhood would count a neuron twice.
"""

from __future__ import annotations

import functools
import itertools

import numpy as np

from ._errors import OptionError
from ._validate import check_bool


@functools.cache
def moves(ndim: int) -> tuple[tuple[int, ...], ...]:
    """The ``3**ndim - 1`` Moore moves in lexicographic order (every engine's move order).

    >>> moves(1)
    ((-1,), (1,))
    >>> moves(2)[:4]
    ((-1, -1), (-1, 0), (-1, 1), (0, -1))
    >>> len(moves(3))
    26
    """
    return tuple(d for d in itertools.product((-1, 0, 1), repeat=ndim) if any(d))


@functools.cache
def move_array(ndim: int) -> np.ndarray:
    """``moves(ndim)`` as a read-only ``(3**ndim - 1, ndim)`` int64 array."""
    out = np.array(moves(ndim), dtype=np.int64).reshape(-1, ndim)
    out.flags.writeable = False
    return out


def check_periodic(periodic, shape: tuple[int, ...], name: str = "periodic") -> tuple[bool, ...]:
    """``periodic`` (a bool, or one bool per axis) as a tuple of bools, or raise an
    :class:`~core._errors.OptionError` naming ``name``.

    Each periodic axis must hold at least 3 cells (see the module docstring).
    """
    ndim = len(shape)
    if isinstance(periodic, bool | np.bool_):
        flags = (bool(periodic),) * ndim
    else:
        per_axis = f"expected true, false or one flag per axis ({ndim})"
        if isinstance(periodic, str | bytes) or not hasattr(periodic, "__len__"):
            raise OptionError(
                name,
                f"{name} must be a bool or one bool per axis ({ndim}), got {periodic!r}",
                wire="expected true, false or a list of flags",
            )
        if len(periodic) != ndim:
            raise OptionError(
                name,
                f"{name} must be a bool or one bool per axis ({ndim}), got {len(periodic)} values",
                wire=f"{per_axis}, got {list(periodic)!r}",
            )
        if not all(isinstance(p, bool | np.bool_) for p in periodic):
            bad = next(p for p in periodic if not isinstance(p, bool | np.bool_))
            raise OptionError(
                name,
                f"{name} must be True or False, got {bad!r}",
                wire=f"{per_axis}, got {list(periodic)!r}",
            )
        flags = tuple(bool(p) for p in periodic)
    for axis, (wrap, n) in enumerate(zip(flags, shape, strict=True)):
        if wrap and n < 3:
            why = "(on a shorter ring two moves reach the same neighbour)"
            raise OptionError(
                name,
                f"{name}: axis {axis} has {n} cells; a periodic axis needs at least 3 {why}",
                wire=f"axis {axis} has {n} cells; a wrapped axis needs at least 3 {why}",
            )
    return flags


def sub_moves(d: tuple[int, ...]) -> list[tuple[int, ...]]:
    """The moves changing a non-empty proper subset of the axes ``d`` changes."""
    axes = [a for a, v in enumerate(d) if v]
    out = []
    for k in range(1, len(axes)):
        for subset in itertools.combinations(axes, k):
            out.append(tuple(v if a in subset else 0 for a, v in enumerate(d)))
    return out


@functools.cache
def _side_table(ndim: int) -> tuple[np.ndarray, np.ndarray]:
    """``(start, sub)``: the sub-moves of ``moves(ndim)[j]`` are ``sub[start[j]:start[j+1]]``."""
    subs = [sub_moves(d) for d in moves(ndim)]
    start = np.zeros(len(subs) + 1, dtype=np.int64)
    start[1:] = np.cumsum([len(x) for x in subs])
    flat = [s for x in subs for s in x]
    sub = np.array(flat, dtype=np.int64).reshape(-1, ndim)
    start.flags.writeable = False
    sub.flags.writeable = False
    return start, sub


def _wrap_ghosts(padded: np.ndarray, periodic: tuple[bool, ...]) -> None:
    """Fill the ghost hyperplanes of each periodic axis with the cells they wrap to."""
    for axis, wrap in enumerate(periodic):
        if not wrap:
            continue
        n = padded.shape[axis] - 2
        index = [slice(None)] * padded.ndim
        src = list(index)
        index[axis], src[axis] = 0, n
        padded[tuple(index)] = padded[tuple(src)]
        index[axis], src[axis] = n + 1, 1
        padded[tuple(index)] = padded[tuple(src)]


class _Layout:
    """What a :class:`Lattice` computes from its shape, periodic flags and corner rule
    alone, shared by every lattice of that layout (small: the grid-sized ``canon`` of a
    periodic lattice is its own).  Nothing writes these arrays; they stay writeable
    because the compiled engines take them (a read-only array is another numba type:
    every kernel would compile twice)."""

    def __init__(self, shape: tuple[int, ...], periodic: tuple[bool, ...], corner_cutting: bool):
        ndim = len(shape)
        self.pshape = tuple(n + 2 for n in shape)
        self.pshape_array = np.array(self.pshape, dtype=np.int64)
        self.periodic_array = np.array(periodic, dtype=np.bool_)
        strides = np.ones(ndim, dtype=np.int64)
        for a in range(ndim - 2, -1, -1):
            strides[a] = strides[a + 1] * self.pshape[a + 1]
        self.strides = strides
        self.plain_strides = tuple(int(v) for v in strides)
        self.offset = sum(self.plain_strides)
        self.interior = tuple(slice(1, -1) for _ in shape)
        self.wrap = any(periodic)
        self.offsets = move_array(ndim) @ strides
        if corner_cutting:
            self.side_start = np.zeros(len(self.offsets) + 1, dtype=np.int64)
            self.side_offsets = np.zeros(0, dtype=np.int64)
        else:
            start, sub = _side_table(ndim)
            self.side_start = start.copy()
            self.side_offsets = sub @ strides


_NO_CANON = np.zeros(1, dtype=np.int64)  # a lattice without periodic axes (never written)


@functools.lru_cache(maxsize=64)
def _layout(shape: tuple[int, ...], periodic: tuple[bool, ...], corner_cutting: bool) -> _Layout:
    return _Layout(shape, periodic, corner_cutting)


class Lattice:
    """The padded flat layout of one grid (``free`` already checked), see the module doc.

    Attributes
    ----------
    shape, ndim, periodic : the grid's shape, rank and periodic flags
    pshape : shape padded by one ring; strides : flat strides of ``pshape`` (elements)
    pfree : (prod(pshape),) bool, ghosts as described above
    wrap : whether any axis is periodic; canon : (prod(pshape),) int64 (identity if not)
    offsets : (M,) int64 flat offset of each move
    side_start, side_offsets : corner rule; move ``j`` needs ``pfree[p + side_offsets[s]]``
        for ``s`` in ``side_start[j]:side_start[j + 1]`` (empty with corner cutting)
    """

    def __init__(self, free: np.ndarray, periodic: tuple[bool, ...], corner_cutting: bool):
        self.shape = tuple(free.shape)
        self.ndim = free.ndim
        self.periodic = periodic
        self.corner_cutting = corner_cutting
        layout = _layout(self.shape, tuple(periodic), bool(corner_cutting))
        self.pshape = layout.pshape
        self.pshape_array = layout.pshape_array
        self.periodic_array = layout.periodic_array
        self._runs = None
        self.strides = layout.strides
        self._strides = layout.plain_strides  # plain ints: index() is hot
        self._offset = layout.offset  # the padding ring's shift, (1, ..., 1) . strides
        self.interior = layout.interior
        self.wrap = layout.wrap
        self.n_free = int(np.count_nonzero(free))
        pfree = np.zeros(self.pshape, dtype=bool)
        pfree[self.interior] = free
        self.canon = _NO_CANON  # unused unless an axis wraps
        if self.wrap:
            canon = np.arange(pfree.size, dtype=np.int64).reshape(self.pshape)
            _wrap_ghosts(pfree, periodic)
            _wrap_ghosts(canon, periodic)
            self.canon = canon.ravel()
        self.pfree = pfree.ravel()
        self.offsets = layout.offsets
        self.side_start = layout.side_start
        self.side_offsets = layout.side_offsets

    def table(self, allowed: np.ndarray | None = None):
        """``(offsets, side_start, side_offsets)`` of the allowed moves only (all if None)."""
        if allowed is None or bool(np.all(allowed)):
            return self.offsets, self.side_start, self.side_offsets
        idx = np.flatnonzero(allowed)
        sides = [self.side_offsets[self.side_start[j] : self.side_start[j + 1]] for j in idx]
        start = np.zeros(len(idx) + 1, dtype=np.int64)
        start[1:] = np.cumsum([len(s) for s in sides])
        flat = np.concatenate(sides) if sides else np.zeros(0, dtype=np.int64)
        return self.offsets[idx], start, flat.astype(np.int64)

    def runs(self) -> tuple[np.ndarray, int]:
        """``(starts, length)``: the real cells as contiguous runs along the last axis of
        the padded layout, in C order (for kernels that read the interior only)."""
        if self._runs is None:
            if self.ndim == 1:
                starts = np.ones(1, dtype=np.int64)
            else:
                lead = np.indices(self.shape[:-1]).reshape(self.ndim - 1, -1)
                starts = (lead + 1).T @ self.strides[:-1] + self.strides[-1]
            self._runs = np.ascontiguousarray(starts, dtype=np.int64), self.shape[-1]
        return self._runs

    @property
    def size(self) -> int:
        """Cells of the padded layout."""
        return self.pfree.size

    def index(self, cell) -> int:
        """Flat padded index of a real cell (a tuple of ndim ints)."""
        return self._offset + sum(int(v) * s for v, s in zip(cell, self._strides, strict=True))

    def indices(self, cells) -> np.ndarray:
        """Flat padded indices (int64) of an iterable of cells."""
        arr = np.asarray(list(cells), dtype=np.int64).reshape(-1, self.ndim)
        return (arr + 1) @ self.strides

    def cells(self, indices: np.ndarray) -> np.ndarray:
        """``(k, ndim)`` int64 cells of flat padded indices of real cells."""
        rest = np.asarray(indices, dtype=np.int64).reshape(-1)
        out = np.empty((rest.size, self.ndim), dtype=np.int64)
        for a, stride in enumerate(self._strides[:-1]):  # divmod: quicker than unravel_index
            out[:, a], rest = np.divmod(rest, stride)
        out[:, -1] = rest
        out -= 1
        return out

    def view(self, flat: np.ndarray) -> np.ndarray:
        """The real cells of a flat padded array, as a (strided) view of ``shape``."""
        return flat.reshape(self.pshape)[self.interior]

    def unpad(self, flat: np.ndarray) -> np.ndarray:
        """The real cells of a flat padded array, as a C-contiguous copy of ``shape``."""
        return np.ascontiguousarray(self.view(flat))

    def pad(self, grid: np.ndarray, fill=0.0) -> np.ndarray:
        """A flat padded copy of a grid-shaped array (ghosts = ``fill``)."""
        out = np.full(self.pshape, fill, dtype=grid.dtype)
        out[self.interior] = grid
        return out.reshape(-1)


def check_lattice_args(free: np.ndarray, periodic, corner_cutting) -> Lattice:
    """A :class:`Lattice` of a checked ``free`` from raw ``periodic`` and ``corner_cutting``."""
    periodic = check_periodic(periodic, free.shape)
    return Lattice(free, periodic, check_bool(corner_cutting, "corner_cutting"))
