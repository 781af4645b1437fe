"""Same seed, same numbers: one Dask worker, two Dask workers, or none at all."""

from __future__ import annotations

import json
import time

import pytest
from neurofield.experiments import LocalDask, Task, run_tasks, task_seed

from .conftest import SEED, run_cli

pytestmark = pytest.mark.slow


def test_same_seed_gives_identical_csvs_with_one_and_two_dask_workers(quick_run, tmp_path):
    proc = run_cli(
        tmp_path,
        "--quick",
        "--seed",
        str(SEED),
        "--workers",
        "1",
        "--only",
        "fig3,fig4,inhibition,sta_noise,noise_scaling,analog",
        "--no-progress",
    )
    assert proc.returncode == 0, proc.stderr
    for name in (
        "fig3.csv",
        "fig4.csv",
        "fig4_trials.csv",
        "inhibition.csv",
        "sta_noise.csv",
        "noise_scaling.csv",
        "noise_scaling_fit.csv",
        "analog.csv",
    ):
        one = (tmp_path / name).read_bytes()
        two = (quick_run.out / name).read_bytes()
        assert one == two, f"{name} differs between 1 and 2 workers"


def test_another_seed_gives_other_numbers(quick_run, tmp_path):
    proc = run_cli(
        tmp_path,
        "--quick",
        "--seed",
        str(SEED + 1),
        "--workers",
        "0",
        "--only",
        "fig3",
        "--no-progress",
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "fig3.csv").read_bytes() != (quick_run.out / "fig3.csv").read_bytes()


def _slow_square(params: dict) -> tuple[int, int]:
    # later tasks finish first, so completion order is the reverse of task order
    time.sleep(0.02 * (5 - params["i"]))
    return params["i"], params["i"] ** 2 + params["seed"] % 7


def test_run_tasks_returns_task_order_whatever_order_workers_finish():
    tasks = [Task(_slow_square, {"i": i, "seed": task_seed(SEED, 99, i)}) for i in range(6)]
    serial = run_tasks(tasks)
    seen = []
    with LocalDask(2, processes=False) as client:
        on_dask = run_tasks(tasks, client=client, progress=lambda d, t: seen.append((d, t)))
    assert on_dask == serial and [r[0] for r in serial] == list(range(6))
    assert seen[0] == (0, 6) and seen[-1] == (6, 6) and len(seen) == 7


def test_task_seed_depends_on_every_part_of_the_key():
    seeds = {task_seed(s, a, b) for s in range(3) for a in range(3) for b in range(3)}
    assert len(seeds) == 27
    assert task_seed(0, 4, 1) == task_seed(0, 4, 1)
    with pytest.raises(ValueError, match="non-negative"):
        task_seed(-1, 2)


def test_an_existing_cluster_given_by_address_gives_the_same_numbers(quick_run, tmp_path):
    with LocalDask(1, processes=False) as client:
        address = client.scheduler.address
        assert address.startswith("tcp://127.0.0.1:")
        proc = run_cli(
            tmp_path,
            "--quick",
            "--seed",
            str(SEED),
            "--scheduler",
            address,
            "--only",
            "fig3",
            "--no-progress",
        )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "fig3.csv").read_bytes() == (quick_run.out / "fig3.csv").read_bytes()


def test_two_local_clusters_run_side_by_side():
    # each scheduler's HTTP server takes a free port (8787 held by one must not stop another)
    tasks = [Task(_slow_square, {"i": i, "seed": i}) for i in range(3)]
    with LocalDask(1, processes=False) as first, LocalDask(1, processes=False) as second:
        assert run_tasks(tasks, client=first) == run_tasks(tasks, client=second)


