"""neurofield.core.cspace: forward kinematics, the C-space rule against independent checks, planning
across the seam, enclosed goals and joint limits."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from neurofield.core import plan
from neurofield.core.cspace import PlanarArm, grid_rectangles

TWO_PI = 2 * math.pi


# -- independent geometry (not the module's formulas) ----------------------------------------
def segment_meets_disc(a, b, centre, r) -> bool:
    """Whether segment a-b has a point strictly closer than r to centre: the roots of
    |a + t (b - a) - centre|^2 = r^2 and the endpoints."""
    a, b, c = (np.asarray(v, dtype=float) for v in (a, b, centre))
    if np.hypot(*(a - c)) < r or np.hypot(*(b - c)) < r:
        return True
    d, f = b - a, a - c
    qa, qb, qc = d @ d, 2 * (f @ d), f @ f - r * r
    disc = qb * qb - 4 * qa * qc
    if qa == 0 or disc <= 0:
        return False
    t1 = (-qb - math.sqrt(disc)) / (2 * qa)
    t2 = (-qb + math.sqrt(disc)) / (2 * qa)
    return t1 < 1 and t2 > 0  # the open chord overlaps [0, 1]


def inside_by_winding(p, poly) -> bool:
    """Point in polygon by the winding angle (sums to +-2 pi inside)."""
    total = 0.0
    for k in range(len(poly)):
        u = np.asarray(poly[k - 1], dtype=float) - p
        v = np.asarray(poly[k], dtype=float) - p
        total += math.atan2(u[0] * v[1] - u[1] * v[0], u @ v)
    return abs(total) > math.pi


def segments_intersect(a, b, c, d) -> bool:
    """Solve a + s (b - a) = c + t (d - c) for s, t in [0, 1]."""
    m = np.array([b - a, c - d]).T
    if abs(np.linalg.det(m)) < 1e-15:
        return False
    s, t = np.linalg.solve(m, c - a)
    return 0 <= s <= 1 and 0 <= t <= 1


def segment_meets_polygon(a, b, poly) -> bool:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if inside_by_winding(a, poly) or inside_by_winding(b, poly):
        return True
    return any(
        segments_intersect(a, b, np.asarray(poly[k - 1], float), np.asarray(poly[k], float))
        for k in range(len(poly))
    )


def pose_points(lengths, q):
    """Forward kinematics by hand: a loop adding each link."""
    x = y = theta = 0.0
    out = [(0.0, 0.0)]
    for length, angle in zip(lengths, q, strict=True):
        theta += angle
        x += length * math.cos(theta)
        y += length * math.sin(theta)
        out.append((x, y))
    return np.array(out)


def collides(lengths, q, circles=(), polygons=(), thickness=0.0) -> bool:
    pts = pose_points(lengths, q)
    for a, b in itertools.pairwise(pts):
        if any(segment_meets_disc(a, b, (x, y), r + thickness / 2) for x, y, r in circles):
            return True
        if any(segment_meets_polygon(a, b, np.asarray(p, float)) for p in polygons):
            return True
    return False


def clearance(lengths, q, circles, thickness=0.0) -> list[float]:
    """Per link: the smallest distance to a circle's rim minus half the thickness, found by
    dense sampling along the link (independent of any closed form)."""
    pts = pose_points(lengths, q)
    t = np.linspace(0, 1, 2001)[:, None]
    out = []
    for a, b in itertools.pairwise(pts):
        along = a + t * (b - a)
        d = min(np.hypot(*(along - (x, y)).T).min() - r for x, y, r in circles)
        out.append(d - thickness / 2)
    return out


def sweep_bound(lengths, q, delta) -> list[float]:
    """The documented eps_i at pose q: 2 sin(delta/4) * the larger end sum of distances."""
    pts = pose_points(lengths, q)
    out = []
    for i in range(len(lengths)):
        ends = [sum(np.hypot(*(pts[e] - pts[j])) for j in range(i + 1)) for e in (i, i + 1)]
        out.append(2 * math.sin(delta / 4) * max(ends))
    return out


def random_scene(rng, n_circles=6, n_polys=2, spread=2.0):
    """Random circles and pentagons, none over the base (that would block every pose)."""

    def centre():
        while True:
            c = rng.uniform(-spread, spread, 2)
            if np.hypot(*c) > 0.9:
                return c

    circles = np.array([[*centre(), rng.uniform(0.05, 0.35)] for _ in range(n_circles)])
    polys = []
    for _ in range(n_polys):
        middle = centre()
        angles = np.sort(rng.uniform(0, TWO_PI, 5))
        polys.append(middle + rng.uniform(0.1, 0.4) * np.c_[np.cos(angles), np.sin(angles)])
    return circles, polys


# -- forward kinematics ----------------------------------------------------------------------
def test_points_on_hand_computed_poses():
    arm = PlanarArm([1.0, 0.8])
    np.testing.assert_allclose(arm.points([0, 0]), [[0, 0], [1, 0], [1.8, 0]], atol=1e-15)
    np.testing.assert_allclose(
        arm.points([math.pi / 2, -math.pi / 2]), [[0, 0], [0, 1], [0.8, 1]], atol=1e-15
    )
    np.testing.assert_allclose(
        arm.points([math.pi, math.pi]), [[0, 0], [-1, 0], [-0.2, 0]], atol=1e-15
    )
    arm3 = PlanarArm([1, 1, 1])
    np.testing.assert_allclose(
        arm3.points([math.pi / 2] * 3), [[0, 0], [0, 1], [-1, 1], [-1, 0]], atol=1e-15
    )
    batch = arm.points([[0, 0], [math.pi / 2, -math.pi / 2]])
    assert batch.shape == (2, 3, 2)
    np.testing.assert_allclose(batch[1], [[0, 0], [0, 1], [0.8, 1]], atol=1e-15)
    np.testing.assert_allclose(arm.tip([math.pi / 2, 0]), [0, 1.8], atol=1e-15)


# -- the C-space rule ------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("lengths", "resolution", "thickness", "limits"),
    [
        ([1.0], 50, 0.0, None),
        ([1.0, 0.8], 48, 0.0, None),
        ([1.0, 0.8], 37, 0.12, [(-1.0, 2.5), None]),
        ([0.9, 0.7, 0.5], 16, 0.05, None),
    ],
)
def test_compiled_kernel_equals_the_numpy_reference(lengths, resolution, thickness, limits):
    for seed in range(3):
        circles, polys = random_scene(np.random.default_rng(seed))
        arm = PlanarArm(lengths, limits, thickness=thickness)
        fast = arm.cspace(circles=circles, polygons=polys, resolution=resolution)
        ref = arm.cspace(
            circles=circles, polygons=polys, resolution=resolution, implementation="reference"
        )
        assert fast.free.shape == (resolution,) * len(lengths)
        np.testing.assert_array_equal(fast.free, ref.free)
        assert 0 < fast.free.sum() < fast.free.size  # a real mix of free and blocked


def test_free_cell_centre_poses_never_collide():
    rng = np.random.default_rng(1)
    circles, polys = random_scene(rng)
    arm = PlanarArm([1.0, 0.8], thickness=0.1)
    cs = arm.cspace(circles=circles, polygons=polys, resolution=40)
    free_cells = np.argwhere(cs.free)
    assert len(free_cells) > 200
    for cell in free_cells:
        assert not collides(arm.link_lengths, cs.angles(cell), circles, polys, 0.1), cell


def test_every_sampled_pose_of_a_free_cell_is_collision_free():
    """The sweep bound covers the whole cell, corners included, not only its centre."""
    rng = np.random.default_rng(2)
    circles, polys = random_scene(rng, n_circles=8)
    lengths = [1.0, 0.8, 0.5]
    arm = PlanarArm(lengths, thickness=0.05)
    cs = arm.cspace(circles=circles, polygons=polys, resolution=14)
    free_cells = np.argwhere(cs.free)
    # cells next to a blocked one are where a too small bound would show
    edge = [c for c in free_cells if not cs.free[tuple((c + np.array([1, 0, 0])) % 14)]]
    assert len(edge) > 20
    corners = np.array(np.meshgrid(*[(-0.5, 0.5)] * 3)).reshape(3, -1).T
    for cell in edge[:60]:
        centre = cs.angles(cell)
        offsets = np.r_[corners, rng.uniform(-0.5, 0.5, (20, 3))] * cs.delta
        for q in centre + offsets:
            assert not collides(lengths, q, circles, polys, 0.05), (cell, q)


def test_blocked_cells_come_within_the_sweep_bound_of_an_obstacle():
    rng = np.random.default_rng(3)
    circles, _ = random_scene(rng, n_polys=0)
    lengths = [1.0, 0.8]
    arm = PlanarArm(lengths, thickness=0.08)
    cs = arm.cspace(circles=circles, resolution=45)
    blocked = np.argwhere(~cs.free)
    assert len(blocked) > 100
    for cell in blocked[rng.choice(len(blocked), 150, replace=False)]:
        q = cs.angles(cell)
        gaps = clearance(lengths, q, circles, 0.08)
        bounds = sweep_bound(lengths, q, cs.delta)
        # the nearest link comes within its bound of a circle (sampling along the link finds
        # the distance to 1/2000 of a link: allow that much)
        assert min(g - e for g, e in zip(gaps, bounds, strict=True)) <= 1e-3, cell


def test_occupancy_grid_is_its_blocked_runs_as_rectangles():
    free = np.ones((6, 8), dtype=bool)
    free[1, 2:5] = False
    free[4, 6] = False
    rects = grid_rectangles(free, (0.0, 2.0, 0.5, 2.0))
    assert len(rects) == 2
    np.testing.assert_allclose(rects[0], [[0.5, 1.5], [1.25, 1.5], [1.25, 1.75], [0.5, 1.75]])
    arm = PlanarArm([1.0, 0.8])
    by_grid = arm.cspace(grid=free, extent=(0.0, 2.0, 0.5, 2.0), resolution=60)
    by_polys = arm.cspace(polygons=rects, resolution=60)
    np.testing.assert_array_equal(by_grid.free, by_polys.free)
    assert not by_grid.free.all()


# -- planning on the torus -------------------------------------------------------------------
def test_shortest_path_crosses_the_seam_and_beats_every_non_wrapping_path():
    arm = PlanarArm([1.0, 0.8])
    # a post beside the arm at angle pi/2: going from q0 = 0.4 to q0 = -0.4 the short way is
    # through q0 = 0 (the seam of the grid); the other way round passes the post
    cs = arm.cspace(circles=[(0.0, 1.3, 0.25)], resolution=90)
    start, goal = [0.4, 0.3], [TWO_PI - 0.4, 0.3]
    wrapped = cs.plan(start, goal)
    assert wrapped.reached
    steps = np.abs(np.diff(wrapped.cells[:, 0]))
    assert (steps == cs.resolution - 1).any()  # one step crosses from cell 0 to cell 89
    s, g = cs.cell(start), cs.cell(goal)
    flat = plan(cs.free, s, g, periodic=False)
    assert flat.reached
    assert wrapped.cost < flat.cost
    # the joint path is continuous and ends at the goal one turn down: -0.4 rad
    assert np.abs(np.diff(wrapped.angles, axis=0)).max() <= cs.delta + 1e-12
    np.testing.assert_allclose(wrapped.angles[0], start)
    np.testing.assert_allclose(wrapped.angles[-1], [-0.4, 0.3])
    np.testing.assert_allclose(wrapped.tip, arm.tip(wrapped.angles))


def test_moving_linearly_between_path_poses_never_collides():
    rng = np.random.default_rng(4)
    circles, polys = random_scene(rng, n_circles=8, spread=1.6)
    lengths = [1.0, 0.8]
    arm = PlanarArm(lengths, thickness=0.05)
    cs = arm.cspace(circles=circles, polygons=polys, resolution=60)
    free = np.argwhere(cs.free)
    found = 0
    for k in range(40):
        a, b = free[rng.choice(len(free), 2, replace=False)]
        start = cs.angles(a) + rng.uniform(-0.49, 0.49, 2) * cs.delta
        goal = cs.angles(b) + rng.uniform(-0.49, 0.49, 2) * cs.delta
        path = cs.plan(start, goal, metric="octile")
        if not path.reached:
            continue
        found += 1
        for p, q in zip(path.angles[:-1], path.angles[1:], strict=True):
            for t in np.linspace(0, 1, 9):
                assert not collides(lengths, p + t * (q - p), circles, polys, 0.05), (k, p, q)
        if found >= 8:
            break
    assert found >= 8


def test_an_enclosed_goal_pose_is_not_reached():
    arm = PlanarArm([1.0, 0.8])
    # two posts either side of the first link at q0 = pi/2 trap it: a goal with q0 = pi/2
    # cannot be reached from q0 = 3 pi/2 however the elbow turns
    posts = [(0.5 * math.cos(a), 0.5 * math.sin(a), 0.08) for a in (1.2, math.pi - 1.2)]
    cs = arm.cspace(circles=posts, resolution=72)
    out = cs.plan([3 * math.pi / 2, 0.0], [math.pi / 2, 0.0])
    assert out.reached is False
    assert out.result.reason == "goal is not reachable from start"
    assert out.cells.tolist() == [list(cs.cell([3 * math.pi / 2, 0.0]))]
    np.testing.assert_allclose(out.angles[0], [3 * math.pi / 2, 0.0])


def test_pose_in_collision_is_refused_naming_start():
    arm = PlanarArm([1.0, 0.8])
    cs = arm.cspace(circles=[(1.0, 0.0, 0.2)], resolution=36)
    with pytest.raises(ValueError, match=r"^start: the pose collides"):
        cs.plan([0.0, 0.0], [math.pi, 0.0])
    with pytest.raises(ValueError, match=r"^goal: the pose clears the obstacles by only"):
        cs.plan([math.pi, 0.0], [0.32, 0.0])


# -- joint limits ----------------------------------------------------------------------------
def test_limited_joint_is_not_periodic_and_blocks_cells_past_its_limits():
    arm = PlanarArm([1.0, 0.8], joint_limits=[(-1.0, 1.0), None])
    cs = arm.cspace(resolution=36)
    assert cs.periodic == (False, True)
    assert cs.origins == (-1.0, 0.0)
    delta = TWO_PI / 36
    inside = int(2.0 // delta)  # cells wholly within [-1, 1]
    assert cs.free[:inside].all() and not cs.free[inside:].any()
    np.testing.assert_allclose(cs.angles((0, 0)), [-1.0 + delta / 2, delta / 2])
    assert cs.cell([-0.99, 0.0]) == (0, 0)
    assert cs.cell([0.0, TWO_PI + 0.01]) == (int(1.0 // delta), 0)
    with pytest.raises(ValueError, match=r"q\[0\] = 1.5 rad is outside joint 0's limits"):
        cs.cell([1.5, 0.0])


def test_limits_force_the_long_way_round():
    # without limits 2.5 -> -2.5 is 1.28 rad through pi; limits [-3, 3] shut that door
    free_arm = PlanarArm([1.0])
    limited = PlanarArm([1.0], joint_limits=[(-3.0, 3.0)])
    short = free_arm.cspace(resolution=120).plan([2.5], [-2.5])
    long = limited.cspace(resolution=120).plan([2.5], [-2.5])
    assert short.reached and long.reached
    assert abs(short.angles[-1, 0] - short.angles[0, 0]) == pytest.approx(TWO_PI - 5.0)
    assert long.angles[-1, 0] == pytest.approx(-2.5)
    assert long.angles[:, 0].min() >= -3.0 and long.angles[:, 0].max() <= 3.0
    assert long.cost > 3 * short.cost


# -- bad input -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"link_lengths": [1.0, -0.5]}, r"link_lengths\[1\] must be a finite length > 0"),
        ({"link_lengths": []}, "link_lengths must be a non-empty sequence"),
        ({"link_lengths": [1.0], "thickness": -1}, "thickness must be a finite number >= 0"),
        ({"link_lengths": [1.0], "joint_limits": [(1.0, 0.0)]}, r"joint_limits\[0\] must be"),
        ({"link_lengths": [1.0], "joint_limits": [None, None]}, "joint_limits must be None or"),
    ],
)
def test_bad_arms_are_refused_naming_the_argument(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PlanarArm(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"resolution": 2}, "resolution must be >= 3"),
        ({"resolution": 9.5}, "resolution must be an integer"),
        ({"circles": [(0, 0, -1)]}, r"circles\[0\] has a negative radius"),
        ({"circles": [(0, 0)]}, r"circles must be a sequence of \(x, y, r\)"),
        ({"polygons": [[(0, 0), (1, 0)]]}, r"polygons\[0\] must be at least 3"),
        ({"extent": (0, 1, 0, 1)}, "extent: given without a grid"),
        ({"grid": np.ones((2, 2), bool)}, "extent: an occupancy grid needs its extent"),
        ({"implementation": "gpu"}, "implementation must be one of"),
    ],
)
def test_bad_cspace_arguments_are_refused_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PlanarArm([1.0, 0.8]).cspace(**kwargs)


@pytest.mark.parametrize(
    "name", ["neurofield.core.cspace._arm", "neurofield.core.cspace._obstacles"]
)
def test_docstring_examples_hold(name):
    import doctest
    import importlib

    result = doctest.testmod(
        importlib.import_module(name), optionflags=doctest.NORMALIZE_WHITESPACE
    )
    assert result.attempted > 0 and result.failed == 0
