"""NeuralField.lta_block_max on the unit-delay fast path keeps the block minima of the
arrival time up to date (core._block_heights) instead of reading every cell: every read,
between any number of ticks and edits, equals the block reduction of the field's LTA."""

import numpy as np
from coresupport import grids, periodic_flags
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import NeuralField
from neurofield.core._block_heights import EditedPlanes, dilate  # private, vs references
from test_repair import apply, edits


def block_max(lta, factor):
    h, w = lta.shape
    out = np.zeros((-(-h // factor), -(-w // factor)))
    for (r, c), v in np.ndenumerate(np.maximum(lta, 0.0)):
        out[r // factor, c // factor] = max(out[r // factor, c // factor], v)
    return out


def check(field, factor):
    np.testing.assert_array_equal(field.lta_block_max(factor), block_max(field.lta, factor))


@settings(max_examples=120, deadline=None)
@given(
    grid=grids(cells=3, max_side=24, max_density=0.4),
    factor=st.integers(1, 7),
    corner_cutting=st.booleans(),
    data=st.data(),
)
def test_block_maxima_follow_ticks_and_edits_read_at_any_gaps(grid, factor, corner_cutting, data):
    free, goal, other, third = grid
    periodic = data.draw(periodic_flags(free.shape))
    field = NeuralField(free, goal, corner_cutting=corner_cutting, periodic=periodic)
    if data.draw(st.booleans()):
        check(field, factor)  # read from tick 0 on, or first mid-wave
    goals = [goal]
    for _ in range(data.draw(st.integers(1, 6))):
        field.run(data.draw(st.integers(0, 12)))
        if data.draw(st.booleans()):
            check(field, factor)
        action = data.draw(st.sampled_from(["paint", "goal", "none"]))
        if action == "paint":
            for mask, blocked in data.draw(edits(free.shape, goals, count=2)):
                free = apply(free, mask, blocked, goals)
                assert field.edit(free=free)
        elif action == "goal":
            goals = data.draw(st.sampled_from([[other], [goal, third], [third]]))
            free = apply(free, np.zeros_like(free), False, goals)
            assert field.edit(free=free, goal=goals)
        if data.draw(st.booleans()):
            check(field, factor)
    field.run(data.draw(st.integers(0, 40)))
    check(field, factor)


def test_two_factors_are_kept_apart_and_a_wall_painted_over_a_block_clears_it():
    free = np.ones((32, 32), dtype=bool)
    field = NeuralField(free, (0, 0))
    field.run(50)  # the wave is over: every block holds LTA
    check(field, 8)
    check(field, 5)
    walled = free.copy()
    walled[8:16, 8:16] = False  # block (1, 1) of factor 8 is all wall now
    assert field.edit(free=walled)
    got = field.lta_block_max(8)
    assert got[1, 1] == 0.0
    np.testing.assert_array_equal(got, block_max(field.lta, 8))
    for _ in range(30):
        field.step()
        check(field, 8)
        check(field, 5)


def test_dilate_grows_by_chebyshev_blocks_and_wraps_on_periodic_axes():
    mask = np.zeros((5, 6), dtype=bool)
    mask[0, 0] = True
    grown = dilate(mask, 1, (False, False))
    assert grown.sum() == 4 and grown[:2, :2].all()
    wrapped = dilate(mask, 1, (True, True))
    assert wrapped.sum() == 9 and wrapped[4, 5] and wrapped[4, 1] and wrapped[1, 5]
    assert dilate(mask, 9, (False, False)).all()
    np.testing.assert_array_equal(dilate(mask, 0, (True, False)), mask)


@settings(max_examples=100, deadline=None)
@given(
    grid=grids(cells=3, max_side=40, max_density=0.4),
    corner_cutting=st.booleans(),
    data=st.data(),
)
def test_frames_after_edits_are_packbits_of_active_read_at_any_gaps(grid, corner_cutting, data):
    # active_packed after an edit repacks only the blocks the edit and the ticks since can
    # have changed; every read equals packing the closed form
    free, goal, other, _ = grid
    periodic = data.draw(periodic_flags(free.shape))
    field = NeuralField(free, goal, corner_cutting=corner_cutting, periodic=periodic)
    field.run(data.draw(st.integers(0, 15)))
    goals = [goal]
    # small blocks too, so that reads miss blocks if the tracking is wrong (the private
    # repacking checked against the closed form: no public knob sets its block size)
    state = field._engine.state
    state._edited_planes = EditedPlanes(state, data.draw(st.sampled_from([3, 32])))
    for _ in range(data.draw(st.integers(1, 5))):
        if data.draw(st.booleans()):
            goals = data.draw(st.sampled_from([[goal], [other], [goal, other]]))
            free = apply(free, np.zeros_like(free), False, goals)
            assert field.edit(free=free, goal=goals)
        else:
            for mask, blocked in data.draw(edits(free.shape, goals, count=2)):
                free = apply(free, mask, blocked, goals)
                assert field.edit(free=free)
        for _ in range(data.draw(st.integers(0, 3))):
            field.run(data.draw(st.integers(0, 40)))
            bits, count = field.active_packed()
            active = field.active
            np.testing.assert_array_equal(bits, np.packbits(active.ravel(), bitorder="little"))
            assert count == np.count_nonzero(active)


def test_frames_on_a_torus_whose_side_is_not_a_multiple_of_the_block_follow_the_seam():
    # found by the hypothesis test above: a 1 x 40 ring in blocks of 3 has a 1-cell block at
    # the seam, which the wave crosses in one tick (a dilation by whole blocks missed it)
    free = np.ones((1, 40), dtype=bool)
    field = NeuralField(free, (0, 1), corner_cutting=False, periodic=(False, True))
    field.run(1)
    state = field._engine.state  # the private repacking, in blocks of 3 (see above)
    state._edited_planes = EditedPlanes(state, 3)
    assert field.edit(free=free, goal=[(0, 1)])
    for ticks in (0, 3, 1, 1, 5):
        field.run(ticks)
        bits, count = field.active_packed()
        active = field.active
        np.testing.assert_array_equal(bits, np.packbits(active.ravel(), bitorder="little"))
        assert count == np.count_nonzero(active)
