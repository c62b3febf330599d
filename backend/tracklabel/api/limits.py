"""Request body limits, per route, enforced while the body streams in (before any parsing).

Every route takes at most ``Settings.max_json_bytes`` (JSON bodies are small: 500 answers are
~75 kB); the routes whose OpenAPI says they take an upload (``uploads.multipart_body``) take
the upload limit instead. A declared Content-Length over the limit is refused before a byte is
read; a body without one (chunked) is counted as it arrives and refused the moment it passes
the limit, so no request costs more memory than its route allows.
"""

from __future__ import annotations

import re
from typing import Any

from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from tracklabel.api.errors import error_response
from tracklabel.errors import PayloadTooLarge
from tracklabel.settings import Settings

# Room for the multipart envelope and the small text fields around an uploaded file.
MULTIPART_OVERHEAD = 64 * 1024
# Marks an operation in ``openapi_extra`` as one that takes a file upload.
UPLOAD_MARK = "x-tracklabel-upload"


def _message(limit: int) -> str:
    return f"the request body is over this route's limit of {limit:,} bytes"


class BodyTooLarge(HTTPException):
    """Raised while the body streams in. An HTTPException, not a DomainError: FastAPI turns
    anything else raised while it reads a body into "400 error parsing the body"."""

    def __init__(self, limit: int) -> None:
        super().__init__(413, _message(limit))


class BodyLimitMiddleware:
    def __init__(self, app: ASGIApp, settings: Settings) -> None:
        self.app = app
        self.settings = settings
        self.json_limit = settings.max_json_bytes
        self._uploads: list[tuple[str, re.Pattern[str]]] | None = None

    def _limit_for(self, scope: Scope) -> int:
        if self._uploads is None:
            self._uploads = upload_operations(scope["app"].openapi())
        method, path = scope["method"].lower(), scope["path"]
        for m, pattern in self._uploads:
            if m == method and pattern.match(path):
                return self._upload_limit()
        return self.json_limit

    def _upload_limit(self) -> int:
        # Read now, not at start-up: the setting is the upload code's limit too.
        return self.settings.max_upload_bytes + MULTIPART_OVERHEAD

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = _content_length(scope)
        # Bodies under both limits never look the route up (the hot paths are small JSON).
        limit = min(self.json_limit, self._upload_limit())
        checked = False
        if declared is not None and declared > limit:
            limit, checked = self._limit_for(scope), True
            if declared > limit:
                await error_response(PayloadTooLarge(_message(limit)))(scope, receive, send)
                return
        seen = 0

        async def limited() -> Message:
            nonlocal seen, limit, checked
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > limit and not checked:
                    limit, checked = self._limit_for(scope), True
                if seen > limit:
                    raise BodyTooLarge(limit)
            return message

        await self.app(scope, limited, send)


def upload_operations(openapi: dict[str, Any]) -> list[tuple[str, re.Pattern[str]]]:
    """(method, path pattern) of every operation the OpenAPI marks as taking an upload."""
    out = []
    for path, operations in openapi.get("paths", {}).items():
        for method, operation in operations.items():
            if isinstance(operation, dict) and operation.get(UPLOAD_MARK):
                parts = re.split(r"\{[^}]+\}", path)
                pattern = "[^/]+".join(re.escape(p) for p in parts)
                out.append((method, re.compile(f"^{pattern}$")))
    return out


def _content_length(scope: Scope) -> int | None:
    for name, value in scope.get("headers", ()):
        if name == b"content-length":
            return int(value) if value.isdigit() else None
    return None
