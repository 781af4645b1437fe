"""POST /api/plan/trace over real HTTP: exact traces on a small grid, the wave's first-fire
ticks against an independent BFS on the paper's demo map (by name), the open-set sizes
against the per-cell arrays, and every bad input a 4xx naming what is wrong."""

from __future__ import annotations

import typing

import httpx
import numpy as np
import pytest
from coresupport import hop_distance
from neurofield.core._trace import ALGORITHMS
from neurofield.server.schemas import Algorithm

ROWS = ["...", "##.", "..."]  # start (0, 0), goal (2, 0): around the wall's right end
SMALL = {"grid": {"rows": ROWS}, "start": [0, 0], "goal": [2, 0]}


def post(server, body, timeout=180):
    r = httpx.post(f"{server.url}/api/plan/trace", json=body, timeout=timeout)
    return r.status_code, r.json()


def test_the_schemas_algorithms_are_cores():
    assert typing.get_args(Algorithm) == ALGORITHMS


def test_a_small_grid_traces_exactly(live_server):
    status, out = post(live_server, SMALL)
    assert status == 200, out
    assert (out["shape"], out["start"], out["goal"]) == ([3, 3], [0, 0], [[2, 0]])
    field = out["field"]
    # hops from the goal (2, 0): fire = hops + 1 until the start fires at tick 5
    assert field["ticks"] == 5 and field["fire"] == [5, 4, 4, -1, -1, 3, 1, 2, 3]
    assert field["fired"] == 7 and field["fired_by_tick"] == [0, 1, 2, 4, 6, 7]
    # active at t: fired at f <= t with t - f even
    assert field["active_by_tick"] == [0, 1, 1, 3, 3, 4]
    assert field["reached"] and field["cost"] == 4
    astar, dijkstra = out["searches"]
    assert astar["algorithm"] == "astar" and dijkstra["algorithm"] == "dijkstra"
    assert astar["order"] == [0, 1, 5, 7, 6] and astar["g"] == [0, 1, 2, 3, 4]
    assert astar["opened"] == [0, 1, 2, -1, -1, 2, 4, 3, 3]
    assert astar["closed"] == [0, 1, -1, -1, -1, 2, 4, 3, -1]
    assert astar["open_sizes"] == [1, 1, 2, 3, 3, 2] and astar["max_open"] == 3
    assert dijkstra["order"] == [0, 1, 5, 2, 8, 7, 6] and dijkstra["expanded"] == 7
    for s in (astar, dijkstra):
        assert s["reached"] and s["cost"] == 4
        assert s["path"] == [[0, 0], [0, 1], [1, 2], [2, 1], [2, 0]]
        assert s["seconds"] >= 0
    status, only = post(live_server, {**SMALL, "algorithms": ["dijkstra"]})
    assert status == 200 and [s["algorithm"] for s in only["searches"]] == ["dijkstra"]


def test_the_paper_demo_by_name_fires_at_its_hop_distances(live_server):
    status, out = post(live_server, {"map": "paper-demo"})
    assert status == 200, out
    stored = httpx.get(f"{live_server.url}/api/maps/paper-demo?grid=rows", timeout=30).json()
    free = np.array([[ch == "." for ch in row] for row in stored["grid"]["rows"]])
    assert out["start"] == stored["start"] and out["goal"] == [stored["goal"]]
    hops = hop_distance(free, tuple(stored["goal"]))
    n = int(hops[tuple(stored["start"])]) + 1
    field = out["field"]
    assert field["ticks"] == n
    expected = np.where(hops + 1 <= n, hops + 1, -1).astype(int)
    assert field["fire"] == expected.ravel().tolist()
    assert field["fired"] == int((expected > 0).sum())
    # the field's path and both searches' are equally short (chebyshev: hops)
    assert field["cost"] == n - 1
    for s in out["searches"]:
        assert s["cost"] == n - 1
        opened, closed = np.array(s["opened"]), np.array(s["closed"])
        literal = [
            int(((opened >= 0) & (opened <= k) & ~((closed >= 0) & (closed < k))).sum())
            for k in range(s["expanded"] + 1)
        ]
        assert s["open_sizes"] == literal
        assert sorted(s["order"]) == np.flatnonzero(closed >= 0).tolist()
    astar, dijkstra = out["searches"]
    assert astar["expanded"] < dijkstra["expanded"] <= int(free.sum())


def test_a_metric_without_whole_tick_delays_has_no_field_and_says_why(live_server):
    status, out = post(live_server, {**SMALL, "metric": "octile"})
    assert status == 200, out
    assert out["field"] is None
    assert "whole ticks" in out["field_reason"] and "chebyshev" in out["field_reason"]
    # (0, 0) -> (0, 1) -> (1, 2) -> (2, 1) -> (2, 0): two straight moves, two diagonals
    assert out["searches"][0]["cost"] == pytest.approx(2 + 2 * 2**0.5)


@pytest.mark.parametrize(
    ("patch", "status", "detail"),
    [
        ({"start": [1, 0]}, 422, "start: [1, 0] is an obstacle"),
        ({"goal": [5, 5]}, 422, "goal"),
        ({"map": "paper-demo"}, 422, "grid: give exactly one of `grid` and `map`"),
        ({"grid": None, "map": "nowhere"}, 404, "map: no map named 'nowhere'"),
        ({"algorithms": ["bfs"]}, 422, "algorithms"),
        ({"start": None}, 422, "start: required"),
    ],
)
def test_bad_input_is_named(live_server, patch, status, detail):
    body = {k: v for k, v in {**SMALL, **patch}.items() if v is not None}
    got, out = post(live_server, body)
    assert got == status, out
    assert detail in str(out["detail"])


def test_a_grid_over_the_trace_limit_is_a_413(server_factory):
    server = server_factory(extra_env={"NEUROFIELD_MAX_TRACE_CELLS": "64"})
    status, out = post(server, {"grid": {"rows": ["." * 9] * 9}, "start": [0, 0], "goal": [8, 8]})
    assert status == 413, out
    assert out["detail"].startswith("grid: 81 cells is over the trace limit of 64")
    status, out = post(server, {"grid": {"rows": ["." * 8] * 8}, "start": [0, 0], "goal": [7, 7]})
    assert status == 200 and out["field"]["ticks"] == 8
