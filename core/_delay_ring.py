"""The delay ring of the delayed field: Dial's bucket queue, one bucket per tick.

A ring of ``max_delay + 1`` buckets of doubly linked cells on the padded flat layout
(``head[t % size]`` the first cell firing at tick ``t``, ``nxt`` / ``prv`` the links); each
cell sits in at most one bucket.  Shared by the delayed kernel (``core._field_cost``) and
the repair of an edited delayed field (``core._field_living``), and importing neither.
"""

from __future__ import annotations

import numba
import numpy as np

NONE = np.iinfo(np.int64).max  # no firing tick known yet


@numba.njit(cache=True, nogil=True)
def _link(k, t, head, nxt, prv):
    b = t % head.size
    first = head[b]
    nxt[k] = first
    prv[k] = -1
    if first >= 0:
        prv[first] = k
    head[b] = k


@numba.njit(cache=True, nogil=True)
def _unlink(k, t, head, nxt, prv):
    a = prv[k]
    z = nxt[k]
    if a >= 0:
        nxt[a] = z
    else:
        head[t % head.size] = z
    if z >= 0:
        prv[z] = a
