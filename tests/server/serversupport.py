"""Independent references shared by the server tests (written from docs/design.md, not core/)."""

from __future__ import annotations

from collections import deque

import numpy as np


def hop_distance(free: np.ndarray, goal) -> np.ndarray:
    """8-connected BFS hops from goal (-1 = unreached), written out for the tests."""
    h, w = free.shape
    rho = np.full((h, w), -1)
    rho[goal] = 0
    queue = deque([goal])
    while queue:
        r, c = queue.popleft()
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if 0 <= rr < h and 0 <= cc < w and free[rr, cc] and rho[rr, cc] < 0:
                    rho[rr, cc] = rho[r, c] + 1
                    queue.append((rr, cc))
    return rho


def app_settings(**kwargs):
    """``Settings`` for an in-process app driven by Starlette's TestClient, which says it is
    ``testserver`` (a Host the server does not serve by default).  No start-up warm-up:
    in-process apps share the test process, whose kernels compile on first use anyway
    (test_warmup.py tests the warm-up, on real servers), no frozen heap."""
    from neurofield.server.settings import Settings

    kwargs.setdefault("allowed_hosts", ["testserver"])
    kwargs.setdefault("warm_up", False)
    kwargs.setdefault("freeze_heap", False)  # a full collection per app: the tests make many
    return Settings(**kwargs)


def hop_distance_nd(free: np.ndarray, goal, periodic=False) -> np.ndarray:
    """BFS hops over the 3^N - 1 Moore moves from goal (-1 = unreached), any ndim,
    ``periodic`` wrapping all axes (True) or those flagged; written out for the tests."""
    import itertools

    shape = free.shape
    wraps = (periodic,) * free.ndim if isinstance(periodic, bool) else tuple(periodic)
    moves = [d for d in itertools.product((-1, 0, 1), repeat=free.ndim) if any(d)]
    rho = np.full(shape, -1)
    rho[tuple(goal)] = 0
    queue = deque([tuple(goal)])
    while queue:
        cell = queue.popleft()
        for d in moves:
            nxt = []
            for v, dv, n, w in zip(cell, d, shape, wraps, strict=True):
                v += dv
                if w:
                    v %= n
                elif not 0 <= v < n:
                    break
                nxt.append(v)
            else:
                nxt = tuple(nxt)
                if free[nxt] and rho[nxt] < 0:
                    rho[nxt] = rho[cell] + 1
                    queue.append(nxt)
    return rho


def packed(free: np.ndarray) -> dict:
    """A packed grid (docs/design.md §10.2) built from numpy's own packbits, for request bodies."""
    import base64

    bits = np.packbits(np.asarray(free, dtype=bool).ravel(), bitorder="little")
    return {"shape": list(free.shape), "packed": base64.b64encode(bits.tobytes()).decode()}


def http(method: str, url: str, body=None, timeout: float = 120.0):
    """``(status, parsed JSON body or None)`` of one real HTTP request (JSON in and out;
    4xx and 5xx answers too)."""
    import json
    import urllib.error
    import urllib.request

    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(
        url, data=data, method=method, headers={"content-type": "application/json"}
    )
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            raw = r.read()
            return r.status, (json.loads(raw) if raw else None)
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read() or b"null")


def create_session(server, free: np.ndarray, start=None, goal=None, **extra) -> str:
    """The id of a new session on ``server`` over ``free`` (rows), with ``start`` / ``goal``
    when given and any other body fields (``resolution``, ``params``)."""
    from neurofield.core.maps import format_rows

    body = {"grid": {"rows": format_rows(free)}, **extra}
    if start is not None:
        body["start"] = list(start)
    if goal is not None:
        body["goal"] = list(goal)
    status, out = http("POST", f"{server.url}/api/sessions", body)
    assert status == 201, out
    return out["id"]


def call(server, method: str, sid: str, path: str, body=None):
    """``http`` on ``/api/sessions/{sid}{path}``."""
    return http(method, f"{server.url}/api/sessions/{sid}{path}", body)


def stream_events(ws, kind: str, until, timeout: float = 60.0) -> list[dict]:
    """The ``kind`` events ("car", "fleet", "robot") a session's stream sends until
    ``until(event)`` is true (that one included); binary frames and other events skipped."""
    import json
    import time

    out = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        msg = ws.recv(timeout=max(deadline - time.monotonic(), 0.01))
        if isinstance(msg, bytes):
            continue
        event = json.loads(msg)
        if event["type"] == kind:
            out.append(event)
            if until(event):
                return out
    raise AssertionError(f"timed out; {kind} events so far: {out[-5:]}")
