"""Make the example maps that docs/maps.md and docs/nd.md plan on (run it to regenerate them).

- ``floor.yaml`` + ``floor.pgm``: a ROS map_server floor plan, 5 m x 4 m at 0.05 m/cell:
  two rooms joined by a door, a corridor, and an unscanned (unknown) corner;
- ``maze.png``: a 100 x 100 maze whose walls are mid-dark grey (v = 150: blocked with
  ``--threshold 0.3``, free with the default 0.5), start (0, 0), goal (99, 99);
- ``arena.map`` is MovingAI's ``dao/arena`` (a copy of ``tests/data/movingai/arena.map``);
- ``tower.3dmap``: a 3-D building (``core.random_building((12, 24, 30), seed=3)``: two
  storeys of rooms, pillars, stairwells; axis 0 up) as a MovingAI voxel map;
- ``torus.npy``: the built-in ``torus-demo`` (``core.random_map((40, 60), 0.3, seed=4)``), to
  plan on with ``--periodic``.

Run: ``.venv/bin/python examples/make_maps.py``
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
from neurofield.core.maps import write_map, write_ros_map
from PIL import Image

from neurofield import core

HERE = Path(__file__).resolve().parent


def floor() -> tuple[np.ndarray, np.ndarray]:
    """(free, unknown) of the floor plan, 80 rows x 100 columns, row 0 at the top (north)."""
    free = np.ones((80, 100), dtype=bool)
    free[:2, :] = free[-2:, :] = free[:, :2] = free[:, -2:] = False  # outer walls
    free[20:, 40:42] = False  # the wall between the west and the east room ...
    free[50:58, 40:42] = True  # ... with a door
    free[20:22, 40:] = False  # the east room's north wall ...
    free[20:22, 70:78] = True  # ... with a door to the corridor
    unknown = np.zeros_like(free)
    unknown[2:10, 80:98] = True  # never scanned
    free[unknown] = False
    return free, unknown


def maze(seed: int = 7) -> np.ndarray:
    """Grey levels of a 100 x 100 maze: passages 255 on even rows and columns, walls 150."""
    rng = np.random.default_rng(seed)
    n = 50  # cells; cell (i, j) is pixel (2i, 2j)
    grey = np.full((100, 100), 150, dtype=np.uint8)
    seen = np.zeros((n, n), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    grey[0, 0] = 255
    while stack:  # depth-first maze: every cell reachable, one way between any two
        i, j = stack[-1]
        options = [
            (i + di, j + dj)
            for di, dj in ((0, 1), (1, 0), (0, -1), (-1, 0))
            if 0 <= i + di < n and 0 <= j + dj < n and not seen[i + di, j + dj]
        ]
        if not options:
            stack.pop()
            continue
        a, b = options[rng.integers(len(options))]
        seen[a, b] = True
        grey[2 * a, 2 * b] = grey[i + a, j + b] = 255
        stack.append((a, b))
    grey[99, :] = grey[:, 99] = 255  # an open strip along the south and east edges
    return grey


def main() -> None:
    free, unknown = floor()
    write_ros_map(
        HERE / "floor.yaml", free, resolution=0.05, origin=(0.0, 0.0, 0.0), unknown=unknown
    )
    Image.fromarray(maze(), mode="L").save(HERE / "maze.png")
    shutil.copyfile(HERE.parent / "tests" / "data" / "movingai" / "arena.map", HERE / "arena.map")
    write_map(HERE / "tower.3dmap", core.random_building((12, 24, 30), seed=3))
    write_map(HERE / "torus.npy", core.random_map((40, 60), 0.3, seed=4))


if __name__ == "__main__":
    main()
