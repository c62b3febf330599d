from __future__ import annotations

import datetime as dt
import enum

from sqlalchemy import Boolean, Enum, ForeignKey, Index, Integer, String, UniqueConstraint
from sqlalchemy.orm import Mapped, mapped_column

from tracklabel.db import Base, UTCDateTime, utcnow


class Role(enum.StrEnum):
    admin = "admin"
    refiner = "refiner"
    worker = "worker"


class User(Base):
    __tablename__ = "users"
    # A crowd platform's worker id may stand for several identities (phase1.entries: another
    # browser without the first one's assignment id is someone else), numbered from 1.
    __table_args__ = (UniqueConstraint("platform", "external_id", "identity_index"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    # Admins and refiners log in by username; crowd workers have none.
    username: Mapped[str | None] = mapped_column(String(64), unique=True)
    display_name: Mapped[str] = mapped_column(String(128))
    role: Mapped[Role] = mapped_column(Enum(Role, native_enum=False, length=16))
    password_hash: Mapped[str | None] = mapped_column(String(256))
    # Crowd platform identity (e.g. "mturk", "prolific"), so a returning worker is recognised.
    platform: Mapped[str | None] = mapped_column(String(32))
    external_id: Mapped[str | None] = mapped_column(String(128))
    identity_index: Mapped[int] = mapped_column(Integer, default=1, server_default="1")
    is_active: Mapped[bool] = mapped_column(Boolean, default=True)
    # A refiner's screening on gold (gold.screening): "candidate" (being screened, or not yet
    # decided) and "rejected" get no real refinement work; "promoted" does. Accounts made the
    # usual way are promoted: only a screening makes someone a candidate.
    screening_status: Mapped[str] = mapped_column(
        String(16), default="promoted", server_default="promoted"
    )
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class AuthSession(Base):
    __tablename__ = "auth_sessions"

    # sha256 of the cookie value: a leaked database does not leak live sessions.
    id: Mapped[str] = mapped_column(String(64), primary_key=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    csrf_token: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    expires_at: Mapped[dt.datetime] = mapped_column(UTCDateTime())


class LoginFailure(Base):
    """A wrong password (or unknown username), kept for the sign-in throttle (auth.throttle):
    in the database, so every server process counts the same failures."""

    __tablename__ = "login_failures"
    __table_args__ = (
        Index("ix_login_failures_username_created_at", "username", "created_at"),
        Index("ix_login_failures_address_created_at", "address", "created_at"),
    )

    id: Mapped[int] = mapped_column(primary_key=True)
    username: Mapped[str] = mapped_column(String(64))
    address: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow, index=True)
