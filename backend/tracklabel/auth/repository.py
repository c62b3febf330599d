"""Queries for users and sessions."""

from __future__ import annotations

import datetime as dt
from collections.abc import Sequence
from typing import cast

from sqlalchemy import ColumnElement, Table, bindparam, delete, func, or_, select
from sqlalchemy.orm import Session
from sqlalchemy.sql.dml import Insert

from tracklabel.auth.models import AuthSession, LoginFailure, Role, User
from tracklabel.db import utcnow


def get_user(session: Session, user_id: int) -> User | None:
    return session.get(User, user_id)


def get_user_by_username(session: Session, username: str) -> User | None:
    return session.scalar(select(User).where(User.username == username))


def get_user_by_external_id(
    session: Session, platform: str, external_id: str, identity_index: int = 1
) -> User | None:
    """A crowd platform's worker (its first identity, unless ``identity_index`` says which)."""
    return session.scalar(
        select(User).where(
            User.platform == platform,
            User.external_id == external_id,
            User.identity_index == identity_index,
        )
    )


def last_identity_index(session: Session, platform: str, external_id: str) -> int:
    found = session.scalar(
        select(func.max(User.identity_index)).where(
            User.platform == platform, User.external_id == external_id
        )
    )
    return int(found or 0)


IDENTITY = ["platform", "external_id", "identity_index"]


def insert_platform_worker(
    session: Session, *, display_name: str, platform: str, external_id: str
) -> None:
    """Add a crowd platform's worker (its first identity) unless it is there: two first arrivals at
    once (two tabs, two app processes) make one user, not a unique-constraint error."""
    table = cast(Table, User.__table__)
    stmt: Insert
    if session.get_bind().dialect.name == "postgresql":
        from sqlalchemy.dialects.postgresql import insert as pg_insert

        stmt = pg_insert(table).on_conflict_do_nothing(index_elements=IDENTITY)
    else:
        from sqlalchemy.dialects.sqlite import insert as sqlite_insert

        stmt = sqlite_insert(table).on_conflict_do_nothing(index_elements=IDENTITY)
    values = {
        "display_name": display_name,
        "role": Role.worker,
        "platform": platform,
        "identity_index": 1,
        "is_active": True,
        "created_at": utcnow(),
    }
    session.execute(stmt, {**values, "external_id": external_id})


def list_users(session: Session, role: Role | None = None) -> list[User]:
    stmt = select(User).order_by(User.id)
    if role is not None:
        stmt = stmt.where(User.role == role)
    return list(session.scalars(stmt))


# Built once: constructing a statement costs more than running it, and every request runs it.
# Columns: the User, then the session's CSRF token; parameters :sid and :now. Other lookups
# that every request of a kind makes join onto it (phase1.repository.save_context).
LIVE_SESSION = (
    select(User, AuthSession.csrf_token)
    .join(AuthSession, User.id == AuthSession.user_id)
    .where(AuthSession.id == bindparam("sid"), AuthSession.expires_at > bindparam("now"))
)


def get_live_session(
    session: Session, session_id: str, now: dt.datetime
) -> tuple[User, str] | None:
    """The session's user and CSRF token in one round trip (every request does this, so it
    loads one entity, not two)."""
    row = session.execute(LIVE_SESSION, {"sid": session_id, "now": now}).first()
    return (row[0], row[1]) if row is not None else None


def delete_session(session: Session, session_id: str) -> None:
    session.execute(delete(AuthSession).where(AuthSession.id == session_id))


def delete_expired_sessions(session: Session, now: dt.datetime) -> None:
    session.execute(delete(AuthSession).where(AuthSession.expires_at <= now))


def delete_user_sessions(session: Session, user_id: int) -> None:
    session.execute(delete(AuthSession).where(AuthSession.user_id == user_id))


def page_users(
    session: Session, roles: Sequence[Role], search: str | None, offset: int, limit: int
) -> tuple[list[User], int]:
    """Users of the given roles, newest first, optionally matching ``search`` (a substring of the
    username, the display name or the crowd platform's id), and how many match in all."""
    cond: list[ColumnElement[bool]] = [User.role.in_(list(roles))]
    if search:
        pattern = "%" + search.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_") + "%"
        cond.append(
            or_(
                User.username.ilike(pattern, escape="\\"),
                User.display_name.ilike(pattern, escape="\\"),
                User.external_id.ilike(pattern, escape="\\"),
            )
        )
    total = session.scalar(select(func.count(User.id)).where(*cond)) or 0
    users = session.scalars(
        select(User).where(*cond).order_by(User.id.desc()).offset(offset).limit(limit)
    )
    return list(users), int(total)


# ---- sign-in failures (auth.throttle) ------------------------------------------------------


def nth_newest_failure(
    session: Session, kind: str, key: str, since: dt.datetime, n: int
) -> dt.datetime | None:
    """The time of the ``n``-th newest failure since ``since`` for a username (``kind``
    "account") or a client address ("address"); None when there are fewer."""
    column = LoginFailure.username if kind == "account" else LoginFailure.address
    return session.scalar(
        select(LoginFailure.created_at)
        .where(column == key, LoginFailure.created_at > since)
        .order_by(LoginFailure.created_at.desc())
        .offset(n - 1)
        .limit(1)
    )


def add_login_failure(session: Session, username: str, address: str, now: dt.datetime) -> None:
    session.add(LoginFailure(username=username[:64], address=address[:64], created_at=now))
    session.flush()


def delete_login_failures_before(session: Session, before: dt.datetime) -> None:
    session.execute(delete(LoginFailure).where(LoginFailure.created_at <= before))


def delete_login_failures_of(session: Session, username: str) -> None:
    session.execute(delete(LoginFailure).where(LoginFailure.username == username))
