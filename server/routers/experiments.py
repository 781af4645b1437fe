"""Experiment sweeps started from the app (issue 7): start, follow, fetch figures.

A run writes the same files as ``neurofield reproduce`` under
``<data_dir>/experiments/<id>/``; its status lives in the app's SQLite database.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, Path, Request
from fastapi.responses import FileResponse
from neurofield.experiments import ExperimentRuns
from neurofield.server.errors import LimitReached, NotFound, error_responses
from neurofield.server.schemas import Experiment, ExperimentStart

router = APIRouter(prefix="/api/experiments", tags=["experiments"])


def get_runs(request: Request) -> ExperimentRuns:
    return request.app.state.experiment_runs  # created in the lifespan, closed after it


RunsDep = Annotated[ExperimentRuns, Depends(get_runs)]
RunId = Annotated[str, Path(pattern=r"^[A-Za-z0-9_-]{1,64}$")]


def _get(runs: ExperimentRuns, run_id: str) -> dict:
    try:
        return runs.get(run_id)
    except KeyError:
        raise NotFound(f"experiment: no run with id {run_id!r}") from None


@router.post("", status_code=202, response_model=Experiment, responses=error_responses(422, 429))
def start_experiment(runs: RunsDep, body: ExperimentStart | None = None) -> dict:
    """Start a sweep in the background; follow it with ``GET /api/experiments/{id}``."""
    body = body or ExperimentStart()
    try:
        return runs.start(quick=body.quick, seed=body.seed, figures=body.figures)
    except ExperimentRuns.LimitError as exc:
        raise LimitReached(str(exc)) from None


@router.get("", response_model=list[Experiment])
def list_experiments(runs: RunsDep) -> list[dict]:
    """Every run, newest first (without results)."""
    return runs.list()


@router.get("/{run_id}", response_model=Experiment, responses=error_responses(404, 422))
def get_experiment(run_id: RunId, runs: RunsDep) -> dict:
    """Status, progress and, once done, the results (fig 4 rows, claims, ...)."""
    return _get(runs, run_id)


@router.get(
    "/{run_id}/files/{name}", response_class=FileResponse, responses=error_responses(404, 422)
)
def get_experiment_file(run_id: RunId, name: str, runs: RunsDep) -> FileResponse:
    """One file of a finished run: fig1.png ... fig6.png, figN.csv/json, report.md/html."""
    _get(runs, run_id)
    try:
        path = runs.file_path(run_id, name)
    except KeyError:
        raise NotFound(f"experiment file: run {run_id!r} has no file {name!r}") from None
    return FileResponse(path)
