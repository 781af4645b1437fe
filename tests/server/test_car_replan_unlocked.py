"""A session's car replans without the session's lock (issue 22): on a real server, while
the replan an edit asked for builds a big lattice and plans on it, a step of the session's
field (which takes the lock) answers with the car still ``planning``; the edit itself
answers once the car is replanned, and the websocket tells the same order."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from test_car_live import call, car_events, pose, session
from websockets.sync.client import connect

pytestmark = pytest.mark.slow

SIDE = 160  # 160 x 160 cells at 72 headings: 1.84 M lattice states, seconds of a core
BIG_CAR = {"length": 0.4, "width": 0.2, "turning_radius": 0.5, "headings": 72}


def test_a_replan_runs_without_the_lock_and_the_edit_answers_replanned(live_server):
    sid = session(live_server, np.ones((SIDE, SIDE), dtype=bool), goal=[0, 0], start=[5, 5])
    body = {
        "vehicle": BIG_CAR,
        "start": pose((1.05, 1.05, 0.0)),
        "goal": pose((14.95, 14.95, 0.0)),
        "engine": "exact",  # Dijkstra over every state: the replan is long
    }
    status, s = call(live_server, "PUT", sid, "/car", body)
    assert status == 200 and s["car"]["state"] == "driving", s
    wall = [[r, 80] for r in range(40, 120)]  # in the middle, far from the car
    answers = {}
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:

        def paint():
            answers["paint"] = call(live_server, "POST", sid, "/paint", {"cells": wall})

        painter = threading.Thread(target=paint)
        painter.start()
        car_events(ws, lambda e: e["reason"] == "planning")
        # the replan runs: a step takes the session's lock and answers meanwhile
        status, stepped = call(live_server, "POST", sid, "/step", {"ticks": 1})
        assert status == 200, stepped
        assert stepped["car"]["state"] == "planning" and stepped["car"]["replans"] == 0
        painter.join(timeout=600)
        events = car_events(ws, lambda e: e["reason"] == "replan")
    status, painted = answers["paint"]
    assert status == 200, painted
    car = painted["car"]  # the paint answers with the car replanned on the new map
    assert car["state"] == "driving" and car["replans"] == 1 and car == events[-1]["car"]
    assert car["path"]["start"]["pose"] == s["car"]["pose"]  # from where it stood
