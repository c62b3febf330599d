"""One rendering of every error: ``{"error": code, "detail": message}`` with its status."""

from __future__ import annotations

import logging
import threading
import time
import traceback
from collections import OrderedDict
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from tracklabel.api.observe import request_id, route_template
from tracklabel.api.schemas import ErrorOut
from tracklabel.errors import DomainError, TooManyRequests

log = logging.getLogger(__name__)


# Declared on every operation, so the OpenAPI says what each error body looks like (422
# included: FastAPI would otherwise declare its own validation-error shape, which this API
# never sends).
ERROR_RESPONSES: dict[int | str, dict[str, object]] = {
    status: {"model": ErrorOut, "description": description}
    for status, description in (
        (400, "bad input"),
        (401, "not logged in"),
        (403, "not allowed"),
        (404, "not found"),
        (409, "conflict with the current state"),
        (413, "request body too large"),
        (415, "unsupported file type"),
        (422, "malformed request"),
        (429, "too many attempts; see Retry-After"),
    )
}


def _json(status: int, code: str, detail: str, extra: dict[str, Any] | None = None) -> JSONResponse:
    return JSONResponse({**(extra or {}), "error": code, "detail": detail}, status_code=status)


def error_response(exc: DomainError) -> JSONResponse:
    response = _json(exc.status_code, exc.code, exc.detail, jsonable_encoder(exc.extra))
    if isinstance(exc, TooManyRequests):
        response.headers["Retry-After"] = str(exc.retry_after)
    return response


def _describe_validation(exc: RequestValidationError) -> str:
    parts = []
    for err in exc.errors()[:5]:
        where = ".".join(str(p) for p in err.get("loc", ()) if p != "body")
        parts.append(f"{where}: {err.get('msg', 'invalid')}" if where else err.get("msg", ""))
    return "; ".join(parts) or "the request is malformed"


def install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(DomainError)
    async def domain_error(_request: Request, exc: DomainError) -> JSONResponse:
        return error_response(exc)

    @app.exception_handler(RequestValidationError)
    async def validation_error(_request: Request, exc: RequestValidationError) -> JSONResponse:
        return _json(422, "invalid_request", _describe_validation(exc))

    @app.exception_handler(StarletteHTTPException)
    async def http_error(_request: Request, exc: StarletteHTTPException) -> JSONResponse:
        codes = {404: "not_found", 405: "method_not_allowed", 413: "payload_too_large"}
        code = codes.get(exc.status_code, "http_error")
        return _json(exc.status_code, code, str(exc.detail))


class ErrorLog:
    """Logs an unexpected error's traceback once per place it comes from, then one line per
    repeat: a request that crashes the same way again and again cannot flood the log."""

    def __init__(self, quiet_seconds: float = 600.0, places: int = 256) -> None:
        self.quiet_seconds = quiet_seconds
        self.places = places
        self._seen: OrderedDict[tuple[str, str], tuple[float, int]] = OrderedDict()
        self._lock = threading.Lock()

    def report(self, scope: Scope, exc: BaseException) -> str:
        """Log ``exc``; returns the request id that finds the log line."""
        frames = traceback.extract_tb(exc.__traceback__)
        where = f"{frames[-1].filename}:{frames[-1].lineno}" if frames else "?"
        key = (type(exc).__name__, where)
        now = time.monotonic()
        with self._lock:
            first, repeats = self._seen.get(key, (0.0, -1))
            fresh = repeats < 0 or now - first > self.quiet_seconds
            self._seen[key] = (now, 0) if fresh else (first, repeats + 1)
            self._seen.move_to_end(key)
            while len(self._seen) > self.places:
                self._seen.popitem(last=False)
        rid = request_id(scope) or ""
        fields: dict[str, object] = {"request_id": rid, "route": route_template(scope), "at": where}
        if fresh:
            log.error("api.error.unexpected", exc_info=exc, extra={"fields": fields})
        else:
            # The traceback was logged before: one line per repeat, so a crash cannot flood.
            fields.update(error=type(exc).__name__, repeat=repeats + 1)
            log.error("api.error.unexpected", extra={"fields": fields})
        return rid


class UnexpectedErrorMiddleware:
    """A bug, not bad input: answered as JSON 500 like every error, and logged by ErrorLog.

    Not an ``exception_handler(Exception)``: Starlette re-raises after such a handler so the
    server logs the traceback a second time, on every request.
    """

    def __init__(self, app: ASGIApp) -> None:
        self.app = app
        self.errors = ErrorLog()

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def tracking_send(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, receive, tracking_send)
        except Exception as exc:
            rid = self.errors.report(scope, exc)
            if not started:
                detail = f"something went wrong on the server; it was logged (request {rid})"
                await _json(500, "internal_error", detail)(scope, receive, send)
