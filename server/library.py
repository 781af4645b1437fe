"""The map library: named grids of any ndim (with optional start, goal(s), cost layer and
metadata) kept in SQLite.

Built-in maps (``BUILTIN_MAPS``: ``paper-demo``, the 3-D ``building-3d`` and the periodic
``torus-demo``) are built from ``core`` on every read, never stored, and are read-only:
saving over or deleting one raises ``Conflict``.

A map's ``shape`` is stored as JSON; ``height`` and ``width`` are its last two axes (the
plane a page shows; a 1-D map is 1 x n). Libraries written before N-D maps have no
``shape`` column: opening one adds it and fills it from ``height`` and ``width``; those
from before cost layers get the ``goals`` and ``cost`` columns (empty: one goal, no costs).
"""

from __future__ import annotations

import copy
import functools
import json
import logging
import re
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from neurofield.server.constants import NAME_PATTERN
from neurofield.server.db import Database
from neurofield.server.errors import Conflict
from neurofield.server.grids import plane

from neurofield import core

log = logging.getLogger("neurofield.server")

_NAME = re.compile(NAME_PATTERN)
_EXISTS = "name: a map named {name!r} already exists; send overwrite=true to replace it"
PAPER_DEMO = "paper-demo"
PAPER_DEMO_SOURCE = "neurofield.core.paper_setup(seed=0)"


BUILDING_3D = "building-3d"
BUILDING_SHAPE = (12, 32, 40)  # 2 storeys of 6 cells, a 32 x 40 floor plan
TORUS_DEMO = "torus-demo"
TORUS_SHAPE = (40, 60)


def _paper_demo() -> tuple[np.ndarray, tuple, tuple, dict]:
    free, start, goal = core.paper_setup(seed=0)
    return free, start, goal, {"source": PAPER_DEMO_SOURCE}


def _building_3d() -> tuple[np.ndarray, tuple, tuple, dict]:
    free = core.random_building(BUILDING_SHAPE, seed=1)
    start, goal = core.far_apart_pair(free)
    meta = {
        "source": f"neurofield.core.random_building({BUILDING_SHAPE}, seed=1)",
        "axes": "0 up (storeys of 6 cells), 1-2 the floor plan (row, col)",
    }
    return free, start, goal, meta


def _torus_demo() -> tuple[np.ndarray, tuple, tuple, dict]:
    free = core.random_map(TORUS_SHAPE, 0.3, seed=4)
    start, goal = core.far_apart_pair(free, periodic=True)
    meta = {
        "source": f"neurofield.core.random_map({TORUS_SHAPE}, 0.3, seed=4)",
        "periodic": [True, True],
    }
    return free, start, goal, meta


#: name -> () -> (free, start, goal, meta): the read-only maps every library has. A
#: ``meta["periodic"]`` is how the map wraps (sessions opened on it take it).
BUILTIN_MAPS: dict[str, Callable[[], tuple[np.ndarray, tuple, tuple, dict]]] = {
    PAPER_DEMO: _paper_demo,
    BUILDING_3D: _building_3d,
    TORUS_DEMO: _torus_demo,
}

_SCHEMA = """
CREATE TABLE IF NOT EXISTS maps (
    name    TEXT PRIMARY KEY,
    height  INTEGER NOT NULL,
    width   INTEGER NOT NULL,
    free    BLOB NOT NULL,      -- np.packbits(free.ravel(), bitorder="little"), C order
    start   TEXT,               -- JSON cell ([row, col] in 2-D) or NULL
    goal    TEXT,
    meta    TEXT NOT NULL,      -- JSON object
    created REAL NOT NULL,      -- unix time [s]
    updated REAL NOT NULL,
    shape   TEXT,               -- JSON [d0, d1, ...] (NULL only before the migration)
    goals   TEXT,               -- JSON list of cells when there are several goals, else NULL
    cost    BLOB,               -- the cost layer as little-endian float32, C order (inf =
                                -- blocked), or NULL: every cost 1
    unknown BLOB                -- the cells an imported map left unknown (ROS -1, PGM grey),
                                -- packed like free (bit 1 = unknown), or NULL: none
)
"""
_ADD_SHAPE = "ALTER TABLE maps ADD COLUMN shape TEXT"
_ADD_LATER = {
    "goals": "ALTER TABLE maps ADD COLUMN goals TEXT",
    "cost": "ALTER TABLE maps ADD COLUMN cost BLOB",
    "unknown": "ALTER TABLE maps ADD COLUMN unknown BLOB",
}
_FILL_SHAPE = "UPDATE maps SET shape = json_array(height, width) WHERE shape IS NULL"


