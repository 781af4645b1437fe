"""The page on a big map in headless Chromium: frame times while zooming and painting.

Run: ``.venv/bin/python -m benchmarks.bench_page [--size 4096] [--runs 3] [--before DIR]``

Starts a real ``neurofield serve`` (scene off, no demo), opens a ``size`` x ``size``
session (20 % random obstacles) in headless Chromium (``/usr/bin/chromium``) and records
the interval between ``requestAnimationFrame`` callbacks (the page's frame time) while

* zooming: 24 mouse-wheel steps over the map, in and out, ~30 ms apart;
* painting: a wall dragged across the map in 40 mouse moves;
* playing: the session played at 30 ticks/s for 3 s (a period-2 wave flips every reached
  cell on every frame).

It prints p50 / p95 / max frame time per run (target: p95 < 33 ms, i.e. >= 30 fps) and
how many cells the page recomposed.  The peer, in the same run, is the same page on a
``--peer`` x ``--peer`` map (512 x 512): what is left there is the browser's and the
machine's own frame time, not the map's size.  ``--before DIR`` runs another checkout's
server and page on the big map too.

``--gl`` picks the browser's graphics (both by default, one after the other):

* ``default``: headless Chromium as it starts without graphics flags.  On a machine
  without a GPU it rasters and composites on the CPU (its software compositor), as a
  browser without a usable GPU does; the page uses only a 2-D canvas.
* ``swiftshader``: ``--use-angle=swiftshader --enable-unsafe-swiftshader``, as the browser
  tests run (the 3-D scene needs WebGL): a GPU emulated on the CPU, every composite drawn
  through emulated GL.  On 2 cores this is the slow case (a composite of this page costs
  SwiftShader ~30 ms of CPU, a changed canvas ~30 ms more).
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np

from benchmarks._live import live_server
from neurofield import core

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("NEUROFIELD_CHROMIUM", "/usr/bin/chromium")
GL = {
    "default": ["--no-sandbox"],
    "swiftshader": ["--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader"],
}
VIEWPORT = {"width": 1280, "height": 800}

RECORDER = """() => {
  window.__frames = [];
  let last = null;
  const tick = (t) => {
    if (last !== null) window.__frames.push(t - last);
    last = t;
    if (window.__recording) requestAnimationFrame(tick);
  };
  window.__recording = true;
  requestAnimationFrame(tick);
}"""


def _session(port: int, size: int) -> str:
    free = core.random_map((size, size), 0.2, seed=1, keep_free=[(0, 0), (size - 1, size - 1)])
    bits = np.packbits(free.ravel(), bitorder="little").tobytes()
    grid = {"shape": [size, size], "packed": base64.b64encode(bits).decode()}
    body = {"grid": grid, "start": [0, 0], "goal": [size - 1, size - 1]}
    r = httpx.post(f"http://127.0.0.1:{port}/api/sessions", json=body, timeout=300)
    assert r.status_code == 201, r.text[:300]
    return r.json()["id"]


def _stats(frames: list[float]) -> dict:
    a = np.asarray(frames) if frames else np.asarray([np.nan])
    return {
        "p50": float(np.percentile(a, 50)),
        "p95": float(np.percentile(a, 95)),
        "max": float(a.max()),
        "n": len(frames),
    }


COMPOSED = "() => ({ ...(window.neurofield.renderer.composed || {}) })"


def _record(page, action) -> dict:
    before = page.evaluate(COMPOSED)
    page.evaluate(RECORDER)
    action()
    page.wait_for_timeout(200)
    page.evaluate("() => { window.__recording = false; }")
    out = _stats(page.evaluate("window.__frames"))
    after = page.evaluate(COMPOSED)
    out["composed"] = {k: after[k] - before.get(k, 0) for k in after}
    return out


def one_run(browser, port: int, sid: str, run: int = 0) -> dict:
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    t = time.perf_counter()
    page.goto(f"http://127.0.0.1:{port}/?session={sid}")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=300_000)
    page.wait_for_function(
        "!!(window.neurofield.model && window.neurofield.model.grid)", timeout=300_000
    )
    load = time.perf_counter() - t
    page.wait_for_timeout(500)
    box = page.locator("#map").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2

    def zoom():
        page.mouse.move(cx, cy)
        for k in range(24):
            page.mouse.wheel(0, -120 if k < 12 else 120)
            page.wait_for_timeout(30)

    def paint():  # each run on cells of its own (a wall painted again changes nothing)
        x0, x1 = box["x"] + 0.2 * box["width"], box["x"] + 0.8 * box["width"]
        y = cy + 37 * run - 60
        page.mouse.move(x0, y)
        page.mouse.down()
        for k in range(1, 41):
            page.mouse.move(x0 + (x1 - x0) * k / 40, y + 20 * np.sin(k / 6))
            page.wait_for_timeout(15)
        page.mouse.up()

    def play():
        page.evaluate("() => window.neurofield.model.play(30)")
        page.wait_for_timeout(3000)
        page.evaluate("() => window.neurofield.model.pause()")

    out = {"load": load, "zoom": _record(page, zoom), "paint": _record(page, paint)}
    out["play"] = _record(page, play)
    out["errors"] = errors
    context.close()
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=4096)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--peer", type=int, default=512, help="side of the small peer map")
    parser.add_argument("--before", type=Path, default=None, help="another checkout's root")
    parser.add_argument("--gl", choices=[*GL, "both"], default="both", help="graphics flags")
    args = parser.parse_args(argv)
    gls = list(GL) if args.gl == "both" else [args.gl]
    from playwright.sync_api import sync_playwright

    servers = [("after", ROOT, args.peer), ("after", ROOT, args.size)]
    if args.before is not None:
        servers.insert(0, ("before", args.before.resolve(), args.size))
    print(
        f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}; "
        f"{args.size}x{args.size} map, viewport {VIEWPORT['width']}x{VIEWPORT['height']}, "
        f"headless Chromium, graphics: {', '.join(gls)}"
    )
    head = (
        f"{'gl':11} {'server':7} {'map':>5} {'run':>3} {'load [s]':>8}  "
        f"{'zoom p50/p95/max [ms]':>24}  "
        f"{'paint p50/p95/max [ms]':>24}  {'play p50/p95/max [ms]':>24}"
    )
    print(head)
    print("-" * len(head))
    results = {}
    with sync_playwright() as pw:
        for gl in gls:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=GL[gl], headless=True)
            try:
                _runs(browser, gl, servers, args.runs, results)
            finally:
                browser.close()
    print(json.dumps({k: [{m: v[m] for m in ("zoom", "paint", "play")} for v in vs]
                      for k, vs in results.items()}))  # fmt: skip
    return 0


def _runs(browser, gl: str, servers, runs: int, results: dict) -> None:
    for name, root, size in servers:
        with (
            tempfile.TemporaryDirectory() as data,
            live_server(data, root=root) as (_proc, port),
        ):
            sid = _session(port, size)
            for run in range(runs):
                r = one_run(browser, port, sid, run)
                results.setdefault(f"{gl} {name} {size}", []).append(r)
                z, p, q = r["zoom"], r["paint"], r["play"]
                print(
                    f"{gl:11} {name:7} {size:>5} {run + 1:>3} {r['load']:8.1f}  "
                    f"{z['p50']:7.1f} / {z['p95']:6.1f} / {z['max']:6.1f}  "
                    f"{p['p50']:7.1f} / {p['p95']:6.1f} / {p['max']:6.1f}  "
                    f"{q['p50']:7.1f} / {q['p95']:6.1f} / {q['max']:6.1f}"
                    + f"  load avg {os.getloadavg()[0]:.1f}"
                    + f"  composed: paint {p.get('composed')}, play {q.get('composed')}"
                    + (f"  errors: {r['errors'][:1]}" if r["errors"] else ""),
                    flush=True,
                )


if __name__ == "__main__":
    sys.exit(main())
