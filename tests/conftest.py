"""Fixtures shared by every test folder: free ports, a real `neurofield serve`, Chromium."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "artifacts"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def port_is_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
        return True


@dataclass
class LiveServer:
    """A `neurofield serve` subprocess on free loopback ports."""

    process: subprocess.Popen
    port: int
    viser_port: int
    data_dir: Path
    log_path: Path
    env: dict = field(default_factory=dict)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    @property
    def ws_url(self) -> str:
        return f"ws://127.0.0.1:{self.port}"

    @property
    def viser_url(self) -> str:
        return f"http://127.0.0.1:{self.viser_port}"

    def log(self) -> str:
        return self.log_path.read_text(errors="replace") if self.log_path.exists() else ""

    def stop(self, sig: int = signal.SIGINT, timeout: float = 20.0) -> int:
        if self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=10)
        return self.process.returncode


def start_server(
    data_dir: Path,
    *,
    port: int | None = None,
    viser_port: int | None = None,
    extra_env: dict[str, str] | None = None,
    timeout: float = 180.0,
    host: str = "127.0.0.1",
) -> LiveServer:
    """Start `neurofield serve` as a subprocess and wait until /api/health answers 200 (503
    while its plan kernels compile: minutes from a cold numba cache on a busy machine).

    A port ``free_port`` chose can be taken before the server binds it (any outgoing
    connection on the machine may get it as its ephemeral port): the start is then tried
    again on other free ports, up to five times; a port the caller gave is not."""
    for attempt in range(5):
        server = _start_server_once(
            data_dir,
            port=port or free_port(),
            viser_port=viser_port or free_port(),
            extra_env=extra_env,
            timeout=timeout,
            host=host,
        )
        if isinstance(server, LiveServer):
            return server
        if (port and server == "port") or (viser_port and server == "viser_port") or attempt == 4:
            break
    raise RuntimeError(f"neurofield serve could not bind its {server} (in use)")


def _start_server_once(data_dir, *, port, viser_port, extra_env, timeout, host):
    """A ready server, or which of its ports was in use (``"port"`` / ``"viser_port"``)."""
    data_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, NEUROFIELD_DATA_DIR=str(data_dir), PYTHONUNBUFFERED="1")
    env.update(extra_env or {})
    log_path = data_dir / f"serve-{port}.log"
    # The child keeps its own copy of the descriptor, so the parent's file can close now
    # (an unclosed file is a ResourceWarning, and warnings are errors).
    cmd = [
        sys.executable,
        "-m",
        "neurofield.cli",
        "serve",
        "--host",
        host,
        "--port",
        str(port),
        "--viser-port",
        str(viser_port),
    ]
    with open(log_path, "wb") as log:
        process = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT)
    server = LiveServer(process, port, viser_port, data_dir, log_path, env)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            if f"bind on address ('{host}', {port}): address already in use" in server.log():
                return "port"
            raise RuntimeError(f"neurofield serve exited early:\n{server.log()}")
        # the answer must be this process's (bound: uvicorn says so), not another
        # server's that holds the port
        if f"Uvicorn running on http://{host}:{port}" not in server.log():
            time.sleep(0.2)
            continue
        try:
            with urllib.request.urlopen(f"{server.url}/api/health", timeout=2) as r:
                if r.status == 200:
                    if f"3-D scene not started on port {viser_port}" in server.log():
                        server.stop()
                        return "viser_port"
                    return server
        except OSError:
            time.sleep(0.2)
    server.stop()
    raise RuntimeError(f"neurofield serve did not answer within {timeout} s:\n{server.log()}")


@pytest.fixture
def server_factory(tmp_path) -> Iterator[Callable[..., LiveServer]]:
    """Start as many real servers as a test needs; all are stopped afterwards."""
    started: list[LiveServer] = []

    def make(data_dir: Path | None = None, **kwargs) -> LiveServer:
        server = start_server(data_dir or tmp_path / "data", **kwargs)
        started.append(server)
        return server

    yield make
    for server in started:
        server.stop()


def _call(server: LiveServer, method: str, path: str, body=None):
    """``(status, parsed JSON or None)`` of one request to ``server`` (4xx/5xx too)."""
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(
        server.url + path, data=data, method=method, headers={"content-type": "application/json"}
    )
    try:
        with urllib.request.urlopen(req, timeout=120) as r:
            raw = r.read()
            return r.status, (json.loads(raw) if raw else None)
    except urllib.error.HTTPError as exc:
        raw = exc.read()
        return exc.code, (json.loads(raw) if raw else None)


def reset_server(server: LiveServer, timeout: float = 300.0) -> None:
    """Leave ``server`` as a first start leaves it: every session, stored map and scenario
    deleted, a session on the paper demo open again (as ``settings.demo`` opens one), and no
    plan running or queued (an abandoned plan would hold the next module's back)."""
    status, sessions = _call(server, "GET", "/api/sessions")
    assert status == 200, sessions
    for s in sessions:
        status, out = _call(server, "DELETE", f"/api/sessions/{s['id']}")
        assert status in (204, 404), out  # 404: evicted meanwhile
    status, maps = _call(server, "GET", "/api/maps")
    assert status == 200, maps
    for m in maps:
        if not m["builtin"]:
            status, out = _call(server, "DELETE", f"/api/maps/{m['name']}")
            assert status == 204, out
    status, scenarios = _call(server, "GET", "/api/scenarios")
    assert status == 200, scenarios
    for sc in scenarios:
        status, out = _call(server, "DELETE", f"/api/scenarios/{sc['name']}")
        assert status == 204, out
    status, out = _call(server, "POST", "/api/sessions", {"map": "paper-demo"})
    assert status == 201, out
    deadline = time.monotonic() + timeout
    while True:
        status, health = _call(server, "GET", "/api/health")
        lanes = (health or {}).get("plans", {}).values()
        if status == 200 and all(x["running"] == 0 and x["queued"] == 0 for x in lanes):
            return
        if time.monotonic() > deadline:
            raise AssertionError(f"plans still running after {timeout} s: {health}")
        time.sleep(0.1)


@pytest.fixture(scope="session")
def _shared_servers(tmp_path_factory) -> Iterator[Callable[[], LiveServer]]:
    """The one real server the modules share (started on first use, again if it died)."""
    started: list[LiveServer] = []

    def get() -> LiveServer:
        if not started or started[-1].process.poll() is not None:
            started.append(start_server(tmp_path_factory.mktemp("live") / "data"))
        return started[-1]

    yield get
    for server in started:
        server.stop()


@pytest.fixture(scope="module")
def live_server(_shared_servers) -> Iterator[LiveServer]:
    """A real server for a test module: one process the modules share (a start costs
    seconds of CPU, ~50 modules use one), reset after each module (``reset_server``) so
    the next finds what a first start serves.  A module that needs a process of its own
    (its log, its first start) overrides it with ``own_live_server``."""
    server = _shared_servers()
    yield server
    # first the module's pages (an open page could start a session of its own again)
    _CHROMIUM.close_contexts()
    if server.process.poll() is None:
        reset_server(server)


@pytest.fixture(scope="module")
def own_live_server(tmp_path_factory) -> Iterator[LiveServer]:
    """A real server started for one test module alone."""
    server = start_server(tmp_path_factory.mktemp("live") / "data")
    yield server
    server.stop()


def chromium_or_skip() -> str:
    """Path of Chromium; skip when it is missing locally, fail when CI=true."""
    if Path(CHROMIUM).exists():
        return CHROMIUM
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"CI=true but {CHROMIUM} is missing: browser tests must run in CI")
    pytest.skip(f"{CHROMIUM} not installed (apt-get install chromium)")


