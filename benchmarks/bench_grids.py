"""Benchmark of grids on the wire: packed (docs/design.md §10.2) against text rows.

Run: ``.venv/bin/python -m benchmarks.bench_grids [--quick]``

For random 2-D maps (25 % obstacles) of 1024², 2048² and 4096² cells, and a 128³ voxel map
(packed only: rows are 2-D), it measures
1. the body size of ``{"grid": ...}`` as rows and packed (ratio rows / packed);
2. the server's parse of a big body in-process: ``server.bodies.parse`` (the numpy rows
   path the server already takes for big bodies) plus ``server.grids.free_from_grid``,
   best of 5 after a warm-up (ratio rows / packed);
3. end to end over HTTP against a real ``neurofield serve``: ``PUT /api/maps/{name}``
   with each body (parse, check, store in SQLite), best of 5 (ratio rows / packed).
Ratios > 1 mean packed is smaller / faster; both sides are measured in the same run.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time

import numpy as np
from neurofield.core.maps import format_rows
from neurofield.server import bodies, grids
from neurofield.server.schemas import MapPut

from benchmarks._live import live_server, request
from neurofield import core

MAX_CELLS = 4096 * 4096


def bodies_for(free: np.ndarray) -> dict[str, bytes]:
    out = {"packed": json.dumps({"grid": grids.packed_grid(free)}).encode()}
    if free.ndim == 2:
        out["rows"] = json.dumps({"grid": {"rows": format_rows(free)}}).encode()
    return out


def best_ms(fn, repeat: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1e3)
    return min(times)


def parse(raw: bytes) -> np.ndarray:
    body = bodies.parse(MapPut, raw)
    return grids.free_from_grid(body.grid, max_cells=MAX_CELLS)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1024² and 128³ only")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    shapes = [(1024, 1024), (128, 128, 128)]
    if not args.quick:
        shapes[1:1] = [(2048, 2048), (4096, 4096)]
    maps = {s: core.random_map(s, 0.25, seed=1) for s in shapes}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        env = {"NEUROFIELD_MAX_BODY_BYTES": str(64 << 20)}
        with live_server(tmp, **env) as (_proc, port):
            for shape, free in maps.items():
                name = "x".join(map(str, shape))
                for form, raw in bodies_for(free).items():
                    assert (parse(raw) == free).all()
                    parse_ms = best_ms(lambda raw=raw: parse(raw), args.repeat)

                    def put(raw=raw, form=form):
                        status, out = request(port, "PUT", f"/api/maps/b-{form}", raw)
                        assert status == 200, out[:200]

                    http_ms = best_ms(put, args.repeat)
                    rows.append((name, form, len(raw), parse_ms, http_ms))
    print(f"{'grid':>14} {'form':>7} {'body [MiB]':>11} {'parse [ms]':>11} {'PUT [ms]':>9}")
    for name, form, size, parse_ms, http_ms in rows:
        print(f"{name:>14} {form:>7} {size / 2**20:11.2f} {parse_ms:11.1f} {http_ms:9.1f}")
    print("\nrows / packed (> 1: packed smaller or faster)")
    by = {(n, f): (s, p, h) for n, f, s, p, h in rows}
    for name in dict.fromkeys(n for n, *_ in rows):
        if (name, "rows") not in by:
            continue
        r, p = by[(name, "rows")], by[(name, "packed")]
        print(
            f"{name:>14}  size {r[0] / p[0]:5.2f}   parse {r[1] / p[1]:5.2f}   "
            f"PUT {r[2] / p[2]:5.2f}"
        )


if __name__ == "__main__":
    main()
