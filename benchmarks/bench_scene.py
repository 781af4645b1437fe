"""Benchmark of the 3-D scene: how many wavefront / height updates a viewer gets per second.

Run: ``.venv/bin/python -m benchmarks.bench_scene [--quick]``

For square random maps (20 % obstacles) a session plays at 30 ticks/s in this process with
the scene attached; a viser client in another process (the protocol client of
``tests/scenesupport.py``, so it competes for CPU, not for the GIL) counts the scene
updates it receives. The peer is the field itself: the ratio is updates per tick; the
goal is >= 10 wavefront updates per second at every size (large grids shown in blocks).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time

FPS = 30.0
SECONDS = 6.0


def _client(port: int, session_id: str, seconds: float, out, inbox) -> None:
    from tests.scenesupport import ViserProtocolClient

    client = ViserProtocolClient(port, query_session=session_id)
    counts = {"colours": 0, "heights": 0}
    handle = client._handle

    def counting(message: dict) -> None:
        if message["type"] == "SceneNodeUpdateMessage" and message["name"] == "/neurofield/field":
            counts["colours"] += "batched_colors" in message["updates"]
            counts["heights"] += "batched_scales" in message["updates"]
        handle(message)

    client._handle = counting
    client.wait_for(lambda c: "/neurofield/field" in c.nodes, timeout=120, what="the field")
    out.put("ready")
    inbox.get()  # the session starts playing
    counts.update(colours=0, heights=0)
    time.sleep(seconds)
    out.put(dict(counts))
    client.close()


def measure(side: int, seconds: float = SECONDS) -> dict:
    from neurofield.server.scene import start_scene
    from neurofield.server.scene._surface import display_factor
    from neurofield.server.sessions import SessionManager

    from neurofield import core

    manager = SessionManager(max_cells=4096 * 4096)
    free = core.random_map((side, side), 0.2, seed=1, keep_free=[(0, 0), (side - 1, side - 1)])
    session = manager.create(free, start=(0, 0), goal=(side - 1, side - 1))
    handle = start_scene(manager, port=0)
    ctx = mp.get_context("spawn")
    to_client, from_client = ctx.Queue(), ctx.Queue()
    proc = ctx.Process(
        target=_client, args=(handle.port, session.id, seconds, from_client, to_client)
    )
    proc.start()
    try:
        assert from_client.get(timeout=180) == "ready"
        tick0 = session.tick
        session.play(FPS)
        to_client.put("go")
        counts = from_client.get(timeout=seconds + 60)
        session.pause()
        ticks = session.tick - tick0
    finally:
        proc.join(timeout=30)
        handle.stop()
        manager.close()
    return {
        "side": side,
        "factor": display_factor((side, side)),
        "ticks/s": ticks / seconds,
        "colours/s": counts["colours"] / seconds,
        "heights/s": counts["heights"] / seconds,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes, 3 s each")
    parser.add_argument("--sizes", type=int, nargs="+", help="grid sides (default 100 .. 4096)")
    args = parser.parse_args()
    sides = (256, 1024) if args.quick else (100, 1024, 2048, 4096)
    sides = tuple(args.sizes) if args.sizes else sides
    seconds = 3.0 if args.quick else SECONDS
    print(f"session playing at {FPS:.0f} ticks/s; goal: >= 10 wavefront updates/s")
    print(f"load average {os.getloadavg()[0]:.1f} at the start")
    print(
        f"{'grid':>11} {'block':>5} {'ticks/s':>8} {'wave/s':>7} {'height/s':>8} "
        f"{'wave/tick':>9} goal"
    )
    for side in sides:
        r = measure(side, seconds)
        ratio = r["colours/s"] / r["ticks/s"] if r["ticks/s"] else float("nan")
        print(
            f"{side:>5}x{side:<5} {r['factor']:>5} {r['ticks/s']:>8.1f} {r['colours/s']:>7.1f} "
            f"{r['heights/s']:>8.1f} {ratio:>9.2f} {'ok' if r['colours/s'] >= 10 else 'MISS'}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
