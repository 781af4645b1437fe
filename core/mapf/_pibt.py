"""PIBT, priority inheritance with backtracking (Okumura et al., AIJ 2022), compiled.

One call plans one tick for every agent: agents in priority order take the neighbour (or
their own cell) nearest their goal by their distance field, ties broken at random; an agent
pushing into an occupied cell hands its priority to the occupant, who must move first or
the pusher tries its next choice (backtracking). No two agents take one cell, none swap
along an edge. LaCAM (``_lacam``) calls the same step with some agents' moves fixed in
advance (its constraints), and PIBT alone is that step repeated (``pibt_solve``).

The swap operation of LaCAM* (Okumura, IJCAI 2023) is included: when an agent and the one
in its way would each have to pass the other in a corridor, the pusher takes its worst
choice first and then pulls the other into its vacated cell.

Arrays: ``nbr`` (n, 4) int32 neighbours (-1 padding), ``deg`` (n,) int32 neighbour counts,
``dist`` (agents, n) distance fields, ``goals`` (agents,) int32; configurations are int32
arrays of one compact cell per agent; ``NONE`` (-1) marks "not decided".
"""

from __future__ import annotations

import numba
import numpy as np

NONE = -1


@numba.njit(cache=True, nogil=True)
def _random(state):
    """A float in [0, 1) from the xorshift64* generator ``state`` (uint64 array of one)."""
    x = state[0]
    x ^= x >> numba.uint64(12)
    x ^= x << numba.uint64(25)
    x ^= x >> numba.uint64(27)
    state[0] = x
    return float((x * numba.uint64(2685821657736338717)) >> numba.uint64(11)) / 9007199254740992.0


@numba.njit(cache=True, nogil=True)
def _is_dead_end_goal(v, deg, occ_now, goals):
    """Whether ``v`` is a dead end holding the agent whose goal it is (never pulled)."""
    a = occ_now[v]
    return deg[v] == 1 and a != NONE and goals[a] == v


@numba.njit(cache=True, nogil=True)
def _swap_required(pusher, puller, v_pusher, v_puller, nbr, deg, dist, occ_now, goals):
    """Whether ``pusher`` (at ``v_pusher``) must pass ``puller`` (at ``v_puller``) along a
    corridor, where neither can step aside."""
    tmp = NONE
    while dist[pusher, v_puller] < dist[pusher, v_pusher]:
        n = deg[v_puller]
        for j in range(4):
            u = nbr[v_puller, j]
            if u < 0:
                continue
            if u == v_pusher or _is_dead_end_goal(u, deg, occ_now, goals):
                n -= 1
            else:
                tmp = u
        if n >= 2:
            return False  # room to pass at v_puller
        if n <= 0:
            break
        v_pusher = v_puller
        v_puller = tmp
    return (dist[puller, v_pusher] < dist[puller, v_puller]) and (
        dist[pusher, v_pusher] == 0 or dist[pusher, v_puller] < dist[pusher, v_pusher]
    )


@numba.njit(cache=True, nogil=True)
def _swap_possible(v_pusher, v_puller, nbr, deg, occ_now, goals):
    """Whether pulling along the corridor from ``v_puller`` reaches a cell with room."""
    origin = v_pusher
    tmp = NONE
    while v_puller != origin:
        n = deg[v_puller]
        for j in range(4):
            u = nbr[v_puller, j]
            if u < 0:
                continue
            if u == v_pusher or _is_dead_end_goal(u, deg, occ_now, goals):
                n -= 1
            else:
                tmp = u
        if n >= 2:
            return True
        if n <= 0:
            return False
        v_pusher = v_puller
        v_puller = tmp
    return False


@numba.njit(cache=True, nogil=True)
def _swap_partner(i, first, q_from, q_to, nbr, deg, dist, occ_now, goals):
    """The agent ``i`` should swap with (its best choice being ``first``), or NONE."""
    here = q_from[i]
    if first == here:
        return NONE
    j = occ_now[first]
    if (
        j != NONE
        and q_to[j] == NONE
        and _swap_required(i, j, here, q_from[j], nbr, deg, dist, occ_now, goals)
        and _swap_possible(q_from[j], here, nbr, deg, occ_now, goals)
    ):
        return j
    for k in range(4):  # clearing: an agent behind i that must pass it
        u = nbr[here, k]
        if u < 0:
            continue
        a = occ_now[u]
        if a == NONE or first == q_from[a]:
            continue
        if _swap_required(a, i, here, first, nbr, deg, dist, occ_now, goals) and _swap_possible(
            first, here, nbr, deg, occ_now, goals
        ):
            return a
    return NONE


