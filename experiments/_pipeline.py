"""The reproduction end to end: build the sweeps, run them, write data, figures, report."""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

import numpy as np
from neurofield.experiments import _sweeps_noise, _sweeps_paper, _tasks
from neurofield.experiments._config import FIELDS, FIGURES, fields_of, get_config, shared_fields
from neurofield.experiments._files import cells, write_json
from neurofield.experiments._sweep import Progress, RunContext, run_tasks
from neurofield.experiments._tasks import map_seed

from neurofield import core

SWEEPS = {**_sweeps_paper.SWEEPS, **_sweeps_noise.SWEEPS}


def normalize_figures(figures: Iterable[str] | None) -> tuple[str, ...]:
    """The requested figure names in canonical order (all of them for ``None``)."""
    if figures is None:
        return FIGURES
    wanted = {str(f).strip() for f in figures if str(f).strip()}
    unknown = sorted(wanted - set(FIGURES))
    if unknown:
        raise ValueError(f"figures: unknown name(s) {unknown}; choose from {list(FIGURES)}")
    if not wanted:
        raise ValueError("figures: give at least one figure name")
    return tuple(f for f in FIGURES if f in wanted)


# ---------------------------------------------------------------- single-run figures


def _fig12(out: Path, seed: int, figures) -> dict:
    from neurofield.experiments import _figures as F

    free, start, goal, dist = _tasks.paper_map(map_seed(seed, 0))
    reach = np.isfinite(dist) & free
    rho = np.where(reach, dist, -1)
    field = core.NeuralField(free, goal)
    mid = (int(dist[start]) + 1) // 2
    for _ in range(mid):
        field.step()
    active = np.asarray(field.active, dtype=bool).copy()
    expected = reach & (rho < mid) & ((mid - 1 - rho) % 2 == 0)
    fired = field.run_until_active(start)
    n = field.tick
    lta = np.asarray(field.lta, dtype=float).copy()
    lta_err = np.abs(lta - np.where(reach, np.maximum(0, n - rho), 0))[free]
    summary = {
        "fig1": {
            "tick": mid,
            "shape": list(free.shape),
            "start": list(start),
            "goal": list(goal),
            "active_cells": int(active.sum()),
            "closed_form_mismatches": int((active != expected)[free].sum()),
            "active_in_obstacles": int(active[~free].sum()),
        },
        "fig2": {
            "tick": n,
            "start_fired": bool(fired),
            "lta_max": float(lta.max()),
            "max_abs_error_vs_n_minus_rho": float(lta_err.max()),
            "wrong_cells": int((lta_err > 0).sum()),
        },
    }
    if "fig1" in figures:
        rows = [
            "".join("o" if a else ("." if f else "#") for a, f in zip(ra, rf, strict=True))
            for ra, rf in zip(active, free, strict=True)
        ]
        write_json(
            out / "fig1.json",
            {
                **summary["fig1"],
                "rows": rows,
                "legend": {"o": "active", ".": "free", "#": "obstacle"},
            },
        )
        F.fig1_sta_waves(free, active, mid, start, goal, out / "fig1.png")
    if "fig2" in figures:
        np.savetxt(out / "fig2.csv", lta, fmt="%d", delimiter=",")
        write_json(out / "fig2.json", summary["fig2"])
        F.fig2_lta(free, lta, n, start, goal, out / "fig2.png")
    return summary


def straight_start(free, goal, dist, target=(10, 10)) -> tuple[int, int]:
    """The reachable free cell nearest ``target``, straight above the paper's goal.

    A vertical trip is where the metrics differ: the chebyshev field has many optimal
    paths (straight or diagonal, all cost the same), the diagonal metric only zigzags.
    """
    rows, cols = np.nonzero(free & np.isfinite(dist) & (dist > 0))
    k = int(np.argmin((rows - target[0]) ** 2 + (cols - target[1]) ** 2))
    return int(rows[k]), int(cols[k])


def _fig56(out: Path, seed: int, figures) -> dict:
    from neurofield.experiments import _figures as F

    free, _, goal, dist = _tasks.paper_map(map_seed(seed, 0))
    start = straight_start(free, goal, dist)
    summary = {}
    setups = (
        ("fig5", "chebyshev", "diagonal", "fig 5 - no direction favoured"),
        ("fig6", "diagonal", "chebyshev", "fig 6 - diagonal direction favoured"),
    )
    for name, metric, other, title in setups:
        if name not in figures:
            continue
        r = core.plan(free, start, goal, metric=metric, engine="relaxation")
        exact = core.plan(free, start, goal, metric=metric, engine="exact")
        other_best = core.plan(free, start, goal, metric=other, engine="exact")
        p = np.asarray(r.path)
        diag = int(np.all(p[1:] != p[:-1], axis=1).sum())
        summary[name] = {
            "other_metric": other,
            "cost_under_other_metric": path_cost(p, other),
            "other_metric_optimal_cost": float(other_best.cost),
            "start": list(start),
            "goal": list(goal),
            "metric": metric,
            "kernel": core.metric_kernel(metric).tolist(),
            "engine": r.engine,
            "reached": bool(r.reached),
            "cost": float(r.cost),
            "exact_cost": float(exact.cost),
            "moves": len(p) - 1,
            "moves_diagonal": diag,
            "moves_straight": len(p) - 1 - diag,
        }
        write_json(out / f"{name}.json", {**summary[name], "path": cells(p)})
        label = (
            f"{title}\n{metric} cost {r.cost:g}; under {other}: "
            f"{summary[name]['cost_under_other_metric']:g} (best {other_best.cost:g})"
        )
        F.fig56_metric_path(free, start, goal, p, label, out / f"{name}.png")
    if "fig6_field" in figures:
        from neurofield.experiments import _fig6_field

        summary["fig6_field"] = _fig6_field.run(out, free, start, goal)
    return summary


