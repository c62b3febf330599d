"""SQLite writers in one process queue on a lock instead of polling SQLite's busy handler
(tracklabel.db._SQLiteConnection): the lock is taken by the first write of a transaction and
given back however the transaction ends."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from sqlalchemy import Engine, text
from sqlalchemy.exc import IntegrityError

from tracklabel.db import _SQLiteConnection, make_engine


@pytest.fixture
def engine(tmp_path: Path) -> Iterator[Engine]:
    engine = make_engine(f"sqlite:///{tmp_path / 'w.sqlite3'}")
    with engine.begin() as c:
        c.execute(text("CREATE TABLE t (id INTEGER PRIMARY KEY, k TEXT UNIQUE NOT NULL)"))
    yield engine
    engine.dispose()


def _raw(conn: object) -> _SQLiteConnection:
    raw = conn.connection.dbapi_connection  # type: ignore[attr-defined]
    assert isinstance(raw, _SQLiteConnection)
    return raw


def _lock_is_free(engine: Engine) -> bool:
    with engine.connect() as c:
        lock = _raw(c).write_lock
    assert lock is not None
    if lock.acquire(blocking=False):
        lock.release()
        return True
    return False


def test_reads_do_not_take_the_lock_and_writes_hold_it_until_commit(engine: Engine) -> None:
    with engine.connect() as c:
        raw = _raw(c)
        c.execute(text("SELECT count(*) FROM t")).scalar()
        assert not raw.holds_write_lock
        c.execute(text("INSERT INTO t (k) VALUES ('a')"))
        assert raw.holds_write_lock
        c.execute(text("INSERT INTO t (k) VALUES ('b')"))  # the same transaction: no second take
        assert not _lock_is_free(engine)
        c.commit()
        assert not raw.holds_write_lock
    assert _lock_is_free(engine)


@pytest.mark.parametrize("end", ["rollback", "close", "failed statement"])
def test_the_lock_is_given_back_however_the_transaction_ends(engine: Engine, end: str) -> None:
    c = engine.connect()
    c.execute(text("INSERT INTO t (k) VALUES ('a')"))
    if end == "rollback":
        c.rollback()
    elif end == "failed statement":
        with pytest.raises(IntegrityError):
            c.execute(text("INSERT INTO t (k) VALUES ('a')"))
        c.rollback()
    c.close()
    assert _lock_is_free(engine)
    with engine.connect() as c2:
        count = c2.execute(text("SELECT count(*) FROM t")).scalar()
    assert count == 0


def test_autocommit_writes_give_the_lock_back_at_once(engine: Engine) -> None:
    with engine.connect().execution_options(isolation_level="AUTOCOMMIT") as c:
        c.execute(text("INSERT INTO t (k) VALUES ('a')"))
        assert not _raw(c).holds_write_lock
        assert _lock_is_free(engine)


@pytest.mark.parametrize("hold", [0.36, 0.47, 0.53])
def test_a_second_writer_goes_on_as_soon_as_the_first_commits(engine: Engine, hold: float) -> None:
    # SQLite's busy handler would retry after sleeps growing to 100 ms (retries near 428, 528
    # and 628 ms of waiting), so for these hold times it would go on some 60 to 100 ms late.
    first_inserted = threading.Event()
    times: dict[str, float] = {}

    def first() -> None:
        with engine.begin() as c:
            c.execute(text("INSERT INTO t (k) VALUES ('first')"))
            first_inserted.set()
            time.sleep(hold)
        times["first_committed"] = time.perf_counter()

    def second() -> None:
        first_inserted.wait()
        with engine.begin() as c:
            c.execute(text("INSERT INTO t (k) VALUES ('second')"))
            times["second_wrote"] = time.perf_counter()

    with ThreadPoolExecutor(2) as pool:
        for f in [pool.submit(first), pool.submit(second)]:
            f.result()
    waited = times["second_wrote"] - times["first_committed"]
    assert waited < 0.03, f"the second writer went on {waited * 1000:.0f} ms after the commit"


def test_many_concurrent_writers_all_succeed(engine: Engine) -> None:
    def write(i: int) -> None:
        for j in range(20):
            with engine.begin() as c:
                c.execute(text("SELECT count(*) FROM t")).scalar()
                c.execute(text("INSERT INTO t (k) VALUES (:k)"), {"k": f"{i}-{j}"})

    with ThreadPoolExecutor(16) as pool:
        list(pool.map(write, range(32)))
    with engine.connect() as c:
        assert c.execute(text("SELECT count(*) FROM t")).scalar() == 32 * 20
    assert _lock_is_free(engine)


def test_in_memory_databases_have_no_lock() -> None:
    engine = make_engine("sqlite://")
    with engine.connect() as c:
        c.execute(text("CREATE TABLE t (k TEXT)"))
        c.execute(text("INSERT INTO t VALUES ('a')"))
        assert _raw(c).write_lock is None
        assert not _raw(c).holds_write_lock
    engine.dispose()
