"""Does the server give memory back? RSS over many paint+run cycles and session rounds.

Run: ``.venv/bin/python -m benchmarks.bench_soak [--cycles 100] [--rounds 5]``

Against a real ``neurofield serve`` (scene off, no demo), on 2048 x 2048 maps:

1. one session painted (100 random cells) and run until the start fires, ``--cycles``
   times: every paint restarts the field, so each cycle drops a 2048² field;
2. ``--rounds`` rounds of 31 sessions created from a library map, each painted and run,
   then all deleted.

It prints the server's resident memory (VmRSS) as it goes and the growth after the first
cycles / round (target: < 50 MiB), the peer being the same server after its first round:
a leak shows as growth that keeps coming, a cache as a step that does not.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

import numpy as np
from neurofield.core.maps import format_rows

from benchmarks._live import live_server, request, rss_mib

SIDE = 2048
TARGET_MIB = 50.0


def paint_and_run(port: int, sid: str, rng: np.random.Generator) -> None:
    cells = rng.integers(1, SIDE - 1, size=(100, 2))
    cells = cells[(cells != SIDE // 2).any(axis=1)].tolist()
    body = json.dumps({"cells": cells, "obstacle": bool(rng.integers(2))}).encode()
    status, raw = request(port, "POST", f"/api/sessions/{sid}/paint", body)
    assert status == 200, raw[:200]
    status, raw = request(port, "POST", f"/api/sessions/{sid}/run")
    assert status == 200, raw[:200]


def settle(pid: int) -> float:
    time.sleep(0.3)  # let the last request's buffers go
    return rss_mib(pid)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--sessions", type=int, default=31)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    free = np.ones((SIDE, SIDE), dtype=bool)
    start, goal = [0, 0], [SIDE // 2, SIDE // 2]
    print(f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
    ok = True
    with tempfile.TemporaryDirectory() as data, live_server(data) as (proc, port):
        base = settle(proc.pid)
        print(f"server at start: {base:.0f} MiB RSS")
        map_body = {"grid": {"rows": format_rows(free)}, "start": start, "goal": goal}
        status, raw = request(port, "PUT", "/api/maps/soak", json.dumps(map_body).encode())
        assert status == 200, raw[:200]

        print(f"\n1. one {SIDE}² session, paint (100 cells) + run, {args.cycles} times")
        status, raw = request(port, "POST", "/api/sessions", b'{"map": "soak"}')
        sid = json.loads(raw)["id"]
        marks = {}
        for cycle in range(1, args.cycles + 1):
            paint_and_run(port, sid, rng)
            if cycle in (1, 10) or cycle % 25 == 0 or cycle == args.cycles:
                marks[cycle] = settle(proc.pid)
                print(f"   after cycle {cycle:4d}: {marks[cycle]:7.0f} MiB")
        first = min(10, args.cycles)
        growth = marks[args.cycles] - marks[first]
        ok &= growth < TARGET_MIB
        print(f"   growth after cycle {first}: {growth:+.0f} MiB (target < {TARGET_MIB:g})")
        request(port, "DELETE", f"/api/sessions/{sid}")

        print(
            f"\n2. {args.rounds} rounds of {args.sessions} {SIDE}² sessions: create, "
            "paint + run each, delete all"
        )
        rounds = []
        for r in range(1, args.rounds + 1):
            ids = []
            for _ in range(args.sessions):
                status, raw = request(port, "POST", "/api/sessions", b'{"map": "soak"}')
                assert status == 201, raw[:200]
                ids.append(json.loads(raw)["id"])
                paint_and_run(port, ids[-1], rng)
            full = rss_mib(proc.pid)
            for i in ids:
                request(port, "DELETE", f"/api/sessions/{i}")
            rounds.append(settle(proc.pid))
            print(
                f"   round {r}: {full:7.0f} MiB with {args.sessions} sessions, "
                f"{rounds[-1]:7.0f} MiB after deleting them"
            )
        growth = rounds[-1] - rounds[0]
        ok &= growth < TARGET_MIB
        print(f"   growth after round 1: {growth:+.0f} MiB (target < {TARGET_MIB:g})")
    print("target met" if ok else "TARGET MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
