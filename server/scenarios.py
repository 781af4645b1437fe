"""MAPF scenarios kept beside the map library: named MovingAI ``.scen`` texts in SQLite.

A scenario is the text of a MovingAI MAPF scenario file (``version 1``, then one agent a
line: bucket, map file, width, height, start x, start y, goal x, goal y, optimal length;
x the column, y the row). A k-agent instance is its first k lines, as the benchmark
defines it. It is stored as sent, with what the routes check against: the map file it
names, the map size it is for (every line must name the same one) and its line count.

There are no built-in scenarios: the built-in maps are generated, and the MovingAI
benchmark has no scenario files for them.
"""

from __future__ import annotations

import time
from typing import Any

from neurofield.core.mapf import Instance, parse_scenario
from neurofield.core.maps import parse_movingai_scen
from neurofield.server.errors import NotFound
from neurofield.server.library import check_name

_SCHEMA = """
CREATE TABLE IF NOT EXISTS scenarios (
    name    TEXT PRIMARY KEY,
    text    TEXT NOT NULL,      -- the .scen file as sent
    map     TEXT NOT NULL,      -- the map file its lines name (e.g. random-32-32-20.map)
    height  INTEGER NOT NULL,   -- the map size its lines name
    width   INTEGER NOT NULL,
    agents  INTEGER NOT NULL,   -- its lines (agents)
    updated REAL NOT NULL       -- unix time [s]
)
"""
_INFO = "name, map, height, width, agents, updated"


def _info(name, map_name, height, width, agents, updated) -> dict[str, Any]:
    return {
        "name": name,
        "map": map_name,
        "height": height,
        "width": width,
        "agents": agents,
        "updated": updated,
    }


def check_scenario_name(name: str) -> str:
    """``name`` when it is a valid scenario name (the map names' rule), else ValueError."""
    try:
        return check_name(name)
    except ValueError as exc:
        raise ValueError(str(exc).replace("map name", "scenario name")) from None


def parse(text: str, *, name: str) -> dict[str, Any]:
    """The facts of a ``.scen`` text (``ValueError`` naming the line that is wrong): its
    ``map``, ``height``, ``width`` and ``agents``."""
    lines = parse_movingai_scen(text, name=name)
    if not lines:
        raise ValueError(f"{name}: no agents in the scenario")
    first = lines[0]
    for k, line in enumerate(lines[1:], start=1):
        if (line.map_name, line.height, line.width) != (first.map_name, first.height, first.width):
            raise ValueError(
                f"{name}: agent {k} is for {line.map_name} ({line.height} x {line.width}), "
                f"agent 0 for {first.map_name} ({first.height} x {first.width}): one map a "
                "scenario"
            )
    return {
        "map": first.map_name,
        "height": first.height,
        "width": first.width,
        "agents": len(lines),
    }


class ScenarioLibrary:
    """Save, list, get and delete named scenarios; they live in ``db`` beside the maps."""

    def __init__(self, db) -> None:
        self.db = db
        with db.connection() as conn:
            conn.execute(_SCHEMA)

    def save(self, name: str, text: str) -> dict[str, Any]:
        """Store the ``.scen`` ``text`` under ``name`` (replacing one stored there); its
        info. ``ValueError`` when the text is not a one-map MovingAI scenario."""
        check_scenario_name(name)
        facts = parse(text, name=name)
        now = time.time()
        with self.db.connection() as conn:
            conn.execute(
                "INSERT INTO scenarios (name, text, map, height, width, agents, updated)"
                " VALUES (?, ?, ?, ?, ?, ?, ?) ON CONFLICT(name) DO UPDATE SET"
                " text=excluded.text, map=excluded.map, height=excluded.height,"
                " width=excluded.width, agents=excluded.agents, updated=excluded.updated",
                (name, text, facts["map"], facts["height"], facts["width"], facts["agents"], now),
            )
        return self.info(name)

    def _row(self, name: str, columns: str):
        check_scenario_name(name)
        row = (
            self.db.connection()
            .execute(f"SELECT {columns} FROM scenarios WHERE name = ?", (name,))
            .fetchone()
        )
        if row is None:
            raise KeyError(name)
        return row

    def info(self, name: str) -> dict[str, Any]:
        """``{"name", "map", "height", "width", "agents", "updated"}`` (KeyError)."""
        return _info(*self._row(name, _INFO))

    def text(self, name: str) -> str:
        """The ``.scen`` text as it was stored (KeyError)."""
        return self._row(name, "text")[0]

    def instance(self, name: str, agents: int | None = None) -> tuple[dict, Instance]:
        """``(info, instance)``: the instance of the first ``agents`` lines (all when None);
        KeyError for an unknown name, ``ValueError`` naming ``agents_count`` when the
        scenario has fewer lines."""
        info = self.info(name)
        if agents is not None and agents > info["agents"]:
            raise ValueError(
                f"agents_count: scenario {name!r} has {info['agents']} agents, "
                f"{agents} were asked for"
            )
        return info, parse_scenario(self.text(name), agents=agents, name=name)

    def list(self) -> list[dict[str, Any]]:
        """Every scenario's info, by name."""
        rows = self.db.connection().execute(f"SELECT {_INFO} FROM scenarios ORDER BY name")
        return [_info(*row) for row in rows.fetchall()]

    def delete(self, name: str) -> None:
        """Remove a scenario (KeyError if unknown)."""
        check_scenario_name(name)
        with self.db.connection() as conn:
            cur = conn.execute("DELETE FROM scenarios WHERE name = ?", (name,))
        if cur.rowcount == 0:
            raise KeyError(name)


def agents_of(body, free, scenarios: ScenarioLibrary, *, max_agents: int, where: str):
    """``(starts, goals, how core's starts[i] is named in an error)`` of a request that
    gives ``agents`` (each with ``start`` and ``goal``) or the first ``agents_count`` of
    the stored ``scenario`` (``NotFound`` for an unknown one; ``ValueError`` for both or
    neither, more than ``max_agents``, or a scenario for another map size than ``free``'s,
    which is ``where``: e.g. ``"the grid"``)."""
    if (body.agents is None) == (body.scenario is None):
        raise ValueError("agents: give exactly one of `agents` and `scenario`")
    if body.agents is not None:
        if body.agents_count is not None:
            raise ValueError("agents_count: only with `scenario` (agents lists them all)")
        return [a.start for a in body.agents], [a.goal for a in body.agents], r"agents[\2].\1"
    try:
        info, inst = scenarios.instance(body.scenario, body.agents_count)
    except KeyError:
        raise NotFound(f"scenario: no scenario named {body.scenario!r}") from None
    if len(inst.starts) > max_agents:
        raise ValueError(
            f"agents_count: scenario {body.scenario!r} has {len(inst.starts)} agents, at most "
            f"{max_agents} plan in one request; give agents_count"
        )
    if (info["height"], info["width"]) != free.shape:
        raise ValueError(
            f"scenario: {body.scenario!r} is for {info['map']}, a {info['height']} x "
            f"{info['width']} map; {where} is {free.shape[0]} x {free.shape[1]}"
        )
    return inst.starts, inst.goals, rf"scenario {body.scenario!r} agent \2's \1"
