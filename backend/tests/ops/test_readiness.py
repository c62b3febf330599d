"""/readyz: ready only when the database answers, is at the head revision and the media
directory takes files; /healthz keeps answering whether the process is up."""

from __future__ import annotations

import shutil
from pathlib import Path

from fastapi.testclient import TestClient

from tests import dbutil
from tracklabel import migrate
from tracklabel.api.app import create_app
from tracklabel.settings import Settings


def _client(settings: Settings) -> TestClient:
    return TestClient(create_app(settings))


def test_ready_when_everything_is_in_place(client: TestClient) -> None:
    r = client.get("/readyz")
    assert r.status_code == 200, r.text
    assert r.json() == {
        "status": "ready",
        "checks": {
            "database": {"ok": True, "detail": "reachable"},
            "migrations": {"ok": True, "detail": "at head"},
            "media": {"ok": True, "detail": "writable"},
        },
    }
    # the probe leaves nothing behind
    assert [p.name for p in client.app.state.store.root.iterdir() if p.name.startswith(".")] == []


def test_not_ready_when_the_media_directory_cannot_take_files(
    client: TestClient, settings: Settings
) -> None:
    root = settings.media_root
    shutil.rmtree(root)
    root.write_text("a file where the media directory should be")
    r = client.get("/readyz")
    assert r.status_code == 503
    checks = r.json()["checks"]
    assert not checks["media"]["ok"] and checks["media"]["detail"].startswith("not writable")
    assert checks["database"]["ok"] and checks["migrations"]["ok"]
    assert client.get("/healthz").status_code == 200


def test_not_ready_behind_the_head_revision_or_without_a_schema(
    settings: Settings, tmp_path: Path
) -> None:
    with dbutil.fresh_database(tmp_path) as url:
        s = settings.model_copy(update={"database_url": url})
        with _client(s) as c:
            r = c.get("/readyz")
            assert r.status_code == 503
            assert r.json()["checks"]["migrations"] == {
                "ok": False,
                "detail": "the database has no schema: run `tracklabel db upgrade`",
            }
            migrate.upgrade(url)
            assert c.get("/readyz").status_code == 200
            migrate.downgrade(url, "-1")
            r = c.get("/readyz")
            assert r.status_code == 503 and not r.json()["checks"]["migrations"]["ok"]
            assert r.json()["checks"]["database"]["ok"]
            c.app.state.db.dispose()


def test_not_ready_when_the_database_is_unreachable(settings: Settings, tmp_path: Path) -> None:
    if dbutil.backend() == "postgres":
        url = "postgresql+psycopg://nobody@127.0.0.1:9/nothing"  # the discard port: refused
    else:
        url = f"sqlite:///{tmp_path / 'no-such-dir' / 'db.sqlite3'}"
    s = settings.model_copy(update={"database_url": url})
    with _client(s) as c:
        r = c.get("/readyz")
        assert r.status_code == 503
        checks = r.json()["checks"]
        assert not checks["database"]["ok"] and checks["database"]["detail"].startswith(
            "unreachable"
        )
        assert checks["migrations"]["detail"] == "unknown: the database is unreachable"
