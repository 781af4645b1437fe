"""The heading lattice's motion primitives and configuration space (core.vehicle)."""

from __future__ import annotations

import doctest
import importlib
import math

import numpy as np
import pytest
from neurofield.core.vehicle import Vehicle, control_set
from vehiclesupport import drive, footprint_hits, wrap

CASES = [
    # (length, width, turning_radius, headings, resolution)
    (0.5, 0.3, 1.0, 72, 0.05),
    (0.1, 0.06, 0.15, 16, 0.05),
    (2.0, 1.0, 3.0, 32, 0.25),
]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"{c[3]}headings-r{c[2] / c[4]:g}")
def space(request):
    length, width, radius, headings, res = request.param
    car = Vehicle(length, width, radius, reverse=True, headings=headings)
    return car.cspace(np.ones((6, 6), bool), resolution=res)


def test_every_primitive_ends_on_its_lattice_state_as_its_arc_geometry_says(space):
    r = space.vehicle.turning_radius / space.resolution
    width = space.bin_width
    for p in space.primitives:
        th0 = p.start * width + (math.pi if p.reverse else 0.0)
        x, y, th = drive((0.0, 0.0, th0), p.word, p.params, r)
        assert (x, y) == pytest.approx((p.dx, p.dy), abs=1e-9)
        assert wrap(th - (p.end * width + (math.pi if p.reverse else 0.0))) == pytest.approx(
            0, abs=1e-9
        )
        assert p.length == pytest.approx(sum(p.params) * r, rel=1e-12)
        # the samples run from the start state to the end state
        assert p.poses[0, :2].tolist() == [0.0, 0.0]
        assert p.poses[-1, :2].tolist() == pytest.approx([p.dx, p.dy], abs=1e-12)
        assert wrap(p.poses[0, 2] - p.start * width) == pytest.approx(0, abs=1e-9)
        assert wrap(p.poses[-1, 2] - p.end * width) == pytest.approx(0, abs=1e-9)


def test_curvature_never_exceeds_one_over_the_turning_radius(space):
    r = space.vehicle.turning_radius / space.resolution
    for p in space.primitives:
        steps = np.hypot(*np.diff(p.poses[:, :2], axis=0).T)
        turns = np.abs(wrap(np.diff(p.poses[:, 2])))
        assert np.all(steps <= 0.25 + 1e-9)
        # on an arc of radius r the heading turns by arc / r and the chord is 2 r sin(.)
        arc = np.where(turns > 0, 2 * r * np.arcsin(np.minimum(1, steps / (2 * r))), steps)
        assert np.all(turns <= arc / r + 1e-9)
        # Menger curvature of three consecutive samples
        a, b, c = p.poses[:-2, :2], p.poses[1:-1, :2], p.poses[2:, :2]
        u, v = b - a, c - b
        cross = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
        sides = np.hypot(*(b - a).T) * np.hypot(*(c - b).T) * np.hypot(*(c - a).T)
        with np.errstate(invalid="ignore", divide="ignore"):
            k = np.where(sides > 0, 2 * cross / sides, 0.0)
        assert np.all(k <= 1 / r * (1 + 1e-6))
        assert sum(steps) == pytest.approx(p.length, rel=2e-3)


def test_the_set_is_symmetric_under_quarter_turns_and_the_diagonal_mirror(space):
    bins = space.vehicle.headings
    q = bins // 4
    key = {(p.start, p.end, p.dx, p.dy, p.reverse): p.length for p in space.primitives}
    assert len(key) == len(space.primitives)
    for (s, e, dx, dy, rev), length in key.items():
        turned = ((s + q) % bins, (e + q) % bins, -dy, dx, rev)
        mirrored = ((q - s) % bins, (q - e) % bins, dy, dx, rev)
        assert key[turned] == pytest.approx(length, rel=1e-12)
        assert key[mirrored] == pytest.approx(length, rel=1e-12)


def test_every_bin_has_the_whole_control_set_forward_and_reverse(space):
    bins = space.vehicle.headings
    for b in range(bins):
        for rev in (False, True):
            turns = sorted(
                (p.end - p.start + bins // 2) % bins - bins // 2
                for p in space.primitives
                if p.start == b and p.reverse == rev
            )
            assert turns == sorted(control_set(bins))


def test_reverse_primitives_trace_the_forward_curves_facing_back(space):
    bins = space.vehicle.headings
    fwd = {(p.start, p.end, p.dx, p.dy): p for p in space.primitives if not p.reverse}
    for p in space.primitives:
        if not p.reverse:
            continue
        f = fwd[((p.start + bins // 2) % bins, (p.end + bins // 2) % bins, p.dx, p.dy)]
        assert np.array_equal(p.poses[:, :2], f.poses[:, :2])
        assert np.allclose(wrap(p.poses[:, 2] - f.poses[:, 2] + np.pi), 0)
        assert p.length == f.length


def test_swept_cells_hold_every_cell_the_true_footprint_touches_along_the_curve(space):
    """An exact polygon test at the samples and halfway between them (re-driven)."""
    v = space.vehicle
    res = space.resolution
    r = v.turning_radius / res
    for p in space.primitives[:: max(1, len(space.primitives) // 40)]:
        cells = {(int(-cy), int(cx)) for cx, cy in p.cells}  # (d_row, d_col)
        th0 = p.poses[0, 2] + (math.pi if p.reverse else 0.0)  # the curve is driven forward
        poses = [tuple(q) for q in p.poses]
        # poses between samples, from the curve's definition
        total = p.length
        for s in np.linspace(0, total, 2 * len(p.poses) + 1):
            left, pose = s, (0.0, 0.0, th0)
            for letter, u in zip(p.word, p.params, strict=True):
                seg = min(left, u * r)
                pose = drive(pose, letter, (seg / r,), r)
                left -= seg
            poses.append(pose)
        # an empty block of cells around the start: every cell the footprint touches is a hit
        span = int(max(abs(p.dx), abs(p.dy)) + v.length / res + 4)
        n = 2 * span + 1
        blocked = np.zeros((n, n), bool)
        for x, y, th in poses:  # (the rectangle is the same facing either way)
            pose_m = ((x + span + 0.5) * res, (y + span + 0.5) * res, th)
            for row, col in footprint_hits(blocked, pose_m, v.length, v.width, res):
                assert (row - span, col - span) in cells, (p.start, p.end, p.dx, p.dy)


def test_free_states_are_the_grown_footprint_against_every_blocked_cell():
    rng = np.random.default_rng(3)
    free = rng.random((9, 11)) > 0.15
    car = Vehicle(0.12, 0.07, 0.2, headings=16)
    space = car.cspace(free, resolution=0.05, origin=(1.0, -2.0))
    grow = space.margin
    for row in range(9):
        for col in range(11):
            for b in range(16):
                pose = space.pose((row, col, b))
                hits = footprint_hits(
                    free, pose, car.length + 2 * grow, car.width + 2 * grow, 0.05, (1.0, -2.0)
                )
                assert space.free[row, col, b] == (not hits), (row, col, b, hits)
    assert not space.free.flags.writeable


def test_the_margin_is_what_the_sampling_needs():
    car = Vehicle(0.5, 0.3, 1.0)
    space = car.cspace(np.ones((4, 4), bool), resolution=0.05)
    rho = math.hypot(0.25, 0.15)
    assert space.margin == pytest.approx(0.05 / 8 * (1 + rho / 1.0))


def test_straight_moves_follow_short_grid_vectors_where_they_exist():
    car = Vehicle(0.5, 0.3, 1.0, headings=72)
    space = car.cspace(np.ones((4, 4), bool), resolution=0.05)
    straight = {p.start: (p.dx, p.dy) for p in space.primitives if p.start == p.end}
    assert straight[0] == (1, 0)
    assert straight[9] == (1, 1)  # 45 degrees
    assert straight[18] == (0, 1)
    # 5 degrees has no short grid vector: a gentle S-curve to a point near the ray
    dx, dy = straight[1]
    assert abs(math.degrees(math.atan2(dy, dx)) - 5) < 2.5


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(length=0), "length"),
        (dict(width=-1), "width"),
        (dict(turning_radius=float("nan")), "turning_radius"),
        (dict(reverse="yes"), "reverse"),
        (dict(headings=30), "headings"),
        (dict(headings=4), "headings"),
        (dict(reverse_penalty=0.5), "reverse_penalty"),
        (dict(direction_change_penalty=-1), "direction_change_penalty"),
    ],
)
def test_vehicle_refuses_bad_arguments_naming_them(kwargs, name):
    args = dict(length=0.5, width=0.3, turning_radius=1.0) | kwargs
    with pytest.raises(ValueError, match=f"^{name}"):
        Vehicle(**args)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(free=np.ones((3, 3))), "free"),
        (dict(free=np.ones(3, bool)), "free"),
        (dict(resolution=0), "resolution"),
        (dict(origin=(0, "a")), "origin"),
        (dict(origin=(0, 0, 0.3)), "origin"),
        (dict(ticks_per_cell=0), "ticks_per_cell"),
        (dict(resolution=0.001), "turning_radius"),
    ],
)
def test_cspace_refuses_bad_arguments_naming_them(kwargs, name):
    args = dict(free=np.ones((3, 3), bool), resolution=0.05) | kwargs
    with pytest.raises(ValueError, match=f"^{name}"):
        Vehicle(0.5, 0.3, 1.0).cspace(**args)


@pytest.mark.parametrize(
    "module",
    [
        "neurofield.core.vehicle._vehicle",
        "neurofield.core.vehicle._primitives",
        "neurofield.core.vehicle._path",
    ],
)
def test_docstring_examples_hold(module):
    result = doctest.testmod(importlib.import_module(module))
    assert result.failed == 0
