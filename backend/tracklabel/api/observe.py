"""What every request leaves behind: a request id (``X-Request-ID`` on the response),
``Server-Timing: app;dur=<ms>`` (so clients and benchmarks can tell server time from network
and client time), and one structured log line ``http.request`` with the request id, user id,
route, status and duration.

The route is the matched template (``/api/phase1/enter/{token}``), never the path itself:
paths carry campaign and worker-link tokens, which do not belong in logs.
"""

from __future__ import annotations

import logging
import os
import re
import time
from typing import Any

from starlette.datastructures import MutableHeaders
from starlette.types import ASGIApp, Message, Receive, Scope, Send

REQUEST_ID_HEADER = "X-Request-ID"
_REQUEST_ID = "tracklabel.request_id"
_USER_ID = "tracklabel.user_id"
# A proxy's id (nginx's $request_id) is kept when it is plain; anything else is replaced.
_PLAIN_ID = re.compile(rb"[A-Za-z0-9._:-]{8,64}")
_INCOMING = REQUEST_ID_HEADER.lower().encode()

log = logging.getLogger("tracklabel.http")


def note_user(scope: Scope, user_id: int) -> None:
    """Record who the request is from (called once the session is resolved)."""
    scope[_USER_ID] = user_id


def request_id(scope: Scope) -> str | None:
    value = scope.get(_REQUEST_ID)
    return value if isinstance(value, str) else None


def _incoming_id(scope: Scope) -> str | None:
    for name, value in scope["headers"]:
        if name == _INCOMING:
            return value.decode() if _PLAIN_ID.fullmatch(value) else None
    return None


def route_template(scope: Scope) -> str | None:
    route: Any = scope.get("route")
    path = getattr(route, "path", None)
    return path if isinstance(path, str) else None


class RequestMiddleware:
    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        start = time.perf_counter()
        rid = _incoming_id(scope) or os.urandom(8).hex()
        scope[_REQUEST_ID] = rid
        status = 500  # unless a response starts: an exception escaped to the error handler

        async def send_observed(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = message["status"]
                headers = MutableHeaders(scope=message)
                headers.append(REQUEST_ID_HEADER, rid)
                took = (time.perf_counter() - start) * 1000
                headers.append("Server-Timing", f"app;dur={took:.2f}")
            await send(message)

        try:
            await self.app(scope, receive, send_observed)
        finally:
            log.info(
                "http.request",
                extra={
                    "fields": {
                        "request_id": rid,
                        "method": scope["method"],
                        "route": route_template(scope),
                        "status": status,
                        "duration_ms": round((time.perf_counter() - start) * 1000, 2),
                        "user_id": scope.get(_USER_ID),
                    }
                },
            )
