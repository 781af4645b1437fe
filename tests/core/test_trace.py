"""core.search_trace and core.wave_trace: what A*, Dijkstra and the field did, cell by cell.

The trace is recorded inside A*'s own search (core._astar): traced and untraced searches
must give the same path and cost; the closing order must obey the textbook invariants
(Dijkstra's g, A*'s f = g + h with a consistent heuristic, never decrease); the wave's
first-fire ticks must be the hop distances + 1 of an independent BFS, and its active set
at each tick the literal field's.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from coresupport import cost_to_goal, grids, hop_distance, move_ok, preset_kernel
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core._astar import astar_path
from neurofield.core._lattice import Lattice
from neurofield.core._metrics import metric_kernel, move_costs

from neurofield import core

# 3 x 3, the middle row walled but for its right end; start top-left, goal bottom-left
FREE = np.array([[True, True, True], [False, False, True], [True, True, True]])


def test_astar_trace_exact_values_on_a_small_grid():
    t = core.search_trace(FREE, (0, 0), (2, 0))
    assert t.algorithm == "astar" and t.cost == 4.0
    assert t.path.tolist() == [[0, 0], [0, 1], [1, 2], [2, 1], [2, 0]]
    # chebyshev h = max(|dr|, |dc|) to (2, 0)
    assert t.order.tolist() == [[0, 0], [0, 1], [1, 2], [2, 1], [2, 0]]
    assert t.g.tolist() == [0, 1, 2, 3, 4]
    assert t.h.tolist() == [2, 2, 2, 1, 0]
    assert t.closed.tolist() == [[0, 1, -1], [-1, -1, 2], [4, 3, -1]]
    # (0, 2) and (2, 2) were opened (after 2 and 3 expansions) and never closed
    assert t.opened.tolist() == [[0, 1, 2], [-1, -1, 2], [4, 3, 3]]
    assert t.open_sizes().tolist() == [1, 1, 2, 3, 3, 2]
    assert t.expanded == 5


def test_dijkstra_trace_exact_values_on_a_small_grid():
    t = core.search_trace(FREE, (0, 0), (2, 0), algorithm="dijkstra")
    assert t.cost == 4.0 and t.expanded == 7  # every free cell: none is farther than the goal
    assert t.g.tolist() == [0, 1, 2, 2, 3, 3, 4]
    assert t.h.tolist() == [0] * 7
    assert t.closed.tolist() == [[0, 1, 3], [-1, -1, 2], [6, 5, 4]]
    assert t.open_sizes().tolist() == [1, 1, 2, 3, 2, 1, 1, 0]


def test_an_unreachable_goal_is_traced_to_exhaustion():
    free = np.array([[True, True, False, True]])
    t = core.search_trace(free, (0, 0), (0, 3))
    assert t.path is None and t.cost == math.inf
    assert t.order.tolist() == [[0, 0], [0, 1]]
    assert t.open_sizes().tolist() == [1, 1, 0]


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="algorithm: expected one of astar, dijkstra"):
        core.search_trace(FREE, (0, 0), (2, 0), algorithm="bfs")
    with pytest.raises(ValueError, match="start"):
        core.search_trace(FREE, (1, 0), (2, 0))


def octile_like(name, d):
    """The test's own heuristic for the 2-D presets (docs/design.md §3): gaps sorted."""
    a, b = sorted(d, reverse=True)
    return {
        "chebyshev": a,
        "manhattan": a + b,
        "octile": a + (math.sqrt(2) - 1) * b,
        "diagonal": a,
    }[name]


cases = st.tuples(
    grids(max_side=24, cells=2),
    st.sampled_from(["chebyshev", "octile", "manhattan", "diagonal"]),
    st.booleans(),
)


@settings(max_examples=120, deadline=None)
@given(cases, st.sampled_from(["astar", "dijkstra"]))
def test_traced_search_is_the_untraced_search(case, algorithm):
    (free, goal, start), metric, cut = case
    t = core.search_trace(free, start, goal, metric=metric, corner_cutting=cut, algorithm=algorithm)
    lat = Lattice(free, (False, False), corner_cutting=cut)
    costs = move_costs(metric_kernel(metric))
    if algorithm == "astar":  # the same search without its trace: the same path
        path, along = astar_path(lat, start, [goal], costs)
        if path is None:
            assert t.path is None
        else:
            assert t.path.tolist() == path.tolist() and t.cost == along[-1]
    # and the cost is the independent Dijkstra's (heapq, written from the design)
    best = cost_to_goal(free, goal, preset_kernel(metric, 2), cut)[start]
    assert t.cost == pytest.approx(best, rel=1e-12) or t.cost == best == math.inf


