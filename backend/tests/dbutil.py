"""Fresh, empty databases for tests: a SQLite file, or a new database on the local Postgres."""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import psycopg

PG_HOST = os.environ.get("TRACKLABEL_TEST_PG_HOST", "127.0.0.1")
PG_PORT = int(os.environ.get("TRACKLABEL_TEST_PG_PORT", "5432"))
PG_MAINTENANCE_DB = os.environ.get("TRACKLABEL_TEST_PG_DB", "test")
PG_USERS = [u for u in [os.environ.get("TRACKLABEL_TEST_PG_USER"), "postgres", "root"] if u]


def backend() -> str:
    value = os.environ.get("TRACKLABEL_TEST_DB", "sqlite")
    if value not in ("sqlite", "postgres"):
        raise RuntimeError(f"TRACKLABEL_TEST_DB must be sqlite or postgres, not {value!r}")
    return value


def _pg_connect(dbname: str) -> tuple[psycopg.Connection, str]:
    errors = []
    for user in PG_USERS:
        try:
            conn = psycopg.connect(
                host=PG_HOST,
                port=PG_PORT,
                user=user,
                dbname=dbname,
                autocommit=True,
                connect_timeout=5,
            )
            return conn, user
        except psycopg.OperationalError as exc:
            errors.append(f"{user}: {exc}")
    raise RuntimeError(
        f"cannot reach PostgreSQL at {PG_HOST}:{PG_PORT}/{dbname}: " + " | ".join(errors)
    )


@contextmanager
def fresh_postgres() -> Iterator[str]:
    conn, user = _pg_connect(PG_MAINTENANCE_DB)
    name = f"tracklabel_test_{uuid.uuid4().hex[:12]}"
    with conn:
        conn.execute(f'CREATE DATABASE "{name}"')
    try:
        yield f"postgresql+psycopg://{user}@{PG_HOST}:{PG_PORT}/{name}"
    finally:
        conn, _ = _pg_connect(PG_MAINTENANCE_DB)
        with conn:
            conn.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


@contextmanager
def fresh_sqlite(directory: Path) -> Iterator[str]:
    path = directory / f"test-{uuid.uuid4().hex[:8]}.sqlite3"
    yield f"sqlite:///{path}"


@contextmanager
def fresh_database(directory: Path, kind: str | None = None) -> Iterator[str]:
    kind = kind or backend()
    ctx = fresh_postgres() if kind == "postgres" else fresh_sqlite(directory)
    with ctx as url:
        yield url


def sqlite_file_or_skip(url: str) -> str:
    """The SQLite file behind ``url``; skips the test on Postgres, which has no single writer
    lock that an import could hold (those tests are about SQLite's)."""
    import pytest
    from sqlalchemy import make_url

    if not url.startswith("sqlite"):
        pytest.skip("SQLite only: PostgreSQL has no database-wide write lock to hold")
    path = make_url(url).database
    assert path
    return path


def assert_writable_now(path: str) -> None:
    """Take SQLite's write lock from a connection of its own, without any busy wait: raises
    "database is locked" if another connection holds it."""
    import sqlite3

    other = sqlite3.connect(path, timeout=0, isolation_level=None)
    try:
        other.execute("BEGIN IMMEDIATE")
        other.execute("ROLLBACK")
    finally:
        other.close()
