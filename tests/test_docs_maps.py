"""docs/maps.md's commands work verbatim on the maps shipped in examples/."""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
from neurofield.core.maps import read_map
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def page_commands() -> list[list[str]]:
    text = (ROOT / "docs" / "maps.md").read_text()
    block = re.search(r"```console\n(.*?)```", text, re.DOTALL).group(1)
    return [
        shlex.split(line.removeprefix("$ "))
        for line in block.splitlines()
        if line.startswith("$ .venv/bin/neurofield ")
    ]


def run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    assert argv[0] == ".venv/bin/neurofield"
    cmd = [sys.executable, "-m", "neurofield.cli", *argv[1:]]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=300)


def test_the_page_shows_the_four_commands_on_files_in_the_repository():
    commands = page_commands()
    assert [c[1] for c in commands] == ["plan", "plan", "plan", "bench"]
    for argv in commands:
        path = argv[2] if argv[1] == "plan" else argv[3]
        assert (ROOT / path).exists(), path


def test_the_page_plan_commands_reach_their_goals_verbatim(tmp_path):
    # run from a scratch folder that holds the repository's examples/, so --png lands there
    (tmp_path / "examples").symlink_to(EXAMPLES)
    floor, arena, maze = (c for c in page_commands() if c[1] == "plan")
    out = run(floor, tmp_path)
    assert out.returncode == 0, out.stderr
    assert "reached: yes" in out.stdout and "start [m]: (1.175, 0.425)" in out.stdout
    out = run(arena, tmp_path)
    assert out.returncode == 0, out.stderr
    assert "reached: yes" in out.stdout and "cost: 51.0122" in out.stdout
    with Image.open(tmp_path / "path.png") as png:
        assert png.size == (784, 784)  # 49 cells at 16 px (--png aims at about 1024 px)
    out = run(maze, tmp_path)
    assert out.returncode == 0, out.stderr
    answer = json.loads(out.stdout)
    assert answer["reached"] and answer["path"][0] == [0, 0] and answer["path"][-1] == [99, 99]
    free = read_map(EXAMPLES / "maze.png", threshold=0.3).free
    assert all(free[r, c] for r, c in answer["path"])  # through the maze, not its grey walls
    assert read_map(EXAMPLES / "maze.png").free.all()  # the default 0.5: grey walls are free


def test_the_page_bench_command_matches_every_sampled_scenario():
    (bench,) = (c for c in page_commands() if c[1] == "bench")
    out = run(bench, ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.rstrip().endswith("all scenarios match")


def test_make_maps_makes_the_shipped_maps():
    sys.path.insert(0, str(EXAMPLES))
    try:
        import make_maps
    finally:
        sys.path.remove(str(EXAMPLES))
    free, unknown = make_maps.floor()
    shipped = read_map(EXAMPLES / "floor.yaml")
    np.testing.assert_array_equal(shipped.free, free)
    np.testing.assert_array_equal(shipped.unknown, unknown)
    assert (shipped.resolution, shipped.origin) == (0.05, (0.0, 0.0, 0.0))
    with Image.open(EXAMPLES / "maze.png") as png:
        np.testing.assert_array_equal(np.asarray(png), make_maps.maze())
    assert (EXAMPLES / "arena.map").read_bytes() == (
        ROOT / "tests" / "data" / "movingai" / "arena.map"
    ).read_bytes()