def test_keep_adds_experiments_to_a_run_and_the_report_is_that_of_one_run(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    quick = ("--quick", "--seed", str(SEED), "--workers", "0", "--no-progress")
    proc = run_cli(one, *quick, "--only", "fig3,fig5,fig6")
    assert proc.returncode == 0, proc.stderr
    assert run_cli(two, *quick, "--only", "fig3").returncode == 0
    proc = run_cli(two, *quick, "--only", "fig5,fig6", "--keep")
    assert proc.returncode == 0, proc.stderr
    a = json.loads((one / "results.json").read_text())
    b = json.loads((two / "results.json").read_text())
    assert b["figures"] == ["fig3", "fig5", "fig6"]
    assert {c["figure"] for c in b["claims"]} >= {"fig 3", "fig 5/6"}
    assert a["claims"] == b["claims"] and a["fig3"] == b["fig3"] and a["fig6"] == b["fig6"]
    for name in ("fig3.csv", "fig3.json", "fig6.json", "report.md", "report.html"):
        assert (one / name).read_bytes() == (two / name).read_bytes(), name
    # without --keep a run reports only what it ran
    assert run_cli(two, *quick, "--only", "fig5").returncode == 0
    assert json.loads((two / "results.json").read_text())["figures"] == ["fig5"]


def test_keep_refuses_a_run_of_another_seed_or_other_sizes(tmp_path):
    proc = run_cli(tmp_path, "--quick", "--seed", str(SEED), "--workers", "0", "--only", "fig3")
    assert proc.returncode == 0, proc.stderr
    proc = run_cli(tmp_path, "--quick", "--seed", "8", "--workers", "0", "--only", "fig5", "--keep")
    assert proc.returncode == 2 and f"has seed {SEED}, this run 8" in proc.stderr
    proc = run_cli(tmp_path, "--size", "medium", "--seed", str(SEED), "--only", "fig5", "--keep")
    assert (
        proc.returncode == 2 and "fig3 in" in proc.stderr and "other sizes (quick)" in proc.stderr
    )
    proc = run_cli(tmp_path, "--quick", "--size", "full", "--only", "fig5")
    assert proc.returncode == 2 and "not allowed with" in proc.stderr


def test_keep_takes_experiments_of_another_size_and_the_report_names_each_size(tmp_path):
    from neurofield.experiments import _report
    from neurofield.experiments._config import FULL, MEDIUM
    from neurofield.experiments._pipeline import _kept

    config = MEDIUM.to_dict()
    del config["analog_thresholds"]  # a run older than the theta sweep
    old = {"seed": 0, "figures": ["fig3", "fig4", "analog"], "config": config}
    old.update({"fig3": {"a": 1}, "fig4": {"b": 2}, "analog": {"c": 3}})
    (tmp_path / "results.json").write_text(json.dumps(old))
    kept, fields, sizes = _kept(tmp_path, FULL, 0, ["noise_scaling"])
    assert kept == {"fig3": {"a": 1}, "fig4": {"b": 2}, "analog": {"c": 3}}
    assert sizes == {"fig3": "medium", "fig4": "medium", "analog": "medium"}
    assert fields["fig4_maps"] == 6 and fields["fig4_seeds"] == 5
    assert fields["analog_maps"] == 6 and fields["analog_thresholds"] is None
    assert not any(k.startswith(("fig3_", "scaling_")) for k in fields)  # fig3 medium = full
    s = {
        "config": {**FULL.to_dict(), **fields},
        "seed": 0,
        "figures": ["fig3", "fig4", "noise_scaling"],
        "sizes": {"fig3": "medium", "fig4": "medium", "noise_scaling": "full"},
        "fig3": {},
        "fig4": {},
        "noise_scaling": {},
    }
    assert _report._command(s) == (
        "`neurofield reproduce --out DIR --size medium --seed 0`, then "
        "`neurofield reproduce --out DIR --size full --seed 0 --only noise_scaling --keep`"
    )
    text = _report._sizes(s)
    assert (
        "**full** for noise_scaling; **medium** for fig3, fig4 (fig3: the same grid as the "
        "full run)." in text
    )
    assert "Fig. 4: 6 maps x 5 noise seeds" in text and "noise_scaling: 100 square maps" in text
