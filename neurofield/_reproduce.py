"""`neurofield reproduce` (not built yet)."""

from __future__ import annotations

import argparse


def configure(parser: argparse.ArgumentParser) -> None:
    pass


def run(args: argparse.Namespace) -> int:
    raise SystemExit("neurofield reproduce: not implemented yet")
