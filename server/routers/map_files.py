"""Map files in and out of the library: multipart import of any map format, export to any.

- ``POST /api/maps/{name}/import`` (multipart): field ``files`` once per file — a PNG / PGM /
  BMP image, a MovingAI ``.map`` or 3-D ``.3dmap``, a numpy ``.npy`` (any ndim), a ``.txt``
  of rows (3-D: slices with a blank line between), or a ROS map_server ``.yaml`` together
  with the image it names; optional form fields ``format``, ``threshold``, ``negate``,
  ``unknown_free``. Saves the grid (and the file's metadata) under ``name``, with a start
  and a goal on free cells far apart (``core.far_apart_pair``).
- ``GET /api/maps/{name}/export?format=png|pgm|bmp|ros|movingai|txt|npy|3dmap``: the stored
  map as a file (``ros``: a zip of ``<name>.yaml`` + ``<name>.pgm``). A format that cannot
  hold the map's ndim is a 422 naming ``format`` (``npy`` holds any; ``3dmap`` 3-D; ``txt``
  2-D or 3-D; the rest 2-D).
"""

from __future__ import annotations

import io
import math
import tempfile
import zipfile
from pathlib import Path
from typing import Annotated, Literal

from fastapi import APIRouter, File, Form, Query, Request, Response, UploadFile
from neurofield.core.maps import MapTooLarge, encode_map, read_map
from neurofield.server import grids
from neurofield.server.deps import LibraryDep, SettingsDep
from neurofield.server.errors import NotFound, TooLarge, error_responses
from neurofield.server.offload import heavy
from neurofield.server.routers.maps import Name
from neurofield.server.schemas import ImportedMap

from neurofield import core

router = APIRouter(prefix="/api/maps", tags=["maps"])

MAX_FILES = 8
CHUNK = 1 << 20
ROS_SUFFIXES = (".yaml", ".yml")
MEDIA_TYPES = {
    "png": "image/png",
    "pgm": "image/x-portable-graymap",
    "bmp": "image/bmp",
    "txt": "text/plain; charset=utf-8",
    "movingai": "text/plain; charset=utf-8",
    "ros": "application/zip",
    "npy": "application/octet-stream",
    "3dmap": "text/plain; charset=utf-8",
}


def _safe_filename(raw: str | None, index: int) -> str:
    # Browsers may send a path ("C:\\maps\\a.png"); keep the last component only.
    name = (raw or "").replace("\\", "/").rsplit("/", 1)[-1].strip()
    if not name or name in (".", "..") or "\x00" in name:
        raise ValueError(f"files[{index}]: file name {raw!r} is not usable")
    if len(name) > 255:
        raise ValueError(f"files[{index}]: file name is longer than 255 characters")
    return name


async def _save_uploads(files: list[UploadFile], directory: Path, max_bytes: int) -> list[Path]:
    paths: list[Path] = []
    seen: set[str] = set()
    for i, upload in enumerate(files):
        name = _safe_filename(upload.filename, i)
        if name.lower() in seen:
            raise ValueError(f"files[{i}]: {name!r} was uploaded twice")
        seen.add(name.lower())
        path = directory / name
        size = 0
        with open(path, "wb") as out:
            while chunk := await upload.read(CHUNK):
                size += len(chunk)
                if size > max_bytes:
                    raise TooLarge(f"files[{i}]: {name} is over the limit of {max_bytes} bytes")
                out.write(chunk)
        if size == 0:
            raise ValueError(f"files[{i}]: {name} is empty")
        paths.append(path)
    return paths


def _main_file(paths: list[Path]) -> Path:
    yamls = [p for p in paths if p.suffix.lower() in ROS_SUFFIXES]
    if len(yamls) > 1:
        raise ValueError("files: more than one ROS .yaml uploaded; import one map at a time")
    if yamls:
        return yamls[0]
    if len(paths) > 1:
        raise ValueError(
            "files: several files but no ROS .yaml naming its image; upload one map file "
            "(or a .yaml with its image)"
        )
    return paths[0]


