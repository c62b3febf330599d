"""Admin endpoints for accounts: staff (admins, refiners) and crowd workers."""

from __future__ import annotations

import datetime as dt
from typing import Literal

from fastapi import APIRouter, Query, Request, status
from pydantic import BaseModel, Field

from tracklabel.api.deps import AdminUser, SessionDep, SettingsDep
from tracklabel.api.params import INT4_MAX, Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.auth import accounts, service
from tracklabel.auth.models import Role, User

router = APIRouter(prefix="/api/users", tags=["users"], route_class=TransactionalRoute)


class AccountOut(BaseModel):
    id: int
    username: str | None
    display_name: str
    role: Role
    is_active: bool
    platform: str | None
    external_id: str | None
    created_at: dt.datetime
    # A crowd worker's personal signed link (staff log in with a password instead).
    link: str | None


class AccountPageOut(BaseModel):
    items: list[AccountOut]
    total: int


class StaffIn(BaseModel):
    username: str = Field(min_length=1, max_length=64)
    password: str = Field(min_length=1, max_length=1024)
    role: Literal["admin", "refiner"]
    display_name: str | None = Field(default=None, max_length=128)


class AccountPatch(BaseModel):
    is_active: bool | None = None
    display_name: str | None = Field(default=None, min_length=1, max_length=128)


def _out(request: Request, secret: str, user: User) -> AccountOut:
    link = (
        f"{request.base_url}w/{service.worker_link_token(secret, user)}"
        if user.role == Role.worker
        else None
    )
    return AccountOut(
        id=user.id,
        username=user.username,
        display_name=user.display_name,
        role=user.role,
        is_active=user.is_active,
        platform=user.platform,
        external_id=user.external_id,
        created_at=user.created_at,
        link=link,
    )


@router.get("")
def list_users(
    request: Request,
    _admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
    role: list[Role] = Query(default_factory=list, max_length=3),
    search: str | None = Query(default=None, max_length=128),
    offset: int = Query(default=0, ge=0, le=INT4_MAX),
    limit: int = Query(default=100, ge=1, le=500),
) -> AccountPageOut:
    """Accounts, newest first; ``role`` may repeat (``?role=admin&role=refiner``)."""
    page = accounts.list_accounts(session, role, search, offset, limit)
    return AccountPageOut(
        items=[_out(request, settings.secret_key, u) for u in page.users], total=page.total
    )


@router.post("", status_code=status.HTTP_201_CREATED)
def create_staff(
    body: StaffIn, request: Request, _admin: AdminUser, session: SessionDep, settings: SettingsDep
) -> AccountOut:
    user = accounts.create_staff(
        session,
        username=body.username,
        password=body.password,
        role=Role(body.role),
        display_name=body.display_name,
    )
    return _out(request, settings.secret_key, user)


@router.patch("/{user_id}")
def update_user(
    user_id: Id,
    body: AccountPatch,
    request: Request,
    admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
) -> AccountOut:
    """Rename, disable (ending the account's sessions at once) or re-enable an account."""
    user = accounts.get_account(session, user_id)
    accounts.update_account(
        session, admin, user, active=body.is_active, display_name=body.display_name
    )
    return _out(request, settings.secret_key, user)
