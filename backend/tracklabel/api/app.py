"""The FastAPI application."""

from __future__ import annotations

import gc
from collections.abc import AsyncIterator, Callable
from contextlib import AbstractAsyncContextManager, asynccontextmanager

import anyio.to_thread
from fastapi import FastAPI

from tracklabel import logs
from tracklabel.api import (
    assist,
    auth,
    campaigns,
    datasets,
    exports,
    gold,
    health,
    phase1,
    quality,
    queries,
    refine,
    screenings,
    tracks,
    users,
    videos,
    workers,
)
from tracklabel.api.errors import ERROR_RESPONSES, UnexpectedErrorMiddleware, install_error_handlers
from tracklabel.api.frontend import install_frontend
from tracklabel.api.headers import SecurityHeadersMiddleware
from tracklabel.api.limits import BodyLimitMiddleware
from tracklabel.api.observe import RequestMiddleware
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings, get_settings


def _lifespan(settings: Settings) -> Callable[[FastAPI], AbstractAsyncContextManager[None]]:
    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        anyio.to_thread.current_default_thread_limiter().total_tokens = settings.threads
        # Everything loaded at start-up lives as long as the server: keep it out of the
        # collector's full passes, which otherwise stall requests for tens of ms.
        gc.collect()
        gc.freeze()
        yield
        app.state.db.dispose()

    return lifespan


def create_app(settings: Settings | None = None, db: Database | None = None) -> FastAPI:
    settings = settings or get_settings()
    logs.configure(settings.log_format)
    app = FastAPI(
        lifespan=_lifespan(settings),
        title="Tracklabel",
        version="0.1.0",
        openapi_url="/api/openapi.json",
        docs_url="/api/docs",
        redoc_url=None,
    )
    app.state.settings = settings
    if db is None:
        pool: dict[str, object] = (
            {"sqlite_synchronous": settings.sqlite_synchronous}
            if settings.is_sqlite
            else {
                "pool_size": settings.db_pool_size,
                "max_overflow": settings.db_max_overflow,
            }
        )
        db = Database(settings.database_url, **pool)
    app.state.db = db
    settings.media_root.mkdir(parents=True, exist_ok=True)
    app.state.store = MediaStore(settings.media_root)
    install_error_handlers(app)
    # Added innermost first: the request id and the security headers go on everything, 500s
    # and 413s included.
    app.add_middleware(BodyLimitMiddleware, settings=settings)
    app.add_middleware(UnexpectedErrorMiddleware)
    app.add_middleware(RequestMiddleware)
    app.add_middleware(SecurityHeadersMiddleware, settings=settings)
    # Routes are matched in order: the ones hit many times a second (answer saves, frames)
    # come first.
    for router in (
        phase1.router,
        videos.router,
        refine.router,
        assist.router,
        health.router,
        auth.router,
        workers.router,
        users.router,
        datasets.router,
        queries.router,
        campaigns.router,
        tracks.router,
        exports.router,
        gold.router,
        quality.router,
        screenings.router,
    ):
        app.include_router(router, responses=ERROR_RESPONSES)
    install_frontend(app, settings.frontend_dist)
    return app
