"""Experiment sweeps started from the app (reproduce helper fills this in; issue 7)."""

from fastapi import APIRouter

router = APIRouter(prefix="/api/experiments", tags=["experiments"])