class _Chromium:
    """One headless Chromium for a run of consecutive browser tests.  Playwright's sync API
    keeps its event loop marked running in this thread while it is open (``asyncio.run``
    then refuses), so it is closed before the first test that does not ask for it."""

    def __init__(self) -> None:
        self._pw = None
        self._browser = None

    def get(self):
        if self._browser is None or not self._browser.is_connected():
            self.close()
            executable = chromium_or_skip()
            if shutil.which(executable) is None:
                pytest.fail(f"{executable} is not executable")
            from playwright.sync_api import sync_playwright

            self._pw = sync_playwright().start()
            self._browser = self._pw.chromium.launch(
                executable_path=executable, args=CHROMIUM_ARGS, headless=True
            )
        return self._browser

    def close_contexts(self) -> None:
        if self._browser is not None and self._browser.is_connected():
            for context in list(self._browser.contexts):
                context.close()

    def close(self) -> None:
        browser, pw, self._browser, self._pw = self._browser, self._pw, None, None
        try:
            if browser is not None:
                browser.close()
        finally:
            if pw is not None:
                pw.stop()


_CHROMIUM = _Chromium()


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    if "browser" not in item.fixturenames:
        _CHROMIUM.close()


def pytest_runtest_teardown(item, nextitem):
    # the contexts a module left open go with it, as they did with a browser of its own
    if nextitem is None or getattr(nextitem, "module", None) is not getattr(item, "module", None):
        _CHROMIUM.close_contexts()


def pytest_sessionfinish(session):
    _CHROMIUM.close()


@pytest.fixture
def browser():
    """A headless Debian Chromium driven by Python Playwright; consecutive browser tests
    share one (every test opens its own context: no cookies, storage or pages carry over)."""
    return _CHROMIUM.get()


@pytest.fixture
def artifacts_dir(request) -> Path:
    """Where a test writes screenshots and other artifacts (kept after the run)."""
    d = ARTIFACTS / request.node.name.replace("/", "_").replace("[", "_").replace("]", "")
    d.mkdir(parents=True, exist_ok=True)
    return d
