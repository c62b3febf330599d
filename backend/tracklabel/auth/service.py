"""Log in, sessions, CSRF tokens and crowd workers' signed links."""

from __future__ import annotations

import datetime as dt
import functools
import logging
import re
from dataclasses import dataclass

from sqlalchemy.orm import Session

from tracklabel.auth import repository, throttle, tokens
from tracklabel.auth.models import AuthSession, Role, User
from tracklabel.auth.passwords import MIN_PASSWORD_LENGTH, hash_password, verify_password
from tracklabel.db import utcnow
from tracklabel.errors import Conflict, Forbidden, InvalidInput, NotFound, Unauthorized

log = logging.getLogger(__name__)

WORKER_LINK_PURPOSE = "worker-link"
USERNAME_RE = re.compile(r"^[A-Za-z0-9_.@-]{1,64}$")


@functools.cache
def _dummy_hash() -> str:
    # Spends the same Argon2 time for unknown users, so timing does not reveal which names exist.
    return hash_password("not-a-real-password")


@dataclass(frozen=True)
class IssuedSession:
    token: str
    csrf_token: str
    user: User
    expires_at: dt.datetime


def create_user(
    session: Session,
    *,
    username: str,
    password: str,
    role: Role,
    display_name: str | None = None,
) -> User:
    if not USERNAME_RE.match(username):
        raise InvalidInput("username may use letters, digits and _ . @ - (1 to 64 characters)")
    if role == Role.worker:
        raise InvalidInput("crowd workers enter through signed links, not passwords")
    if len(password) < MIN_PASSWORD_LENGTH:
        raise InvalidInput(f"password must have at least {MIN_PASSWORD_LENGTH} characters")
    if repository.get_user_by_username(session, username) is not None:
        raise Conflict(f"user {username!r} already exists")
    user = User(
        username=username,
        display_name=display_name or username,
        role=role,
        password_hash=hash_password(password),
    )
    session.add(user)
    session.flush()
    log.info("auth.user.created user_id=%s role=%s", user.id, role.value)
    return user


def set_password(session: Session, user: User, password: str) -> None:
    if len(password) < MIN_PASSWORD_LENGTH:
        raise InvalidInput(f"password must have at least {MIN_PASSWORD_LENGTH} characters")
    user.password_hash = hash_password(password)
    session.flush()


def set_user_active(session: Session, user: User, active: bool) -> None:
    """Enable or disable an account. Disabling ends every session of the account at once: its
    cookies stop working on the next request, not when they expire. A disabled account can no
    longer log in or enter through a link (``authenticate``, ``worker_from_link``)."""
    user.is_active = active
    if not active:
        repository.delete_user_sessions(session, user.id)
    session.flush()
    log.info("auth.user.%s user_id=%s", "enabled" if active else "disabled", user.id)


def authenticate(session: Session, username: str, password: str) -> User:
    user = repository.get_user_by_username(session, username)
    if user is None or user.password_hash is None:
        verify_password(_dummy_hash(), password)
        raise Unauthorized("wrong username or password", code="invalid_credentials")
    if not verify_password(user.password_hash, password):
        raise Unauthorized("wrong username or password", code="invalid_credentials")
    if not user.is_active:
        raise Forbidden("this account is disabled")
    return user


def sign_in(
    session: Session, policy: throttle.LoginPolicy, username: str, password: str, address: str
) -> User:
    """``authenticate`` behind the throttle (auth.throttle): refused with 429 once the account
    or the address has used up its failures, the right password included. A failure is
    committed here, before the error rolls the request back: it must count."""
    throttle.check(session, policy, username, address)
    try:
        user = authenticate(session, username, password)
    except Unauthorized:
        session.rollback()
        throttle.record_failure(session, policy, username, address)
        session.commit()
        raise
    throttle.clear_account(session, username)
    return user


def start_session(session: Session, user: User, days: int) -> IssuedSession:
    now = utcnow()
    repository.delete_expired_sessions(session, now)
    token = tokens.random_token()
    auth = AuthSession(
        id=tokens.digest(token),
        user_id=user.id,
        csrf_token=tokens.random_token(24),
        created_at=now,
        expires_at=now + dt.timedelta(days=days),
    )
    session.add(auth)
    session.flush()
    log.info("auth.session.started user_id=%s role=%s", user.id, user.role.value)
    return IssuedSession(token, auth.csrf_token, user, auth.expires_at)


def resolve_session(session: Session, token: str) -> tuple[User, str] | None:
    """The active user behind a live session token, with the session's CSRF token."""
    return active_only(repository.get_live_session(session, tokens.digest(token), utcnow()))


def active_only(found: tuple[User, str] | None) -> tuple[User, str] | None:
    """What a live-session lookup found, unless the account has been disabled since."""
    return found if found is not None and found[0].is_active else None


def end_session(session: Session, token: str) -> None:
    repository.delete_session(session, tokens.digest(token))


def create_worker(
    session: Session, *, display_name: str, platform: str | None = None, external_id: str | None
) -> User:
    if not display_name.strip():
        raise InvalidInput("a worker needs a name")
    if platform and external_id:
        existing = repository.get_user_by_external_id(session, platform, external_id)
        if existing is not None:
            return existing
        repository.insert_platform_worker(
            session,
            display_name=display_name.strip()[:128],
            platform=platform,
            external_id=external_id,
        )
        user = repository.get_user_by_external_id(session, platform, external_id)
        assert user is not None  # inserted now, or by whoever got there first
        log.info("auth.worker.created user_id=%s platform=%s", user.id, platform)
        return user
    user = User(
        display_name=display_name.strip()[:128],
        role=Role.worker,
        platform=platform,
        external_id=external_id,
    )
    session.add(user)
    session.flush()
    log.info("auth.worker.created user_id=%s platform=%s", user.id, platform)
    return user


def worker_link_token(secret: str, worker: User) -> str:
    if worker.role != Role.worker:
        raise InvalidInput("signed links are for crowd workers")
    return tokens.sign(secret, WORKER_LINK_PURPOSE, str(worker.id))


def worker_from_link(session: Session, secret: str, token: str) -> User:
    value = tokens.unsign(secret, WORKER_LINK_PURPOSE, token)
    if value is None or not value.isdigit():
        raise Unauthorized("this link is not valid", code="invalid_link")
    user = repository.get_user(session, int(value))
    if user is None or user.role != Role.worker:
        raise NotFound("this link's worker no longer exists")
    if not user.is_active:
        raise Forbidden("this worker account is disabled")
    return user
