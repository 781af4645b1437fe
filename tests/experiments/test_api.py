"""`POST /api/experiments`: a background run reports progress, finishes, equals the CLI."""

from __future__ import annotations

import time

import pytest
from fastapi.testclient import TestClient
from neurofield.server.app import create_app
from neurofield.server.settings import Settings

from .conftest import SEED

pytestmark = pytest.mark.slow


def _app(data_dir):
    return create_app(
        Settings(
            data_dir=data_dir,
            scene=False,
            demo=False,
            viser_port=None,
            allowed_hosts=["testserver"],  # the TestClient's host name
        )
    )


def _wait(client, run_id: str, timeout: float = 240.0) -> tuple[dict, list[dict]]:
    seen = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        r = client.get(f"/api/experiments/{run_id}")
        assert r.status_code == 200, r.text
        run = r.json()
        seen.append(run)
        if run["status"] in ("done", "failed"):
            return run, seen
        time.sleep(0.2)
    raise AssertionError(f"run {run_id} not finished after {timeout} s: {seen[-1]}")


@pytest.fixture(scope="module")
def api_run(tmp_path_factory):
    data_dir = tmp_path_factory.mktemp("api-data")
    with TestClient(_app(data_dir)) as client:
        r = client.post(
            "/api/experiments", json={"quick": True, "seed": SEED, "figures": ["fig4", "fig3"]}
        )
        assert r.status_code == 202, r.text
        started = r.json()
        run, seen = _wait(client, started["id"])
        files = {
            name: client.get(f"/api/experiments/{run['id']}/files/{name}")
            for name in ("fig4.csv", "fig3.csv", "fig4.png", "report.md")
        }
        listed = client.get("/api/experiments").json()
    return {
        "data_dir": data_dir,
        "started": started,
        "run": run,
        "seen": seen,
        "files": files,
        "listed": listed,
    }


def test_the_run_starts_queued_and_reports_progress_until_done(api_run):
    started, run, seen = api_run["started"], api_run["run"], api_run["seen"]
    assert started["status"] in ("queued", "running") and started["results"] is None
    assert run["status"] == "done", run["error"]
    total = run["progress"]["total"]
    assert total > 0 and run["progress"]["done"] == total and run["progress"]["fraction"] == 1
    dones = [s["progress"]["done"] for s in seen]
    assert dones == sorted(dones)  # progress never goes backwards
    assert any(s["status"] == "running" and s["progress"]["done"] < total for s in seen)
    assert [e["id"] for e in api_run["listed"]] == [run["id"]]


def test_api_results_equal_the_cli_for_the_same_seed(api_run, quick_run):
    files = api_run["files"]
    for name in ("fig4.csv", "fig3.csv"):
        assert files[name].status_code == 200
        assert files[name].content == (quick_run.out / name).read_bytes(), name
    rows = api_run["run"]["results"]["fig4"]["rows"]
    cli = quick_run.csv("fig4.csv")
    assert len(rows) == len(cli)
    for a, b in zip(rows, cli, strict=True):
        assert a["model"] == b["model"] and a["bits"] == float(b["bits"])
        assert a["spurious_mean"] == pytest.approx(float(b["spurious_mean"]), rel=1e-9)
        assert a["replan_success_rate"] == pytest.approx(float(b["replan_success_rate"]))
    assert files["fig4.png"].headers["content-type"] == "image/png"
    assert files["fig4.png"].content[:8] == b"\x89PNG\r\n\x1a\n"
    assert "fig 4 (state)" in files["report.md"].text


def test_runs_live_in_the_database_and_survive_a_restart(api_run):
    run = api_run["run"]
    with TestClient(_app(api_run["data_dir"])) as client:
        again = client.get(f"/api/experiments/{run['id']}").json()
        assert again["status"] == "done" and again["results"] == run["results"]
        r = client.get(f"/api/experiments/{run['id']}/files/fig3.csv")
        assert r.status_code == 200 and r.content == api_run["files"]["fig3.csv"].content


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"seed": -1}, "seed"),
        ({"seed": "x"}, "seed"),
        ({"figures": ["fig9"]}, "figures[0]"),
        ({"figures": []}, "figures"),
        ({"quick": True, "extra": 1}, "extra"),
    ],
)
def test_bad_start_requests_get_422_naming_the_field(tmp_path, body, field):
    with TestClient(_app(tmp_path)) as client:
        r = client.post("/api/experiments", json=body)
        assert r.status_code == 422
        assert r.json()["detail"].startswith(f"{field}:"), r.json()


def test_unknown_runs_and_files_are_404(api_run, tmp_path):
    run_id = api_run["run"]["id"]
    with TestClient(_app(api_run["data_dir"])) as client:
        r = client.get("/api/experiments/nope")
        assert r.status_code == 404 and "no run with id 'nope'" in r.json()["detail"]
        r = client.get(f"/api/experiments/{run_id}/files/fig1.png")  # not in this run
        assert r.status_code == 404 and "no file 'fig1.png'" in r.json()["detail"]
        r = client.get(f"/api/experiments/{run_id}/files/..%2Fneurofield.sqlite3")
        assert r.status_code == 404
