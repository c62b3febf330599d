"""Engine, sessions and the declarative base (naming convention shared with Alembic)."""

from __future__ import annotations

import datetime as dt
import sqlite3
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from sqlalchemy import DateTime, Engine, MetaData, create_engine, event, text
from sqlalchemy.engine import Dialect, ExceptionContext
from sqlalchemy.orm import DeclarativeBase, Session, sessionmaker
from sqlalchemy.types import TypeDecorator

NAMING_CONVENTION = {
    "ix": "ix_%(column_0_label)s",
    "uq": "uq_%(table_name)s_%(column_0_N_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
    "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
}


class Base(DeclarativeBase):
    metadata = MetaData(naming_convention=NAMING_CONVENTION)


def utcnow() -> dt.datetime:
    return dt.datetime.now(dt.UTC)


class UTCDateTime(TypeDecorator[dt.datetime]):
    """Stores UTC; SQLite drops the zone, so it is put back on the way out."""

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_bind_param(self, value: dt.datetime | None, dialect: Dialect) -> dt.datetime | None:
        if value is None:
            return None
        if value.tzinfo is None:
            raise ValueError("naive datetimes are not stored; use an aware UTC datetime")
        return value.astimezone(dt.UTC)

    def process_result_value(
        self, value: dt.datetime | None, dialect: Dialect
    ) -> dt.datetime | None:
        if value is None:
            return None
        if value.tzinfo is None:
            return value.replace(tzinfo=dt.UTC)
        return value.astimezone(dt.UTC)


BUSY_TIMEOUT_S = 10.0
_DML = ("INSERT", "UPDATE", "DELETE", "REPLACE")
_write_locks: dict[str, threading.Lock] = {}
_write_locks_guard = threading.Lock()


def _write_lock_for(path: str) -> threading.Lock:
    with _write_locks_guard:
        return _write_locks.setdefault(path, threading.Lock())


class _SQLiteConnection(sqlite3.Connection):
    """A SQLite connection whose writers queue in this process instead of polling.

    SQLite lets one writer at a time in; the others are told "busy" and its busy handler
    retries after sleeps that grow to 100 ms. Under load the lock is then often free while
    every waiter sleeps: at saturation saves stalled for up to a second. So a transaction
    first takes this process's lock for the file (see ``_before_execute``) when it starts
    writing, and gives it back as it commits, rolls back or closes: the next writer wakes at
    once. Writers in other processes still meet SQLite's own lock and busy handler.
    """

    write_lock: threading.Lock | None = None
    holds_write_lock = False

    def release_write_lock(self) -> None:
        if self.holds_write_lock and self.write_lock is not None:
            self.holds_write_lock = False
            self.write_lock.release()

    def commit(self) -> None:
        try:
            super().commit()
        finally:
            self.release_write_lock()

    def rollback(self) -> None:
        try:
            super().rollback()
        finally:
            self.release_write_lock()

    def close(self) -> None:
        try:
            super().close()
        finally:
            self.release_write_lock()


def _before_execute(
    conn: Any, cursor: Any, statement: str, params: Any, context: Any, many: bool
) -> None:
    raw = cursor.connection
    if not isinstance(raw, _SQLiteConnection) or raw.holds_write_lock or raw.write_lock is None:
        return
    if not statement.lstrip()[:7].upper().startswith(_DML):
        return  # reads, and DDL (which the driver runs without opening a transaction)
    if not raw.write_lock.acquire(timeout=BUSY_TIMEOUT_S):
        raise sqlite3.OperationalError("database is locked (another writer held it too long)")
    raw.holds_write_lock = True


def _after_execute(
    conn: Any, cursor: Any, statement: str, params: Any, context: Any, many: bool
) -> None:
    raw = cursor.connection
    # A write run in autocommit mode ended its own transaction: nothing will commit it.
    if isinstance(raw, _SQLiteConnection) and raw.holds_write_lock and not raw.in_transaction:
        raw.release_write_lock()


def _on_error(context: ExceptionContext) -> None:
    conn = context.connection
    raw = None if conn is None or conn.invalidated else conn.connection.dbapi_connection
    if isinstance(raw, _SQLiteConnection) and raw.holds_write_lock and not raw.in_transaction:
        raw.release_write_lock()


# SQLite's durability (README, "Operations"). In WAL mode, NORMAL syncs the WAL only at
# checkpoints: a committed transaction survives the process being killed (the WAL is in the OS's
# page cache) but not a power loss or kernel crash, which can take the last commits. FULL syncs
# the WAL on every commit: an acknowledged save survives a power loss too. A paid campaign
# cannot lose acknowledged work, so FULL is the default.
SQLITE_SYNCHRONOUS = ("FULL", "NORMAL")


def _pragmas_with(synchronous: str) -> Callable[[Any, Any], None]:
    if synchronous not in SQLITE_SYNCHRONOUS:
        raise ValueError(f"SQLite synchronous must be one of {SQLITE_SYNCHRONOUS}")

    def pragmas(dbapi_connection: Any, record: Any) -> None:
        _sqlite_pragmas(dbapi_connection, record, synchronous)

    return pragmas