def check_name(name: str) -> str:
    """``name`` when it is a valid map name, else ``ValueError`` naming the problem."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(
            f"name: {name!r} is not a valid map name (1-64 characters: letters, digits, "
            "'_', '.', '-'; starting with a letter or digit)"
        )
    return name


def _cell(value) -> list[int] | None:
    return None if value is None else [int(v) for v in value]


@functools.lru_cache(maxsize=len(BUILTIN_MAPS))
def _built(name: str):
    """A built-in map, built once (the builders are deterministic); callers copy ``free``."""
    free, start, goal, meta = BUILTIN_MAPS[name]()
    free.flags.writeable = False
    return free, tuple(start), tuple(goal), meta


_INFO_KEYS = ("name", "shape", "height", "width", "updated", "builtin")


def _info(name: str, shape: str, updated: float) -> dict[str, Any]:
    shape = [int(n) for n in json.loads(shape)]
    h, w = plane(shape)
    return {
        "name": name,
        "shape": shape,
        "height": h,
        "width": w,
        "updated": updated,
        "builtin": False,
    }


class MapLibrary:
    """Save, list, get and delete named maps; survives restarts (the data lives in ``db``)."""

    def __init__(self, db: Database) -> None:
        self.db = db
        with db.connection() as conn:
            conn.execute(_SCHEMA)
            columns = {row[1] for row in conn.execute("PRAGMA table_info(maps)")}
            if "shape" not in columns:  # a library from before N-D maps
                conn.execute(_ADD_SHAPE)
            for column, add in _ADD_LATER.items():  # ... from before cost layers, unknowns
                if column not in columns:
                    conn.execute(add)
            conn.execute(_FILL_SHAPE)
        self._move_stored_builtins()

    # -- built-in maps -----------------------------------------------------------------
    @staticmethod
    def is_builtin(name: str) -> bool:
        return name in BUILTIN_MAPS

    def _refuse_builtin(self, name: str, action: str) -> None:
        if name in BUILTIN_MAPS:
            raise Conflict(
                f"name: {name!r} is a built-in map and cannot be {action}; "
                "save your map under another name"
            )

    def _move_stored_builtins(self) -> None:
        """Older versions stored ``paper-demo`` as a row (and let users overwrite it): drop
        an unchanged copy, keep a changed one under a free name so no data is lost."""
        for name, build in BUILTIN_MAPS.items():
            try:
                stored = self._stored(name)
            except KeyError:
                continue
            free, start, goal, _ = build()
            same = (
                stored["free"].shape == free.shape
                and bool((stored["free"] == free).all())
                and stored["start"] == tuple(start)
                and stored["goal"] == tuple(goal)
            )
            with self.db.connection() as conn:
                if same:
                    conn.execute("DELETE FROM maps WHERE name = ?", (name,))
                    continue
                new = self._free_name(conn, f"{name}-saved")
                conn.execute("UPDATE maps SET name = ? WHERE name = ?", (new, name))
            log.warning(
                "map library: the stored %r differs from the built-in; kept as %r", name, new
            )

    @staticmethod
    def _free_name(conn, base: str) -> str:
        taken = {r[0] for r in conn.execute("SELECT name FROM maps")}
        name, n = base, 1
        while name in taken or name in BUILTIN_MAPS:
            n += 1
            name = f"{base}-{n}"
        return name

    @staticmethod
    def _builtin(name: str) -> dict[str, Any]:
        free, start, goal, meta = _built(name)
        free = free.copy()
        h, w = plane(free.shape)
        return {
            "name": name,
            "shape": list(free.shape),
            "height": h,
            "width": w,
            "free": free,
            "start": tuple(start),
            "goal": tuple(goal),
            "goals": (tuple(goal),),
            "cost": None,
            "unknown": None,
            "meta": copy.deepcopy(meta),
            "created": 0.0,
            "updated": 0.0,
            "builtin": True,
        }

    # -- user maps -----------------------------------------------------------------------
    def exists(self, name: str) -> bool:
        check_name(name)
        if name in BUILTIN_MAPS:
            return True
        row = self.db.connection().execute("SELECT 1 FROM maps WHERE name = ?", (name,))
        return row.fetchone() is not None

    def check_writable(self, name: str, *, overwrite: bool) -> None:
        """``Conflict`` when a save under ``name`` would be refused (before costly work)."""
        self._refuse_builtin(name, "replaced")
        if not overwrite and self.exists(name):
            raise Conflict(_EXISTS.format(name=name))

    def save(
        self,
        name: str,
        free,
        start=None,
        goal=None,
        meta: dict | None = None,
        *,
        overwrite: bool = True,
        goals=(),
        cost=None,
        unknown=None,
    ) -> dict:
        """Store ``free`` (bool, any ndim, True = free) under ``name``, with its ``start``,
        ``goal`` (the first goal) and further ``goals`` (cells), its ``cost`` layer (an
        array of ``free``'s shape, or None) and the cells its file left ``unknown`` (bool,
        ``free``'s shape; None or none set: every cell known). Unknown cells are free or
        obstacles as the import chose; the mask says only that the map did not know.

        An existing user map is replaced when ``overwrite`` (else ``Conflict``); a built-in
        map is never replaced (``Conflict``).
        """
        check_name(name)
        self._refuse_builtin(name, "replaced")
        free = np.asarray(free, dtype=bool)
        if free.ndim < 1 or free.size == 0:
            raise ValueError(f"free must be a non-empty array, got shape {free.shape}")
        if cost is not None:
            cost = np.asarray(cost)
            if cost.shape != free.shape:
                raise ValueError(f"cost: expected the grid's shape {free.shape}, got {cost.shape}")
            cost = np.ascontiguousarray(cost, dtype="<f4").tobytes()
        if unknown is not None:
            unknown = np.asarray(unknown, dtype=bool)
            if unknown.shape != free.shape:
                raise ValueError(
                    f"unknown: expected the grid's shape {free.shape}, got {unknown.shape}"
                )
            packed = np.packbits(unknown.ravel(), bitorder="little").tobytes()
            unknown = packed if unknown.any() else None
        every = list(
            dict.fromkeys(tuple(int(v) for v in g) for g in ([goal] if goal else []) + list(goals))
        )
        meta = dict(meta or {})
        blob = np.packbits(free.ravel(), bitorder="little").tobytes()
        now = time.time()
        h, w = plane(free.shape)
        values = (
            name,
            h,
            w,
            json.dumps([int(n) for n in free.shape], separators=(",", ":")),
            blob,
            json.dumps(_cell(start)) if start is not None else None,
            json.dumps(_cell(goal)) if goal is not None else None,
            json.dumps(meta),
            now,
            now,
            json.dumps([list(g) for g in every]) if len(every) > 1 else None,
            cost,
            unknown,
        )
        insert = (
            "INSERT INTO maps (name, height, width, shape, free, start, goal, meta, created,"
            " updated, goals, cost, unknown) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"
        )
        with self.db.connection() as conn:
            if overwrite:
                conn.execute(
                    insert + " ON CONFLICT(name) DO UPDATE SET height=excluded.height,"
                    " width=excluded.width, shape=excluded.shape, free=excluded.free,"
                    " start=excluded.start,"
                    " goal=excluded.goal, meta=excluded.meta, updated=excluded.updated,"
                    " goals=excluded.goals, cost=excluded.cost, unknown=excluded.unknown",
                    values,
                )
            elif conn.execute(insert + " ON CONFLICT(name) DO NOTHING", values).rowcount == 0:
                raise Conflict(
                    f"name: a map named {name!r} already exists; send overwrite=true to replace it"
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
        """``{"name", "shape", "height", "width", "updated", "builtin"}`` of one map
        (KeyError)."""
        if name in BUILTIN_MAPS:
            stored = self._builtin(name)
            return {k: stored[k] for k in _INFO_KEYS}
        return _info(*self._row(name, "name, shape, updated"))

    def _stored(self, name: str) -> dict[str, Any]:
        n, shape, blob, start, goal, meta, created, updated, goals, cost, unknown = self._row(
            name, "name, shape, free, start, goal, meta, created, updated, goals, cost, unknown"
        )
        shape = tuple(json.loads(shape))
        cells = int(np.prod(shape))
        bits = np.unpackbits(np.frombuffer(blob, dtype=np.uint8), count=cells, bitorder="little")
        h, w = plane(shape)
        goal = None if goal is None else tuple(json.loads(goal))
        if goals is not None:
            goals = tuple(tuple(g) for g in json.loads(goals))
        else:
            goals = () if goal is None else (goal,)
        if cost is not None:
            cost = np.frombuffer(cost, dtype="<f4").astype(np.float64).reshape(shape)
        if unknown is not None:
            packed = np.frombuffer(unknown, dtype=np.uint8)
            unknown = np.unpackbits(packed, count=cells, bitorder="little").astype(bool)
            unknown = unknown.reshape(shape)
        return {
            "name": n,
            "shape": list(shape),
            "height": h,
            "width": w,
            "free": bits.astype(bool).reshape(shape),
            "start": None if start is None else tuple(json.loads(start)),
            "goal": goal,
            "goals": goals,
            "cost": cost,
            "unknown": unknown,
            "meta": json.loads(meta),
            "created": created,
            "updated": updated,
            "builtin": False,
        }

    def get(self, name: str) -> dict[str, Any]:
        """``{"name", "free", "start", "goal", "goals", "cost", "unknown", "meta", "shape",
        "height", "width", "created", "updated", "builtin"}`` (KeyError if unknown):
        ``goals`` every goal (the first is ``goal``), ``cost`` the float64 cost layer or
        None, ``unknown`` the cells the imported file left unknown (bool) or None."""
        check_name(name)
        if name in BUILTIN_MAPS:
            return self._builtin(name)
        return self._stored(name)

    def list(self) -> list[dict[str, Any]]:
        """Every map's ``{"name", "shape", "height", "width", "updated", "builtin"}``, by
        name."""
        rows = (
            self.db.connection()
            .execute("SELECT name, shape, updated FROM maps ORDER BY name")
            .fetchall()
        )
        maps = [_info(*row) for row in rows]
        maps += [self.info(name) for name in BUILTIN_MAPS]
        return sorted(maps, key=lambda m: m["name"])

    def delete(self, name: str) -> None:
        """Remove a user map (KeyError if unknown, ``Conflict`` for a built-in)."""
        check_name(name)
        self._refuse_builtin(name, "deleted")
        with self.db.connection() as conn:
            cur = conn.execute("DELETE FROM maps WHERE name = ?", (name,))
        if cur.rowcount == 0:
            raise KeyError(name)
