"""Is this process ready for traffic? Its database answers, its schema is the one the code
expects, and the media directory takes new files. (``/healthz`` only says the process is up.)"""

from __future__ import annotations

import os
import uuid
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy import Engine, text
from sqlalchemy.exc import SQLAlchemyError


@dataclass(frozen=True)
class Check:
    name: str
    ok: bool
    detail: str


@dataclass(frozen=True)
class Readiness:
    checks: list[Check]

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def as_json(self) -> dict[str, object]:
        return {
            "status": "ready" if self.ok else "unavailable",
            "checks": {c.name: {"ok": c.ok, "detail": c.detail} for c in self.checks},
        }


def _database(engine: Engine) -> tuple[Check, set[str] | None]:
    """Reachable, and the revisions it is at (None when it cannot tell)."""
    try:
        with engine.connect() as conn:
            conn.execute(text("SELECT 1"))
    except SQLAlchemyError as exc:
        cause = getattr(exc, "orig", None) or exc
        return Check("database", False, f"unreachable ({type(cause).__name__})"), None
    try:
        with engine.connect() as conn:
            rows = conn.execute(text("SELECT version_num FROM alembic_version")).scalars()
            return Check("database", True, "reachable"), {str(r) for r in rows}
    except SQLAlchemyError:
        return Check("database", True, "reachable"), set()  # no schema at all


def _migrations(current: set[str] | None, expected: Collection[str]) -> Check:
    if current is None:
        return Check("migrations", False, "unknown: the database is unreachable")
    if current == set(expected):
        return Check("migrations", True, "at head")
    if not current:
        return Check("migrations", False, "the database has no schema: run `tracklabel db upgrade`")
    return Check(
        "migrations", False, "the database is not at the code's schema: run `tracklabel db upgrade`"
    )


def _media(root: Path) -> Check:
    probe = root / f".ready-{uuid.uuid4().hex}"
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        try:
            os.write(fd, b"ok")
        finally:
            os.close(fd)
        probe.unlink()
    except OSError as exc:
        return Check("media", False, f"not writable ({exc.strerror or type(exc).__name__})")
    return Check("media", True, "writable")


def check(engine: Engine, media_root: Path, expected_heads: Collection[str]) -> Readiness:
    database, current = _database(engine)
    return Readiness([database, _migrations(current, expected_heads), _media(media_root)])