def _sqlite_pragmas(dbapi_connection: Any, _record: Any, synchronous: str) -> None:
    if isinstance(dbapi_connection, _SQLiteConnection) and dbapi_connection.write_lock is None:
        database = dbapi_connection.execute("PRAGMA database_list").fetchone()[2]
        if database:  # a file, not an in-memory database
            dbapi_connection.write_lock = _write_lock_for(str(Path(database).resolve()))
    cursor = dbapi_connection.cursor()
    # The busy timeout first: everything after it may wait for another writer.
    cursor.execute(f"PRAGMA busy_timeout={int(BUSY_TIMEOUT_S * 1000)}")
    cursor.execute("PRAGMA foreign_keys=ON")
    cursor.execute(f"PRAGMA synchronous={synchronous}")
    # WAL is a property of the file; switching needs an exclusive lock, so only do it once.
    if cursor.execute("PRAGMA journal_mode").fetchone()[0] != "wal":
        cursor.execute("PRAGMA journal_mode=WAL")
    cursor.close()


def make_engine(url: str, *, sqlite_synchronous: str = "FULL", **kwargs: Any) -> Engine:
    if url.startswith("sqlite"):
        if ":memory:" not in url and url not in ("sqlite://", "sqlite:///"):
            # Keep connections open: each new one repeats the pragmas above.
            kwargs.setdefault("pool_size", 32)
            kwargs.setdefault("max_overflow", 512)
        connect_args = {"check_same_thread": False, "factory": _SQLiteConnection}
        engine = create_engine(url, connect_args=connect_args, **kwargs)
        event.listen(engine, "connect", _pragmas_with(sqlite_synchronous))
        event.listen(engine, "before_cursor_execute", _before_execute)
        event.listen(engine, "after_cursor_execute", _after_execute)
        event.listen(engine, "handle_error", _on_error)
        return engine
    if url.startswith("postgresql://"):
        url = "postgresql+psycopg://" + url.removeprefix("postgresql://")
    kwargs.setdefault("pool_size", 20)
    kwargs.setdefault("max_overflow", 20)
    kwargs.setdefault("pool_pre_ping", True)
    # An unreachable server fails a request (and /readyz) in seconds, not at the TCP timeout.
    kwargs.setdefault("connect_args", {"connect_timeout": 10})
    return create_engine(url, **kwargs)


class Database:
    """Owns the engine and session factory for one database URL."""

    def __init__(self, url: str, **engine_kwargs: Any) -> None:
        self.url = url
        self.engine = make_engine(url, **engine_kwargs)
        self.session_factory = sessionmaker(self.engine, expire_on_commit=False)

    @contextmanager
    def session(self) -> Iterator[Session]:
        """A unit of work: commits when the block succeeds, rolls back when it raises."""
        session = self.session_factory()
        try:
            yield session
            session.commit()
        except BaseException:
            session.rollback()
            raise
        finally:
            session.close()

    def dispose(self) -> None:
        self.engine.dispose()


def lock_row(session: Session, table: str, row_id: int, *, skip_locked: bool = False) -> bool:
    """Hold row ``row_id`` of ``table`` until the transaction ends, so that checks made after
    this call stay true until the writes that follow them commit, in every app process.

    Postgres locks the row (``FOR NO KEY UPDATE``: inserts whose foreign keys point at it
    go on); with ``skip_locked``, a row another transaction holds is not waited for and
    False is returned. SQLite has no row locks, and its reads before a transaction's first
    write see an older state: a no-op update takes the database's write lock, which
    serialises every writer, and opens the transaction, so the reads after it see the latest
    commits (there is nothing to skip: the lock is the whole database's, and it is ours).
    """
    if session.get_bind().dialect.name == "sqlite":
        session.execute(text(f"UPDATE {table} SET id = id WHERE id = :id"), {"id": row_id})
        return True
    skip = " SKIP LOCKED" if skip_locked else ""
    found = session.execute(
        text(f"SELECT id FROM {table} WHERE id = :id FOR NO KEY UPDATE{skip}"), {"id": row_id}
    ).first()
    return found is not None or not skip_locked


def on_rollback(session: Session, callback: Callable[[], None]) -> None:
    """Run ``callback`` if this session's transaction is rolled back instead of committed.

    Services that write files next to rows use it so a failed request leaves no file behind.
    """
    session.info.setdefault("on_rollback", []).append(callback)


def on_commit(session: Session, callback: Callable[[], None]) -> None:
    """Run ``callback`` once this session's transaction has been committed."""
    session.info.setdefault("on_commit", []).append(callback)


@event.listens_for(Session, "after_commit")
def _after_commit(session: Session) -> None:
    session.info.pop("on_rollback", None)
    for callback in session.info.pop("on_commit", []):
        callback()


@event.listens_for(Session, "after_soft_rollback")
def _run_rollback_callbacks(session: Session, previous_transaction: Any) -> None:
    if not previous_transaction.nested:
        session.info.pop("on_commit", None)
        for callback in reversed(session.info.pop("on_rollback", [])):
            callback()
