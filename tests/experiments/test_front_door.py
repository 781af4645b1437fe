"""The experiments package's front door: public names, one list of figures, cheap import."""

from __future__ import annotations

import subprocess
import sys

import pytest

from neurofield import _reproduce, experiments
from neurofield.cli import build_parser

from .conftest import ROOT


def test_every_name_other_packages_use_is_public():
    for name in ("ExperimentRuns", "LocalDask", "RemoteDask", "Task", "run_tasks", "task_seed"):
        assert name in experiments.__all__ and callable(getattr(experiments, name))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        experiments.nope  # noqa: B018


def test_importing_the_package_loads_no_numpy():
    code = (
        "import sys, neurofield.experiments; "
        "print(sorted({'numpy', 'neurofield.core'} & set(sys.modules)))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"


def test_the_cli_offers_exactly_the_packages_figures():
    assert _reproduce.FIGURES is experiments.FIGURES
    args = build_parser().parse_args(
        ["reproduce", "--out", "x", "--only", ",".join(experiments.FIGURES)]
    )
    assert args.only == list(experiments.FIGURES)
