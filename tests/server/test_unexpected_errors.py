"""An unexpected exception in a route is a 500 with a ``detail`` and the keep-alive
connection stays usable (uvicorn closes a connection whose app raised), over real HTTP."""

from __future__ import annotations

import http.client
import json
import threading
import time

import uvicorn
from fastapi import FastAPI
from neurofield.server import errors

from tests.conftest import free_port


def _serve(app: FastAPI) -> tuple[uvicorn.Server, threading.Thread, int]:
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="critical"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    for _ in range(600):
        if server.started:
            return server, thread, port
        time.sleep(0.05)
    raise RuntimeError("uvicorn did not start")


def test_a_bug_is_a_500_with_a_detail_and_the_connection_goes_on(caplog):
    app = FastAPI()
    errors.install(app)

    @app.get("/bug")
    def bug():
        raise TypeError("int() argument must be a string")

    @app.get("/fine")
    def fine():
        return {"ok": True}

    server, thread, port = _serve(app)
    try:
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        conn.request("GET", "/bug")
        r = conn.getresponse()
        body = json.loads(r.read())
        assert r.status == 500
        assert body["detail"].startswith("server: an internal error (TypeError)"), body
        assert "int() argument" not in body["detail"]  # no internals on the wire
        conn.request("GET", "/fine")  # the same connection
        r = conn.getresponse()
        assert r.status == 200 and json.loads(r.read()) == {"ok": True}
        conn.close()
    finally:
        server.should_exit = True
        thread.join(30)
    logged = [rec for rec in caplog.records if rec.exc_info and rec.exc_info[0] is TypeError]
    assert logged, "the traceback is logged"
