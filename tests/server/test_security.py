"""Origin and Host checks (server.security): unit rules and a real server under attack."""

from __future__ import annotations

import http.client
import json
import socket

import pytest
from neurofield.server.security import allowed_origins, host_allowed, origin_allowed
from neurofield.server.settings import Settings
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect


def settings(**kwargs) -> Settings:
    kwargs.setdefault("port", 8000)
    kwargs.setdefault("viser_port", 8080)
    return Settings(**kwargs)


def test_default_hosts_are_the_loopback_names_and_the_bound_host():
    s = settings(host="127.0.0.1")
    for host in ("127.0.0.1:8000", "localhost:8000", "LOCALHOST", "[::1]:8000", None):
        assert host_allowed(host, s), host
    for host in ("evil.example:8000", "127.0.0.1.evil.example", "", "[::2]:8000"):
        assert not host_allowed(host, s), host
    named = settings(host="robot.lan")
    assert host_allowed("robot.lan:8000", named) and not host_allowed("other.lan", named)
    # Docker binds every interface: the wildcard is not a name, loopback names still are
    docker = settings(host="0.0.0.0")
    assert host_allowed("localhost:8000", docker) and not host_allowed("0.0.0.0:8000", docker)


def test_default_origins_are_this_servers_page_and_scene_ports():
    s = settings(host="127.0.0.1")
    for origin in (
        "http://127.0.0.1:8000",
        "http://localhost:8080",
        "http://[::1]:8000",
        "HTTP://LocalHost:8000/",
        None,
    ):
        assert origin_allowed(origin, s), origin
    for origin in (
        "http://127.0.0.1:9000",
        "https://127.0.0.1:8000",
        "http://evil.example",
        "null",
        "",
    ):
        assert not origin_allowed(origin, s), origin
    assert "http://localhost" in allowed_origins(settings(host="127.0.0.1", port=80))


def test_allow_lists_come_from_comma_separated_environment_variables(monkeypatch):
    monkeypatch.setenv("NEUROFIELD_ALLOWED_ORIGINS", "http://robot.lan:8000, https://ui.example")
    monkeypatch.setenv("NEUROFIELD_ALLOWED_HOSTS", "robot.lan,*.example")
    s = Settings()
    assert s.allowed_origins == ["http://robot.lan:8000", "https://ui.example"]
    assert origin_allowed("https://ui.example", s)
    assert not origin_allowed("http://127.0.0.1:8000", s)  # the list replaces the default
    assert host_allowed("robot.lan:8000", s) and host_allowed("a.b.example", s)
    assert not host_allowed("example.org", s) and not host_allowed("robot.lan.evil", s)
    assert host_allowed("localhost", s)  # loopback names always: no rebinding page sends them
    monkeypatch.setenv("NEUROFIELD_ALLOWED_HOSTS", "*")
    monkeypatch.setenv("NEUROFIELD_ALLOWED_ORIGINS", "*")
    assert host_allowed("anything:1", Settings()) and origin_allowed("http://x", Settings())


def request(server, method, path, *, body=b"", headers=None):
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
    try:
        conn.request(method, path, body=body, headers=headers or {})
        r = conn.getresponse()
        return r.status, json.loads(r.read() or b"null")
    finally:
        conn.close()


def multipart(name: str, data: bytes) -> tuple[bytes, str]:
    boundary = "nfboundary"
    body = (
        (
            f'--{boundary}\r\nContent-Disposition: form-data; name="files"; filename="{name}"\r\n'
            f"Content-Type: application/octet-stream\r\n\r\n"
        ).encode()
        + data
        + f"\r\n--{boundary}--\r\n".encode()
    )
    return body, f"multipart/form-data; boundary={boundary}"


def upgrade_status(server, path: str, host: str) -> int:
    """Status of a websocket upgrade that names ``host`` (a client sending its own Host)."""
    with socket.create_connection(("127.0.0.1", server.port), timeout=10) as sock:
        sock.sendall(
            f"GET {path} HTTP/1.1\r\nHost: {host}\r\nUpgrade: websocket\r\n"
            "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
            "Sec-WebSocket-Version: 13\r\n\r\n".encode()
        )
        return int(sock.recv(1024).split(b" ", 2)[1])


EVIL = "http://evil.example"


