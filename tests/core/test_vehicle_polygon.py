"""Polygon footprints (core.vehicle): the configuration space and every path checked by an
exact polygon-vs-cell test written independently (vehiclesupport.polygon_hits)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from neurofield.core.vehicle import Vehicle
from neurofield.core.vehicle._geometry import shape_cells, touched_cells
from vehiclesupport import place, polygon_hits

# A forklift seen from above: a body behind the pose and two forks ahead of it, so the
# outline is not convex and neither front-back nor left-right symmetric.
FORKLIFT = [
    (-0.12, -0.07),
    (0.02, -0.07),
    (0.02, -0.05),
    (0.12, -0.05),
    (0.12, -0.03),
    (0.02, -0.03),
    (0.02, 0.04),
    (0.1, 0.04),
    (0.1, 0.06),
    (0.02, 0.06),
    (-0.12, 0.06),
]


def test_the_polygon_kernel_is_the_rectangle_kernel_on_a_rectangle():
    """With no margin, a rectangle given as a polygon touches exactly the cells the
    rectangle's own separating-axis kernel finds, at random poses (cells)."""
    rng = np.random.default_rng(0)
    poses = np.column_stack([rng.uniform(-3, 3, (200, 2)), rng.uniform(-4, 4, 200)])
    hl, hw = 2.3, 1.1
    outline = ((-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw))
    for pose in poses:
        a = touched_cells([pose], hl, hw)
        b = shape_cells([pose], ("polygon", outline, 0.5))
        np.testing.assert_array_equal(a, b)


def test_free_states_are_the_grown_polygon_against_every_blocked_cell():
    rng = np.random.default_rng(5)
    free = rng.random((10, 12)) > 0.12
    car = Vehicle(turning_radius=0.2, footprint=FORKLIFT, headings=16)
    origin = (1.0, -2.0)
    space = car.cspace(free, resolution=0.05, origin=origin)
    assert 0 < space.free.sum() < space.free.size
    for row in range(10):
        for col in range(12):
            for b in range(16):
                poly = place(FORKLIFT, space.pose((row, col, b)))
                hits = polygon_hits(free, poly, 0.05, origin, grow=space.margin)
                assert space.free[row, col, b] == (not hits), (row, col, b, hits)


def test_the_margin_uses_the_farthest_vertex():
    car = Vehicle(turning_radius=1.0, footprint=FORKLIFT)
    rho = max(math.hypot(x, y) for x, y in FORKLIFT)
    assert car.footprint_radius == pytest.approx(rho)
    space = car.cspace(np.ones((4, 4), bool), resolution=0.05)
    assert space.margin == pytest.approx(0.05 / 8 * (1 + rho / 1.0))
    assert car.length == pytest.approx(0.24) and car.width == pytest.approx(0.13)


def _maze(seed):
    rng = np.random.default_rng(seed)
    free = np.ones((24, 30), bool)
    for _ in range(5):
        r, c = rng.integers(2, 22), rng.integers(4, 26)
        if rng.random() < 0.5:
            free[r, max(0, c - 5) : c + 5] = False
        else:
            free[max(0, r - 5) : r + 5, c] = False
    free[:7, :9] = True
    free[-7:, -9:] = True
    return free


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_paths_of_an_asymmetric_polygon_are_collision_free_forward_and_reverse(seed):
    """Reverse primitives of an asymmetric footprint sweep other cells than the forward
    ones; every pose of every path keeps the true polygon off every blocked cell."""
    free = _maze(seed)
    car = Vehicle(turning_radius=0.15, reverse=True, footprint=FORKLIFT, headings=16)
    space = car.cspace(free, resolution=0.05)
    start = space.pose((3, 4, 0))
    goal = space.pose((20, 25, 4))
    results = {e: space.plan(start, goal, engine=e) for e in ("exact", "astar", "field")}
    costs = {e: r.cost for e, r in results.items()}
    assert len(set(costs.values())) == 1, costs
    r = results["astar"]
    assert r.reached and r.reverse.any()  # the cheapest path reverses here
    assert np.all(np.hypot(*np.diff(r.poses[:, :2], axis=0).T) <= 0.05 / 2 + 1e-12)
    for pose in r.poses:
        assert polygon_hits(free, place(FORKLIFT, pose), 0.05) == [], pose


def test_a_reversing_forklift_uses_its_own_reverse_sweep():
    """A reverse primitive drives its forward twin's curve facing back: for a rectangle the
    same cells, for the forklift its own (swept from its own poses), and some differ."""
    car = Vehicle(turning_radius=0.2, reverse=True, footprint=FORKLIFT, headings=16)
    space = car.cspace(np.ones((6, 6), bool), resolution=0.05)
    by_key = {}
    for p in space.primitives:
        by_key.setdefault((p.start, p.end, p.dx, p.dy, p.reverse), p)
    differ = 0
    for (s, e, dx, dy, rev), p in by_key.items():
        if rev:
            continue
        back = by_key.get(((s + 8) % 16, (e + 8) % 16, dx, dy, True))
        assert back is not None
        np.testing.assert_array_equal(back.cells, shape_cells(back.poses, _shape(space)))
        differ += not np.array_equal(np.unique(back.cells, axis=0), np.unique(p.cells, axis=0))
    assert differ > 0


