"""What do clients that ask for a big LTA and never read it cost the server? RSS per load.

Run: ``.venv/bin/python -m benchmarks.bench_slow_readers [--readers 20] [--side 4096]``

Starts a real ``neurofield serve`` (scene off) with a ``side`` x ``side`` session stepped
100 ticks, then opens ``readers`` connections that each send ``GET /api/sessions/{id}/lta``
(JSON, then base64) with a 4 KiB receive buffer and read nothing. It prints the server's
RSS before (the peer, measured in the same run), while the readers hang on, after they
close, and after a send timeout cut them off by itself (``--send-timeout``, the setting
``NEUROFIELD_SEND_TIMEOUT_SECONDS``). Issue 25's target: within +200 MB with 20 readers on
4096 x 4096, and back to about the peer once they are gone.
"""

from __future__ import annotations

import argparse
import socket
import tempfile
import time

import numpy as np

from benchmarks._live import create_session, live_server, request, rss_mib


def slow_reader(port: int, path: str) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.connect(("127.0.0.1", port))
    sock.sendall(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
    return sock


def settle(pid: int, seconds: float) -> float:
    """The RSS once it stops moving (within 5 MiB over 1 s), at most ``seconds`` on."""
    end = time.monotonic() + seconds
    last = rss_mib(pid)
    while time.monotonic() < end:
        time.sleep(1.0)
        now = rss_mib(pid)
        if abs(now - last) < 5:
            return now
        last = now
    return last


def run(readers: int, side: int, send_timeout: float, hold: float) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = {"NEUROFIELD_SEND_TIMEOUT_SECONDS": str(send_timeout)}
        with live_server(tmp, **env) as (proc, port):
            sid = create_session(port, np.ones((side, side), dtype=bool), (side // 2, side // 2))
            status, _ = request(port, "POST", f"/api/sessions/{sid}/step", b'{"ticks": 100}')
            assert status == 200
            request(port, "GET", f"/api/sessions/{sid}/lta?encoding=base64")  # warm the path
            peer = settle(proc.pid, 10)
            print(f"{readers} slow readers of a {side} x {side} LTA (RSS of the server, MiB)")
            print(f"{'encoding':10} {'idle':>8} {'readers':>9} {'closed':>8} {'timed out':>10}")
            for encoding in ("json", "base64"):
                path = f"/api/sessions/{sid}/lta?encoding={encoding}"
                idle = settle(proc.pid, 10)
                socks = [slow_reader(port, path) for _ in range(readers)]
                time.sleep(hold)  # every answer has started and filled the socket buffers
                held = rss_mib(proc.pid)
                for s in socks:
                    s.close()
                closed = settle(proc.pid, 20)
                socks = [slow_reader(port, path) for _ in range(readers)]
                # the server cuts them off by itself, each once its socket stays full for
                # send_timeout (some answers start later: they wait for a worker thread)
                time.sleep(3 * send_timeout + hold)
                cut = settle(proc.pid, 20)
                for s in socks:
                    s.close()
                print(
                    f"{encoding:10} {idle:8.0f} {held:9.0f} {closed:8.0f} {cut:10.0f}"
                    f"   (+{held - idle:.0f} held, +{closed - idle:.0f} after close,"
                    f" +{cut - idle:.0f} after the timeout)"
                )
            print(f"peer: the idle server {peer:.0f} MiB; target: held within +200 MiB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--readers", type=int, default=20)
    parser.add_argument("--side", type=int, default=4096)
    parser.add_argument("--send-timeout", type=float, default=10.0)
    parser.add_argument("--hold", type=float, default=5.0, help="seconds the readers hang on")
    args = parser.parse_args()
    run(args.readers, args.side, args.send_timeout, args.hold)


if __name__ == "__main__":
    main()
