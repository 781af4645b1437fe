"""ROS map_server maps: map_saver-style files, modes, world coordinates, safety checks."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core.maps import (
    cell_to_world,
    read_map,
    read_ros_map,
    world_to_cell,
    write_ros_map,
)
from PIL import Image

# An occupancy grid in ROS order: data[j][i] with j = 0 the BOTTOM row; -1 unknown.
# Drawn top row first here for readability, then flipped.
GRID_TOP_FIRST = [
    # 0  1  2   3   4  5  6  7
    [0, 0, 0, 100, 0, 0, 0, 0],
    [0, 0, 0, 100, 0, 0, -1, 0],
    [0, 0, 0, 100, 0, 0, 0, 0],
    [0, 0, 0, 0, 0, 100, 100, 100],
    [-1, -1, 0, 0, 0, 0, 0, 0],
]
RESOLUTION = 0.25
ORIGIN = (-1.0, 2.0, 0.0)


def _map_saver(
    tmp_path, grid_top_first=GRID_TOP_FIRST, *, name="map", resolution=RESOLUTION, origin=ORIGIN
):
    """Write files the way ROS map_saver does (P5 PGM 254/0/205 + its YAML layout)."""
    data = np.asarray(grid_top_first)[::-1]  # ROS order: row 0 = bottom
    height, width = data.shape
    pixels = bytearray()
    for y in range(height):
        for x in range(width):
            value = data[height - y - 1, x]
            if 0 <= value <= 25:
                pixels.append(254)
            elif value >= 65:
                pixels.append(0)
            else:
                pixels.append(205)
    header = f"P5\n# CREATOR: map_saver.cpp {resolution:.3f} m/pix\n{width} {height}\n255\n"
    (tmp_path / f"{name}.pgm").write_bytes(header.encode() + bytes(pixels))
    (tmp_path / f"{name}.yaml").write_text(
        f"image: {name}.pgm\nresolution: {resolution:.6f}\n"
        f"origin: [{origin[0]:.6f}, {origin[1]:.6f}, {origin[2]:.6f}]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\n"
    )
    return tmp_path / f"{name}.yaml"


def test_map_saver_files_read_back_with_the_right_cells(tmp_path):
    free, unknown, params = read_ros_map(_map_saver(tmp_path))
    grid = np.asarray(GRID_TOP_FIRST)
    assert free.tolist() == (grid == 0).tolist()
    assert unknown.tolist() == (grid == -1).tolist()
    assert params == {
        "image": "map.pgm",
        "resolution": 0.25,
        "origin": [-1.0, 2.0, 0.0],
        "negate": False,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        "mode": "trinary",
    }
    free_u, _, _ = read_ros_map(tmp_path / "map.yaml", unknown_free=True)
    assert free_u.tolist() == (grid != 100).tolist()


def test_world_coordinates_have_origin_at_the_lower_left_pixel(tmp_path):
    data = read_map(_map_saver(tmp_path))
    assert data.format == "ros" and data.resolution == 0.25 and data.origin == ORIGIN
    height = data.shape[0]  # 5 rows of 0.25 m
    # Lower-left cell (row 4, col 0) spans x in [-1, -0.75], y in [2, 2.25].
    assert data.cell_to_world((height - 1, 0)).tolist() == [-0.875, 2.125]
    # Top-right cell (row 0, col 7): x in [0.75, 1.0], y in [3.0, 3.25].
    assert data.cell_to_world((0, 7)).tolist() == [0.875, 3.125]
    assert data.world_to_cell((-1.0, 2.0)).tolist() == [4, 0]
    assert data.world_to_cell((0.99, 3.24)).tolist() == [0, 7]
    assert data.world_to_cell([(-0.5, 2.6), (1.01, 2.0)]).tolist() == [[2, 2], [4, 8]]


def test_path_planned_in_metres_goes_around_the_wall(tmp_path):
    from neurofield.core import plan

    data = read_map(_map_saver(tmp_path))
    start = tuple(data.world_to_cell((-0.9, 3.2)))  # top-left corner cell
    goal = tuple(data.world_to_cell((0.1, 3.2)))  # right of the wall, top row
    assert start == (0, 0) and goal == (0, 4)
    result = plan(data.free, start, goal, metric="octile", corner_cutting=False)
    assert result.reached
    path = [tuple(p) for p in result.path.tolist()]
    assert path[0] == start and path[-1] == goal
    assert all(data.free[p] for p in path)
    # Around the wall at column 3 (rows 0-2): down to row 3, under it, back up.
    assert result.cost == pytest.approx(6 + 2 * math.sqrt(2))
    xy = data.cell_to_world(result.path)
    assert xy[0].tolist() == [-0.875, 3.125] and xy[-1].tolist() == [0.125, 3.125]
    metres = np.hypot(*np.diff(xy, axis=0).T).sum()
    assert metres == pytest.approx(result.cost * 0.25)


def test_round_trip_keeps_cells_unknown_and_frame(tmp_path):
    rng = np.random.default_rng(7)
    free = rng.random((12, 9)) > 0.3
    unknown = ~free & (rng.random((12, 9)) > 0.5)
    image = write_ros_map(
        tmp_path / "r.yaml", free, resolution=0.1, origin=(3.5, -2.25, 0.5), unknown=unknown
    )
    assert image == tmp_path / "r.pgm"
    assert image.read_bytes().startswith(b"P5")
    assert set(np.unique(np.asarray(Image.open(image))).tolist()) <= {0, 205, 254}
    back, back_unknown, params = read_ros_map(tmp_path / "r.yaml")
    assert np.array_equal(back, free) and np.array_equal(back_unknown, unknown)
    assert params["resolution"] == 0.1 and params["origin"] == [3.5, -2.25, 0.5]
    assert (tmp_path / "r.yaml").read_text() == (
        "image: r.pgm\nresolution: 0.100000\norigin: [3.500000, -2.250000, 0.500000]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )


def _grey_map(tmp_path, grey, yaml_extra="", *, mode="L"):
    Image.fromarray(np.asarray(grey, dtype=np.uint8), mode=mode).save(tmp_path / "g.png")
    (tmp_path / "g.yaml").write_text(
        "image: g.png\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\n" + yaml_extra
    )
    return tmp_path / "g.yaml"


def test_trinary_negate_and_thresholds(tmp_path):
    # p = (255 - v) / 255: 0 -> 1.0, 100 -> 0.608, 200 -> 0.216, 210 -> 0.176, 255 -> 0.
    path = _grey_map(
        tmp_path, [[0, 100, 200, 210, 255]], "occupied_thresh: 0.6\nfree_thresh: 0.2\n"
    )
    free, unknown, _ = read_ros_map(path)
    assert free.tolist() == [[False, False, False, True, True]]
    assert unknown.tolist() == [[False, False, True, False, False]]
    # negate: p = v / 255: 0 -> 0, 100 -> 0.392, 200 -> 0.784, 210 -> 0.824, 255 -> 1.
    path = _grey_map(
        tmp_path, [[0, 100, 200, 210, 255]], "negate: 1\noccupied_thresh: 0.6\nfree_thresh: 0.2\n"
    )
    free, unknown, _ = read_ros_map(path)
    assert free.tolist() == [[True, False, False, False, False]]
    assert unknown.tolist() == [[False, True, False, False, False]]


def test_scale_mode_makes_transparent_pixels_unknown(tmp_path):
    rgba = np.array([[[255, 255, 255, 255], [255, 255, 255, 128], [0, 0, 0, 255]]])
    path = _grey_map(tmp_path, rgba, "mode: scale\n", mode="RGBA")
    free, unknown, params = read_ros_map(path)
    assert params["mode"] == "scale"
    assert free.tolist() == [[True, False, False]]
    assert unknown.tolist() == [[False, True, False]]
    # trinary ignores alpha
    path = _grey_map(tmp_path, rgba, "mode: trinary\n", mode="RGBA")
    assert read_ros_map(path)[0].tolist() == [[True, True, False]]


def test_raw_mode_reads_occupancy_percent(tmp_path):
    path = _grey_map(tmp_path, [[0, 10, 50, 100, 101, 255]], "mode: raw\n")
    free, unknown, _ = read_ros_map(path)
    assert free.tolist() == [[True, True, False, False, False, False]]
    assert unknown.tolist() == [[False, False, True, False, True, True]]


@pytest.mark.parametrize(
    ("yaml_text", "message"),
    [
        (
            "image: g.png\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 1.7\n",
            "m.yaml: occupied_thresh must be in (0, 1], got 1.7",
        ),
        (
            "image: g.png\nresolution: 1\norigin: [0, 0, 0]\nfree_thresh: -0.1\n",
            "m.yaml: free_thresh must be in [0, 1), got -0.1",
        ),
        (
            "image: g.png\nresolution: 1\norigin: [0, 0, 0]\nfree_thresh: 0.7\n",
            "m.yaml: free_thresh (0.7) must not exceed occupied_thresh (0.65)",
        ),
        ("image: g.png\norigin: [0, 0, 0]\n", "m.yaml: missing required key 'resolution'"),
        ("image: g.png\nresolution: -2\norigin: [0, 0, 0]\n", "m.yaml: resolution must be > 0"),
        (
            "image: g.png\nresolution: fine\norigin: [0, 0, 0]\n",
            "m.yaml: resolution must be a number, got 'fine'",
        ),
        ("image: g.png\nresolution: 1\norigin: 5\n", "m.yaml: origin must be a list [x, y, yaw]"),
        (
            "image: g.png\nresolution: 1\norigin: [0, 0, 0]\nmode: fancy\n",
            "m.yaml: mode must be one of trinary, scale, raw, got 'fancy'",
        ),
        (
            "image: g.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: 3\n",
            "m.yaml: negate must be 0 or 1, got 3",
        ),
        ("image: [g.png\n", "m.yaml: not valid YAML at line"),
        ("- a\n- b\n", "m.yaml: expected a YAML mapping"),
        (
            "image: " + "[" * 3000 + "]" * 3000 + "\n",
            "m.yaml: not valid map YAML (nested 3000 levels deep)",
        ),
        (
            "image: !!python/object/apply:os.system ['true']\nresolution: 1\norigin: [0, 0]\n",
            "m.yaml: not valid YAML",
        ),
        (
            "image: missing.pgm\nresolution: 1\norigin: [0, 0, 0]\n",
            "m.yaml: image file 'missing.pgm' not found",
        ),
        (
            "image: ../outside.png\nresolution: 1\norigin: [0, 0, 0]\n",
            "m.yaml: image '../outside.png' is outside the map's directory",
        ),
    ],
)
def test_malformed_ros_yaml_names_the_file_and_the_problem(tmp_path, yaml_text, message):
    upload = tmp_path / "upload"
    upload.mkdir()
    Image.fromarray(np.zeros((2, 2), dtype=np.uint8)).save(upload / "g.png")
    Image.fromarray(np.zeros((2, 2), dtype=np.uint8)).save(tmp_path / "outside.png")
    (upload / "m.yaml").write_text(yaml_text)
    with pytest.raises(ValueError) as info:
        read_ros_map(upload / "m.yaml")
    assert message in str(info.value)


def test_absolute_image_path_outside_the_directory_is_refused(tmp_path):
    (tmp_path / "up").mkdir()
    Image.fromarray(np.zeros((2, 2), dtype=np.uint8)).save(tmp_path / "secret.png")
    (tmp_path / "up" / "m.yaml").write_text(
        f"image: {tmp_path / 'secret.png'}\nresolution: 1\norigin: [0, 0, 0]\n"
    )
    with pytest.raises(ValueError, match="is outside the map's directory"):
        read_ros_map(tmp_path / "up" / "m.yaml")
    # Explicitly allowed when the caller says so.
    free, _, _ = read_ros_map(tmp_path / "up" / "m.yaml", image_root=None)
    assert free.tolist() == [[False, False], [False, False]]


@settings(max_examples=60, deadline=None)
@given(
    row=st.integers(0, 49),
    col=st.integers(0, 79),
    resolution=st.sampled_from([0.05, 0.1, 0.25, 1.0]),
    ox=st.floats(-100, 100),
    oy=st.floats(-100, 100),
    yaw=st.floats(-3.1, 3.1),
)
def test_world_to_cell_inverts_cell_to_world(row, col, resolution, ox, oy, yaw):
    frame = {"resolution": resolution, "origin": (ox, oy, yaw), "height": 50}
    xy = cell_to_world((row, col), **frame)
    assert world_to_cell(xy, **frame).tolist() == [row, col]


def _alias_bomb(levels: int) -> str:
    lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join([*lines, f"image: *a{levels - 1}", "resolution: 1", "origin: [0, 0, 0]"])


def test_a_yaml_alias_bomb_is_refused_before_it_expands(tmp_path):
    (tmp_path / "m.yaml").write_text(_alias_bomb(9))  # 9^9 = 387 M strings if expanded
    started = time.monotonic()
    with pytest.raises(ValueError) as info:
        read_ros_map(tmp_path / "m.yaml")
    assert str(info.value) == "m.yaml: YAML anchors and aliases (& and *) are not allowed"
    assert time.monotonic() - started < 1.0


def test_a_long_bad_value_is_quoted_cut_to_about_100_characters(tmp_path):
    (tmp_path / "m.yaml").write_text(
        "image: [" + ", ".join(["segment"] * 2000) + "]\nresolution: 1\norigin: [0, 0]\n"
    )
    with pytest.raises(ValueError) as info:
        read_ros_map(tmp_path / "m.yaml")
    detail = str(info.value)
    assert detail.startswith("m.yaml: image must be a file name, got ['segment', 'segment'")
    assert detail.endswith("...") and len(detail) < 150


def test_numbers_written_without_a_dot_are_numbers_as_map_server_reads_them(tmp_path):
    Image.fromarray(np.full((2, 3), 254, dtype=np.uint8)).save(tmp_path / "g.png")
    (tmp_path / "m.yaml").write_text(
        "image: g.png\nresolution: 5e-2\norigin: [-1E1, 2, +.5]\noccupied_thresh: 6.5e-1\n"
    )
    free, _, params = read_ros_map(tmp_path / "m.yaml")
    assert params["resolution"] == 0.05 and params["origin"] == [-10.0, 2.0, 0.5]
    assert params["occupied_thresh"] == 0.65 and free.all()
    (tmp_path / "m.yaml").write_text("image: g.png\nresolution: 5e\norigin: [0, 0]\n")
    with pytest.raises(ValueError, match=r"^m\.yaml: resolution must be a number, got '5e'$"):
        read_ros_map(tmp_path / "m.yaml")


@pytest.mark.parametrize(
    ("image", "detail"),
    [
        ("w" * 3000 + ".png", "m.yaml: image file name is longer than 255 characters"),
        ("sub/" + "w" * 300 + ".png", "m.yaml: image file name is longer than 255 characters"),
        ('"w\\0.png"', "m.yaml: image file name 'w\\x00.png' is not usable"),
        (
            "/".join(["d" * 200] * 30) + ".png",  # every part fits, the whole path does not
            "m.yaml: image file '" + "d" * 96 + "... cannot be read (File name too long)",
        ),
    ],
)
def test_an_image_name_the_file_system_cannot_hold_is_a_clear_error(tmp_path, image, detail):
    # the OS refuses such names (ENAMETOOLONG, embedded NUL): that is bad input, not a crash
    Image.fromarray(np.zeros((2, 2), dtype=np.uint8)).save(tmp_path / "w.png")
    (tmp_path / "m.yaml").write_text(f"image: {image}\nresolution: 1\norigin: [0, 0, 0]\n")
    with pytest.raises(ValueError) as info:
        read_ros_map(tmp_path / "m.yaml")
    assert str(info.value) == detail and len(str(info.value)) < 160
