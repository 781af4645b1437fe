"""What do viewers that drop off the 3-D scene without a close leave behind? Server RSS.

Run: ``.venv/bin/python -m benchmarks.bench_scene_viewers [--viewers 600] [--parallel 4]``

Starts a real ``neurofield serve`` with its scene on and the paper's 100 x 100 demo session,
then opens ``viewers`` viser websockets and resets each TCP connection (no close frame, as a
killed tab or a cut network leaves): half while the scene waits for the page to say which
session it wants, half once the field has arrived (``tests.scenesupport.abrupt_viewer``),
``parallel`` at a time. It prints the server's RSS before (the peer, measured in the same
run), after each sixth of the viewers, and once they are all gone and it settles, with the
growth per 100 viewers over the last half. Issue 25 saw 600 such viewers grow the server
260 -> 352 MiB and still growing (+10 MiB per 100 at the end); the target is a flat last half.
"""

from __future__ import annotations

import argparse
import itertools
import json
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

from neurofield.core.maps import format_rows

from benchmarks._live import free_port, live_server, request, rss_mib
from neurofield import core
from tests.scenesupport import abrupt_viewer


def settle(pid: int, seconds: float) -> float:
    """The RSS once it stops moving (within 1 MiB over 1 s), at most ``seconds`` on."""
    end = time.monotonic() + seconds
    last = rss_mib(pid)
    while time.monotonic() < end:
        time.sleep(1.0)
        now = rss_mib(pid)
        if abs(now - last) < 1:
            return now
        last = now
    return last


def run(viewers: int, parallel: int, **env: str) -> None:
    free, start, goal = core.paper_setup(seed=0)
    body = {"grid": {"rows": format_rows(free)}, "start": list(start), "goal": list(goal)}
    viser_port = free_port()
    with (
        tempfile.TemporaryDirectory() as tmp,
        live_server(tmp, viser_port=viser_port, **env) as (
            proc,
            port,
        ),
    ):
        status, raw = request(port, "POST", "/api/sessions", json.dumps(body).encode())
        assert status == 201, raw[:200]
        sid = json.loads(raw)["id"]
        kinds = itertools.cycle(("asked", "scene"))
        with ThreadPoolExecutor(parallel) as pool:

            def wave(n: int) -> None:
                jobs = [
                    pool.submit(abrupt_viewer, viser_port, session_id=sid, until=next(kinds))
                    for _ in range(n)
                ]
                for job in jobs:
                    job.result()

            wave(2 * parallel)  # warm: the first views compile and cache what every view uses
            peer = settle(proc.pid, 20)
            print(f"{viewers} abrupt viewers of the scene, {parallel} at a time (server RSS)")
            print(f"{'viewers':>8} {'RSS [MiB]':>10} {'vs peer':>8}")
            print(f"{0:8d} {peer:10.1f} {0:+8.1f}")
            step = max(viewers // 6, 1)
            marks, done = {}, 0
            t0 = time.monotonic()
            while done < viewers:
                n = min(step, viewers - done)
                wave(n)
                done += n
                marks[done] = settle(proc.pid, 5)
                print(f"{done:8d} {marks[done]:10.1f} {marks[done] - peer:+8.1f}")
            seconds = time.monotonic() - t0
        after = settle(proc.pid, 30)
        print(f"{'settled':>8} {after:10.1f} {after - peer:+8.1f}")
        half = min(marks, key=lambda k: abs(k - viewers / 2))
        per_100 = (marks[viewers] - marks[half]) / max(viewers - half, 1) * 100
        print(
            f"peer: the server before the viewers, {peer:.1f} MiB; last half"
            f" ({half} -> {viewers}): {per_100:+.1f} MiB per 100 viewers;"
            f" {viewers / seconds:.0f} viewers/s"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--viewers", type=int, default=600)
    parser.add_argument("--parallel", type=int, default=4)
    args = parser.parse_args()
    run(args.viewers, args.parallel)


if __name__ == "__main__":
    main()
