"""Security headers on every response.

The Content-Security-Policy allows only the app's own scripts, styles, images (and the
``blob:``/``data:`` URLs the canvas and downloads make), connections and service worker: the
built app runs under it without a violation (e2e/tests/security-headers.spec.ts checks that
in Chromium). Pages may not be framed, except the crowd workers' pages by the sites in
``Settings.crowd_frame_ancestors`` (MTurk shows an external HIT in a frame); forms may post
only here and to MTurk (the finished HIT's externalSubmit form). Links carry
tokens in their paths, so no Referer leaves the app.
"""

from __future__ import annotations

from starlette.datastructures import MutableHeaders
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from tracklabel.settings import Settings

APP_POLICY = (
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
    "connect-src 'self'; font-src 'self'; worker-src 'self'; manifest-src 'self'; "
    "object-src 'none'; base-uri 'none'; form-action 'self' https://*.mturk.com"
)
# FastAPI's interactive API docs load Swagger UI from its CDN with an inline start-up script.
DOCS_POLICY = (
    "default-src 'none'; script-src https://cdn.jsdelivr.net 'unsafe-inline'; "
    "style-src https://cdn.jsdelivr.net; img-src 'self' data: https://fastapi.tiangolo.com; "
    "connect-src 'self'; base-uri 'none'; form-action 'none'"
)
DOCS_PATH = "/api/docs"
# Client routes of the crowd workers' pages (frontend/src/router.tsx).
CROWD_PREFIXES = ("/c/", "/w/", "/work/")


def security_headers(settings: Settings) -> dict[tuple[str, bool], list[tuple[bytes, bytes]]]:
    """The headers for (policy kind, framable by the crowd platforms), built once."""
    common = [
        (b"x-content-type-options", b"nosniff"),
        (b"referrer-policy", b"no-referrer"),
        (b"cross-origin-opener-policy", b"same-origin"),
        (b"permissions-policy", b"camera=(), microphone=(), geolocation=(), payment=()"),
    ]
    if settings.secure_cookies:
        common.append((b"strict-transport-security", b"max-age=31536000"))
    out: dict[tuple[str, bool], list[tuple[bytes, bytes]]] = {}
    for kind, policy in (("app", APP_POLICY), ("docs", DOCS_POLICY)):
        closed = f"{policy}; frame-ancestors 'none'".encode()
        out[(kind, False)] = [
            *common,
            (b"content-security-policy", closed),
            (b"x-frame-options", b"DENY"),
        ]
        ancestors = settings.crowd_frame_ancestors.strip() or "'none'"
        framable = f"{policy}; frame-ancestors 'self' {ancestors}".encode()
        out[(kind, True)] = [*common, (b"content-security-policy", framable)]
    return out


class SecurityHeadersMiddleware:
    def __init__(self, app: ASGIApp, settings: Settings) -> None:
        self.app = app
        self.headers = security_headers(settings)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        path: str = scope.get("path", "")
        key = ("docs" if path == DOCS_PATH else "app", path.startswith(CROWD_PREFIXES))
        extra = self.headers[key]

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = MutableHeaders(scope=message)
                for name, value in extra:
                    headers.raw.append((name, value))
            await send(message)

        await self.app(scope, receive, send_with_headers)
