"""One rendering of every error: ``{"error": code, "detail": message}`` with its status."""

from __future__ import annotations

import logging
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from tracklabel.api.observe import REQUEST_ID_HEADER, request_id, route_template
from tracklabel.errors import DomainError

log = logging.getLogger(__name__)


def _json(status: int, code: str, detail: str, extra: dict[str, Any] | None = None) -> JSONResponse:
    return JSONResponse({**(extra or {}), "error": code, "detail": detail}, status_code=status)


def _describe_validation(exc: RequestValidationError) -> str:
    parts = []
    for err in exc.errors()[:5]:
        where = ".".join(str(p) for p in err.get("loc", ()) if p != "body")
        parts.append(f"{where}: {err.get('msg', 'invalid')}" if where else err.get("msg", ""))
    return "; ".join(parts) or "the request is malformed"


def install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(DomainError)
    async def domain_error(_request: Request, exc: DomainError) -> JSONResponse:
        return _json(exc.status_code, exc.code, exc.detail, jsonable_encoder(exc.extra))

    @app.exception_handler(RequestValidationError)
    async def validation_error(_request: Request, exc: RequestValidationError) -> JSONResponse:
        return _json(422, "invalid_request", _describe_validation(exc))

    @app.exception_handler(Exception)
    async def unexpected_error(request: Request, exc: Exception) -> JSONResponse:
        # A bug, not bad input: logged with its traceback, answered as JSON like every error,
        # with the request id that finds the log line (this response is made outside the
        # middleware that adds it to the others).
        rid = request_id(request.scope) or ""
        log.exception(
            "api.error.unexpected",
            exc_info=exc,
            extra={"fields": {"request_id": rid, "route": route_template(request.scope)}},
        )
        response = _json(
            500,
            "internal_error",
            f"something went wrong on the server; it was logged (request {rid})",
        )
        response.headers[REQUEST_ID_HEADER] = rid
        return response

    @app.exception_handler(StarletteHTTPException)
    async def http_error(_request: Request, exc: StarletteHTTPException) -> JSONResponse:
        code = {404: "not_found", 405: "method_not_allowed"}.get(exc.status_code, "http_error")
        return _json(exc.status_code, code, str(exc.detail))
