"""`neurofield plan` on 3-D and N-D maps (.3dmap, .npy, text slices) and with --periodic,
through the real command (a subprocess), plus its error messages."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys

import numpy as np
import pytest
from neurofield.core.maps import write_map

from neurofield import core
from neurofield.cli import main


def _cli(*argv):
    proc = subprocess.run(
        [sys.executable, "-m", "neurofield.cli", "plan", *map(str, argv)],
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


def _legal(free, path, periodic=False):
    wraps = np.broadcast_to(periodic, (free.ndim,))
    shape = np.array(free.shape)
    for a, b in itertools.pairwise(path):
        d = np.array(b) - np.array(a)
        d = np.where(wraps, (d + 1) % shape - 1, d)  # a step across the seam is +-1
        assert np.abs(d).max() == 1, (a, b)
    assert all(free[tuple(c)] for c in path)


def test_plan_on_a_3dmap_building_prints_an_optimal_3d_path(tmp_path):
    building = core.random_building((6, 12, 14), seed=7)
    write_map(tmp_path / "b.3dmap", building)
    start, goal = core.far_apart_pair(building)
    best = core.plan(building, start, goal, engine="exact").cost
    proc = _cli(
        tmp_path / "b.3dmap",
        "--start",
        ",".join(map(str, start)),
        "--goal",
        ",".join(map(str, goal)),
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == f"map: {tmp_path / 'b.3dmap'} (3dmap, 6 x 12 x 14)"
    assert f"cost: {best:g}" in lines
    path_line = next(line for line in lines if line.startswith("path: "))
    path = [tuple(map(int, p.split(","))) for p in path_line.removeprefix("path: ").split()]
    assert path[0] == start and path[-1] == goal and len(path) == best + 1
    _legal(building, path)


@pytest.mark.parametrize(
    ("flags", "cost"),
    [
        ((), 9.0),
        (("--periodic",), 1.0),
        (("--periodic", "0,0,1"), 1.0),
        (("--periodic", "1,1,0"), 9.0),
    ],
)
def test_periodic_wraps_every_axis_or_the_ones_flagged(tmp_path, flags, cost):
    free = np.ones((3, 4, 10), dtype=bool)
    free[:, 1:, 5] = False  # a wall with a gap along row 0
    np.save(tmp_path / "slab.npy", free)
    proc = _cli(tmp_path / "slab.npy", "--start", "0,0,0", "--goal", "0,0,9", *flags, "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["format"] == "npy" and out["shape"] == [3, 4, 10]
    assert out["cost"] == cost and out["steps"] == cost
    wraps = [len(flags) == 1] * 3 if len(flags) < 2 else [f == "1" for f in flags[1].split(",")]
    assert out["periodic"] == wraps
    _legal(free, out["path"], wraps)
    assert "height" not in out  # only 2-D answers have height and width


def test_a_4d_npy_and_3d_text_slices_plan_like_the_library(tmp_path, capsys):
    hyper = core.random_map((3, 4, 5, 6), 0.2, seed=3, keep_free=[(0, 0, 0, 0), (2, 3, 4, 5)])
    np.save(tmp_path / "h.npy", hyper.astype(np.uint8))
    code = main(["plan", str(tmp_path / "h.npy"), "--start", "0,0,0,0", "--goal", "2,3,4,5"])
    out = capsys.readouterr().out
    assert code == 0 and "(npy, 3 x 4 x 5 x 6)" in out
    assert f"cost: {core.plan(hyper, (0, 0, 0, 0), (2, 3, 4, 5)).cost:g}" in out.splitlines()
    (tmp_path / "s.txt").write_text("...\n.#.\n\n...\n...\n")
    code = main(["plan", str(tmp_path / "s.txt"), "--start", "0,0,1", "--goal", "1,1,1", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["format"] == "txt" and out["shape"] == [2, 2, 3]
    assert out["path"] == [[0, 0, 1], [1, 1, 1]] and out["cost"] == 1.0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--start", "0,0", "--goal", "0,0,9"], "--start must be 3 integers separated by commas"),
        (["--start", "0,0,0", "--goal", "0,0,9", "--periodic", "1,0"], "--periodic has 2 flags"),
        (["--start", "0,0,0", "--goal", "0,0,9", "--png", "x.png"], "--png draws 2-D maps"),
        (["--start", "0,0,0", "--goal", "0,0,9", "--periodic", "1,1,1"], "periodic: axis 0 has 2"),
    ],
)
def test_nd_input_errors_exit_2_naming_the_option(tmp_path, capsys, argv, message):
    np.save(tmp_path / "m.npy", np.ones((2, 3, 10), dtype=bool))
    assert main(["plan", str(tmp_path / "m.npy"), *argv]) == 2
    assert message in capsys.readouterr().err


def test_a_bad_periodic_value_is_a_usage_error_from_the_real_command(tmp_path):
    np.save(tmp_path / "m.npy", np.ones((3, 3), dtype=bool))
    proc = _cli(tmp_path / "m.npy", "--start", "0,0", "--goal", "2,2", "--periodic", "sometimes")
    assert proc.returncode == 2
    assert "--periodic: takes nothing (every axis) or one 0/1 per axis like 1,0" in proc.stderr
