"""Text rows: the fast parser agrees with the reference ``parse_rows`` (or defers to it)."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core.maps import _text, parse_rows, parse_text_map, rows_to_free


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


def test_rows_that_are_not_a_list_of_strings_defer_to_the_reference():
    for rows in ([], "..", [".", 3], [""]):
        assert rows_to_free(rows) is None


def test_text_files_take_the_fast_path_and_keep_the_reference_messages():
    assert parse_text_map("..#\n@..\n").tolist() == [[True, True, False], [False, True, True]]
    with pytest.raises(ValueError, match=r"^m\.txt: row 1 has 2 cells, row 0 has 1$"):
        parse_text_map(".\n..\n", name="m.txt")


def test_docstring_examples_hold():
    assert doctest.testmod(_text, optionflags=doctest.NORMALIZE_WHITESPACE).failed == 0
