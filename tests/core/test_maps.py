"""Map formats: text rows, MovingAI .map/.scen (more formats in test_maps_*.py)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from neurofield.core.maps import (
    Scenario,
    format_rows,
    length_matches,
    parse_movingai_map,
    parse_rows,
    printed_decimals,
    read_movingai_map,
    read_movingai_scen,
    write_movingai_map,
    write_movingai_scen,
)

ROOT = Path(__file__).resolve().parents[2]
MOVINGAI = ROOT / "tests" / "data" / "movingai"

TINY_MAP = "type octile\nheight 3\nwidth 4\nmap\n.G@T\nSOW.\n....\n"


def test_parse_rows_and_format_rows_round_trip():
    rows = ["..#.", "@...", "...."]
    free = parse_rows(rows)
    assert free.tolist() == [
        [True, True, False, True],
        [False, True, True, True],
        [True, True, True, True],
    ]
    assert format_rows(free) == ["..#.", "#...", "...."]


def test_movingai_terrain_characters_map_to_free_and_blocked(tmp_path):
    path = tmp_path / "tiny.map"
    path.write_text(TINY_MAP)
    free = read_movingai_map(path)
    assert free.dtype == bool
    assert free.tolist() == [
        [True, True, False, False],
        [True, False, False, True],
        [True, True, True, True],
    ]


def test_movingai_map_tolerates_crlf_and_trailing_blank_lines():
    text = TINY_MAP.replace("\n", "\r\n") + "\r\n\r\n"
    assert parse_movingai_map(text).tolist() == parse_movingai_map(TINY_MAP).tolist()


def test_movingai_map_round_trip(tmp_path):
    rng = np.random.default_rng(4)
    free = rng.random((7, 11)) > 0.3
    write_movingai_map(tmp_path / "r.map", free)
    back = read_movingai_map(tmp_path / "r.map")
    assert back.dtype == bool and np.array_equal(back, free)
    assert (tmp_path / "r.map").read_text().startswith("type octile\nheight 7\nwidth 11\nmap\n")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("type octile\nheight 3\nwidth 4\n", "x.map: no 'map' line"),
        ("type octile\nwidth 4\nmap\n....\n", "x.map: header has no 'height' line"),
        ("type octile\nheight two\nwidth 4\nmap\n", "x.map: height must be an integer, got 'two'"),
        ("type octile\nheight 2\nwidth 4\nmap\n....\n", "x.map: header says height 2, found 1"),
        ("type octile\nheight 2\nwidth 4\nmap\n....\n...\n", "x.map: map row 1 (line 6) has 3"),
        ("type octile\nheight 1\nwidth 4\nmap\n..x.\n", "map row 0, column 2: unknown terrain 'x'"),
        ("hello world\n", "x.map: line 1: expected 'type', 'height', 'width' or 'map'"),
    ],
)
def test_malformed_movingai_maps_name_the_file_and_the_problem(tmp_path, text, message):
    path = tmp_path / "x.map"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        read_movingai_map(path)
    assert message in str(info.value)


def test_movingai_map_too_many_cells_is_refused_before_reading_rows():
    with pytest.raises(ValueError, match=r"m: map is 100000 x 100000 = 10000000000 cells"):
        parse_movingai_map(
            "type octile\nheight 100000\nwidth 100000\nmap\n", name="m", max_cells=4096 * 4096
        )


def test_binary_file_is_not_taken_for_a_map(tmp_path):
    path = tmp_path / "b.map"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00")
    with pytest.raises(ValueError, match=r"b\.map: looks like a binary file"):
        read_movingai_map(path)


def test_scenario_start_and_goal_are_row_col(tmp_path):
    path = tmp_path / "s.map.scen"
    path.write_text("version 1\n3\tmaps/x.map\t4\t3\t1\t2\t3\t0\t3.82843\n")
    (s,) = read_movingai_scen(path)
    assert s == Scenario(
        bucket=3,
        map_name="maps/x.map",
        width=4,
        height=3,
        start=(2, 1),
        goal=(0, 3),
        optimal_length=3.82843,
        length_text="3.82843",
    )


def test_scenario_round_trip_keeps_printed_text(tmp_path):
    scens = [
        Scenario(0, "a.map", 5, 4, (3, 0), (0, 4), 4.0, "4"),
        Scenario(1, "a.map", 5, 4, (1, 1), (2, 3), 2.41421356, "2.41421356"),
    ]
    write_movingai_scen(tmp_path / "a.map.scen", scens)
    assert read_movingai_scen(tmp_path / "a.map.scen") == scens


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("0\tm\t4\t3\t1\t2\t3\n", "s.scen: line 2: expected 9 tab-separated fields"),
        ("0\tm\t4\t3\t1\t2\t3\t0\tabc\n", "line 2: optimal_length must be a number, got 'abc'"),
        ("0\tm\t4\t3\t1\t2\t4\t0\t2\n", "line 2: goal (x=4, y=0) is outside the 4 x 3 map"),
        ("0\tm\t4\t3\tone\t2\t3\t0\t2\n", "line 2: bucket, width, height and coordinates"),
    ],
)
def test_malformed_scenarios_name_the_line(tmp_path, line, message):
    path = tmp_path / "s.scen"
    path.write_text("version 1\n" + line)
    with pytest.raises(ValueError) as info:
        read_movingai_scen(path)
    assert message in str(info.value)


def test_printed_decimals():
    assert [printed_decimals(t) for t in ("4787", "320.764", "2.00000000", "1e-05")] == [0, 3, 8, 5]


def test_length_matches_within_half_a_unit_of_the_last_printed_digit():
    s = Scenario(0, "m", 9, 9, (0, 0), (1, 2), 2.41421, "2.41421")
    assert length_matches(1 + math.sqrt(2), s)  # 2.414213...
    assert length_matches(2.414215, s)
    assert not length_matches(2.41422, s)
    assert not length_matches(math.inf, s)
    whole = Scenario(0, "m", 9, 9, (0, 0), (0, 5), 4787.0, "4787")
    assert length_matches(4787.4, whole) and not length_matches(4787.6, whole)
    # random512-10-0.map.scen line 564 prints 230.764 for 95 + 96 sqrt(2) = 230.7645020:
    # a near-tie the generator rounded down; 5 % of a unit of slack accepts it.
    near_tie = Scenario(1, "m", 512, 512, (86, 358), (277, 262), 230.764, "230.764")
    assert length_matches(230.76450198781737, near_tie)
    assert not length_matches(230.76456, near_tie)
    eight = Scenario(0, "m", 9, 9, (0, 0), (0, 5), 2.0, "2.00000000")
    assert length_matches(2.000000004, eight) and not length_matches(2.00000001, eight)


def test_sample_movingai_files_parse_with_the_published_shapes():
    free = read_movingai_map(MOVINGAI / "den312d.map")
    assert free.shape == (81, 65)
    scens = read_movingai_scen(MOVINGAI / "den312d.map.scen")
    assert len(scens) == 320
    assert all(s.width == 65 and s.height == 81 for s in scens)
    assert all(free[s.start] and free[s.goal] for s in scens)
    assert scens[0].start == (11, 10) and scens[0].goal == (12, 13)
