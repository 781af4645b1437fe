"""Map file import/export endpoints (maps helper fills this in; issue 4)."""

from fastapi import APIRouter

router = APIRouter(prefix="/api/maps", tags=["maps"])