@router.post(
    "/{name}/import",
    status_code=201,
    response_model=ImportedMap,
    responses=error_responses(409, 413, 422),
)
async def import_map(
    name: Name,
    library: LibraryDep,
    settings: SettingsDep,
    request: Request,
    files: Annotated[
        list[UploadFile],
        File(description="the map file; for ROS maps the .yaml and the image it names"),
    ],
    format: Annotated[
        Literal["txt", "image", "ros", "movingai", "npy", "3dmap"] | None,
        Form(description="map format (default: detected from the file)"),
    ] = None,
    threshold: Annotated[
        float,
        Form(ge=0, le=1, description="images: occupied when (255 - v) / 255 > threshold"),
    ] = 0.5,
    negate: Annotated[bool, Form(description="images: bright pixels are obstacles")] = False,
    unknown_free: Annotated[
        bool, Form(description="ROS maps: unknown cells are free (default: blocked)")
    ] = False,
    overwrite: Annotated[
        bool, Form(description="replace an existing user map of that name (default: 409)")
    ] = False,
) -> dict:
    """Import a map file into the library under ``name``.

    An existing user map is replaced only with ``overwrite=true`` (else 409); built-in maps
    are never replaced (409).
    """
    library.check_writable(name, overwrite=overwrite)
    if not files:
        raise ValueError("files: no file uploaded")
    if len(files) > MAX_FILES:
        raise ValueError(f"files: {len(files)} files uploaded, at most {MAX_FILES}")
    options = {"format": format, "threshold": threshold, "negate": negate}
    options["unknown_free"] = unknown_free
    with tempfile.TemporaryDirectory(prefix="neurofield-upload-") as tmp:
        directory = Path(tmp)
        paths = await _save_uploads(files, directory, settings.max_body_bytes)
        # decoding an image is heavy: a worker thread, never the event loop
        return await heavy(
            request, _store, library, name, paths, directory, settings, options, overwrite
        )


def _store(library, name, paths, directory, settings, options, overwrite) -> dict:
    """Read the uploaded map and save it in the library (in a worker thread)."""
    main = _main_file(paths)
    try:
        data = read_map(
            main,
            **options,
            image_root=directory,
            max_cells=settings.max_cells,
            max_bytes=settings.max_body_bytes,
        )
    except MapTooLarge as exc:
        raise TooLarge(str(exc)) from None
    grids.check_shape(
        data.shape, max_cells=settings.max_cells, field=main.name, max_ndim=settings.max_ndim
    )
    meta = data.to_meta()
    meta["source"] = [p.name for p in paths]
    # a map opens ready to plan: start and goal on free cells, far apart in its largest
    # connected part (a file has neither)
    start, goal = core.far_apart_pair(data.free) if data.free.any() else (None, None)
    info = library.save(
        name, data.free, start, goal, meta=meta, overwrite=overwrite, unknown=data.unknown
    )
    return {**info, "meta": meta}


def _ros_frame(meta: dict) -> tuple[float | None, list[float] | None]:
    """Resolution and origin kept from an imported ROS map, when they are sane."""
    resolution, origin = meta.get("resolution"), meta.get("origin")
    ok_res = isinstance(resolution, int | float) and math.isfinite(resolution) and resolution > 0
    ok_origin = (
        isinstance(origin, list)
        and len(origin) in (2, 3)
        and all(isinstance(v, int | float) and math.isfinite(v) for v in origin)
    )
    return (resolution if ok_res else None), (origin if ok_origin else None)


@router.get(
    "/{name}/export",
    responses={
        200: {
            "content": {t: {} for t in sorted(set(MEDIA_TYPES.values()))},
            "description": "the map file (ros: a zip of <name>.yaml + <name>.pgm)",
        },
        **error_responses(404, 422),
    },
    response_class=Response,
)
async def export_map(
    name: Name,
    library: LibraryDep,
    request: Request,
    format: Annotated[
        Literal["png", "pgm", "bmp", "ros", "movingai", "txt", "npy", "3dmap"],
        Query(
            description="file format; ros = zip of map_server YAML + P5 PGM; npy any ndim, "
            "3dmap 3-D, txt 2-D or 3-D, the others 2-D"
        ),
    ] = "png",
) -> Response:
    """A stored map as a file in any format."""
    return await heavy(request, _export, library, name, format)


def _export(library, name: str, format: str) -> Response:
    try:
        stored = library.get(name)
    except KeyError:
        raise NotFound(f"map: no map named {name!r}") from None
    resolution, origin = _ros_frame(stored.get("meta") or {})
    files = encode_map(stored["free"], format, name=name, resolution=resolution, origin=origin)
    if format == "ros":
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            for filename, data in files.items():
                zf.writestr(filename, data)
        body, filename = buf.getvalue(), f"{name}.zip"
    else:
        ((filename, body),) = files.items()
    return Response(
        content=body,
        media_type=MEDIA_TYPES[format],
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )
