"""Reproduce the paper's experiments: sweeps (Dask), figures (matplotlib), report.

``reproduce(out, quick=False, seed=0, figures=None, client=None, progress=None)`` writes
fig1.png ... fig6.png, their data (figN.csv / figN.json), the beyond-the-paper studies
(inhibition, sta_noise), report.md, report.html and results.json into ``out``.
"""

from experiments._config import FIGURES, FULL, QUICK, Config, get_config
from experiments._pipeline import reproduce
from experiments._sweep import task_seed

__all__ = ["FIGURES", "FULL", "QUICK", "Config", "get_config", "reproduce", "task_seed"]
