"""What the app's lifespan owns: created at start, closed after it; files kept private."""

from __future__ import annotations

import json
import os
import stat
import sys
import time

from fastapi.testclient import TestClient
from neurofield.server import memory
from neurofield.server.app import create_app
from neurofield.server.db import Database
from serversupport import app_settings


def test_lifespan_creates_and_closes_the_experiment_runs_and_limiters(tmp_path):
    app = create_app(app_settings(data_dir=tmp_path / "d", scene=False, demo=False))
    with TestClient(app) as c:
        runs = app.state.experiment_runs
        assert app.state.plan_pool._max_workers == max(2, (os.cpu_count() or 1) - 1)
        assert app.state.heavy_limiter.total_tokens == (os.cpu_count() or 1)
        assert c.get("/api/experiments").json() == []
    assert app.state.plan_pool._shutdown
    assert runs._closed  # closed after the lifespan: no run can start on a closed database
    try:
        runs.start(quick=True, seed=0, figures=["fig1"])
    except runs.LimitError as exc:
        assert str(exc) == "experiments: the server is stopping"
    else:  # pragma: no cover - the assertion reports it
        raise AssertionError("a closed ExperimentRuns accepted a run")


def test_only_the_newest_finished_experiment_runs_are_kept(tmp_path):
    data = tmp_path / "d"
    db = Database(data / "neurofield.sqlite3")
    app = create_app(app_settings(data_dir=data, scene=False, demo=False, keep_experiments=2))
    with TestClient(app):
        pass  # creates the table
    conn = db.connection()
    now = time.time()
    with conn:
        for i in range(5):
            conn.execute(
                "INSERT INTO experiments (id, created, updated, status, stage, quick, seed,"
                " figures) VALUES (?, ?, ?, 'done', 'done', 1, 0, ?)",
                (f"run{i}", now + i, now + i, json.dumps(["fig1"])),
            )
            (data / "experiments" / f"run{i}").mkdir(parents=True)
    db.close()
    with TestClient(app) as c:
        assert [r["id"] for r in c.get("/api/experiments").json()] == ["run4", "run3"]
    assert sorted(p.name for p in (data / "experiments").iterdir()) == ["run3", "run4"]


def test_the_library_file_is_readable_by_its_owner_only(tmp_path):
    data = tmp_path / "d"
    with TestClient(create_app(app_settings(data_dir=data, scene=False))) as c:
        c.put("/api/maps/m", json={"grid": {"rows": [".."]}})
        for name in ("neurofield.sqlite3", "neurofield.sqlite3-wal"):
            mode = stat.S_IMODE((data / name).stat().st_mode)
            assert mode == 0o600, f"{name} is {oct(mode)}"
    old = tmp_path / "old"
    old.mkdir()
    (old / "neurofield.sqlite3").touch(mode=0o644)
    os.chmod(old / "neurofield.sqlite3", 0o644)
    Database(old / "neurofield.sqlite3").close()
    assert stat.S_IMODE((old / "neurofield.sqlite3").stat().st_mode) == 0o600


def test_freed_memory_goes_back_to_the_os_when_a_session_is_deleted(tmp_path, monkeypatch):
    trims = []
    monkeypatch.setattr(memory, "release_freed_memory", lambda: trims.append(1) or True)
    with TestClient(create_app(app_settings(data_dir=tmp_path / "d", scene=False))) as c:
        sid = c.get("/api/sessions").json()[0]["id"]
        assert trims == []
        assert c.delete(f"/api/sessions/{sid}").status_code == 204
        assert trims == [1]
    monkeypatch.undo()
    assert memory.release_freed_memory() is (sys.platform == "linux")  # glibc's malloc_trim


def test_the_start_up_heap_is_kept_out_of_collections_while_the_app_runs(tmp_path):
    import gc

    app = create_app(
        app_settings(data_dir=tmp_path / "d", scene=False, demo=False, freeze_heap=True)
    )
    with TestClient(app) as c:
        frozen = gc.get_freeze_count()
        assert frozen > 10_000  # the modules' objects at least (numba, FastAPI, pydantic)
        assert (
            c.post(
                "/api/plan", json={"grid": {"rows": [".."]}, "start": [0, 0], "goal": [0, 1]}
            ).json()["reached"]
            is True
        )
    assert gc.get_freeze_count() == 0  # given back to the collector with the lifespan
