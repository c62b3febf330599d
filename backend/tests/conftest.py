"""Shared fixtures. DB tests run against SQLite or Postgres (TRACKLABEL_TEST_DB)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import argon2
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import text

from tests import dbutil
from tracklabel import logs, migrate
from tracklabel.api.app import create_app
from tracklabel.auth import passwords
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role
from tracklabel.db import Base, Database
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings, get_settings

ADMIN_PASSWORD = "admin-password-1"
REFINER_PASSWORD = "refiner-password-1"
DB_FIXTURES = {"db", "database_url", "settings", "app", "client", "admin", "refiner", "store"}


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    # The Postgres pass runs only what touches a database (`-m db`).
    for item in items:
        if DB_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.db)


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "db: uses the database (run on SQLite and Postgres)")
    # The apps the tests make log in the tests' own thread, so each line is captured with
    # the test that logged it.
    logs.configure("json", background=False)
    # Still argon2id, at its cheapest cost (m=8 KiB, t=1): hashing at the production cost takes
    # ~0.1-0.2 s, twice per signed-in test. The production parameters are tests/api/test_auth's
    # subject, in servers started as users start them (tests/ops), and in e2e.
    passwords.use_parameters(argon2.profiles.CHEAPEST)


@pytest.fixture(scope="session")
def database_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """One migrated database per test run; each test empties it afterwards."""
    with dbutil.fresh_database(tmp_path_factory.mktemp("db")) as url:
        migrate.upgrade(url)
        yield url


def _empty_all_tables(db: Database) -> None:
    tables = [t.name for t in reversed(Base.metadata.sorted_tables)]
    with db.engine.begin() as conn:
        if db.engine.dialect.name == "postgresql":
            conn.execute(text(f"TRUNCATE {', '.join(tables)} RESTART IDENTITY CASCADE"))
        else:
            conn.execute(text("UPDATE tracks SET head_revision_id = NULL"))
            for name in tables:
                conn.execute(text(f"DELETE FROM {name}"))


@pytest.fixture
def settings(database_url: str, tmp_path: Path) -> Settings:
    return Settings(
        env="test",
        secret_key="test-secret-key-of-the-test-suite-0123456789",
        database_url=database_url,
        var_dir=tmp_path / "var",
        frontend_dist=tmp_path / "no-frontend",
        max_upload_bytes=8 * 1024 * 1024,
        # Not the production default (FULL, an fsync per commit, ~7 ms here): what a commit
        # survives is tests/ops/test_crash.py's subject, with each setting; the rest is not.
        sqlite_synchronous="NORMAL",
    )


@pytest.fixture
def db(settings: Settings) -> Iterator[Database]:
    database = Database(settings.database_url, sqlite_synchronous=settings.sqlite_synchronous)
    yield database
    _empty_all_tables(database)
    database.dispose()


@pytest.fixture
def store(settings: Settings) -> MediaStore:
    settings.media_root.mkdir(parents=True, exist_ok=True)
    return MediaStore(settings.media_root)


@pytest.fixture
def app(settings: Settings, db: Database):  # type: ignore[no-untyped-def]
    return create_app(settings, db=db)


@pytest.fixture
def client(app) -> Iterator[TestClient]:  # type: ignore[no-untyped-def]
    with TestClient(app) as c:
        yield c


def _staff(db: Database, username: str, password: str, role: Role) -> int:
    with db.session() as session:
        return auth_service.create_user(session, username=username, password=password, role=role).id


@pytest.fixture
def admin(db: Database) -> int:
    return _staff(db, "admin", ADMIN_PASSWORD, Role.admin)


@pytest.fixture
def refiner(db: Database) -> int:
    return _staff(db, "refiner", REFINER_PASSWORD, Role.refiner)


def login(client: TestClient, username: str, password: str) -> str:
    """Log the client in; returns the CSRF token and sets it as a default header."""
    r = client.post("/api/auth/login", json={"username": username, "password": password})
    assert r.status_code == 200, r.text
    csrf: str = r.json()["csrf_token"]
    client.headers["X-CSRF-Token"] = csrf
    return csrf


@pytest.fixture
def admin_client(client: TestClient, admin: int) -> TestClient:
    login(client, "admin", ADMIN_PASSWORD)
    return client


@pytest.fixture
def cli_env(settings: Settings, monkeypatch: pytest.MonkeyPatch, db: Database) -> Iterator[None]:
    """The environment the CLI reads, pointing at the test database and var dir."""
    monkeypatch.setenv("TRACKLABEL_DATABASE_URL", settings.database_url)
    monkeypatch.setenv("TRACKLABEL_VAR_DIR", str(settings.var_dir))
    get_settings.cache_clear()
    yield
    get_settings.cache_clear()
