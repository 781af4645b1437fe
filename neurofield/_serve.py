"""`neurofield serve`: the page, the REST/websocket API and the 3-D scene in one process."""

from __future__ import annotations

import argparse
import contextlib
import sys


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--host",
        default=None,
        help="interface to bind (default 127.0.0.1; 0.0.0.0 = every interface)",
    )
    parser.add_argument("--port", type=int, default=None, help="page and API port (default 8000)")
    parser.add_argument(
        "--viser-port", type=int, default=None, help="3-D scene port (default 8080)"
    )
    parser.add_argument(
        "--log-level", default="info", choices=["critical", "error", "warning", "info", "debug"]
    )
    parser.epilog = (
        "Settings also come from NEUROFIELD_* environment variables, e.g. "
        "NEUROFIELD_DATA_DIR (map library), NEUROFIELD_MAX_SESSIONS."
    )


def _urls(app) -> list[str]:
    settings = app.state.settings
    host = settings.host
    shown = "127.0.0.1" if host in ("0.0.0.0", "::", "") else host
    if ":" in shown:
        shown = f"[{shown}]"
    base = f"http://{shown}:{settings.port}"
    scene_port = getattr(app.state.scene, "port", None)
    lines = [f"  page       {base}/", f"  API docs   {base}/docs"]
    lines.append(
        f"  3-D scene  http://{shown}:{scene_port}/" if scene_port else "  3-D scene  (not running)"
    )
    lines.append(f"  data       {settings.data_dir}")
    return lines


def run(args: argparse.Namespace) -> int:
    import uvicorn

    from neurofield.server.app import create_app
    from neurofield.server.limits import guarded_http_protocol
    from neurofield.server.settings import Settings

    overrides = {
        k: v
        for k, v in (("host", args.host), ("port", args.port), ("viser_port", args.viser_port))
        if v is not None
    }
    settings = Settings(**overrides)
    # A plan thread in pure Python (MAXNET's controller, the field's noisy replans) holds
    # the GIL for whole switch intervals; every step of a request on the event loop waits
    # one out. 0.5 ms instead of 5 ms: health p99 during /api/plan/many MAXNET 1024 starts
    # 159 -> 38 ms, the field with -64 bit noise 112 -> 37 ms (benchmarks/bench_health.py)
    sys.setswitchinterval(settings.gil_switch_interval_seconds)

    def announce(app) -> None:
        print("neurofield is running (Ctrl-C stops it):", *_urls(app), sep="\n", flush=True)

    app = create_app(settings, on_ready=announce)
    config = uvicorn.Config(
        app,
        host=settings.host,
        port=settings.port,
        log_level=args.log_level,
        http=guarded_http_protocol(settings.header_timeout_seconds),
        ws_max_size=1024 * 1024,  # client messages are small JSON commands
        limit_concurrency=settings.limit_concurrency,
        timeout_keep_alive=settings.keep_alive_seconds,
        timeout_graceful_shutdown=5,
        server_header=False,  # no "server: uvicorn" (nothing to tell a probe)
    )
    server = uvicorn.Server(config)
    with contextlib.suppress(KeyboardInterrupt):  # uvicorn re-raises Ctrl-C after shutdown
        server.run()
    if not server.started:
        print(
            "neurofield serve: error: the server did not start (see the log above)", file=sys.stderr
        )
        return 1
    print("neurofield stopped", flush=True)
    return 0