def _shape(space):
    return space.vehicle.footprint_shape(space.margin, space.resolution)


@pytest.mark.parametrize(
    ("footprint", "message"),
    [
        ([(0, 0), (1, 0)], "footprint must be 3 to 64"),
        ([(0, 0), (1, 0), (2, 0)], "footprint: the polygon has no area"),
        ([(0, 0), (2, 2), (2, 0), (0, 1)], "footprint: edges 0 and 2 cross"),
        ([(0, 0), (1, 0), (1, 0), (0, 1)], "footprint: vertices 1 and 2 are the same"),
        ([(0, 0), (1, float("nan")), (0, 1)], "footprint: every vertex must be finite"),
        ("abc", "footprint must be"),
        ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], "footprint must be 3 to 64"),
    ],
)
def test_bad_polygons_are_refused_naming_the_footprint(footprint, message):
    with pytest.raises(ValueError, match=f"^{message}"):
        Vehicle(turning_radius=1.0, footprint=footprint)


def test_a_rectangle_and_a_footprint_together_are_refused():
    with pytest.raises(ValueError, match=r"length and width .* or footprint, not both"):
        Vehicle(0.5, 0.3, 1.0, footprint=FORKLIFT)
    with pytest.raises(ValueError, match=r"^length must be a number"):
        Vehicle(turning_radius=1.0)


def test_either_orientation_is_the_same_vehicle():
    a = Vehicle(turning_radius=0.2, footprint=FORKLIFT, headings=16)
    b = Vehicle(turning_radius=0.2, footprint=FORKLIFT[::-1], headings=16)
    np.testing.assert_array_equal(a.outline, b.outline)  # counter-clockwise, as given
    np.testing.assert_array_equal(a.outline, np.array(FORKLIFT))
    free = _maze(0)
    sa = a.cspace(free, resolution=0.05)
    sb = b.cspace(free, resolution=0.05)
    np.testing.assert_array_equal(sa.free, sb.free)


# A trailer seen from its hitch: the outline lies wholly ahead of the pose.
TRAILER = [(0.04, -0.06), (0.2, -0.06), (0.2, 0.06), (0.04, 0.06)]


def test_whether_the_footprint_holds_its_pose():
    assert Vehicle(0.5, 0.3, 1.0).covers_pose
    assert Vehicle(turning_radius=1.0, footprint=FORKLIFT).covers_pose
    assert not Vehicle(turning_radius=1.0, footprint=TRAILER).covers_pose
    edge = [(0.0, -0.1), (0.3, -0.1), (0.3, 0.1), (0.0, 0.1)]  # the pose on an edge
    assert Vehicle(turning_radius=1.0, footprint=edge).covers_pose


def test_the_astar_bound_holds_for_a_footprint_off_its_pose():
    """The pose of a trailer crosses blocked cells (the outline is elsewhere), so the 2-D
    bound must not route it round them: it stays under the cost to go, and A* agrees with
    Dijkstra."""
    free = np.ones((22, 26), bool)
    free[4:18, 12] = False  # a thin wall the pose may pass over, the trailer not
    car = Vehicle(turning_radius=0.15, reverse=True, footprint=TRAILER, headings=16)
    space = car.cspace(free, resolution=0.05)
    goal = space.pose((11, 20, 0))
    cost = space.cost_to_goal(goal)
    flat = space.flat_bound([(11, 20)]) * space.resolution
    reach = np.isfinite(cost)
    assert reach.sum() > 100
    assert np.all(flat[:, :, None].repeat(16, 2)[reach] <= cost[reach] + 1e-12)
    start = space.pose((11, 4, 0))
    a, d = space.plan(start, goal, engine="astar"), space.plan(start, goal, engine="exact")
    assert a.reached and a.cost == d.cost
    for pose in a.poses:
        assert polygon_hits(free, place(TRAILER, pose), 0.05) == [], pose


@pytest.mark.parametrize("footprint", [None, FORKLIFT])
def test_footprint_cells_are_the_cells_the_true_footprint_touches(footprint):
    """``CarSpace.footprint_cells`` (what a session keeps free under its car) against the
    classic polygon-vs-square reference, at random poses off the lattice, near the edges."""
    rng = np.random.default_rng(7)
    h, w, res, origin = 12, 16, 0.05, (0.3, -0.2)
    if footprint is None:
        car = Vehicle(0.24, 0.13, 0.3, headings=16)
    else:
        car = Vehicle(turning_radius=0.3, headings=16, footprint=footprint)
    space = car.cspace(np.ones((h, w), dtype=bool), resolution=res, origin=origin)
    nowhere = np.zeros((h, w), dtype=bool)  # every cell "blocked": the reference lists all
    for _ in range(60):
        pose = (
            origin[0] + rng.uniform(-0.05, w * res + 0.05),
            origin[1] + rng.uniform(-0.05, h * res + 0.05),
            rng.uniform(-7.0, 7.0),
        )
        want = polygon_hits(nowhere, car.footprint(pose), res, origin)
        want = sorted((r, c) for r, c in want if 0 <= r < h and 0 <= c < w)
        assert sorted(map(tuple, space.footprint_cells(pose).tolist())) == want, pose
