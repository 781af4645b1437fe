"""Which neighbours are coupled (numpy, for the reference loops): the Moore moves of any
ndim, wrapped on periodic axes, minus corner-cutting moves if asked (docs/design.md §3, §10.1)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from ._lattice import check_periodic, moves, sub_moves
from ._validate import check_bool, check_free


def shifted(a: np.ndarray, delta, periodic=None, fill=0) -> np.ndarray:
    """``out[i] = a[i + delta]``: wrapped on periodic axes, ``fill`` off the grid elsewhere.

    >>> shifted(np.arange(4), (1,), fill=-1).tolist(), shifted(np.arange(4), (1,), (True,)).tolist()
    ([1, 2, 3, -1], [1, 2, 3, 0])
    """
    periodic = (False,) * a.ndim if periodic is None else periodic
    out = a
    for axis, (d, wrap) in enumerate(zip(delta, periodic, strict=True)):
        if d and wrap:
            out = np.roll(out, -d, axis=axis)
    dst = []
    src = []
    for d, wrap, n in zip(delta, periodic, a.shape, strict=True):
        if wrap or d == 0:
            dst.append(slice(None))
            src.append(slice(None))
        else:
            lo, hi = max(0, -d), min(n, n - d)
            if lo >= hi:
                return np.full_like(a, fill)
            dst.append(slice(lo, hi))
            src.append(slice(lo + d, hi + d))
    if all(s == slice(None) for s in dst):
        return out.copy() if out is a else out
    res = np.full_like(a, fill)
    res[tuple(dst)] = out[tuple(src)]
    return res


def couplings(
    free: np.ndarray, corner_cutting: bool, periodic: tuple[bool, ...]
) -> Iterator[tuple[int, tuple[int, ...], np.ndarray]]:
    """``(j, d, mask)`` for each move ``d = moves(ndim)[j]``: ``mask[i]`` = neuron ``i`` hears
    neighbour ``i + d``.

    Both neurons must be free (obstacles have lambda = 0 and stay silent) and, without
    corner cutting, a move changing several axes also needs every cell ``i + s`` free,
    ``s`` changing a non-empty proper subset of those axes.
    """
    for j, d in enumerate(moves(free.ndim)):
        m = free & shifted(free, d, periodic, False)
        if not corner_cutting:
            for s in sub_moves(d):
                m &= shifted(free, s, periodic, False)
        yield j, d, m


def coupling_masks(free, corner_cutting=True, *, periodic=False) -> np.ndarray:
    """``mask[j, i]``: neuron ``i`` hears neighbour ``i + moves(ndim)[j]`` (bool).

    Parameters
    ----------
    free : bool ndarray, any ndim >= 1
    corner_cutting : bool
        When false a move changing several axes needs every cell on the way free.
    periodic : bool or sequence of bool

    Returns
    -------
    masks : (3**ndim - 1, *free.shape) bool ndarray

    Examples
    --------
    >>> coupling_masks(np.array([True, True, False])).astype(int).tolist()
    [[0, 1, 0], [1, 0, 0]]
    >>> coupling_masks(np.ones(3, dtype=bool), periodic=True).astype(int).tolist()
    [[1, 1, 1], [1, 1, 1]]
    """
    free = check_free(free)
    corner_cutting = check_bool(corner_cutting, "corner_cutting")
    periodic = check_periodic(periodic, free.shape)
    out = np.empty((3**free.ndim - 1, *free.shape), dtype=bool)
    for j, _d, m in couplings(free, corner_cutting, periodic):
        out[j] = m
    return out
