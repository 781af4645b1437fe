"""The scene's geometry, pure numpy (server/scene/_surface.py): blocks, layout, rays."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.server import wire
from neurofield.server.scene import _surface


def test_display_factor_keeps_the_longest_side_within_the_limit():
    assert _surface.display_factor((100, 100)) == 1
    assert _surface.display_factor((128, 3)) == 1
    assert _surface.display_factor((129, 3)) == 2
    assert _surface.display_factor((4096, 4096)) == 32
    assert _surface.display_factor((10, 10), max_side=3) == 4
    with pytest.raises(ValueError, match="max_side"):
        _surface.display_factor((10, 10), max_side=0)


def test_blocks_reduce_obstacles_by_majority_lta_by_max_activity_by_any():
    free = np.array([[1, 0, 0, 1, 1], [1, 0, 1, 1, 0], [0, 0, 1, 1, 1]], dtype=bool)
    np.testing.assert_array_equal(
        _surface.block_obstacle(free, 2),
        # block (0,0): 2 of 4 blocked; (0,1): 1 of 4; (0,2): 1 of 2; (1,*): 2/2, 0/2, 0/1
        [[True, False, True], [True, False, False]],
    )
    lta = np.arange(15, dtype=float).reshape(3, 5)
    np.testing.assert_array_equal(
        _surface.block_lta(lta, free, 2), [[5.0, 8.0, 4.0], [0.0, 13.0, 14.0]]
    )
    active = np.zeros((3, 5), dtype=bool)
    active[2, 4] = True
    np.testing.assert_array_equal(
        _surface.block_any(active, 2), [[False, False, False], [False, False, True]]
    )


def test_layout_puts_row_zero_at_the_far_edge_and_maps_points_back_to_cells():
    layout = _surface.Layout.for_shape((7, 5))
    assert layout.cell_xy((0, 0)) == (0.5, 6.5)
    assert layout.cell_xy((6, 4)) == (4.5, 0.5)
    for r in range(7):
        for c in range(5):
            assert layout.cell_at(*layout.cell_xy((r, c))) == (r, c)
    assert layout.cell_at(-0.1, 3.0) is None
    assert layout.cell_at(2.0, 7.01) is None
    big = _surface.Layout.for_shape((300, 130), max_side=128)
    assert big.factor == 3 and big.display_shape == (100, 44)
    centres, sizes = big.block_centres(), big.block_sizes()
    assert centres.shape == (4400, 2) and sizes.shape == (4400, 2)
    np.testing.assert_array_equal(centres[0], [1.5, 298.5])
    np.testing.assert_array_equal(sizes[43], [1.0, 3.0])  # the last column holds 130 - 129
    np.testing.assert_array_equal(centres[43], [129.5, 298.5])


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 12),
    st.integers(1, 12),
    st.integers(0, 143),
    st.floats(0.0, 20.0),
    st.floats(-0.45, 0.45),
    st.floats(-0.45, 0.45),
)
def test_a_ray_straight_down_hits_the_cell_below(h, w, k, top, dx, dy):
    layout = _surface.Layout.for_shape((h, w))
    cell = (k % h, (k // h) % w)
    tops = np.full(layout.display_shape, top)
    x, y = layout.cell_xy(cell)
    assert _surface.ray_to_cell(layout, tops, (x + dx, y + dy, 50.0), (0, 0, -1)) == cell


def test_a_slanted_ray_hits_the_side_of_a_tall_block_before_the_ground():
    layout = _surface.Layout.for_shape((1, 10))
    tops = np.zeros((1, 10))
    tops[0, 6] = 5.0
    # From the left, 2 units up, going right and slightly down: the wall at col 6 stops it.
    assert _surface.ray_to_cell(layout, tops, (0.5, 0.5, 2.0), (1.0, 0.0, -0.05)) == (0, 6)
    tops[0, 6] = 0.0
    assert _surface.ray_to_cell(layout, tops, (0.5, 0.5, 2.0), (1.0, 0.0, -0.05)) is None
    assert _surface.ray_to_cell(layout, tops, (0.5, 0.5, 2.0), (1.0, 0.0, -0.4)) == (0, 5)
    assert _surface.ray_to_cell(layout, tops, (0.5, 0.5, 2.0), (0.0, 0.0, 0.0)) is None
    assert _surface.ray_to_cell(layout, tops, (-5.0, 0.5, 2.0), (-1.0, 0.0, -1.0)) is None


@settings(max_examples=80, deadline=None)
@given(
    st.tuples(st.integers(-20, 20), st.integers(-20, 20)),
    st.tuples(st.integers(-20, 20), st.integers(-20, 20)),
)
def test_segment_cells_is_an_8_connected_line_from_a_to_b(a, b):
    cells = _surface.segment_cells(a, b)
    assert cells[0] == a and cells[-1] == b
    assert len(cells) == max(abs(a[0] - b[0]), abs(a[1] - b[1])) + 1
    for p, q in itertools.pairwise(cells):
        assert max(abs(p[0] - q[0]), abs(p[1] - q[1])) == 1


def test_box_colours_ramp_by_height_with_front_active_and_obstacles_on_top():
    lta = np.array([[0.0, 5.0, 10.0, 10.0]])
    obstacle = np.array([[False, False, False, True]])
    active = np.array([[False, True, False, False]])
    front = np.array([[False, False, True, False]])
    rgb = _surface.box_colours(lta, obstacle, active, front)
    assert rgb.dtype == np.uint8 and rgb.shape == (4, 3)
    ramp = _surface.height_colours(lta)
    np.testing.assert_array_equal(ramp[0], [48, 62, 150])  # the lowest colour
    np.testing.assert_array_equal(ramp[2], [220, 60, 40])  # the highest
    lightened = np.floor(ramp[1] * (1 - _surface.ACTIVE_LIGHTEN) + 255 * _surface.ACTIVE_LIGHTEN)
    np.testing.assert_array_equal(rgb[1], lightened)
    np.testing.assert_array_equal(rgb[2], _surface.FRONT_RGB)
    np.testing.assert_array_equal(rgb[3], _surface.OBSTACLE_RGB)
    np.testing.assert_array_equal(rgb[0], ramp[0])


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 70),
    st.one_of(st.integers(1, 40), st.integers(1, 9).map(lambda k: 8 * k)),
    st.sampled_from([1, 2, 3, 5, 7, 8, 16, 24]),
    st.integers(0, 2**32 - 1),
    st.sampled_from([0.002, 0.3]),
)
def test_frame_blocks_equal_the_blocks_of_the_decoded_frame(h, w, factor, seed, density):
    # widths and factors that are multiples of 8 take the packed-bytes path
    active = np.random.default_rng(seed).random((h, w)) < density
    frame = wire.encode_frame(17, active)
    _, decoded = wire.decode_frame(frame)
    shape, blocks = _surface.frame_blocks(frame, factor)
    assert shape == (h, w)
    expected = np.zeros((-(-h // factor), -(-w // factor)), dtype=bool)
    for r, c in np.argwhere(decoded):
        expected[r // factor, c // factor] = True
    np.testing.assert_array_equal(blocks, expected)
    np.testing.assert_array_equal(_surface.block_any(active, factor), expected)
