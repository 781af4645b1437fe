"""One quick reproduction shared by every test here (it is the expensive part)."""

from __future__ import annotations

import csv
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SEED = 7


@dataclass
class QuickRun:
    out: Path
    seconds: float
    stdout: str
    stderr: str

    def csv(self, name: str) -> list[dict]:
        with open(self.out / name, newline="") as fh:
            return list(csv.DictReader(fh))


def run_cli(out: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "neurofield.cli", "reproduce", "--out", str(out), *args]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory) -> QuickRun:
    """`neurofield reproduce --quick --seed 7 --workers 2` into a temporary folder."""
    out = tmp_path_factory.mktemp("quick")
    t0 = time.monotonic()
    proc = run_cli(out, "--quick", "--seed", str(SEED), "--workers", "2")
    seconds = time.monotonic() - t0
    assert proc.returncode == 0, f"reproduce failed:\n{proc.stdout}\n{proc.stderr}"
    return QuickRun(out, seconds, proc.stdout, proc.stderr)
