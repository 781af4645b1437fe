"""Experiment runs started from the app: a queue, one worker thread, rows in SQLite.

Each run writes into ``root/<id>/`` exactly what ``neurofield reproduce`` writes; its
status, progress and summary live in the ``experiments`` table of the app's database.
Sweeps run in this process (no Dask), which gives the same numbers as the CLI for a seed.
"""

from __future__ import annotations

import json
import logging
import queue
import re
import secrets
import shutil
import threading
import time
from pathlib import Path

log = logging.getLogger("neurofield.experiments")

SCHEMA = """
CREATE TABLE IF NOT EXISTS experiments (
    id TEXT PRIMARY KEY,
    created REAL NOT NULL,
    updated REAL NOT NULL,
    status TEXT NOT NULL,
    stage TEXT NOT NULL,
    quick INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    figures TEXT NOT NULL,
    done INTEGER NOT NULL DEFAULT 0,
    total INTEGER NOT NULL DEFAULT 0,
    results TEXT,
    error TEXT
)
"""
FILE_NAME = re.compile(r"^[A-Za-z0-9_]+\.(png|csv|json|md|html)$")
PROGRESS_EVERY = 0.25  # [s] between progress writes


class ExperimentRuns:
    """Start, follow and list experiment runs (thread-safe).

    Parameters
    ----------
    db : server.db.Database (anything with a per-thread ``connection()``).
    root : folder holding one sub-folder of files per run.
    max_pending : runs queued or running at once; more raise ``LimitError``.
    keep_finished : finished (done or failed) runs kept, newest first; older ones and
        their files are deleted whenever a run finishes (None keeps all).

    Call :meth:`close` when done (the app does after its lifespan's ``yield``).
    """

    class LimitError(RuntimeError):
        pass

    def __init__(
        self, db, root: str | Path, *, max_pending: int = 4, keep_finished: int | None = None
    ):
        self.db = db
        self.root = Path(root)
        self.max_pending = max_pending
        self.keep_finished = keep_finished
        self._closed = False
        self._queue: queue.Queue[str | None] = queue.Queue()
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        conn = db.connection()
        with conn:
            conn.execute(SCHEMA)
            # A run that was queued or running when the last server stopped never finishes.
            conn.execute(
                "UPDATE experiments SET status='failed', stage='interrupted', updated=?, "
                "error='interrupted: the server stopped before the run finished' "
                "WHERE status IN ('queued', 'running')",
                (time.time(),),
            )
        self.prune()

    # -- reading -------------------------------------------------------------------------
    def _row(self, run_id: str) -> dict:
        cur = self.db.connection().execute("SELECT * FROM experiments WHERE id=?", (run_id,))
        row = cur.fetchone()
        if row is None:
            raise KeyError(run_id)
        return dict(zip([d[0] for d in cur.description], row, strict=True))

    def get(self, run_id: str) -> dict:
        """The run as the API shows it (``KeyError`` when unknown)."""
        row = self._row(run_id)
        total = row["total"]
        results = json.loads(row["results"]) if row["results"] else None
        files = results.get("files", []) if results else []
        return {
            "id": row["id"],
            "status": row["status"],
            "stage": row["stage"],
            "quick": bool(row["quick"]),
            "seed": row["seed"],
            "figures": json.loads(row["figures"]),
            "created": row["created"],
            "updated": row["updated"],
            "progress": {
                "done": row["done"],
                "total": total,
                "fraction": 1.0
                if row["status"] == "done"
                else (row["done"] / total if total else 0.0),
            },
            "error": row["error"],
            "files": files,
            "results": results,
        }

    def list(self) -> list[dict]:
        """Every run, newest first, without the results."""
        ids = [
            r[0]
            for r in self.db.connection().execute(
                "SELECT id FROM experiments ORDER BY created DESC, id"
            )
        ]
        out = []
        for run_id in ids:
            run = self.get(run_id)
            run.pop("results")
            out.append(run)
        return out

    def file_path(self, run_id: str, name: str) -> Path:
        """Path of one file of a finished run (``KeyError`` when not there)."""
        run = self.get(run_id)
        if run["status"] != "done" or not FILE_NAME.match(name) or name not in run["files"]:
            raise KeyError(name)
        path = self.root / run_id / name
        if not path.is_file():
            raise KeyError(name)
        return path

    # -- running -------------------------------------------------------------------------
    def start(self, *, quick: bool, seed: int, figures: list[str] | None) -> dict:
        """Queue a run and return it (``ValueError`` for bad input, ``LimitError`` if full)."""
        from neurofield.experiments._pipeline import normalize_figures

        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
            raise ValueError(f"seed: must be an integer in [0, 2**32), got {seed!r}")
        names = list(normalize_figures(figures))
        run_id = secrets.token_urlsafe(12)
        now = time.time()
        with self._lock:
            if self._closed:
                raise self.LimitError("experiments: the server is stopping")
            conn = self.db.connection()
            pending = conn.execute(
                "SELECT COUNT(*) FROM experiments WHERE status IN ('queued', 'running')"
            ).fetchone()[0]
            if pending >= self.max_pending:
                raise self.LimitError(
                    f"experiments: {pending} runs are queued or running (limit "
                    f"{self.max_pending}); wait for one to finish"
                )
            with conn:
                conn.execute(
                    "INSERT INTO experiments (id, created, updated, status, stage, quick, seed,"
                    " figures) VALUES (?, ?, ?, 'queued', 'queued', ?, ?, ?)",
                    (run_id, now, now, int(bool(quick)), seed, json.dumps(names)),
                )
            self._queue.put(run_id)
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._work, name="experiments", daemon=True)
                self._thread.start()
        return self.get(run_id)

    def _set(self, run_id: str, **fields) -> None:
        fields["updated"] = time.time()
        cols = ", ".join(f"{k}=?" for k in fields)
        conn = self.db.connection()
        with conn:
            conn.execute(f"UPDATE experiments SET {cols} WHERE id=?", (*fields.values(), run_id))

    def _work(self) -> None:
        while True:
            try:
                run_id = self._queue.get(timeout=5.0)
            except queue.Empty:
                with self._lock:
                    if self._queue.empty():
                        self._thread = None
                        return
                continue
            if run_id is None:  # close()
                return
            try:
                self._run(run_id)
            except Exception as exc:  # a failed run must not kill the worker
                if self._closed:
                    return  # the database is gone; the next start marks the run failed
                log.exception("experiment %s failed", run_id)
                self._set(
                    run_id, status="failed", stage="failed", error=f"{type(exc).__name__}: {exc}"
                )
            if not self._closed:
                self.prune()

    def prune(self) -> list[str]:
        """Delete the finished runs beyond the newest ``keep_finished`` and their files."""
        if self.keep_finished is None:
            return []
        conn = self.db.connection()
        old = [
            r[0]
            for r in conn.execute(
                "SELECT id FROM experiments WHERE status IN ('done', 'failed')"
                " ORDER BY updated DESC, id LIMIT -1 OFFSET ?",
                (self.keep_finished,),
            )
        ]
        with conn:
            conn.executemany("DELETE FROM experiments WHERE id=?", [(r,) for r in old])
        for run_id in old:
            shutil.rmtree(self.root / run_id, ignore_errors=True)
        return old

    def close(self, timeout: float = 5.0) -> None:
        """Take no more runs and let the worker end (a run in progress is abandoned: the
        next start marks it failed)."""
        with self._lock:
            self._closed = True
            thread = self._thread
        self._queue.put(None)
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout)

    def _run(self, run_id: str) -> None:
        from neurofield.experiments._pipeline import reproduce

        row = self._row(run_id)
        self._set(run_id, status="running", stage="sweeps")
        last = [0.0]

        def progress(done: int, total: int) -> None:
            now = time.monotonic()
            if done == total or now - last[0] >= PROGRESS_EVERY:
                last[0] = now
                stage = "figures" if done == total else "sweeps"
                self._set(run_id, done=done, total=total, stage=stage)

        summary = reproduce(
            self.root / run_id,
            quick=bool(row["quick"]),
            seed=row["seed"],
            figures=json.loads(row["figures"]),
            client=None,
            progress=progress,
        )
        self._set(run_id, status="done", stage="done", results=json.dumps(summary, sort_keys=True))
