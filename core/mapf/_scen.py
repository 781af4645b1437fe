"""MovingAI MAPF scenarios: a ``.scen`` file's first ``k`` lines are a ``k``-agent instance.

The MAPF benchmark (Stern et al., SoCS 2019) uses the grid benchmark's scenario format
(``core.maps.parse_movingai_scen``: one tab-separated line per agent, x the column, y the
row); the ``.map`` files are read by ``core.maps.read_movingai_map``.
"""

from __future__ import annotations

import numbers
import os
from dataclasses import dataclass
from pathlib import Path

from neurofield.core.maps import parse_movingai_scen, read_movingai_map


@dataclass(frozen=True)
class Instance:
    """A MAPF instance: ``starts[i]`` and ``goals[i]`` are agent ``i``'s ``(row, col)``."""

    starts: list[tuple[int, int]]
    goals: list[tuple[int, int]]
    map_name: str


def parse_scenario(text: str, *, agents: int | None = None, name: str = "scen") -> Instance:
    """The instance of the first ``agents`` lines (all when None) of a ``.scen`` text.

    >>> line = "0\\tm.map\\t4\\t3\\t{}\\t{}\\t{}\\t{}\\t4\\n"
    >>> text = "version 1\\n" + line.format(1, 2, 3, 0) + line.format(0, 0, 0, 2)
    >>> parse_scenario(text, agents=1)
    Instance(starts=[(2, 1)], goals=[(0, 3)], map_name='m.map')
    """
    lines = parse_movingai_scen(text, name=name)
    if agents is not None:
        if isinstance(agents, bool) or not isinstance(agents, numbers.Integral) or agents < 1:
            raise ValueError(f"agents must be a positive integer, got {agents!r}")
        if agents > len(lines):
            raise ValueError(f"agents: {name} has {len(lines)} agents, {agents} were asked for")
        lines = lines[:agents]
    if not lines:
        raise ValueError(f"{name}: no agents in the scenario")
    return Instance(
        [s.start for s in lines], [s.goal for s in lines], lines[0].map_name if lines else ""
    )


def read_scenario(path: str | os.PathLike, *, agents: int | None = None) -> Instance:
    """The instance of the first ``agents`` lines of a MovingAI MAPF ``.scen`` file."""
    path = Path(path)
    return parse_scenario(path.read_text(encoding="ascii"), agents=agents, name=path.name)


def read_instance(map_path, scen_path, *, agents: int | None = None):
    """``(free, instance)`` of a MovingAI MAPF map and scenario, the scenario checked to
    name the map's size."""
    free = read_movingai_map(map_path, max_cells=None)
    scen_path = Path(scen_path)
    lines = parse_movingai_scen(scen_path.read_text(encoding="ascii"), name=scen_path.name)
    if lines and (lines[0].height, lines[0].width) != free.shape:
        raise ValueError(
            f"{scen_path.name} is for a {lines[0].height} x {lines[0].width} map, "
            f"{Path(map_path).name} is {free.shape[0]} x {free.shape[1]}"
        )
    return free, read_scenario(scen_path, agents=agents)
