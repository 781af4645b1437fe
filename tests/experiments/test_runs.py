"""The app's run store: limits, restarts, bad input (no sweep needed for these)."""

from __future__ import annotations

import time

import pytest
from neurofield.experiments import ExperimentRuns
from neurofield.server.db import Database


def _insert(db: Database, run_id: str, status: str, created: float = 1000.0) -> None:
    conn = db.connection()
    with conn:
        conn.execute(
            "INSERT INTO experiments (id, created, updated, status, stage, quick, seed, figures)"
            " VALUES (?, ?, ?, ?, ?, 1, 0, '[\"fig4\"]')",
            (run_id, created, created, status, status),
        )


def test_a_run_left_running_by_a_stopped_server_is_marked_interrupted(tmp_path):
    db = Database(tmp_path / "db.sqlite3")
    ExperimentRuns(db, tmp_path / "runs")
    _insert(db, "old-run", "running")
    runs = ExperimentRuns(db, tmp_path / "runs")  # what the next server start does
    run = runs.get("old-run")
    assert run["status"] == "failed" and run["stage"] == "interrupted"
    assert "server stopped" in run["error"] and run["files"] == [] and run["results"] is None
    with pytest.raises(KeyError):
        runs.file_path("old-run", "fig4.csv")


def test_starting_more_runs_than_the_limit_is_refused_without_queueing(tmp_path):
    db = Database(tmp_path / "db.sqlite3")
    runs = ExperimentRuns(db, tmp_path / "runs", max_pending=2)
    _insert(db, "a", "queued")
    _insert(db, "b", "running", created=2000.0)
    with pytest.raises(ExperimentRuns.LimitError, match=r"2 runs are queued or running"):
        runs.start(quick=True, seed=0, figures=["fig5"])
    assert [r["id"] for r in runs.list()] == ["b", "a"]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"seed": -1, "figures": None}, r"seed: must be an integer in \[0, 2\*\*32\)"),
        ({"seed": True, "figures": None}, r"seed: must be an integer"),
        ({"seed": 0, "figures": ["fig7"]}, r"figures: unknown name\(s\) \['fig7'\]"),
        ({"seed": 0, "figures": []}, r"figures: give at least one figure name"),
    ],
)
def test_bad_start_arguments_raise_value_errors_naming_them(tmp_path, kwargs, message):
    runs = ExperimentRuns(Database(tmp_path / "db.sqlite3"), tmp_path / "runs")
    with pytest.raises(ValueError, match=message):
        runs.start(quick=True, **kwargs)
    assert runs.list() == []


def test_a_small_run_finishes_and_serves_only_its_own_files(tmp_path):
    runs = ExperimentRuns(Database(tmp_path / "db.sqlite3"), tmp_path / "runs")
    run = runs.start(quick=True, seed=3, figures=["fig5", "fig6"])
    deadline = time.monotonic() + 60
    while runs.get(run["id"])["status"] not in ("done", "failed"):
        assert time.monotonic() < deadline, runs.get(run["id"])
        time.sleep(0.1)
    done = runs.get(run["id"])
    assert done["status"] == "done", done["error"]
    assert {"fig5.png", "fig6.png", "fig5.json", "report.md"} <= set(done["files"])
    fig6 = done["results"]["fig6"]
    assert fig6["moves_diagonal"] > fig6["moves_straight"]
    assert runs.file_path(run["id"], "fig5.png").read_bytes()[:4] == b"\x89PNG"
    for name in ("fig1.png", "../db.sqlite3", "results.json.bak"):
        with pytest.raises(KeyError):
            runs.file_path(run["id"], name)
