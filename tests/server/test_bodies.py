"""neurofield.server.bodies: the numpy path for big bodies gives what the ordinary path gives (the
same model, the same arrays, the same error), or defers to it."""

from __future__ import annotations

import json

import numpy as np
import pytest
from fastapi.exceptions import RequestValidationError
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core.maps import format_rows, parse_rows
from neurofield.server import bodies
from neurofield.server.errors import validation_detail
from neurofield.server.schemas import PaintRequest, PlanRequest, SessionPatch


def ordinary(model, raw: bytes):
    """What FastAPI itself would do: json.loads, then the model."""
    try:
        data = json.loads(raw)
    except ValueError:
        return "malformed"
    return bodies._validate(model, data)


def outcome(fn):
    try:
        return fn()
    except RequestValidationError as exc:
        return ("error", validation_detail(exc))


def spaced(draw, parts: list[str]) -> str:
    """JSON tokens joined with random white space."""
    ws = st.sampled_from(["", "", " ", "\n", "\t ", "  "])
    return "".join(p + draw(ws) for p in parts)


good_number = st.integers(0, 70000).map(str)  # 65536 and up: out of range for a cell
bad_number = st.sampled_from(["-1", "1.0", "true", "007", "1e3", '"3"', "null", "123456"])
numbers = st.integers(0, 40).flatmap(lambda k: bad_number if k == 0 else good_number)


@st.composite
def paint_bodies(draw) -> bytes:
    n = draw(st.integers(0, 12))
    cells = []
    for _ in range(n):
        arity = draw(st.sampled_from([2] * 30 + [1, 3]))
        cells.append("[" + ",".join(draw(numbers) for _ in range(arity)) + "]")
    array = spaced(draw, ["["] + [c + ("," if i < n - 1 else "") for i, c in enumerate(cells)])
    array += "]"
    fields = [f'"cells": {array}']
    if draw(st.booleans()):
        fields.append('"obstacle": ' + draw(st.sampled_from(["true", "false", "1", '"x"'])))
    if draw(st.integers(0, 9)) == 0:
        fields.append('"extra": 1')
    order = draw(st.permutations(fields))
    return ("{" + spaced(draw, [", ".join(order)]) + "}").encode()


@st.composite
def plan_bodies(draw) -> bytes:
    h, w = draw(st.integers(1, 6)), draw(st.integers(1, 6))
    alphabet = draw(st.sampled_from([".#@", ".#", ".#x", '.#"', ".#\\"]))
    rows = [draw(st.text(alphabet, min_size=w, max_size=w)) for _ in range(h)]
    if draw(st.integers(0, 4)) == 0:
        rows[draw(st.integers(0, h - 1))] += "."
    row_text = [json.dumps(r) if '"' not in r and "\\" not in r else '"' + r + '"' for r in rows]
    array = spaced(draw, ["["] + [r + ("," if i < h - 1 else "") for i, r in enumerate(row_text)])
    grid = '{"rows": ' + array + "]}"
    fields = [f'"grid": {grid}', '"start": [0, 0]', f'"goal": [{h - 1}, {w - 1}]']
    if draw(st.booleans()):
        fields.append('"metric": "octile"')
    order = draw(st.permutations(fields))
    return ("{" + ", ".join(order) + "}").encode()


def fast(model, raw: bytes, monkeypatch, chunk: int = 8):
    monkeypatch.setattr(bodies, "NUMPY_BYTES", 0)  # every body takes the numpy path
    monkeypatch.setattr(bodies, "CHUNK", chunk)  # in many small pieces
    return bodies.parse(model, raw)


@settings(max_examples=400, deadline=None)
@given(paint_bodies(), st.integers(1, 64))
def test_paint_bodies_parse_alike_on_both_paths(raw, chunk):
    with pytest.MonkeyPatch.context() as mp:
        got = outcome(lambda: fast(PaintRequest, raw, mp, chunk))
    want = outcome(lambda: ordinary(PaintRequest, raw))
    if want == "malformed":
        assert isinstance(got, tuple) and got[1].startswith("body: malformed JSON")
        return
    if isinstance(want, tuple):
        assert got == want
        return
    assert got.obstacle == want.obstacle
    # cells of any length are a valid body (the session checks them against its ndim)
    assert [[int(v) for v in c] for c in got.cell_array()] == want.cells


