"""`neurofield bench movingai DIR`: published lengths reproduced; mismatches exit 1."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from neurofield.core.maps import sample_evenly as sample

from neurofield.cli import main

# The MovingAI sample shipped with the tests (tests/data/movingai/README.md).
MOVINGAI = Path(__file__).resolve().parent / "data" / "movingai"
MAPS = ["arena.map", "Berlin_0_256.map", "den312d.map", "maze512-1-0.map", "random512-10-0.map"]


@pytest.fixture(scope="module")
def data_dir() -> Path:
    if not (MOVINGAI / "arena.map.scen").is_file():
        pytest.fail(f"MovingAI sample data missing at {MOVINGAI.resolve()}")
    return MOVINGAI


def _bench(capsys, *argv):
    code = main(["bench", "movingai", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out, err


def _copy(data_dir: Path, tmp_path: Path, *stems: str) -> Path:
    for stem in stems:
        shutil.copy(data_dir / f"{stem}.map", tmp_path)
        shutil.copy(data_dir / f"{stem}.map.scen", tmp_path)
    return tmp_path


def test_sample_is_evenly_spaced_and_keeps_both_ends():
    assert sample(10, None) == list(range(10))
    assert sample(10, 20) == list(range(10))
    assert sample(11, 3) == [0, 5, 10]
    assert sample(11961, 4) == [0, 3987, 7973, 11960]
    assert sample(5, 1) == [0]


def test_all_five_sample_maps_match_the_published_lengths(data_dir, capsys):
    # Every scenario of the small maps would take seconds; a 150-per-map even sample covers
    # every bucket of all five, including the maze's 4787-long corridors.
    code, out, err = _bench(capsys, data_dir, "--limit", "150", "--json")
    assert code == 0, err
    result = json.loads(out)
    assert result["metric"] == "octile" and result["corner_cutting"] is False
    assert [m["map"] for m in result["maps"]] == MAPS
    for m in result["maps"]:
        assert m["scenarios"] == 150 and m["matches"] == 150, m["mismatches"][:3]
        assert m["mean_ms"] > 0 and m["p99_ms"] > 0
    assert {m["map"]: m["of"] for m in result["maps"]} == {
        "arena.map": 160,
        "Berlin_0_256.map": 930,
        "den312d.map": 320,
        "maze512-1-0.map": 1196,
        "random512-10-0.map": 1670,
    }


def test_a_whole_map_runs_every_scenario_and_prints_the_table(data_dir, tmp_path, capsys):
    code, out, _ = _bench(capsys, _copy(data_dir, tmp_path, "arena", "den312d"))
    assert code == 0
    lines = out.splitlines()
    assert lines[0] == "MovingAI benchmark: metric=octile engine=exact corner_cutting=False"
    arena = next(line for line in lines if line.startswith("arena.map"))
    assert arena.split()[1:3] == ["160", "160"] and "sampled" not in arena
    den = next(line for line in lines if line.startswith("den312d.map"))
    assert den.split()[1:3] == ["320", "320"]
    assert lines[-1] == "all scenarios match"


def test_relaxation_engine_matches_too(data_dir, tmp_path, capsys):
    code, out, err = _bench(
        capsys,
        _copy(data_dir, tmp_path, "den312d"),
        "--engine",
        "relaxation",
        "--limit",
        "12",
        "--json",
    )
    assert code == 0, err
    (m,) = json.loads(out)["maps"]
    assert m["scenarios"] == 12 and m["matches"] == 12


def test_astar_engine_matches_every_scenario_of_a_map(data_dir, tmp_path, capsys):
    d = _copy(data_dir, tmp_path, "den312d", "arena")
    code, out, err = _bench(capsys, d, "--engine", "astar", "--json")
    assert code == 0, err
    result = json.loads(out)
    assert result["engine"] == "astar" and result["scheduler"] is None
    assert [(m["map"], m["scenarios"], m["matches"]) for m in result["maps"]] == [
        ("arena.map", 160, 160),
        ("den312d.map", 320, 320),
    ]


def test_maps_spread_over_a_dask_cluster_give_the_same_answers(data_dir, tmp_path, capsys):
    from neurofield.experiments import LocalDask

    d = _copy(data_dir, tmp_path, "den312d", "arena", "maze512-1-0")
    here = json.loads(_bench(capsys, d, "--engine", "astar", "--limit", "30", "--json")[1])
    from distributed import get_task_stream

    with LocalDask(2, processes=False) as client, get_task_stream(client) as stream:
        address = client.scheduler.address
        assert address.startswith("tcp://")
        code, out, err = _bench(
            capsys, d, "--engine", "astar", "--limit", "30", "--json", "--scheduler", address
        )
        assert code == 0, err
    # the cluster's workers ran one task per map
    assert len([t for t in stream.data if t["key"].startswith("_call")]) == 3
    there = json.loads(out)
    assert there["scheduler"] == address
    strip = [{k: m[k] for k in ("map", "scenarios", "of", "matches")} for m in here["maps"]]
    assert [{k: m[k] for k in ("map", "scenarios", "of", "matches")} for m in there["maps"]] == (
        strip
    )
    assert [m["map"] for m in there["maps"]] == ["arena.map", "den312d.map", "maze512-1-0.map"]


def test_an_unreachable_scheduler_is_a_clear_error(data_dir, tmp_path, capsys):
    from benchmarks._live import free_port

    d = _copy(data_dir, tmp_path, "arena")
    code, out, err = _bench(capsys, d, "--scheduler", f"tcp://127.0.0.1:{free_port()}")
    assert code == 2 and out == ""
    assert err.startswith("neurofield bench: error: scheduler: cannot connect to tcp://127.0.0.1:")


def test_wrong_metric_or_corner_cutting_is_caught_as_mismatches(data_dir, tmp_path, capsys):
    d = _copy(data_dir, tmp_path, "den312d")
    code, out, err = _bench(capsys, d, "--metric", "chebyshev", "--json")
    assert code == 1
    (m,) = json.loads(out)["maps"]
    assert 0 < m["matches"] < m["scenarios"] == 320
    assert err.startswith("mismatch: den312d.map line ")
    code, out, _ = _bench(capsys, d, "--corner-cutting", "--json")
    assert code == 1 and json.loads(out)["maps"][0]["matches"] < 320


def test_a_tampered_length_is_one_mismatch_naming_the_line(data_dir, tmp_path, capsys):
    d = _copy(data_dir, tmp_path, "arena")
    lines = (d / "arena.map.scen").read_text().splitlines()
    fields = lines[5].split("\t")
    fields[8] = f"{float(fields[8]) + 0.01:g}"
    lines[5] = "\t".join(fields)
    (d / "arena.map.scen").write_text("\n".join(lines) + "\n")
    code, out, err = _bench(capsys, d)
    assert code == 1
    assert "mismatch: arena.map line 6: " in err and f"printed {fields[8]}" in err
    assert out.splitlines()[-1] == "1 MISMATCHES"


def test_progress_bar_goes_to_stderr(data_dir, tmp_path, capsys):
    code, out, err = _bench(
        capsys, _copy(data_dir, tmp_path, "arena"), "--progress", "--limit", "20"
    )
    assert code == 0
    assert "20/20" in err and "query" in err
    assert "20/20" not in out


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        ("empty", "has no *.map.scen files"),
        ("no_map", "x.map.scen: map file x.map not found beside it"),
        ("bad_scen", "x.map.scen: line 2: expected 9 tab-separated fields"),
        ("bad_map", "x.map: map row 0 (line 5) has 1 cells, header says width 2"),
        ("wrong_size", "x.map.scen: line 2: scenario is for a 3 x 1 map, x.map is 2 x 1"),
        ("blocked", "x.map.scen: line 2: start (0, 1) is blocked in x.map"),
    ],
)
def test_bad_benchmark_files_exit_2_with_a_message(tmp_path, capsys, setup, message):
    good_map = "type octile\nheight 1\nwidth 2\nmap\n..\n"
    files = {
        "empty": {},
        "no_map": {"x.map.scen": "version 1\n"},
        "bad_scen": {"x.map": good_map, "x.map.scen": "version 1\n0\tx.map\t2\t1\n"},
        "bad_map": {
            "x.map": "type octile\nheight 1\nwidth 2\nmap\n.\n",
            "x.map.scen": "version 1\n",
        },
        "wrong_size": {
            "x.map": good_map,
            "x.map.scen": "version 1\n0\tx.map\t3\t1\t0\t0\t1\t0\t1\n",
        },
        "blocked": {
            "x.map": "type octile\nheight 1\nwidth 2\nmap\n.@\n",
            "x.map.scen": "version 1\n0\tx.map\t2\t1\t1\t0\t0\t0\t1\n",
        },
    }[setup]
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    code, out, err = _bench(capsys, tmp_path)
    assert code == 2 and out == ""
    assert err.startswith("neurofield bench: error: ") and message in err