@numba.njit(cache=True, nogil=True)
def _pibt(i, q_from, q_to, nbr, deg, dist, goals, occ_now, occ_next, cands, tie, rng, swap):
    """Move agent ``i`` (recursively the agents it pushes); False when it must stay and
    its own cell is taken (then its caller tries another cell)."""
    here = q_from[i]
    k = 0
    for j in range(4):
        u = nbr[here, j]
        if u >= 0:
            cands[i, k] = u
            tie[u] = _random(rng)
            k += 1
    cands[i, k] = here
    tie[here] = _random(rng)
    k += 1
    for a in range(1, k):  # insertion sort by distance + tie-breaker (at most 5)
        v = cands[i, a]
        key = dist[i, v] + tie[v]
        b = a - 1
        while b >= 0 and dist[i, cands[i, b]] + tie[cands[i, b]] > key:
            cands[i, b + 1] = cands[i, b]
            b -= 1
        cands[i, b + 1] = v
    partner = NONE
    if swap:
        partner = _swap_partner(i, cands[i, 0], q_from, q_to, nbr, deg, dist, occ_now, goals)
        if partner != NONE:
            for a in range(k // 2):
                cands[i, a], cands[i, k - 1 - a] = cands[i, k - 1 - a], cands[i, a]
    for a in range(k):
        u = cands[i, a]
        if occ_next[u] != NONE:
            continue
        j = occ_now[u]
        if j != NONE and q_to[j] == here:
            continue  # j already moves into i's cell: no swapping along an edge
        occ_next[u] = i
        q_to[i] = u
        if (
            j != NONE
            and u != here
            and q_to[j] == NONE
            and not _pibt(
                j, q_from, q_to, nbr, deg, dist, goals, occ_now, occ_next, cands, tie, rng, swap
            )
        ):
            continue
        # the swap: i stepped back (its worst choice first), so pull the partner after it
        if a == 0 and partner != NONE and q_to[partner] == NONE and occ_next[here] == NONE:
            q_to[partner] = here
            occ_next[here] = partner
        return True
    occ_next[here] = i
    q_to[i] = here
    return False


@numba.njit(cache=True, nogil=True)
def pibt_step(q_from, order, who, where, nbr, deg, dist, goals, work, rng, swap, q_to):
    """Fill ``q_to`` with the next configuration after ``q_from``: first the fixed moves
    ``who[k] -> where[k]`` (LaCAM's constraints), then PIBT in ``order``.

    ``work`` is ``(occ_now, occ_next, cands, tie)``, scratch arrays all NONE / unused on
    entry and left so. False when no collision-free configuration obeys the constraints.
    """
    occ_now, occ_next, cands, tie = work
    n_agents = q_from.size
    for i in range(n_agents):
        q_to[i] = NONE
        occ_now[q_from[i]] = i
    ok = True
    for k in range(who.size):
        i = who[k]
        v = where[k]
        if occ_next[v] != NONE:
            ok = False
            break
        before = q_from[i]
        j = occ_now[v]
        if j != NONE and occ_next[before] == j:  # i and j would swap
            ok = False
            break
        q_to[i] = v
        occ_next[v] = i
    if ok:
        for a in range(n_agents):
            i = order[a]
            if q_to[i] == NONE and not _pibt(
                i, q_from, q_to, nbr, deg, dist, goals, occ_now, occ_next, cands, tie, rng, swap
            ):
                ok = False
                break
    for i in range(n_agents):  # leave the scratch arrays as found
        occ_now[q_from[i]] = NONE
        if q_to[i] != NONE:
            occ_next[q_to[i]] = NONE
    return ok


@numba.njit(cache=True, nogil=True)
def pibt_run(prio, nbr, deg, dist, goals, work, rng, swap, out):
    """PIBT alone from the configuration ``out[0]``: ticks until every agent stands on its
    goal, ``out[t]`` the configuration at tick ``t``. ``prio`` (float64, one per agent)
    carries the priorities on to the next call. Returns the tick at which all are home, or
    -1 when ``out`` filled first (PIBT is incomplete: it may circle forever)."""
    n_agents = goals.size
    none = np.empty(0, dtype=np.int32)
    last = out.shape[0] - 1
    for t in range(last + 1):
        done = True
        for i in range(n_agents):
            if out[t, i] != goals[i]:
                done = False
                break
        if done:
            return t
        if t == last:
            break
        order = np.argsort(-prio, kind="mergesort").astype(np.int32)
        pibt_step(out[t], order, none, none, nbr, deg, dist, goals, work, rng, swap, out[t + 1])
        for i in range(n_agents):
            if out[t + 1, i] != goals[i]:
                prio[i] += 1.0
            else:
                prio[i] -= np.floor(prio[i])
    return -1


def make_work(n_cells: int, n_agents: int):
    """Fresh scratch arrays for :func:`pibt_step`."""
    return (
        np.full(n_cells, NONE, dtype=np.int32),
        np.full(n_cells, NONE, dtype=np.int32),
        np.empty((max(n_agents, 1), 5), dtype=np.int32),
        np.zeros(n_cells, dtype=np.float64),
    )


def make_rng(seed: int) -> np.ndarray:
    """The state of :func:`_random` for a seed (never zero: xorshift would stay at 0)."""
    mixed = (int(seed) * 0x9E3779B97F4A7C15 + 0x2545F4914F6CDD1D) % (1 << 64)
    return np.array([mixed or 1], dtype=np.uint64)


_compiled = False


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the kernels on a 2-cell map, once per process,
    so a solver's clock measures solving, not compiling."""
    global _compiled
    if _compiled:
        return
    from ._fields import _bfs_fields

    nbr = np.array([[-1, 1, -1, -1], [-1, -1, -1, 0]], dtype=np.int32)
    deg = np.ones(2, dtype=np.int32)
    goals = np.array([1], dtype=np.int32)
    dist = np.empty((1, 2), dtype=np.uint16)
    _bfs_fields(nbr, goals, dist, np.iinfo(np.uint16).max)
    out = np.zeros((3, 1), dtype=np.int32)
    prio = np.zeros(1)
    pibt_run(prio, nbr, deg, dist, goals, make_work(2, 1), make_rng(0), True, out)
    _compiled = True
