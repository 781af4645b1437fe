"""The map library: named grids (with optional start, goal and metadata) kept in SQLite."""

from __future__ import annotations

import json
import re
import time
from typing import Any

import numpy as np

from server.db import Database

NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"
_NAME = re.compile(NAME_PATTERN)

_SCHEMA = """
CREATE TABLE IF NOT EXISTS maps (
    name    TEXT PRIMARY KEY,
    height  INTEGER NOT NULL,
    width   INTEGER NOT NULL,
    free    BLOB NOT NULL,      -- np.packbits(free.ravel(), bitorder="little")
    start   TEXT,               -- JSON [row, col] or NULL
    goal    TEXT,
    meta    TEXT NOT NULL,      -- JSON object
    created REAL NOT NULL,      -- unix time [s]
    updated REAL NOT NULL
)
"""


def check_name(name: str) -> str:
    """``name`` when it is a valid map name, else ``ValueError`` naming the problem."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(
            f"name: {name!r} is not a valid map name (1-64 characters: letters, digits, "
            "'_', '.', '-'; starting with a letter or digit)"
        )
    return name


def _cell(value) -> list[int] | None:
    return None if value is None else [int(value[0]), int(value[1])]


class MapLibrary:
    """Save, list, get and delete named maps; survives restarts (the data lives in ``db``)."""

    def __init__(self, db: Database) -> None:
        self.db = db
        with db.connection() as conn:
            conn.execute(_SCHEMA)
            conn.execute(
                "CREATE TABLE IF NOT EXISTS library_flags (key TEXT PRIMARY KEY, value TEXT)"
            )

    def save(self, name: str, free, start=None, goal=None, meta: dict | None = None) -> dict:
        """Store ``free`` (bool (H, W), True = free) under ``name``, replacing an older map."""
        check_name(name)
        free = np.asarray(free, dtype=bool)
        if free.ndim != 2 or free.size == 0:
            raise ValueError(f"free must be a non-empty 2-D array, got shape {free.shape}")
        meta = dict(meta or {})
        blob = np.packbits(free.ravel(), bitorder="little").tobytes()
        now = time.time()
        with self.db.connection() as conn:
            conn.execute(
                "INSERT INTO maps (name, height, width, free, start, goal, meta, created, updated)"
                " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)"
                " ON CONFLICT(name) DO UPDATE SET height=excluded.height, width=excluded.width,"
                " free=excluded.free, start=excluded.start, goal=excluded.goal,"
                " meta=excluded.meta, updated=excluded.updated",
                (
                    name,
                    free.shape[0],
                    free.shape[1],
                    blob,
                    json.dumps(_cell(start)) if start is not None else None,
                    json.dumps(_cell(goal)) if goal is not None else None,
                    json.dumps(meta),
                    now,
                    now,
                ),
            )
        return self.info(name)

    def _row(self, name: str, columns: str):
        check_name(name)
        row = (
            self.db.connection()
            .execute(f"SELECT {columns} FROM maps WHERE name = ?", (name,))
            .fetchone()
        )
        if row is None:
            raise KeyError(name)
        return row

    def info(self, name: str) -> dict[str, Any]:
        """``{"name", "height", "width", "updated"}`` of one map (KeyError if unknown)."""
        n, h, w, updated = self._row(name, "name, height, width, updated")
        return {"name": n, "height": h, "width": w, "updated": updated}

    def get(self, name: str) -> dict[str, Any]:
        """``{"name", "free", "start", "goal", "meta", "height", "width", "created",
        "updated"}`` (KeyError if unknown)."""
        n, h, w, blob, start, goal, meta, created, updated = self._row(
            name, "name, height, width, free, start, goal, meta, created, updated"
        )
        bits = np.unpackbits(np.frombuffer(blob, dtype=np.uint8), count=h * w, bitorder="little")
        return {
            "name": n,
            "height": h,
            "width": w,
            "free": bits.astype(bool).reshape(h, w),
            "start": None if start is None else tuple(json.loads(start)),
            "goal": None if goal is None else tuple(json.loads(goal)),
            "meta": json.loads(meta),
            "created": created,
            "updated": updated,
        }

    def list(self) -> list[dict[str, Any]]:
        """Every map's ``{"name", "height", "width", "updated"}``, sorted by name."""
        rows = (
            self.db.connection()
            .execute("SELECT name, height, width, updated FROM maps ORDER BY name")
            .fetchall()
        )
        return [{"name": n, "height": h, "width": w, "updated": u} for n, h, w, u in rows]

    def delete(self, name: str) -> None:
        """Remove a map (KeyError if unknown)."""
        check_name(name)
        with self.db.connection() as conn:
            cur = conn.execute("DELETE FROM maps WHERE name = ?", (name,))
        if cur.rowcount == 0:
            raise KeyError(name)

    def flag(self, key: str) -> str | None:
        row = (
            self.db.connection()
            .execute("SELECT value FROM library_flags WHERE key = ?", (key,))
            .fetchone()
        )
        return None if row is None else row[0]

    def set_flag(self, key: str, value: str) -> None:
        with self.db.connection() as conn:
            conn.execute(
                "INSERT INTO library_flags (key, value) VALUES (?, ?)"
                " ON CONFLICT(key) DO UPDATE SET value=excluded.value",
                (key, value),
            )
