"""Running a sweep's tasks: in this process or on a Dask cluster, same answers either way.

Every task gets its own seed from ``(seed, sweep, index)`` through numpy's
``SeedSequence``, and results are put back in task order, so nothing depends on how many
workers there are or in which order they finish.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from neurofield.experiments._config import SWEEP

# A progress callback receives (tasks done, tasks in total).
Progress = Callable[[int, int], None]


def task_seed(seed: int, *key: int) -> int:
    """A 32-bit seed for one task, derived from the run's ``seed`` and the task's key.

    >>> task_seed(0, 4, 1) == task_seed(0, 4, 1) != task_seed(0, 4, 2)
    True
    """
    if int(seed) < 0 or any(int(k) < 0 for k in key):
        raise ValueError(f"seed and key must be non-negative integers, got {seed}, {key}")
    state = np.random.SeedSequence([int(seed), *(int(k) for k in key)]).generate_state(1)
    return int(state[0])


@dataclass(frozen=True)
class Task:
    """One unit of work: ``run(params)`` must be a module-level (picklable) function."""

    run: Callable[[dict], Any]
    params: dict = field(default_factory=dict)


def _call(task: Task) -> Any:
    return task.run(task.params)


def run_tasks(tasks: Sequence[Task], *, client=None, progress: Progress | None = None) -> list:
    """Results of ``tasks`` in task order, computed here (``client=None``) or on Dask.

    ``client`` is a ``distributed.Client``; ``progress(done, total)`` is called after each
    finished task (from this thread).
    """
    total = len(tasks)
    if progress is not None:
        progress(0, total)
    if client is None:
        results = []
        for i, task in enumerate(tasks):
            results.append(_call(task))
            if progress is not None:
                progress(i + 1, total)
        return results

    from distributed import as_completed

    # pure=False: two equal tasks are still two tasks (never merged by key).
    futures = client.map(_call, list(tasks), pure=False)
    index = {f.key: i for i, f in enumerate(futures)}
    results: list = [None] * total
    done = 0
    try:
        for future in as_completed(futures):
            results[index[future.key]] = future.result()
            done += 1
            if progress is not None:
                progress(done, total)
    finally:
        for future in futures:
            future.release()
    return results


class LocalDask:
    """A ``distributed.LocalCluster`` + ``Client`` for the duration of a ``with`` block.

    ``processes=True`` gives real parallelism for the numpy/numba tasks; each worker has
    one thread so a 2-core machine is not oversubscribed.
    """

    def __init__(self, workers: int, *, processes: bool = True):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        self.processes = processes
        self.cluster = None
        self.client = None

    def __enter__(self):
        from distributed import Client, LocalCluster

        self.cluster = LocalCluster(
            n_workers=self.workers,
            threads_per_worker=1,
            processes=self.processes,
            host="127.0.0.1",
            protocol="tcp://",  # also for threads: a real address other clients can reach
            dashboard_address=":0",  # a free port: 8787 may be taken by another cluster
            silence_logs=logging.ERROR,
        )
        self.client = Client(self.cluster)
        return self.client

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False


class RemoteDask:
    """A ``Client`` connected to an existing scheduler (``tcp://host:8786``)."""

    def __init__(self, address: str):
        if not address or ":" not in address:
            raise ValueError(f"scheduler must look like tcp://host:8786, got {address!r}")
        self.address = address
        self.client = None

    def __enter__(self):
        from distributed import Client

        try:
            self.client = Client(self.address, timeout=5)
        except OSError as exc:
            raise ValueError(f"scheduler: cannot connect to {self.address}: {exc}") from None
        return self.client

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        return False


@dataclass(frozen=True)
class RunContext:
    """What a sweep's ``finish`` needs: where to write, the sizes, the run's seed."""

    out: Any
    cfg: Any
    seed: int

    def rng_for(self, sweep: str) -> Callable[[int], np.random.Generator]:
        """Bootstrap generators of one sweep: ``rng_for(name)(j)`` for its j-th row."""
        key = (SWEEP["bootstrap"], SWEEP[sweep])
        return lambda j: np.random.default_rng(task_seed(self.seed, *key, j))


@dataclass(frozen=True)
class Sweep:
    """One experiment's sweep: ``build(cfg, seed)`` its tasks, ``finish`` its files.

    ``finish(ctx, tasks, results)`` writes the CSVs and figures into ``ctx.out`` and
    returns the experiment's part of the summary (``results.json``).
    """

    build: Callable[[Any, int], list[Task]]
    finish: Callable[[RunContext, list[Task], list], dict]