def path_cost(path, metric) -> float:
    """Summed move costs of ``path`` (k, 2) under ``metric`` (a preset or a kernel).

    >>> path_cost([[0, 0], [1, 1], [1, 2]], "diagonal")
    4.0
    """
    kernel = core.metric_kernel(metric)
    steps = np.diff(np.asarray(path, dtype=int), axis=0)
    return float(sum(kernel[1 + dr, 1 + dc] for dr, dc in steps))


# ---------------------------------------------------------------- the whole run


def _kept(out: Path, cfg, seed: int, figures) -> tuple[dict, dict, dict]:
    """The experiments of ``out/results.json`` not rerun now, checked to fit this run:
    ``(their summaries, the config fields they were run with, their size names)``.

    A kept experiment may have its own sizes (e.g. a medium fig 4 next to a full
    noise_scaling): its fields go into the run's config, and the report says which
    experiment ran at which size. Fields several experiments read (``bootstrap``) must
    agree with this run's.
    """
    path = out / "results.json"
    if not path.is_file():
        return {}, {}, {}
    old = json.loads(path.read_text())
    if old.get("seed") != seed:
        raise ValueError(f"keep: {path} has seed {old.get('seed')}, this run {seed}")
    now = json.loads(json.dumps(cfg.to_dict()))  # as results.json holds it (lists)
    shared = shared_fields(now)
    kept, fields, sizes = {}, {}, {}
    for name in old.get("figures", []):
        if name in figures or name not in FIGURES:
            continue
        theirs = fields_of(name, old["config"])
        size = old.get("sizes", {}).get(name, old["config"]["name"])
        if any(theirs.get(k) != now.get(k) for k in shared & set(fields_of(name, now))):
            raise ValueError(
                f"keep: {name} in {path} was run with other sizes ({size}) "
                f"than this run ({cfg.name}); rerun it with --only"
            )
        kept[name] = old[name]
        # its own values; a field it predates (absent in its config) is None
        mine = {k: theirs.get(k) for k in fields_of(name, now)}
        fields.update({k: v for k, v in {**theirs, **mine}.items() if v != now.get(k)})
        sizes[name] = size
    return kept, fields, sizes


def reproduce(
    out: str | Path,
    *,
    quick: bool = False,
    seed: int = 0,
    figures: Iterable[str] | None = None,
    client=None,
    progress: Progress | None = None,
    size: str | None = None,
    keep: bool = False,
) -> dict:
    """Run the reproduction into ``out`` and return its summary (also ``results.json``).

    ``client`` is a ``distributed.Client`` for the sweeps (``None``: run them here);
    the answers are the same either way for a given ``seed``. ``size`` is ``"quick"``,
    ``"medium"`` or ``"full"`` (default: ``quick`` picks). ``keep=True`` keeps the other
    experiments of the run already in ``out`` (its results.json, files and report
    sections), which must have the same seed and the same sizes for what it keeps:
    every experiment's seeds depend only on (seed, experiment, index), so the report is
    the one a single run of all of them would write.
    """
    from neurofield.experiments import _report

    if isinstance(seed, bool) or int(seed) != seed or seed < 0 or seed >= 2**32:
        raise ValueError(f"seed must be an integer in [0, 2**32), got {seed!r}")
    seed = int(seed)
    figures = normalize_figures(figures)
    cfg = get_config(quick, size)
    out = Path(out)
    kept, kept_fields, kept_sizes = _kept(out, cfg, seed, figures) if keep else ({}, {}, {})
    out.mkdir(parents=True, exist_ok=True)

    summary: dict = {
        "config": {**cfg.to_dict(), **kept_fields},
        "seed": seed,
        "figures": list(normalize_figures([*figures, *kept])),
    }
    summary["sizes"] = {  # the size each sized experiment ran at
        name: kept_sizes.get(name, cfg.name) for name in summary["figures"] if name in FIELDS
    }
    summary.update(kept)
    if {"fig1", "fig2"} & set(figures):
        summary.update(_fig12(out, seed, figures))

    task_lists = {name: sweep.build(cfg, seed) for name, sweep in SWEEPS.items() if name in figures}
    flat = [t for tasks in task_lists.values() for t in tasks]
    results = run_tasks(flat, client=client, progress=progress)
    ctx = RunContext(out, cfg, seed)
    i = 0
    for name, tasks in task_lists.items():
        summary[name] = SWEEPS[name].finish(ctx, tasks, results[i : i + len(tasks)])
        i += len(tasks)
    summary.update(_fig56(out, seed, figures))

    summary["claims"] = _report.claims(summary)
    _report.write(out, summary)
    summary["files"] = sorted({p.name for p in out.iterdir() if p.is_file()} | {"results.json"})
    write_json(out / "results.json", summary)
    return summary
