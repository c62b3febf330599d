"""Serves the built single-page app; unknown paths get index.html so client routes work."""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter, FastAPI
from fastapi.responses import FileResponse, JSONResponse, Response

from tracklabel.errors import NotFound


def install_frontend(app: FastAPI, dist: Path) -> None:
    router = APIRouter(include_in_schema=False)
    root = dist.resolve()

    @router.get("/{path:path}")
    def spa(path: str) -> Response:
        if path.startswith("api/") or path == "api":
            raise NotFound(f"no API route /{path}")
        index = root / "index.html"
        if not index.exists():
            return JSONResponse(
                {"error": "frontend_not_built", "detail": "run `make run` to build the frontend"},
                status_code=503,
            )
        candidate = (root / path).resolve()
        if path and candidate.is_file() and candidate.is_relative_to(root):
            cache = (
                "public, max-age=31536000, immutable"
                if path.startswith("assets/")
                else ("no-cache")
            )
            return FileResponse(candidate, headers={"Cache-Control": cache})
        return FileResponse(index, headers={"Cache-Control": "no-cache"})

    app.include_router(router)