@settings(max_examples=120, deadline=None)
@given(cases, st.sampled_from(["astar", "dijkstra"]))
def test_the_closing_order_obeys_the_search_invariants(case, algorithm):
    (free, goal, start), metric, cut = case
    t = core.search_trace(free, start, goal, metric=metric, corner_cutting=cut, algorithm=algorithm)
    e = t.expanded
    assert e >= 1 and tuple(t.order[0]) == start
    if t.path is not None:
        assert tuple(t.order[-1]) == goal
    # each closed cell's g is its true distance from the start (the kernels are symmetric)
    dist = cost_to_goal(free, start, preset_kernel(metric, 2), cut)
    assert t.g == pytest.approx([dist[tuple(c)] for c in t.order], rel=1e-12)
    # Dijkstra closes by g, A* by f = g + h (the test's own heuristic: consistent)
    h = [octile_like(metric, np.abs(c - np.array(goal))) for c in t.order]
    key = t.g if algorithm == "dijkstra" else t.g + np.array(h)
    assert np.all(np.diff(key) >= -1e-9)
    if algorithm == "astar":
        assert t.h == pytest.approx(h, abs=1e-12)
    # the bookkeeping: closed[] numbers order; a cell was open when closed; each cell but
    # the start was opened by the expansion of a neighbour it can be entered from
    assert all(t.closed[tuple(c)] == i for i, c in enumerate(t.order))
    assert (t.closed >= 0).sum() == e
    for i, c in enumerate(t.order):
        assert 0 <= t.opened[tuple(c)] <= i
    for cell in zip(*np.nonzero(t.opened > 0), strict=True):
        parent = t.order[t.opened[cell] - 1]
        d = tuple(int(v) for v in np.array(cell) - parent)
        assert max(map(abs, d)) == 1 and move_ok(free, tuple(parent), d, cut)
        assert preset_kernel(metric, 2)[tuple(1 + v for v in d)] < math.inf
    sizes = t.open_sizes()
    assert sizes.shape == (e + 1,) and sizes[0] == 1 and np.all(sizes[:e] >= 1)
    literal = [
        sum(1 for c in np.ndindex(free.shape) if 0 <= t.opened[c] <= s and not 0 <= t.closed[c] < s)
        for s in range(e + 1)
    ]
    assert sizes.tolist() == literal


def test_wave_trace_exact_values_on_a_small_grid():
    w = core.wave_trace(FREE, (0, 0), (2, 0))
    assert w.ticks == 5 and w.fired == 7
    assert w.fire.tolist() == [[5, 4, 4], [-1, -1, 3], [1, 2, 3]]
    assert w.active(1).astype(int).tolist() == [[0, 0, 0], [0, 0, 0], [1, 0, 0]]
    assert w.active(3).astype(int).tolist() == [[0, 0, 0], [0, 0, 1], [1, 0, 1]]
    assert w.result.engine == "field" and w.result.reached and w.result.cost == 4.0


@settings(max_examples=60, deadline=None)
@given(grids(max_side=20, cells=2), st.booleans())
def test_the_wave_fires_at_the_hop_distance_plus_one_and_toggles_as_the_field(case, cut):
    free, goal, start = case
    hops = hop_distance(free, goal, cut)
    w = core.wave_trace(free, start, goal, corner_cutting=cut)
    if not math.isfinite(hops[start]):
        assert w.ticks is None and w.fired == 0
        return
    n = int(hops[start]) + 1
    assert w.ticks == n
    expected = np.where(hops + 1 <= n, hops + 1, -1)
    assert w.fire.tolist() == expected.astype(int).tolist()
    field = core.NeuralField(free, goal, corner_cutting=cut, implementation="reference")
    for tick in range(1, n + 1):
        field.step()
        assert field.active.tolist() == w.active(tick).tolist()
