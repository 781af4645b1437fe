"""neurofield.server.grids: the one validator every grid and cell passes on its way in."""

from __future__ import annotations

import base64
import re

import numpy as np
import pytest
from neurofield.server import grids, pieces
from neurofield.server.errors import TooLarge
from neurofield.server.schemas import Grid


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
        grids.free_from_grid(Grid(rows=rows), max_cells=100)
    assert str(info.value).startswith(detail)


def test_too_large_is_one_error_whatever_the_axes():
    with pytest.raises(TooLarge, match=r"^grid: 11x10 = 110 cells is over the limit of 100"):
        grids.check_shape((11, 10), max_cells=100)
    with pytest.raises(TooLarge, match=r"^height: 2x3x4 = 24 cells is over the limit of 20"):
        grids.check_shape((2, 3, 4), max_cells=20, field="height")
    with pytest.raises(TooLarge, match=r"^grid: 1x70000 has a side over 65535 cells$"):
        grids.check_shape((1, 70000), max_cells=10**6)
    with pytest.raises(TooLarge, match="over the limit of 4 cells"):
        grids.free_from_grid(Grid(rows=["...", "..."]), max_cells=4)
    with pytest.raises(ValueError, match=r"^grid: must have at least one cell on every axis"):
        grids.check_shape((3, 0), max_cells=100)
    assert grids.check_shape([2, 3], max_cells=6) == (2, 3)


def test_cells_are_checked_against_the_grid_in_any_dimension():
    free = np.ones((3, 4), dtype=bool)
    free[1, 2] = False
    assert grids.check_cell("start", [0, 3], free) == (0, 3)
    assert grids.check_cell("start", None, free) is None
    for cell, detail in [
        ([3, 0], "start: [3, 0] is outside the 3x4 grid"),
        ([1, 2], "start: [1, 2] is an obstacle"),
        ([1], "start: expected [row, col], got [1]"),
        (["a", 1], "start: expected [row, col], got ['a', 1]"),
    ]:
        with pytest.raises(ValueError) as info:
            grids.check_cell("start", cell, free)
        assert str(info.value) == detail
    cube = np.ones((2, 2, 2), dtype=bool)
    assert grids.check_cell("goal", (1, 0, 1), cube) == (1, 0, 1)
    with pytest.raises(ValueError, match=r"^goal: \[2, 0, 0\] is outside the 2x2x2 grid$"):
        grids.check_cell("goal", (2, 0, 0), cube)
    arr = grids.check_cells([[0, 1], [2, 3]], (3, 4))
    assert arr.dtype == np.int64 and arr.tolist() == [[0, 1], [2, 3]]
    assert grids.check_cells([], (3, 4)).shape == (0, 2)
    assert grids.check_cells([[1, 1, 1]], (2, 2, 2)).shape == (1, 3)
    with pytest.raises(ValueError, match=r"^cells: \[3, 0\] is outside the 3x4 grid$"):
        grids.check_cells([[0, 0], [3, 0]], (3, 4))
    with pytest.raises(ValueError, match=r"^cells: expected a list of \[row, col\] pairs$"):
        grids.check_cells([[1, 2, 3]], (3, 4))


def test_check_grid_copies_and_refuses_the_wrong_number_of_axes():
    free = np.ones((2, 2), dtype=bool)
    out = grids.check_grid(free, max_cells=4)
    out[0, 0] = False
    assert free[0, 0]
    with pytest.raises(ValueError, match=r"^grid: must be a non-empty 2-D grid, got shape \(4,\)$"):
        grids.check_grid(np.ones(4, dtype=bool), max_cells=4)
    assert grids.check_grid(np.ones((2, 2, 2)), max_cells=8, ndim=3).shape == (2, 2, 2)


# -- packed grids (docs/design.md §10.2) ------------------------------------------------------
@pytest.mark.parametrize("shape", [(1,), (7,), (8,), (9,), (3, 5), (2, 3, 4), (3, 1, 2, 5)])
def test_packed_grids_decode_to_what_numpy_packed_in_any_dimension(shape):
    free = np.random.default_rng(sum(shape)).random(shape) < 0.6
    text = base64.b64encode(np.packbits(free.ravel(), bitorder="little")).decode()
    out = grids.grid_from_packed(list(shape), text, max_cells=1000)
    assert out.dtype == bool and out.shape == shape
    np.testing.assert_array_equal(out, free)
    assert grids.packed_grid(out) == {"shape": list(shape), "packed": text}


