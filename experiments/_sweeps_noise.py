"""The sweeps of the noise study: noise_scaling (run length) and analog (the circuit)."""

from __future__ import annotations

from neurofield.experiments import _analog, _scaling
from neurofield.experiments._analog_rows import analog_rows
from neurofield.experiments._config import SWEEP, Config
from neurofield.experiments._files import write_csv
from neurofield.experiments._scaling_rows import scaling_rows
from neurofield.experiments._sweep import RunContext, Sweep, Task, task_seed
from neurofield.experiments._tasks import map_seed

# ---------------------------------------------------------------- noise_scaling


def _scaling_tasks(cfg: Config, seed: int) -> list[Task]:
    key = SWEEP["noise_scaling"]
    tasks = []
    for model in _scaling.MODELS:
        mk = _scaling.MODEL_KEY[model]
        for side in cfg.scaling_sides:
            for m in range(cfg.scaling_maps):
                seeds = [task_seed(seed, key, 1, mk, side, m, k) for k in range(cfg.scaling_seeds)]
                params = {
                    "model": model,
                    "side": side,
                    "map": m,
                    "map_seed": task_seed(seed, key, 0, side, m),  # the same maps for all models
                    "run_seeds": seeds,
                }
                tasks.append(Task(_scaling.scaling_runs, params))
    return tasks


def _scaling_finish(ctx: RunContext, tasks, results) -> dict:
    from neurofield.experiments import _figures_noise as F

    cfg = ctx.cfg
    runs: dict = {}
    for task, result in zip(tasks, results, strict=True):
        runs.setdefault((task.params["model"], task.params["side"]), []).extend(result)
    rows, fits = scaling_rows(
        _scaling.MODELS,
        cfg.scaling_sides,
        runs,
        ctx.rng_for("noise_scaling"),
        n_boot=cfg.bootstrap,
    )
    write_csv(ctx.out / "noise_scaling.csv", rows)
    write_csv(ctx.out / "noise_scaling_fit.csv", fits)
    F.noise_scaling_figure(rows, fits, ctx.out / "noise_scaling.png")
    return {"rows": rows, "fits": fits, "density": _scaling.DENSITY}


# ---------------------------------------------------------------- analog


def _analog_seeds(cfg: Config, seed: int, m: int) -> list[tuple[int, int]]:
    key = SWEEP["analog"]
    return [
        (task_seed(seed, key, 0, m, k), task_seed(seed, key, 1, m, k))
        for k in range(cfg.analog_seeds)
    ]


def _analog_circuit(
    cfg: Config, seed: int, *, theta: float, inhibition: float, leak: float, bits: int
) -> list[Task]:
    """One circuit with both registers at `bits`, over every spread, noise level and map."""
    return [
        Task(
            _analog.analog_runs,
            {
                "threshold": theta,
                "register": "both",
                "inhibition": inhibition,
                "leak": leak,
                "sta_bits": bits,
                "lta_bits": bits,
                "spreads": list(cfg.analog_spread),
                "noise_bits": list(cfg.analog_noise_bits),
                "map": m,
                "map_seed": map_seed(seed, m),
                "run_seeds": _analog_seeds(cfg, seed, m),
            },
        )
        for m in range(cfg.analog_maps)
    ]


def _analog_tasks(cfg: Config, seed: int) -> list[Task]:
    tasks = []
    for a in cfg.analog_inhibition:
        for leak in cfg.analog_leak:
            for bits in cfg.analog_register_bits:
                tasks += _analog_circuit(
                    cfg, seed, theta=cfg.analog_threshold, inhibition=a, leak=leak, bits=bits
                )
    # one register finite, the circuit otherwise ideal (A = 18, no spread, no noise)
    for register in ("sta", "lta"):
        for bits in cfg.analog_single_bits:
            for m in range(cfg.analog_maps):
                params = {
                    "threshold": cfg.analog_threshold,
                    "register": register,
                    "inhibition": 18.0,
                    "leak": 0.0,
                    "sta_bits": bits if register == "sta" else None,
                    "lta_bits": bits if register == "lta" else None,
                    "spreads": [0.0],
                    "noise_bits": [None],
                    "map": m,
                    "map_seed": map_seed(seed, m),
                    "run_seeds": _analog_seeds(cfg, seed, m)[:1],
                }
                tasks.append(Task(_analog.analog_runs, params))
    # theta sweep: the same circuits with other thresholds (8-bit registers)
    for theta in cfg.analog_thresholds:
        for a in cfg.analog_threshold_inhibition:
            for leak in cfg.analog_leak:
                for bits in cfg.analog_threshold_bits:
                    tasks += _analog_circuit(
                        cfg, seed, theta=theta, inhibition=a, leak=leak, bits=bits
                    )
    return tasks


def _analog_finish(ctx: RunContext, tasks, results) -> dict:
    from neurofield.experiments import _figures_noise as F

    rows = analog_rows(tasks, results)
    write_csv(ctx.out / "analog.csv", rows)
    theta = ctx.cfg.analog_threshold
    for leak in ctx.cfg.analog_leak:
        name = "analog.png" if leak == 0 else f"analog_leak{round(leak * 100)}.png"
        F.analog_phase_diagram(rows, leak, theta, ctx.out / name)
    F.analog_registers_figure(rows, ctx.out / "analog_registers.png")
    if ctx.cfg.analog_thresholds:
        F.analog_threshold_figure(rows, ctx.cfg.to_dict(), ctx.out / "analog_threshold.png")
    return {"rows": rows, "threshold": ctx.cfg.analog_threshold}


SWEEPS = {
    "noise_scaling": Sweep(_scaling_tasks, _scaling_finish),
    "analog": Sweep(_analog_tasks, _analog_finish),
}
