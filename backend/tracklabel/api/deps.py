"""Request dependencies: the database session, the current user and role checks."""

from __future__ import annotations

import hmac
from collections.abc import Callable, Iterator
from typing import Annotated

from fastapi import Depends, Request
from sqlalchemy.orm import Session

from tracklabel.auth import service as auth_service
from tracklabel.auth.models import AuthSession, Role, User
from tracklabel.db import Database
from tracklabel.errors import Forbidden, Unauthorized
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings

SESSION_COOKIE = "tracklabel_session"
CSRF_HEADER = "X-CSRF-Token"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})


def get_database(request: Request) -> Database:
    db: Database = request.app.state.db
    return db


def get_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


def get_store(request: Request) -> MediaStore:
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


def get_auth(request: Request, session: SessionDep) -> tuple[User, AuthSession]:
    token = request.cookies.get(SESSION_COOKIE)
    resolved = auth_service.resolve_session(session, token) if token else None
    if resolved is None:
        raise Unauthorized("please log in", code="not_authenticated")
    user, auth = resolved
    if request.method not in SAFE_METHODS:
        sent = request.headers.get(CSRF_HEADER, "")
        if not hmac.compare_digest(sent.encode(), auth.csrf_token.encode()):
            raise Forbidden("missing or wrong CSRF token", code="csrf_failed")
    return user, auth


AuthDep = Annotated[tuple[User, AuthSession], Depends(get_auth, scope="function")]


def get_current_user(auth: AuthDep) -> User:
    return auth[0]


def require_roles(*roles: Role) -> Callable[[User], User]:
    allowed = frozenset(roles)

    def check(user: Annotated[User, Depends(get_current_user, scope="function")]) -> User:
        if user.role not in allowed:
            raise Forbidden(f"this needs the {' or '.join(r.value for r in roles)} role")
        return user

    return check


CurrentUser = Annotated[User, Depends(get_current_user, scope="function")]
AdminUser = Annotated[User, Depends(require_roles(Role.admin), scope="function")]
StaffUser = Annotated[User, Depends(require_roles(Role.admin, Role.refiner), scope="function")]