@settings(max_examples=400, deadline=None)
@given(plan_bodies(), st.integers(1, 64))
def test_grid_bodies_parse_alike_on_both_paths(raw, chunk):
    with pytest.MonkeyPatch.context() as mp:
        got = outcome(lambda: fast(PlanRequest, raw, mp, chunk))
    want = outcome(lambda: ordinary(PlanRequest, raw))
    if want == "malformed":
        assert isinstance(got, tuple) and got[1].startswith("body: malformed JSON")
        return
    if isinstance(want, tuple):
        assert got == want
        return
    assert got.model_dump(exclude={"grid"}) == want.model_dump(exclude={"grid"})
    if got.grid._free is not None:  # the numpy path took it: the reference agrees
        np.testing.assert_array_equal(got.grid._free, parse_rows(want.grid.rows))
    else:
        assert got.grid.rows == want.grid.rows


@settings(max_examples=400, deadline=None)
@given(st.one_of(plan_bodies(), paint_bodies()), st.booleans())
def test_pydantics_json_parser_gives_the_ordinary_model_or_defers_to_it(raw, twice):
    # bodies under NUMPY_BYTES go through model_validate_json; a key seen twice as well
    if twice:
        raw = raw[:-1] + b', "start": [1, 0]}'
    model = PaintRequest if b'"cells"' in raw else PlanRequest
    got = outcome(lambda: bodies.parse(model, raw))
    want = outcome(lambda: ordinary(model, raw))
    if want == "malformed":
        assert isinstance(got, tuple) and got[1].startswith("body: malformed JSON")
    elif isinstance(want, tuple):
        assert got == want
    else:
        assert got.model_dump() == want.model_dump()
        assert getattr(got, "_free", None) is None and getattr(got, "_cells", None) is None


@pytest.mark.parametrize("indent", [None, 0, 2, "\t"])
@pytest.mark.parametrize("separators", [(",", ":"), (", ", ": "), (" ,  ", ":")])
def test_evenly_laid_out_rows_take_the_strided_numpy_path(indent, separators, monkeypatch):
    free = np.random.default_rng(2).random((37, 53)) < 0.6
    free[0, :3] = [True, False, False]  # "." "#" and "@" below
    rows = ["".join("." if v else "#" for v in row) for row in free]
    rows[0] = ".#@" + rows[0][3:]
    raw = json.dumps(
        {"grid": {"rows": rows}, "start": [0, 0], "goal": [0, 0]},
        indent=indent,
        separators=separators if indent is None else (separators[0].rstrip(), separators[1]),
    ).encode()
    start = raw.index(b"[", raw.index(b'"rows"'))
    end = raw.index(b"]", start)
    monkeypatch.setattr(bodies, "CHUNK", 200)  # several blocks of rows
    np.testing.assert_array_equal(bodies._even_rows(raw, start + 1, end), free)
    body = fast(PlanRequest, raw, monkeypatch, chunk=200)
    np.testing.assert_array_equal(body.grid._free, free)
    # one separator unlike the others: not even, the piecewise path still reads it
    uneven = raw.replace(b'",', b'" ,', 1) if b'" ,' not in raw else raw.replace(b'" ,', b'",', 1)
    assert bodies._even_rows(uneven, start + 1, uneven.index(b"]", start)) is None
    np.testing.assert_array_equal(fast(PlanRequest, uneven, monkeypatch, 200).grid._free, free)


def test_a_big_paint_takes_the_numpy_path_and_keeps_every_cell():
    rng = np.random.default_rng(0)
    cells = rng.integers(0, 65536, size=(200_000, 2))
    raw = json.dumps({"obstacle": False, "cells": cells.tolist()}).encode()
    body = bodies.parse(PaintRequest, raw)
    assert body._cells is not None and body.cells == [] and body.obstacle is False
    np.testing.assert_array_equal(body.cell_array(), cells)


def test_a_big_grid_takes_the_numpy_path_and_a_key_seen_twice_does_not():
    free = np.random.default_rng(1).random((1100, 1000)) < 0.7
    rows = format_rows(free)
    raw = json.dumps({"grid": {"rows": rows}}).encode()
    assert len(raw) >= bodies.NUMPY_BYTES
    body = bodies.parse(SessionPatch, raw)
    np.testing.assert_array_equal(body.grid._free, free)
    raw = json.dumps({"grid": {"rows": rows}, "params": {"noise": {"seed": 1}}, "rows": 1})
    with pytest.raises(RequestValidationError) as info:
        bodies.parse(SessionPatch, raw.encode())
    assert validation_detail(info.value) == "rows: Extra inputs are not permitted"
