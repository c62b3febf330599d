"""What admins do with accounts: list them, create staff, rename, disable and re-enable."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from sqlalchemy.orm import Session

from tracklabel.auth import repository, service
from tracklabel.auth.models import Role, User
from tracklabel.errors import Conflict, InvalidInput, NotFound

STAFF_ROLES = (Role.admin, Role.refiner)


@dataclass
class AccountPage:
    users: list[User]
    total: int


def list_accounts(
    session: Session,
    roles: Sequence[Role],
    search: str | None = None,
    offset: int = 0,
    limit: int = 100,
) -> AccountPage:
    users, total = repository.page_users(
        session, roles or tuple(Role), (search or "").strip() or None, offset, limit
    )
    return AccountPage(users, total)


def get_account(session: Session, user_id: int) -> User:
    user = repository.get_user(session, user_id)
    if user is None:
        raise NotFound(f"account {user_id} does not exist")
    return user


def create_staff(
    session: Session, *, username: str, password: str, role: Role, display_name: str | None
) -> User:
    if role not in STAFF_ROLES:
        raise InvalidInput("staff accounts are admins or refiners; workers get links")
    return service.create_user(
        session,
        username=username.strip(),
        password=password,
        role=role,
        display_name=(display_name or "").strip() or None,
    )


def update_account(
    session: Session,
    actor: User,
    user: User,
    *,
    active: bool | None = None,
    display_name: str | None = None,
) -> User:
    """Rename, disable or re-enable ``user`` on behalf of the admin ``actor``. Nobody disables
    their own account (so the admins never lock themselves all out)."""
    if display_name is not None:
        name = display_name.strip()
        if not name or len(name) > 128:
            raise InvalidInput("a display name has 1 to 128 characters")
        user.display_name = name
    if active is not None and active != user.is_active:
        if user.id == actor.id and not active:
            raise Conflict("you cannot disable your own account; ask another admin")
        service.set_user_active(session, user, active)
    session.flush()
    return user