@pytest.mark.slow
def test_a_page_on_another_origin_cannot_change_anything(server_factory):
    server = server_factory()
    own = f"http://127.0.0.1:{server.port}"
    body, ctype = multipart("m.txt", b"..\n..\n")
    # a "simple" cross-site request: multipart import and a text/plain POST
    status, out = request(
        server,
        "POST",
        "/api/maps/stolen/import",
        body=body,
        headers={"Origin": EVIL, "Content-Type": ctype},
    )
    assert status == 403
    assert out["detail"] == (
        "origin: 'http://evil.example' may not change this server's state; set "
        "NEUROFIELD_ALLOWED_ORIGINS to allow it"
    )
    status, _ = request(
        server,
        "POST",
        "/api/experiments",
        body=b'{"quick": true}',
        headers={"Origin": EVIL, "Content-Type": "text/plain"},
    )
    assert status == 403
    sid = request(server, "GET", "/api/sessions")[1][0]["id"]
    for method, path in (("POST", f"/api/sessions/{sid}/play"), ("DELETE", f"/api/sessions/{sid}")):
        assert request(server, method, path, headers={"Origin": "null"})[0] == 403
    assert request(server, "GET", "/api/maps/stolen")[0] == 404
    assert request(server, "GET", "/api/experiments")[1] == []
    assert request(server, "GET", f"/api/sessions/{sid}")[1]["playing"] is False
    # reads and the server's own page still work
    assert request(server, "GET", "/api/maps", headers={"Origin": EVIL})[0] == 200
    status, _ = request(
        server,
        "POST",
        "/api/maps/mine/import",
        body=body,
        headers={"Origin": own, "Content-Type": ctype},
    )
    assert status == 201
    # the websocket upgrade is refused for a foreign origin, accepted for our own
    url = f"ws://127.0.0.1:{server.port}/api/sessions/{sid}/stream"
    with pytest.raises(InvalidStatus) as info:
        connect(url, origin=EVIL, open_timeout=10)
    assert info.value.response.status_code == 403
    with connect(url, origin=own, open_timeout=10) as ws:
        assert json.loads(ws.recv(timeout=10))["type"] == "status"


@pytest.mark.slow
def test_dns_rebinding_is_refused_by_the_host_check_and_allow_lists_open_it(server_factory):
    server = server_factory()
    status, out = request(server, "GET", "/api/maps", headers={"Host": "evil.example:1234"})
    assert status == 400
    assert out["detail"] == (
        "host: 'evil.example:1234' is not a name of this server; set "
        "NEUROFIELD_ALLOWED_HOSTS to serve it"
    )
    long_host = "a" * 5000
    status, out = request(server, "GET", "/api/health", headers={"Host": long_host})
    assert status == 400 and len(out["detail"]) < 200  # never echoes unbounded input
    sid = request(server, "GET", "/api/sessions")[1][0]["id"]
    assert upgrade_status(server, f"/api/sessions/{sid}/stream", "evil.example") == 403
    assert upgrade_status(server, f"/api/sessions/{sid}/stream", "127.0.0.1") == 101
    opened = server_factory(
        extra_env={
            "NEUROFIELD_ALLOWED_HOSTS": "robot.lan",
            "NEUROFIELD_ALLOWED_ORIGINS": "http://robot.lan:8000",
        }
    )
    headers = {"Host": "robot.lan:8000", "Origin": "http://robot.lan:8000"}
    sid = request(opened, "GET", "/api/sessions", headers=headers)[1][0]["id"]
    assert request(opened, "POST", f"/api/sessions/{sid}/step", headers=headers)[0] == 200
    assert request(opened, "GET", "/api/maps", headers={"Host": "evil.example"})[0] == 400


@pytest.mark.slow
def test_a_server_on_every_interface_like_the_docker_image_serves_localhost(server_factory):
    server = server_factory(host="0.0.0.0")
    own = {"Host": f"localhost:{server.port}", "Origin": f"http://localhost:{server.port}"}
    sid = request(server, "GET", "/api/sessions", headers=own)[1][0]["id"]
    assert request(server, "POST", f"/api/sessions/{sid}/step", headers=own)[0] == 200
    # the image's HEALTHCHECK asks 127.0.0.1 without an Origin
    assert request(server, "GET", "/api/health")[0] == 200
    assert request(server, "GET", "/api/health", headers={"Host": "10.1.2.3:8000"})[0] == 400
