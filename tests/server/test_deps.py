"""The server's fast grid parser agrees with the reference ``core.maps.parse_rows``."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.maps import parse_rows
from server.deps import grid_to_free, rows_to_free
from server.schemas import Grid
from server.settings import Settings


@st.composite
def row_lists(draw):
    h = draw(st.integers(1, 12))
    w = draw(st.integers(1, 12))
    alphabet = draw(st.sampled_from([".#@", ".#@x", ".#é", ".#\x00"]))
    rows = [draw(st.text(alphabet, min_size=w, max_size=w)) for _ in range(h)]
    if draw(st.booleans()):  # sometimes ragged
        i = draw(st.integers(0, h - 1))
        rows[i] = rows[i] + draw(st.text(".#", min_size=1, max_size=3))
    return rows


@settings(max_examples=300, deadline=None)
@given(row_lists())
def test_fast_path_equals_parse_rows_or_defers_to_it(rows):
    try:
        expected = parse_rows(rows)
    except ValueError:
        expected = None
    fast = rows_to_free(rows)
    if expected is None:
        assert fast is None
    else:
        assert fast is not None and fast.dtype == bool
        np.testing.assert_array_equal(fast, expected)


@pytest.mark.parametrize(
    ("rows", "detail"),
    [
        (["..", "."], "grid.rows: row 1 has 1 cells, row 0 has 2"),
        (["..", ".é"], "grid.rows: row 1, column 1: unknown character 'é'"),
        (["..", "x."], "grid.rows: row 1, column 0: unknown character 'x'"),
    ],
)
def test_bad_rows_get_the_reference_message(rows, detail):
    with pytest.raises(ValueError) as info:
        grid_to_free(Grid(rows=rows), Settings(scene=False))
    assert str(info.value).startswith(detail)
