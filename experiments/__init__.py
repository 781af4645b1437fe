"""Reproduce the paper's experiments: sweeps (Dask), figures (matplotlib), report.

``reproduce(out, quick=False, seed=0, figures=None, client=None, progress=None)`` writes
fig1.png ... fig6.png, their data (figN.csv / figN.json), the beyond-the-paper studies
(inhibition, sta_noise, noise_scaling, analog), report.md, report.html and results.json
into ``out``.

This module is the package's front door: everything other packages use is named here.
``FIGURES`` and the sweep sizes load at once (no numpy); the rest loads on first use
(PEP 562), so ``neurofield --help`` stays cheap.
"""

from __future__ import annotations

import importlib

from neurofield.experiments._config import FIGURES, FULL, QUICK, Config, get_config

# public name -> private module that defines it (imported on first access)
_LAZY = {
    "reproduce": "neurofield.experiments._pipeline",
    "normalize_figures": "neurofield.experiments._pipeline",
    "ExperimentRuns": "neurofield.experiments._runs",
    "LocalDask": "neurofield.experiments._sweep",
    "RemoteDask": "neurofield.experiments._sweep",
    "Task": "neurofield.experiments._sweep",
    "run_tasks": "neurofield.experiments._sweep",
    "task_seed": "neurofield.experiments._sweep",
}

__all__ = ["FIGURES", "FULL", "QUICK", "Config", "get_config", *_LAZY]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'experiments' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
