"""`neurofield reproduce`: regenerate the paper's figures, their data and the report."""

from __future__ import annotations

import argparse
import sys
import time

from neurofield.experiments import FIGURES


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"seed must be an integer, got {text!r}") from None
    if not 0 <= value < 2**32:
        raise argparse.ArgumentTypeError(f"seed must be in [0, 2**32), got {value}")
    return value


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"workers must be an integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"workers must be >= 0, got {value}")
    return value


def _figures(text: str) -> list[str]:
    names = [t.strip() for t in text.split(",") if t.strip()]
    unknown = [n for n in names if n not in FIGURES]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"unknown figure(s) {unknown or [text]}; choose from {','.join(FIGURES)}"
        )
    return names


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="directory for fig1.png..fig6.png, their data and report.md/html",
    )
    size = parser.add_mutually_exclusive_group()
    size.add_argument(
        "--quick", action="store_true", help="small sweeps (a few minutes; what CI runs)"
    )
    size.add_argument(
        "--size",
        choices=("quick", "medium", "full"),
        default=None,
        help="sweep sizes (default full; medium: fewer maps and seeds, a coarser analog grid)",
    )
    parser.add_argument(
        "--keep",
        action="store_true",
        help="keep the other experiments of the run already in DIR (same seed and sizes) "
        "in results.json and the report",
    )
    parser.add_argument(
        "--seed",
        type=_seed,
        default=0,
        help="seed of the whole run: same seed, same files (default 0)",
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=_workers,
        default=None,
        metavar="N",
        help="local Dask cluster of N single-thread worker processes "
        "(default 2; 0 = no Dask, run in this process)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="use an existing Dask cluster, e.g. tcp://host:8786 (its workers "
        "need neurofield installed)",
    )
    parser.add_argument(
        "--only",
        type=_figures,
        metavar="NAMES",
        help=f"comma-separated subset of {','.join(FIGURES)}",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from contextlib import nullcontext
    from pathlib import Path

    from tqdm import tqdm

    from neurofield.experiments import LocalDask, RemoteDask, reproduce

    if args.scheduler:
        cluster = RemoteDask(args.scheduler)
    elif args.workers is None or args.workers > 0:
        cluster = LocalDask(2 if args.workers is None else args.workers)
    else:
        cluster = nullcontext(None)

    bar = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if args.no_progress:
            return
        if bar is None:
            bar = tqdm(total=total, desc="sweeps", unit="task", file=sys.stderr)
        bar.n = done
        bar.refresh()

    t0 = time.monotonic()
    size = "quick" if args.quick else (args.size or "full")
    if args.keep:  # a mismatch is a usage error (exit 2), before any cluster starts
        from neurofield.experiments._config import get_config
        from neurofield.experiments._pipeline import _kept, normalize_figures

        _kept(Path(args.out), get_config(size=size), args.seed, normalize_figures(args.only))
    with cluster as client:
        summary = reproduce(
            Path(args.out),
            seed=args.seed,
            figures=args.only,
            client=client,
            progress=progress,
            size=size,
            keep=args.keep,
        )
    if bar is not None:
        bar.close()
    out = Path(args.out)
    print(f"wrote {len(summary['files'])} files to {out} in {time.monotonic() - t0:.1f} s")
    for claim in summary["claims"]:
        print(f"  {claim['figure']}: {claim['verdict']}")
    print(f"report: {out / 'report.md'}")
    return 0
