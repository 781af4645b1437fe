"""Exceptions the service raises and the handlers that turn them into 4xx responses.

Every error response is ``{"detail": "<field>: <problem>"}`` (a string), including request
validation errors, so clients read one shape.
"""

from __future__ import annotations

import logging
import re

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from neurofield.core import OptionError
from neurofield.server.schemas import ErrorResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.formparsers import MultiPartException

log = logging.getLogger("neurofield.server")


class TooLarge(ValueError):
    """Input over a size limit (HTTP 413)."""


class Conflict(RuntimeError):
    """The request conflicts with the current state, e.g. saving over a built-in map (409)."""


class Interrupted(Conflict):
    """Long work stopped because its session changed (reset, paint, ...) meanwhile (409)."""


class Cancelled(RuntimeError):
    """Long work stopped because whoever asked for it went away."""


class LimitReached(RuntimeError):
    """A resource limit such as the number of sessions is used up (HTTP 429)."""


class NotFound(KeyError):
    """Unknown session or map (HTTP 404); ``str()`` is the detail."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else "not found"


def on_wire(exc: OptionError, names: dict[str, str] | None = None) -> ValueError:
    """Core's refusal of an argument as the service says it: ``"<field>: <problem>"``, the
    field by its wire name (``names``: core's name -> the wire's, where they differ) and
    cells as JSON lists (``"start: [1, 1] is an obstacle"``)."""
    field = exc.field if names is None else names.get(exc.field, exc.field)
    return ValueError(f"{field}: {exc.wire}")


def error_responses(*codes: int) -> dict[int, dict]:
    """OpenAPI ``responses=`` entries for the listed error codes."""
    text = {
        400: "malformed request, or a Host this server does not serve",
        403: "a page on another origin may not change this server's state",
        404: "unknown session or map",
        408: "the request body arrived too slowly",
        409: "conflicts with the current state",
        413: "body or grid over a size limit",
        422: "invalid input; `detail` names the field and the problem",
        429: "a limit (e.g. the number of sessions) is used up",
    }
    return {c: {"model": ErrorResponse, "description": text.get(c, "error")} for c in codes}


_TYPE_TAGS = {"str", "int", "float", "bool", "list", "dict", "none", "tuple"}


def _is_union_tag(part: str) -> bool:
    # pydantic adds the union member to the location ("metric.literal[...]",
    # "metric.MetricKernel"); our field names are lower_snake_case words.
    return "[" in part or "(" in part or "-" in part or part[:1].isupper() or part in _TYPE_TAGS


def _loc(loc) -> str:
    parts = [str(p) for p in loc]
    if parts and parts[0] in ("body", "query", "path", "header"):
        parts = parts[1:] or parts
    out = ""
    for p in parts:
        if p.isdigit():
            out += f"[{p}]"
        elif not _is_union_tag(p):
            out += f".{p}" if out else p
    return out or "body"


def validation_detail(exc: RequestValidationError) -> str:
    """One line naming each broken field: ``"grid.rows[2]: Input should be a valid string"``."""
    by_field: dict[str, list[str]] = {}
    for err in exc.errors():
        if err.get("type") == "json_invalid":
            ctx = err.get("ctx") or {}
            by_field.setdefault("body", []).append(
                f"malformed JSON ({ctx.get('error', err.get('msg'))})"
            )
            continue
        msg = str(err.get("msg", "invalid")).removeprefix("Value error, ")
        msgs = by_field.setdefault(_loc(err.get("loc", ())), [])
        if msg not in msgs:
            msgs.append(msg)
    parts = [f"{name}: {' or '.join(msgs)}" for name, msgs in list(by_field.items())[:5]]
    return "; ".join(parts) or "body: invalid request"


def _is_json_type(ctype: str) -> bool:
    media = ctype.split(";", 1)[0].strip().lower()
    return media == "application/json" or (
        media.startswith("application/") and media.endswith("+json")
    )


def wrong_content_type(ctype: str | None, exc: RequestValidationError) -> str | None:
    """The detail for a JSON body refused only because its content-type is not JSON.

    FastAPI (and ``server.bodies``) parse nothing under another type, so the body as a
    whole is "not an object" or "missing": say what was wrong instead (``curl -d`` sends
    ``application/x-www-form-urlencoded`` unless told otherwise). ``None`` otherwise.
    """
    if ctype is not None and (_is_json_type(ctype) or ctype.lower().startswith("multipart/")):
        return None
    whole_body = [e for e in exc.errors() if tuple(e.get("loc", ())) == ("body",)]
    if not whole_body or not all(
        e.get("type") in ("model_attributes_type", "missing", "dict_type") for e in whole_body
    ):
        return None
    if ctype is None:
        return "body: send JSON with content-type: application/json (none was sent)"
    shown_type = ctype if len(ctype) <= 60 else ctype[:57] + "..."
    return f"body: send JSON with content-type: application/json, not {shown_type!r}"


def json_error_reason(cause: BaseException | None) -> str:
    """Why ``json.loads`` refused a body, in words."""
    if isinstance(cause, RecursionError):
        return "nested too deeply"
    if isinstance(cause, UnicodeDecodeError):
        return "not UTF-8 text"
    if isinstance(cause, ValueError) and "digits" in str(cause):
        return "a number with more than 4300 digits"
    return str(cause) if cause is not None else "not JSON"


class InternalErrors:
    """ASGI middleware: an exception no handler took (a bug) is logged with its traceback
    and answered ``500 {"detail": "server: an internal error (<type>) ..."}`` on a
    connection that stays open. Starlette re-raises such an exception after its own plain
    500, and uvicorn then closes the keep-alive connection, failing the client's next
    request too. A response already under way is cut as before (it cannot be mended)."""

    def __init__(self, app) -> None:
        self.app = app

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def sending(message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, receive, sending)
        except Exception as exc:
            if started:
                raise
            log.exception("internal error in %s %s", scope.get("method"), scope.get("path"))
            detail = (
                f"server: an internal error ({type(exc).__name__}); this is a bug in the "
                "server, its log has the traceback"
            )
            await JSONResponse({"detail": detail}, status_code=500)(scope, receive, send)


def allowed_methods(request: Request) -> list[str] | None:
    """The methods the app's OpenAPI document gives the request's path (the ``Allow`` of a
    405), sorted; None for a path it does not document."""
    app = request.app
    templates = getattr(app.state, "path_templates", None)
    if templates is None:
        templates = []
        for path, ops in app.openapi().get("paths", {}).items():
            pattern = re.compile(re.sub(r"\\\{[^}/]+\\\}", "[^/]+", re.escape(path)))
            templates.append((pattern, sorted(m.upper() for m in ops if m != "parameters")))
        app.state.path_templates = templates
    for pattern, methods in templates:
        if pattern.fullmatch(request.url.path):
            return methods
    return None


def install(app: FastAPI) -> None:
    """Register the handlers: validation -> 422, ValueError -> 422, TooLarge -> 413,
    Conflict -> 409, NotFound -> 404, LimitReached -> 429, anything else -> 500 on a
    connection that stays usable (:class:`InternalErrors`, outermost)."""

    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, exc: RequestValidationError):
        detail = wrong_content_type(request.headers.get("content-type"), exc)
        return JSONResponse({"detail": detail or validation_detail(exc)}, status_code=422)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException):
        if exc.status_code == 400 and exc.detail == "There was an error parsing the body":
            # FastAPI's answer to a body json.loads could not take: still malformed JSON
            reason = json_error_reason(exc.__cause__)
            return JSONResponse({"detail": f"body: malformed JSON ({reason})"}, status_code=422)
        if exc.status_code == 400 and isinstance(exc.__context__, MultiPartException):
            # Starlette's answer to a form it could not parse: the body is the problem
            why = exc.__context__.__cause__ or exc.detail  # the parser's own words, if any
            detail = f"body: malformed multipart/form-data ({str(why).rstrip('.')[:100]})"
            return JSONResponse({"detail": detail}, status_code=422)
        documented = allowed_methods(request) if exc.status_code == 405 else None
        if documented:
            # Starlette names the methods of the first route on the path only
            allow = ", ".join(documented)
            return JSONResponse(
                {"detail": f"method: {request.method} is not allowed here (allowed: {allow})"},
                status_code=405,
                headers={"Allow": allow},
            )
        return JSONResponse(
            {"detail": str(exc.detail)}, status_code=exc.status_code, headers=exc.headers
        )

    @app.exception_handler(TooLarge)
    async def _too_large(request: Request, exc: TooLarge):
        return JSONResponse({"detail": str(exc)}, status_code=413)

    @app.exception_handler(NotFound)
    async def _not_found(request: Request, exc: NotFound):
        return JSONResponse({"detail": str(exc)}, status_code=404)

    @app.exception_handler(Cancelled)
    async def _cancelled(request: Request, exc: Cancelled):
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.exception_handler(Conflict)
    async def _conflict(request: Request, exc: Conflict):
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.exception_handler(LimitReached)
    async def _limit(request: Request, exc: LimitReached):
        return JSONResponse({"detail": str(exc)}, status_code=429)

    @app.exception_handler(ValueError)
    async def _value(request: Request, exc: ValueError):
        # core raises ValueError naming the argument: that is the client's mistake.
        detail = str(on_wire(exc)) if isinstance(exc, OptionError) else str(exc)
        return JSONResponse({"detail": detail}, status_code=422)

    app.add_middleware(InternalErrors)
