"""Reeds-Shepp curves (core.vehicle._reeds_shepp): every word returned drives to its goal, is
no longer than the forward-only Dubins curve, no shorter than the straight line or the
heading change, and the same either way round; exact lengths where geometry gives them."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core.vehicle._dubins import dubins_length
from neurofield.core.vehicle._reeds_shepp import (
    reeds_shepp_end,
    reeds_shepp_length,
    reeds_shepp_shortest,
)

coord = st.floats(-6, 6, allow_nan=False)
angle = st.floats(-4, 4, allow_nan=False)
pose = st.tuples(coord, coord, angle)
radius = st.floats(0.2, 3.0)


def wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)


@settings(max_examples=400, deadline=None)
@given(pose, pose, radius)
def test_the_shortest_word_drives_to_the_goal_with_curvature_one_over_r(p0, p1, r):
    word, lengths = reeds_shepp_shortest(p0, p1, r)
    assert 1 <= len(word) <= 5 and set(word) <= set("LSR")
    assert word.count("S") <= 1
    x, y, th = reeds_shepp_end(p0, word, lengths, r)
    assert x == pytest.approx(p1[0], abs=1e-7)
    assert y == pytest.approx(p1[1], abs=1e-7)
    assert wrap(th - p1[2]) == pytest.approx(0, abs=1e-7)
    assert sum(abs(v) for v in lengths) == pytest.approx(reeds_shepp_length(*p0, *p1, r))
    cusps = sum(1 for a, b in itertools.pairwise(lengths) if a * b < 0 and abs(a) > 1e-9)
    assert cusps <= 2


@settings(max_examples=400, deadline=None)
@given(pose, pose, radius)
def test_the_length_lies_between_the_lower_bounds_and_dubins(p0, p1, r):
    rs = reeds_shepp_length(*p0, *p1, r)
    assert rs <= dubins_length(*p0, *p1, r) + 1e-9  # forward-only curves are Reeds-Shepp too
    assert rs >= math.hypot(p1[0] - p0[0], p1[1] - p0[1]) - 1e-9
    assert rs >= r * abs(wrap(p1[2] - p0[2])) - 1e-9  # each metre turns at most 1 / r


@settings(max_examples=300, deadline=None)
@given(pose, pose, radius)
def test_the_distance_is_symmetric_and_moves_with_the_frame(p0, p1, r):
    rs = reeds_shepp_length(*p0, *p1, r)
    assert reeds_shepp_length(*p1, *p0, r) == pytest.approx(rs, rel=1e-9, abs=1e-9)
    # the same problem turned by a quarter and shifted
    turn = lambda p: (-p[1] + 2.0, p[0] - 1.0, p[2] + math.pi / 2)  # noqa: E731
    assert reeds_shepp_length(*turn(p0), *turn(p1), r) == pytest.approx(rs, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize(
    ("goal", "want", "word"),
    [
        ((3.0, 0.0, 0.0), 3.0, "S"),  # straight ahead
        ((-2.5, 0.0, 0.0), 2.5, "S"),  # straight back
        ((math.sin(1.0), 1 - math.cos(1.0), 1.0), 1.0, "L"),  # one radian of a left arc
        ((-math.sin(0.7), 1 - math.cos(0.7), -0.7), 0.7, "L"),  # a left arc driven backwards
    ],
)
def test_exact_lengths_where_the_geometry_is_plain(goal, want, word):
    w, lengths = reeds_shepp_shortest((0.0, 0.0, 0.0), goal, 1.0)
    assert reeds_shepp_length(0.0, 0.0, 0.0, *goal, 1.0) == pytest.approx(want, abs=1e-9)
    kept = "".join(c for c, v in zip(w, lengths, strict=True) if abs(v) > 1e-9)
    assert kept == word


def test_a_parallel_shift_sideways_needs_reversing_cheaper_than_going_round():
    # one metre to the left, same heading, radius 1: forward only (Dubins) must loop
    rs = reeds_shepp_length(0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0)
    assert rs < dubins_length(0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0) - 1.0
    _word, lengths = reeds_shepp_shortest((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 1.0)
    assert any(v < 0 for v in lengths) and any(v > 0 for v in lengths)


def test_a_bad_radius_is_named():
    with pytest.raises(ValueError, match="r: a positive"):
        reeds_shepp_shortest((0, 0, 0), (1, 1, 0), 0.0)
