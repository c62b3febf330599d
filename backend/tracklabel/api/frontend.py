"""Serves the built single-page app; unknown paths get index.html so client routes work.

Text files (the JS bundle, CSS, HTML, source maps) go out gzip-compressed to browsers that
accept it: a crowd worker's first visit downloads a third of the bytes. They are compressed
once and kept in memory (the build's assets never change under the same name); images and
everything else go out as they are.
"""

from __future__ import annotations

import gzip
import threading
from collections import OrderedDict
from pathlib import Path

from fastapi import APIRouter, FastAPI, Request
from fastapi.responses import FileResponse, JSONResponse, Response

from tracklabel.errors import NotFound

COMPRESSIBLE = {
    ".js": "text/javascript; charset=utf-8",
    ".mjs": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".html": "text/html; charset=utf-8",
    ".json": "application/json",
    ".map": "application/json",
    ".svg": "image/svg+xml",
    ".txt": "text/plain; charset=utf-8",
    ".webmanifest": "application/manifest+json",
}
MIN_SIZE = 1024  # smaller files gain nothing worth the header
CACHE_BYTES = 32 * 1024 * 1024


def accepts_gzip(accept_encoding: str) -> bool:
    """Whether an Accept-Encoding header allows gzip (``gzip;q=0`` refuses it)."""
    for part in accept_encoding.split(","):
        name, _, params = part.strip().partition(";")
        if name.strip().lower() not in ("gzip", "*"):
            continue
        q = params.strip().lower()
        if q.startswith("q="):
            try:
                return float(q[2:]) > 0
            except ValueError:
                return False
        return True
    return False


class GzipCache:
    """Compressed copies of files, keyed by path, size and modification time, least recently
    used dropped beyond ``limit`` bytes."""

    def __init__(self, limit: int = CACHE_BYTES) -> None:
        self.limit = limit
        self._items: OrderedDict[tuple[Path, int, int], bytes] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()

    def get(self, path: Path) -> bytes:
        st = path.stat()
        key = (path, st.st_size, st.st_mtime_ns)
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        data = gzip.compress(path.read_bytes(), compresslevel=6, mtime=0)
        with self._lock:
            if key not in self._items:
                self._items[key] = data
                self._bytes += len(data)
                while self._bytes > self.limit and len(self._items) > 1:
                    _, dropped = self._items.popitem(last=False)
                    self._bytes -= len(dropped)
        return data


def _send(request: Request, path: Path, cache_control: str, cache: GzipCache) -> Response:
    media_type = COMPRESSIBLE.get(path.suffix.lower())
    if media_type is None:
        return FileResponse(path, headers={"Cache-Control": cache_control})
    headers = {"Cache-Control": cache_control, "Vary": "Accept-Encoding"}
    if path.stat().st_size >= MIN_SIZE and accepts_gzip(request.headers.get("accept-encoding", "")):
        headers["Content-Encoding"] = "gzip"
        return Response(cache.get(path), media_type=media_type, headers=headers)
    return FileResponse(path, media_type=media_type, headers=headers)


def _static_file(root: Path, path: str) -> Path | None:
    """The build's file at ``path``, or None (client routes, and paths no file system would
    take: NUL and other control characters, names too long to look up)."""
    if not path or len(path) > 1024 or not path.isprintable():
        return None
    try:
        candidate = (root / path).resolve()
        found = candidate.is_file() and candidate.is_relative_to(root)
    except (OSError, ValueError):
        return None
    return candidate if found else None


def install_frontend(app: FastAPI, dist: Path) -> None:
    router = APIRouter(include_in_schema=False)
    root = dist.resolve()
    cache = GzipCache()

    @router.get("/{path:path}")
    def spa(path: str, request: Request) -> Response:
        if path.startswith("api/") or path == "api":
            raise NotFound(f"no API route /{path}")
        index = root / "index.html"
        if not index.exists():
            return JSONResponse(
                {"error": "frontend_not_built", "detail": "run `make run` to build the frontend"},
                status_code=503,
            )
        candidate = _static_file(root, path)
        if candidate is not None:
            immutable = path.startswith("assets/")
            control = "public, max-age=31536000, immutable" if immutable else "no-cache"
            return _send(request, candidate, control, cache)
        return _send(request, index, "no-cache", cache)

    app.include_router(router)
