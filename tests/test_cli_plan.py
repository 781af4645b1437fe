"""`neurofield plan MAP ...` on every map format, cells and metres, errors as exit code 2."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from neurofield.core.maps import parse_rows, write_map, write_ros_map
from PIL import Image

from neurofield.cli import main

ROWS = [
    "......",
    ".####.",
    ".#....",
    ".#.##.",
    "......",
]
FREE = parse_rows(ROWS)


def _run(capsys, *argv):
    code = main(["plan", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_prints_reached_cost_steps_and_path(tmp_path, capsys):
    (tmp_path / "m.txt").write_text("\n".join(ROWS) + "\n")
    code, out, err = _run(capsys, tmp_path / "m.txt", "--start", "2,2", "--goal", "0,0")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0] == f"map: {tmp_path / 'm.txt'} (txt, 5 x 6)"
    assert "reached: yes" in lines
    # chebyshev: out of the pocket downwards, round the wall's foot and up the left column:
    # (2,2) (3,2) (4,1) (3,0) (2,0) (1,0) (0,0), 6 moves.
    assert "cost: 6" in lines and "steps: 6" in lines
    assert f"length [cells]: {4 + 2 * math.sqrt(2):.6g}" in lines  # 4 straight, 2 diagonal
    path = next(line for line in lines if line.startswith("path: "))
    cells = [tuple(map(int, p.split(","))) for p in path.removeprefix("path: ").split()]
    assert cells[0] == (2, 2) and cells[-1] == (0, 0) and len(cells) == 7
    assert all(FREE[c] for c in cells)


def test_plan_json_with_octile_and_no_corner_cutting(tmp_path, capsys):
    (tmp_path / "m.txt").write_text("\n".join(ROWS) + "\n")
    code, out, _ = _run(
        capsys,
        tmp_path / "m.txt",
        "--start",
        "2,2",
        "--goal",
        "0,0",
        "--metric",
        "octile",
        "--no-corner-cutting",
        "--json",
    )
    assert code == 0
    result = json.loads(out)
    assert result["reached"] is True and result["format"] == "txt"
    assert result["start"] == [2, 2] and result["goal"] == [0, 0]
    # no corner cutting: (3,2) -> (4,1) would cut the wall's corner at (3,1), so the path is
    # down 2, left 2, up 4 = 8 straight moves.
    assert result["cost"] == 8.0 and result["steps"] == 8
    assert result["path"][0] == [2, 2] and result["path"][-1] == [0, 0]


@pytest.mark.parametrize("ext", ["txt", "png", "pgm", "bmp", "map", "yaml"])
def test_plan_reads_every_format_the_same(tmp_path, capsys, ext):
    write_map(tmp_path / f"m.{ext}", FREE)
    code, out, err = _run(
        capsys,
        tmp_path / f"m.{ext}",
        "--start",
        "2,2",
        "--goal",
        "4,5",
        "--metric",
        "octile",
        "--json",
    )
    assert code == 0, err
    result = json.loads(out)
    assert (result["height"], result["width"]) == (5, 6)
    assert result["cost"] == pytest.approx(3 + math.sqrt(2))
    assert ("path_xy" in result) == (ext == "yaml")


def test_ros_map_start_and_goal_in_metres_and_path_reported_in_metres(tmp_path, capsys):
    write_ros_map(tmp_path / "m.yaml", FREE, resolution=0.5, origin=(10.0, -3.0, 0.0))
    # Cell (row, col) has its centre at x = 10 + (col + 0.5) * 0.5, y = -3 + (4 - row + 0.5) * 0.5
    code, out, err = _run(
        capsys, tmp_path / "m.yaml", "--start-xy", "11.2,-1.8", "--goal-xy", "12.9,-2.9", "--json"
    )
    assert code == 0, err
    result = json.loads(out)
    assert result["start"] == [2, 2] and result["goal"] == [4, 5]
    assert result["start_xy"] == [11.25, -1.75] and result["goal_xy"] == [12.75, -2.75]
    assert result["path_xy"][0] == [11.25, -1.75] and result["path_xy"][-1] == [12.75, -2.75]
    assert len(result["path_xy"]) == len(result["path"])
    for (r, c), (x, y) in zip(result["path"], result["path_xy"], strict=True):
        assert (x, y) == (10 + (c + 0.5) * 0.5, -3 + (4 - r + 0.5) * 0.5)
    assert result["cost_m"] == result["cost"] * 0.5
    code, out, _ = _run(capsys, tmp_path / "m.yaml", "--start-xy", "11.2,-1.8", "--goal", "4,5")
    assert code == 0 and "path [m]: 11.250,-1.750 " in out


def test_a_ros_map_with_a_cost_layer_prints_length_in_metres_and_weighted_cost(tmp_path, capsys):
    """Issue 24 defect 5: `cost [m]` printed the weighted cost times the resolution (23.67
    for a 4.62 m path); the length in metres and the weighted cost, each labelled."""
    free = np.ones((3, 6), dtype=bool)
    write_ros_map(tmp_path / "m.yaml", free, resolution=0.5, origin=(0.0, 0.0, 0.0))
    (tmp_path / "c.txt").write_text("1 1 1 1 1 1\n1 9 9 9 9 1\n1 1 1 1 1 1\n")
    args = (tmp_path / "m.yaml", "--start", "1,0", "--goal", "1,5", "--cost", tmp_path / "c.txt")
    code, out, err = _run(capsys, *args)
    assert code == 0, err
    lines = out.splitlines()
    # (1,0) (2,1) (2,2) (2,3) (2,4) (1,5): two diagonals and three straight moves
    length = 2 * math.sqrt(2) + 3
    assert f"length [m]: {length * 0.5:.6g} ({length:.6g} cells of 0.5 m)" in lines
    assert "cost: 5 (weighted: chebyshev move costs x cell costs)" in lines
    assert not any(line.startswith("cost [m]") for line in lines)
    code, out, err = _run(capsys, *args, "--json")
    result = json.loads(out)
    assert result["length_m"] == pytest.approx(length * 0.5)
    assert result["length_cells"] == pytest.approx(length) and result["cost"] == 5.0


def test_png_shows_map_path_start_and_goal(tmp_path, capsys):
    write_map(tmp_path / "m.txt", FREE)
    code, _, _ = _run(
        capsys, tmp_path / "m.txt", "--start", "2,2", "--goal", "4,5", "--png", tmp_path / "out.png"
    )
    assert code == 0
    img = np.asarray(Image.open(tmp_path / "out.png").convert("RGB"))
    scale = 16  # small maps are drawn at 16 px per cell
    assert img.shape == (5 * scale, 6 * scale, 3)
    cell = img[::scale, ::scale]
    assert tuple(cell[2, 2]) == (30, 160, 30)  # start
    assert tuple(cell[4, 5]) == (30, 60, 220)  # goal
    assert tuple(cell[1, 1]) == (0, 0, 0)  # wall
    assert tuple(cell[0, 0]) == (255, 255, 255)  # free, off the path


def test_png_of_a_big_map_is_scaled_with_markers_larger_than_a_cell(tmp_path, capsys):
    """Issue 24: a 384 x 384 map came out 1 px a cell, start and goal a pixel each."""
    free = np.ones((300, 340), dtype=bool)
    free[100:200, 170] = False
    np.save(tmp_path / "big.npy", free)
    out = tmp_path / "big.png"
    code, text, err = _run(
        capsys, tmp_path / "big.npy", "--start", "150,20", "--goal", "150,320", "--png", out
    )
    assert code == 0, err
    img = np.asarray(Image.open(out).convert("RGB"))
    scale = 4  # ceil(1024 / 340) px a cell
    assert img.shape == (300 * scale, 340 * scale, 3)
    y, x = 150 * scale + 1, 20 * scale + 1  # the start cell's centre pixel
    assert tuple(img[y, x]) == (30, 160, 30)
    assert tuple(img[y, x + 5]) == (30, 160, 30)  # the marker reaches past the 4 px cell
    y, x = 150 * scale + 1, 320 * scale + 1
    assert tuple(img[y, x - 5]) == (30, 60, 220)
    path = next(line for line in text.splitlines() if line.startswith("path: "))
    cells = [tuple(map(int, p.split(","))) for p in path.removeprefix("path: ").split()]
    mid = cells[len(cells) // 2]
    assert tuple(img[mid[0] * scale + 1, mid[1] * scale + 1]) == (220, 30, 30)  # the path
    assert tuple(img[0, 0]) == (255, 255, 255) and tuple(img[120 * scale, 170 * scale]) == (0,) * 3


def test_png_with_lta_colours_the_cells_by_the_fields_lta(tmp_path, capsys):
    from neurofield._plan import LTA_RAMP

    free = np.ones((10, 12), dtype=bool)
    free[2:8, 6] = False
    np.save(tmp_path / "m.npy", free)
    out = tmp_path / "lta.png"
    args = (tmp_path / "m.npy", "--start", "5,1", "--goal", "5,10", "--png", out, "--lta")
    code, text, err = _run(capsys, *args)
    assert code == 0, err
    img = np.asarray(Image.open(out).convert("RGB"))
    scale = 16
    cell = img[::scale, ::scale].astype(int)  # each cell's top-left pixel
    lta = core_lta(free, (5, 10), (5, 1))
    path = next(line for line in text.splitlines() if line.startswith("path: "))
    near = {  # the path's line may cross a neighbouring cell's corner
        (int(r) + dr, int(c) + dc)
        for r, c in (p.split(",") for p in path.removeprefix("path: ").split())
        for dr in (-1, 0, 1)
        for dc in (-1, 0, 1)
    }
    off = [(r, c) for r in range(10) for c in range(12) if free[r, c] and (r, c) not in near]
    assert len(off) > 40
    assert [sum(c) for c in LTA_RAMP] == sorted(sum(c) for c in LTA_RAMP)  # dark to bright
    for a in off:  # equal LTA, equal colour; a higher LTA is a brighter colour
        for b in off:
            assert (tuple(cell[a]) == tuple(cell[b])) == (lta[a] == lta[b]), (a, b)
            if lta[a] > lta[b] > 0:
                assert cell[a].sum() > cell[b].sum(), (a, b)
        if lta[a] == 0:  # the wave had not got there when the start fired
            assert tuple(cell[a]) == (235, 235, 235)
    assert tuple(cell[2, 6]) == (0, 0, 0)  # walls stay black
    code, _, err = _run(capsys, tmp_path / "m.npy", "--start", "5,1", "--goal", "5,10", "--lta")
    assert code == 2 and "--lta draws the LTA into the --png picture" in err


def core_lta(free, goal, start):
    from neurofield.core import plan

    return plan(free, start, goal, need_lta=True).lta


def test_unreachable_goal_exits_1(tmp_path, capsys):
    (tmp_path / "m.txt").write_text("..#..\n..#..\n")
    code, out, _ = _run(capsys, tmp_path / "m.txt", "--start", "0,0", "--goal", "1,4")
    assert code == 1
    assert "reached: no (goal is not reachable from start" in out


@pytest.mark.parametrize(
    ("files", "argv", "message"),
    [
        (
            {"m.txt": "..x\n"},
            ["--start", "0,0", "--goal", "0,1"],
            "m.txt: row 0, column 2: unknown character 'x'",
        ),
        (
            {"m.map": "type octile\nheight 3\nwidth 2\nmap\n..\n"},
            ["--start", "0,0", "--goal", "0,1"],
            "m.map: header says height 3, found 1 map rows",
        ),
        (
            {"m.png": "not a png"},
            ["--start", "0,0", "--goal", "0,1"],
            "m.png: not a PNG image",
        ),
        (
            {"m.yaml": "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 1.7\n"},
            ["--start", "0,0", "--goal", "0,1"],
            "m.yaml: occupied_thresh must be in (0, 1], got 1.7",
        ),
        (
            {"m.txt": "...\n"},
            ["--start", "0;0", "--goal", "0,1"],
            "--start must be R,C (two integers), got '0;0'",
        ),
        ({"m.txt": "..#\n"}, ["--start", "0,0", "--goal", "0,2"], "goal (0, 2) is on an obstacle"),
        ({"m.txt": "...\n"}, ["--start", "0,0", "--goal", "5,1"], "goal (5, 1) is outside"),
        (
            {"m.txt": "...\n"},
            ["--start-xy", "0,0", "--goal", "0,1"],
            "--start-xy needs a map with a world frame",
        ),
        ({}, ["--start", "0,0", "--goal", "0,1"], "m.txt: no such file"),
    ],
)
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, files, argv, message):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    target = tmp_path / (next(iter(files)) if files else "m.txt")
    code, out, err = _run(capsys, target, *argv)
    assert code == 2
    assert out == ""
    assert err.startswith("neurofield plan: error: ") and message in err


def test_ros_world_point_outside_the_map_exits_2(tmp_path, capsys):
    write_ros_map(tmp_path / "m.yaml", FREE, resolution=1.0, origin=(0.0, 0.0, 0.0))
    code, _, err = _run(capsys, tmp_path / "m.yaml", "--start-xy", "6.5,1", "--goal", "0,0")
    assert code == 2 and "--start-xy (6.5, 1) m is outside the map" in err


def test_command_line_entry_point_reports_errors_without_a_traceback(tmp_path):
    (tmp_path / "bad.map").write_text("type octile\nheight 1\nwidth 2\nmap\n.Q\n")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "neurofield.cli",
            "plan",
            str(tmp_path / "bad.map"),
            "--start",
            "0,0",
            "--goal",
            "0,1",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "bad.map: map row 0, column 1: unknown terrain 'Q'" in proc.stderr


@pytest.mark.parametrize("engine", ["field", "relaxation", "exact", "astar"])
def test_every_engine_gives_the_same_optimal_cost(tmp_path, capsys, engine):
    write_map(tmp_path / "m.txt", FREE)
    code, out, err = _run(
        capsys, tmp_path / "m.txt", "--start", "2,2", "--goal", "0,0", "--engine", engine, "--json"
    )
    assert code == 0, err
    result = json.loads(out)
    assert result["engine"] == engine and result["cost"] == 6.0


def test_negative_world_coordinates_are_values_not_options(tmp_path, capsys):
    write_ros_map(tmp_path / "m.yaml", FREE, resolution=1.0, origin=(-6.0, -5.0, 0.0))
    code, out, err = _run(
        capsys, tmp_path / "m.yaml", "--start-xy", "-3.5,-2.5", "--goal-xy", "-.5,-4.5", "--json"
    )
    assert code == 0, err
    result = json.loads(out)
    assert result["start"] == [2, 2] and result["goal"] == [4, 5]
    assert result["start_xy"] == [-3.5, -2.5] and result["goal_xy"] == [-0.5, -4.5]


def test_a_reader_that_leaves_early_gets_no_broken_pipe_traceback():
    root = Path(__file__).resolve().parents[1]
    cmd = [sys.executable, "-m", "neurofield.cli", "plan", "examples/maze.png"]
    cmd += ["--threshold", "0.3", "--start", "0,0", "--goal", "99,99", "--json"]
    proc = subprocess.Popen(cmd, cwd=root, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # like `| head` that has read enough: every write fails (EPIPE)
    err = proc.stderr.read().decode()
    proc.stderr.close()
    assert proc.wait(timeout=120) == 1
    assert "Traceback" not in err and "BrokenPipeError" not in err, err


def test_plan_with_a_cost_layer_from_text_or_npy(tmp_path, capsys):
    (tmp_path / "m.txt").write_text("......\n......\n......\n")
    # a costly band across the middle row: the way goes round it by the bottom row
    (tmp_path / "c.txt").write_text("1 1 1 1 1 1\n1 9 9 9 9 1\n1,1,1,1,1,1\n")
    code, out, err = _run(
        capsys, tmp_path / "m.txt", "--start", "1,0", "--goal", "1,5", "--cost", tmp_path / "c.txt"
    )
    assert code == 0, err
    assert "cost: 5 (weighted: chebyshev move costs x cell costs)" in out.splitlines()
    path = next(line for line in out.splitlines() if line.startswith("path: "))
    cells = [tuple(map(int, p.split(","))) for p in path.removeprefix("path: ").split()]
    assert all(r != 1 for r, _ in cells[1:-1])
    cost = np.ones((3, 6))
    cost[:, 2] = np.inf  # a wall of blocked costs: no way
    np.save(tmp_path / "c.npy", cost)
    code, out, _ = _run(
        capsys, tmp_path / "m.txt", "--start", "1,0", "--goal", "1,5", "--cost", tmp_path / "c.npy"
    )
    assert code == 1 and "reached: no" in out


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1 1\n", "--cost: the layer's shape [1, 2] is not the map's [3, 6]"),
        ("1 1 a 1 1 1\n" * 3, "--cost: line 1 of"),
        ("1 1 1 1 1 1\n1 1\n1 1 1 1 1 1\n", "have different lengths"),
        (
            "1 1 1 1 1 1\n1 0 1 1 1 1\n1 1 1 1 1 1\n",
            "cost must be >= 1 (or inf = blocked) on free cells, got 0 at (1, 1)",
        ),
    ],
)
def test_plan_names_what_is_wrong_with_a_cost_file(tmp_path, capsys, text, message):
    (tmp_path / "m.txt").write_text("......\n......\n......\n")
    (tmp_path / "c.txt").write_text(text)
    code, _, err = _run(
        capsys, tmp_path / "m.txt", "--start", "1,0", "--goal", "1,5", "--cost", tmp_path / "c.txt"
    )
    assert code == 2 and message in err