def test_packed_grids_are_checked_before_anything_is_decoded():
    def fails(shape, text, **kw):
        with pytest.raises(ValueError) as info:
            grids.grid_from_packed(shape, text, max_cells=kw.pop("max_cells", 100), **kw)
        return info

    assert str(fails([3, 5], "AAA").value) == (
        "grid.packed: a 3x5 grid packs into 2 bytes = 4 base64 characters, got 3"
    )
    assert str(fails([3, 5], "A!!=").value).startswith("grid.packed: not valid base64")
    assert str(fails([3, 5], "A=A=").value).startswith("grid.packed: not valid base64")
    assert str(fails([3, 0, 5], "").value) == (
        "grid.shape: must have at least one cell on every axis, got (3, 0, 5)"
    )
    assert str(fails([2] * 5, "AAAA", max_ndim=4).value) == (
        "grid.shape: 5 axes, more than the limit of 4"
    )
    too_big = fails([11, 10], "A" * 20)
    assert too_big.type is TooLarge
    assert str(too_big.value) == "grid.shape: 11x10 = 110 cells is over the limit of 100 cells"
    # a huge shape is refused from its numbers alone, never allocated
    assert fails([2**40, 2**40], "").type is TooLarge
    assert str(fails("abc", "").value).startswith("grid.shape: expected a list")


def test_the_grid_model_takes_one_form_and_answers_with_it_only():
    assert Grid(rows=[".#"]).model_dump() == {"rows": [".#"]}
    assert Grid(shape=[2], packed="AQ==").model_dump() == {"shape": [2], "packed": "AQ=="}
    free = grids.free_from_grid(Grid(shape=[2, 1, 2], packed="Dw=="), max_cells=8)
    assert free.shape == (2, 1, 2) and free.all()
    for bad, words in [
        ({"rows": ["."], "packed": "AQ=="}, "give either rows or shape and packed, not both"),
        ({"shape": [2]}, "a packed grid needs packed too"),
        ({"packed": "AQ=="}, "a packed grid needs shape too"),
        ({}, 'expected {"rows": [...]} or {"shape": [...], "packed": "..."}'),
    ]:
        with pytest.raises(ValueError, match=re.escape(words)):
            Grid.model_validate(bad)


def test_periodic_is_one_flag_per_axis_and_a_ring_has_three_cells():
    assert grids.check_periodic(True, (3, 4)) == (True, True)
    assert grids.check_periodic([False, True], (2, 4)) == (False, True)
    for bad, detail in [
        ([True], "periodic: expected true, false or one flag per axis (2), got [True]"),
        ([1, 0], "periodic: expected true, false or one flag per axis (2), got [1, 0]"),
        (True, "periodic: axis 0 has 2 cells; a wrapped axis needs at least 3"),
    ]:
        with pytest.raises(ValueError) as info:
            grids.check_periodic(bad, (2, 4))
        assert str(info.value).startswith(detail)


@pytest.mark.parametrize("shape", [(1, 1), (1, 7), (7, 1), (5, 9), (300, 4000), (4000, 3)])
def test_rows_in_pieces_are_the_json_of_format_rows(shape, monkeypatch):
    import json

    from neurofield.core.maps import format_rows

    monkeypatch.setattr(pieces, "ROWS_PIECE_BYTES", 4096)  # many pieces even for small grids
    free = np.random.default_rng(sum(shape)).random(shape) < 0.7
    parts = list(pieces.rows_json_pieces(free))
    assert json.loads(b"".join(parts)) == format_rows(free)
    assert len(parts) > 1 and max(len(p) for p in parts) <= max(4096, shape[1] + 3)


def test_a_body_with_rows_later_gets_them_in_place():
    import json

    free = np.array([[True, False], [False, True]])
    body = json.dumps(
        {"id": "x", "grid": {"rows": list(pieces.ROWS_LATER), "shape": None}, "meta": {}},
        separators=(",", ":"),
    ).encode()
    out = b"".join(pieces.with_rows(body, free))
    assert json.loads(out) == {"id": "x", "grid": {"rows": [".#", "#."], "shape": None}, "meta": {}}


def test_a_cost_layer_in_pieces_is_the_base64_of_cost_json(monkeypatch):
    import json

    from neurofield.server import costs

    monkeypatch.setattr(costs, "_COST_PIECE_VALUES", 6)  # a multiple of 3: whole groups
    cost = np.random.default_rng(0).uniform(1, 9, size=(7, 5))
    cost[2, 3] = np.inf
    parts = list(costs.cost_base64_pieces(cost))
    assert len(parts) == 6 and b"".join(parts).decode() == costs.cost_json(cost)["data"]
    free = np.ones((7, 5), dtype=bool)
    body = json.dumps(
        {
            "grid": {"rows": list(pieces.ROWS_LATER)},
            "has_cost": True,
            "cost": costs.cost_placeholder(cost),
        },
        separators=(",", ":"),
    ).encode()
    out = json.loads(b"".join(pieces.with_later(body, [("cost", cost), ("rows", free)])))
    assert out == {"grid": {"rows": ["....."] * 7}, "has_cost": True, "cost": costs.cost_json(cost)}
