"""The sweeps behind the paper's figures 3 and 4 and the first two beyond-the-paper studies.

Noise seeds depend on (map, run) but not on bits: every bits value sees the same random
numbers scaled (common random numbers), so curves are smooth in bits.
"""

from __future__ import annotations

import numpy as np
from neurofield.experiments import _aggregate as agg
from neurofield.experiments import _tasks
from neurofield.experiments._config import SWEEP, Config
from neurofield.experiments._files import cells, write_csv, write_json
from neurofield.experiments._sweep import RunContext, Sweep, Task, task_seed
from neurofield.experiments._tasks import map_seed

from neurofield import core

# stable seed keys of the LTA-noise models (a model added later keeps the others' numbers)
MODEL_KEY = {"state": 0, "readout": 1, "state_positive": 2}


def grouped(tasks: list[Task], results: list, groups: int) -> list[list]:
    """Per-run results collected by each task's ``group`` index."""
    out: list[list] = [[] for _ in range(groups)]
    for task, result in zip(tasks, results, strict=True):
        out[task.params["group"]].extend(result if isinstance(result, list) else [result])
    return out


# ---------------------------------------------------------------- fig 3


def _fig3_tasks(cfg: Config, seed: int) -> list[Task]:
    tasks = []
    chunk = 5
    for i, bits in enumerate(cfg.fig3_bits):
        seeds = [task_seed(seed, SWEEP["fig3"], 0, k) for k in range(cfg.fig3_seeds)]
        for j in range(0, len(seeds), chunk):
            tasks.append(
                Task(
                    _tasks.selection_noise_runs,
                    {
                        "group": i,
                        "bits": bits,
                        "map_seed": map_seed(seed, 0),
                        "run_seeds": seeds[j : j + chunk],
                        "max_steps_factor": cfg.fig3_max_steps_factor,
                        "keep_path": j == 0 and bits in cfg.fig3_show_bits,
                    },
                )
            )
    return tasks


def _fig3_finish(ctx: RunContext, tasks, results) -> dict:
    from neurofield.experiments import _figures as F

    cfg = ctx.cfg
    free, start, goal, dist = _tasks.paper_map(map_seed(ctx.seed, 0))
    runs = grouped(tasks, results, len(cfg.fig3_bits))
    rows = agg.fig3_rows(cfg.fig3_bits, runs, ctx.rng_for("fig3"), n_boot=cfg.bootstrap)
    write_csv(ctx.out / "fig3.csv", rows)
    shown = {
        b: group[0]["path"]
        for b, group in zip(cfg.fig3_bits, runs, strict=True)
        if b in cfg.fig3_show_bits
    }
    clean = core.plan(free, start, goal)
    write_json(
        ctx.out / "fig3.json",
        {
            "optimal_path": cells(clean.path),
            "optimal_cost": float(clean.cost),
            "exact_distance": float(dist[start]),
            "paths": {f"{b:g}": p for b, p in shown.items()},
        },
    )
    F.fig3_selection_noise(free, start, goal, clean.path, shown, rows, ctx.out / "fig3.png")
    return {"rows": rows, "optimal_cost": float(clean.cost), "exact_distance": float(dist[start])}


# ---------------------------------------------------------------- fig 4


def fig4_keys(cfg: Config) -> list[tuple[float, str]]:
    return [(bits, model) for model in cfg.fig4_models for bits in cfg.fig4_bits]


def _fig4_tasks(cfg: Config, seed: int) -> list[Task]:
    tasks = []
    for i, (bits, model) in enumerate(fig4_keys(cfg)):
        mk = MODEL_KEY[model]
        for m in range(cfg.fig4_maps):
            seeds = [
                (
                    task_seed(seed, SWEEP["fig4"], mk, m, k, 0),
                    task_seed(seed, SWEEP["fig4"], mk, m, k, 1),
                )
                for k in range(cfg.fig4_seeds)
            ]
            tasks.append(
                Task(
                    _tasks.lta_noise_runs,
                    {
                        "group": i,
                        "bits": bits,
                        "model": model,
                        "map": m,
                        "map_seed": map_seed(seed, m),
                        "run_seeds": seeds,
                        "max_replans": cfg.max_replans,
                    },
                )
            )
    return tasks


def _fig4_finish(ctx: RunContext, tasks, results) -> dict:
    from neurofield.experiments import _figures as F

    cfg = ctx.cfg
    keys = fig4_keys(cfg)
    runs = grouped(tasks, results, len(keys))
    rows = agg.fig4_rows(keys, runs, ctx.rng_for("fig4"), n_boot=cfg.bootstrap)
    write_csv(ctx.out / "fig4.csv", rows)
    F.fig4_lta_noise(rows, ctx.out / "fig4.png")
    trials = agg.trial_rows(keys, runs, ctx.rng_for("fig4_trials"), n_boot=cfg.bootstrap)
    write_csv(ctx.out / "fig4_trials.csv", trials)
    F.fig4_trials(trials, ctx.out / "fig4_trials.png")
    ticks = np.array([r["ticks"] for group in runs for r in group])
    return {
        "rows": rows,
        "trials": trials,
        "zero_from": {m: agg.zero_from(rows, m) for m in cfg.fig4_models},
        "ticks": {
            "median": float(np.median(ticks)),
            "min": int(ticks.min()),
            "max": int(ticks.max()),
        },
    }


# ---------------------------------------------------------------- beyond: A, STA noise


def _inhibition_tasks(cfg: Config, seed: int) -> list[Task]:
    return [
        Task(
            _tasks.inhibition_run,
            {"group": i, "inhibition": float(a), "map_seed": map_seed(seed, m)},
        )
        for i, a in enumerate(cfg.inhibition_values)
        for m in range(cfg.inhibition_maps)
    ]


def _inhibition_finish(ctx: RunContext, tasks, results) -> dict:
    from neurofield.experiments import _figures as F

    values = ctx.cfg.inhibition_values
    rows = agg.inhibition_rows(values, grouped(tasks, results, len(values)))
    write_csv(ctx.out / "inhibition.csv", rows)
    F.inhibition_figure(rows, core.inhibition_bound(2, 1.0), ctx.out / "inhibition.png")
    return {"rows": rows, "bound": core.inhibition_bound(2, 1.0)}


def _sta_noise_tasks(cfg: Config, seed: int) -> list[Task]:
    tasks = []
    for i, bits in enumerate(cfg.sta_bits):
        for m in range(cfg.sta_maps):
            seeds = [task_seed(seed, SWEEP["sta_noise"], m, k) for k in range(cfg.sta_seeds)]
            tasks.append(
                Task(
                    _tasks.sta_noise_runs,
                    {"group": i, "bits": bits, "map_seed": map_seed(seed, m), "run_seeds": seeds},
                )
            )
    return tasks


def _sta_noise_finish(ctx: RunContext, tasks, results) -> dict:
    from neurofield.experiments import _figures as F

    bits = ctx.cfg.sta_bits
    rows = agg.sta_noise_rows(bits, grouped(tasks, results, len(bits)))
    write_csv(ctx.out / "sta_noise.csv", rows)
    F.sta_noise_figure(rows, ctx.out / "sta_noise.png")
    return {"rows": rows}


SWEEPS = {
    "fig3": Sweep(_fig3_tasks, _fig3_finish),
    "fig4": Sweep(_fig4_tasks, _fig4_finish),
    "inhibition": Sweep(_inhibition_tasks, _inhibition_finish),
    "sta_noise": Sweep(_sta_noise_tasks, _sta_noise_finish),
}
