"""Request dependencies: the database session, the current user and role checks."""

from __future__ import annotations

import datetime as dt
import hmac
from collections.abc import Awaitable, Callable, Iterator
from dataclasses import dataclass
from typing import Annotated, TypeVar

from fastapi import Depends, Request
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool
from starlette.types import Scope

from tracklabel.api.observe import note_user
from tracklabel.auth import service as auth_service
from tracklabel.auth import tokens
from tracklabel.auth.models import Role, User
from tracklabel.db import Database, utcnow
from tracklabel.errors import Forbidden, Unauthorized
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings

SESSION_COOKIE = "tracklabel_session"
CSRF_HEADER = "X-CSRF-Token"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})


# Dependencies without I/O are async: FastAPI runs sync ones in a pool thread, and a thread
# hop per dependency adds up on every request.
async def get_database(request: Request) -> Database:
    db: Database = request.app.state.db
    return db


async def get_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


async def get_store(request: Request) -> MediaStore:
    store: MediaStore = request.app.state.store
    return store


def get_session(db: Annotated[Database, Depends(get_database)]) -> Iterator[Session]:
    """One transaction per request: committed when the route returns, before the response."""
    with db.session() as session:
        yield session


SessionDep = Annotated[Session, Depends(get_session, scope="function")]
SettingsDep = Annotated[Settings, Depends(get_settings)]
DatabaseDep = Annotated[Database, Depends(get_database)]
StoreDep = Annotated[MediaStore, Depends(get_store)]


def client_address(request: Request) -> str:
    """The client's network address (behind the proxy: the one it forwarded, as uvicorn's
    proxy headers settle it), for throttles."""
    return request.client.host if request.client is not None else "unknown"


@dataclass(frozen=True)
class Credentials:
    """What a request presents: its session cookie, method and CSRF header."""

    token: str | None
    method: str
    csrf: str

    @classmethod
    def of(cls, request: Request) -> Credentials:
        return cls(
            request.cookies.get(SESSION_COOKIE),
            request.method,
            request.headers.get(CSRF_HEADER, ""),
        )


def authenticate(session: Session, creds: Credentials) -> tuple[User, str]:
    """The request's user and its session's CSRF token; unsafe methods must present it."""
    resolved = auth_service.resolve_session(session, creds.token) if creds.token else None
    return check_credentials(resolved, creds)


def check_credentials(resolved: tuple[User, str] | None, creds: Credentials) -> tuple[User, str]:
    """Refuse a request whose session was not found (401) or whose CSRF token is wrong (403)."""
    if resolved is None:
        raise Unauthorized("please log in", code="not_authenticated")
    user, csrf_token = resolved
    if creds.method not in SAFE_METHODS and not hmac.compare_digest(
        creds.csrf.encode(), csrf_token.encode()
    ):
        raise Forbidden("missing or wrong CSRF token", code="csrf_failed")
    return user, csrf_token


def get_auth(request: Request, session: SessionDep) -> tuple[User, str]:
    found = authenticate(session, Credentials.of(request))
    note_user(request.scope, found[0].id)
    return found


T = TypeVar("T")
P = TypeVar("P")


def _run_authenticated(
    db: Database, scope: Scope, creds: Credentials, work: Callable[[Session, User], T]
) -> T:
    with db.session() as session:
        user, _csrf = authenticate(session, creds)
        note_user(scope, user.id)
        return work(session, user)


def _run_with_lookup(
    db: Database,
    scope: Scope,
    creds: Credentials,
    lookup: Callable[[Session, str, dt.datetime], tuple[User, str, P] | None],
    work: Callable[[Session, User, P], T],
) -> T:
    with db.session() as session:
        found = lookup(session, tokens.digest(creds.token), utcnow()) if creds.token else None
        resolved = auth_service.active_only(found[:2] if found is not None else None)
        user, _csrf = check_credentials(resolved, creds)
        assert found is not None  # check_credentials answered 401 otherwise
        note_user(scope, user.id)
        return work(session, user, found[2])


async def in_one_thread_with(
    request: Request,
    lookup: Callable[[Session, str, dt.datetime], tuple[User, str, P] | None],
    work: Callable[[Session, User, P], T],
) -> T:
    """Like ``in_one_thread``, for the very hottest endpoint (answer saves): ``lookup`` finds
    the session's user, its CSRF token and what ``work`` needs, in one query built on
    ``auth.repository.LIVE_SESSION`` (called with the session token's digest and the time);
    the same checks as ``authenticate`` then apply before ``work`` runs."""
    db: Database = request.app.state.db
    creds = Credentials.of(request)
    return await run_in_threadpool(_run_with_lookup, db, request.scope, creds, lookup, work)


async def in_one_thread(request: Request, work: Callable[[Session, User], T]) -> T:
    """Authenticate and run ``work`` in one pool thread, in one committed transaction.

    For the hottest endpoints (saves, frames): the dependency chain costs a thread hop per
    sync dependency, plus one to serialise a sync endpoint's response; on a loaded 2-core
    machine those hops were most of a save's latency. ``work`` gets the session and the
    authenticated user; the response is built back on the event loop.
    """
    db: Database = request.app.state.db
    return await run_in_threadpool(
        _run_authenticated, db, request.scope, Credentials.of(request), work
    )


AuthDep = Annotated[tuple[User, str], Depends(get_auth, scope="function")]


async def get_current_user(auth: AuthDep) -> User:
    return auth[0]


def require_roles(*roles: Role) -> Callable[[User], Awaitable[User]]:
    allowed = frozenset(roles)

    async def check(user: Annotated[User, Depends(get_current_user, scope="function")]) -> User:
        if user.role not in allowed:
            raise Forbidden(f"this needs the {' or '.join(r.value for r in roles)} role")
        return user

    return check


CurrentUser = Annotated[User, Depends(get_current_user, scope="function")]
AdminUser = Annotated[User, Depends(require_roles(Role.admin), scope="function")]
StaffUser = Annotated[User, Depends(require_roles(Role.admin, Role.refiner), scope="function")]
