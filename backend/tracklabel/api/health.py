from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import JSONResponse
from sqlalchemy import text
from sqlalchemy.exc import SQLAlchemyError

from tracklabel import migrate
from tracklabel.api.deps import DatabaseDep, SessionDep, StoreDep
from tracklabel.api.routing import TransactionalRoute
from tracklabel.ops import readiness

router = APIRouter(tags=["health"], route_class=TransactionalRoute)


@router.get("/healthz")
def healthz(session: SessionDep) -> JSONResponse:
    try:
        session.execute(text("SELECT 1"))
    except SQLAlchemyError:
        return JSONResponse({"status": "unavailable", "database": "unreachable"}, 503)
    return JSONResponse({"status": "ok", "database": "ok"})


@router.get("/readyz", responses={503: {"description": "not ready: see which check failed"}})
def readyz(db: DatabaseDep, store: StoreDep) -> JSONResponse:
    """Ready for traffic: the database answers, its schema is at the code's head revision and
    the media directory is writable (for load balancers and orchestrators)."""
    report = readiness.check(db.engine, store.root, migrate.head_revisions())
    return JSONResponse(report.as_json(), 200 if report.ok else 503)
