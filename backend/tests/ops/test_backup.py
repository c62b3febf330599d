"""`tracklabel backup` while a real server takes answer saves and videos are ingested, then
`tracklabel restore` into an empty place: every row and every file comes back as it was at
one moment, and the restored copy serves."""

from __future__ import annotations

import os
import shutil
import subprocess
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx2 as httpx
import pytest
from sqlalchemy import Engine, select
from typer.testing import CliRunner

from tests import dbutil, factories
from tests.conftest import ADMIN_PASSWORD
from tests.servers import CLI, running_server
from tracklabel import cli, migrate
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role
from tracklabel.db import Base, Database
from tracklabel.errors import Conflict
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.ops.backup import _media_files, restore
from tracklabel.phase1 import campaigns
from tracklabel.settings import Settings, get_settings
from tracklabel.tasks.models import Phase1Answer

pytestmark = pytest.mark.db

SECRET = "backup-test-secret-0123456789abcdefghijkl"
BATCH = 3  # answers per request: a snapshot has all of a request's answers or none


def _env(url: str, var: Path) -> dict[str, str]:
    return {
        "TRACKLABEL_ENV": "test",
        "TRACKLABEL_SECRET_KEY": SECRET,
        "TRACKLABEL_DATABASE_URL": url,
        "TRACKLABEL_VAR_DIR": str(var),
        "TRACKLABEL_FRONTEND_DIST": str(var / "no-frontend"),
    }


def _as_settings(env: dict[str, str]) -> Settings:
    return Settings(**{k.removeprefix("TRACKLABEL_").lower(): v for k, v in env.items()})  # type: ignore[arg-type]


def _cli(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*CLI, *args], env={**os.environ, **env}, capture_output=True, text=True, timeout=600
    )


@dataclass
class Writer:
    """A crowd worker saving answers in requests of BATCH, one after the other."""

    base: str
    lease_id: int
    frames: list[int]
    cookie: str
    csrf: str
    name: str
    saved: list[list[str]] = field(default_factory=list)  # keys of each acknowledged request
    error: str | None = None

    def run(self, stop: threading.Event) -> None:
        headers = {"Cookie": f"tracklabel_session={self.cookie}", "X-CSRF-Token": self.csrf}
        with httpx.Client(base_url=self.base, headers=headers, timeout=60) as c:
            n = 0
            while not stop.is_set():
                keys = [f"{self.name}-{n:06d}-{j}" for j in range(BATCH)]
                body = {
                    "answers": [
                        {
                            "idempotency_key": k,
                            "frame": self.frames[(n * BATCH + j) % len(self.frames)],
                            "visible": True,
                            "x": 10.0 + n % 50,
                            "y": 20.0 + j,
                        }
                        for j, k in enumerate(keys)
                    ]
                }
                r = c.post(f"/api/phase1/assignments/{self.lease_id}/answers", json=body)
                if r.status_code != 200:
                    self.error = f"{r.status_code} {r.text}"
                    return
                self.saved.append(keys)
                n += 1


def _rows(engine: Engine) -> dict[str, dict[tuple[Any, ...], tuple[Any, ...]]]:
    out = {}
    with engine.connect() as conn:
        for table in Base.metadata.sorted_tables:
            pk = [c.name for c in table.primary_key.columns]
            rows = conn.execute(select(table)).mappings().all()
            out[table.name] = {
                tuple(r[c] for c in pk): tuple(r[c.name] for c in table.columns) for r in rows
            }
    return out


@pytest.fixture
def fresh_url(tmp_path: Path) -> Iterator[str]:
    with dbutil.fresh_database(tmp_path / "restored-db") as url:
        yield url


def test_backup_under_writes_then_restore_brings_back_every_row_and_file(
    tmp_path: Path, fresh_url: str
) -> None:
    if dbutil.backend() == "postgres" and not (
        shutil.which("pg_dump") and shutil.which("pg_restore")
    ):
        pytest.skip("the PostgreSQL client tools (pg_dump, pg_restore) are not installed")
    (tmp_path / "restored-db").mkdir(exist_ok=True)
    with dbutil.fresh_database(tmp_path) as url:
        migrate.upgrade(url)
        var = tmp_path / "var"
        db = Database(url)
        store = MediaStore(var / "media")
        store.root.mkdir(parents=True)
        vid, _v, _p = factories.synth_video(db, store, tmp_path, frames=10, name="first")
        factories.manual_queries(db, store, vid, [(0, 30.5 + i, 40.5) for i in range(4)])
        with db.session() as s:
            auth_service.create_user(s, username="admin", password=ADMIN_PASSWORD, role=Role.admin)
            camp = campaigns.create_campaign(s, campaigns.CampaignSpec("bk", [vid]), None).campaign
            token = campaigns.campaign_token(SECRET, camp)
        env = _env(url, var)
        stop = threading.Event()
        with running_server(env, ready_path="/readyz") as server:
            writers = []
            for i in range(4):
                with httpx.Client(base_url=server.base, timeout=60) as c:
                    r = c.post(f"/api/phase1/enter/{token}", json={"params": {"workerId": f"b{i}"}})
                    assert r.status_code == 200, r.text
                    csrf = r.json()["csrf_token"]
                    a = c.post(
                        f"/api/phase1/campaigns/{camp.id}/next", headers={"X-CSRF-Token": csrf}
                    )
                    assert a.status_code == 200, a.text
                    cookie = c.cookies["tracklabel_session"]
                writers.append(
                    Writer(server.base, a.json()["id"], a.json()["frames"], cookie, csrf, f"w{i}")
                )
            ingested: list[int] = []

            def ingest() -> None:
                n = 0
                while not stop.is_set():
                    v, _, _ = factories.synth_video(
                        db,
                        store,
                        tmp_path / "sources",
                        frames=4,
                        width=96,
                        height=64,
                        seed=n,
                        dataset="more",
                        name=f"more-{n}",
                    )
                    ingested.append(v)
                    n += 1

            threads = [threading.Thread(target=w.run, args=(stop,)) for w in writers]
            threads.append(threading.Thread(target=ingest))
            for t in threads:
                t.start()
            try:

                def wait_for(batches: int) -> None:
                    deadline = time.monotonic() + 120
                    while (
                        any(len(w.saved) < batches for w in writers) or len(ingested) < batches // 3
                    ):
                        assert all(w.error is None for w in writers), [w.error for w in writers]
                        assert time.monotonic() < deadline, "the writers made no progress"
                        time.sleep(0.05)

                wait_for(3)
                before = min(len(w.saved) for w in writers)
                done = _cli(env, "backup", str(tmp_path / "backup"))
                assert done.returncode == 0, done.stderr
                wait_for(max(len(w.saved) for w in writers) + 3)
            finally:
                stop.set()
                for t in threads:
                    t.join(timeout=120)
            assert all(w.error is None for w in writers), [w.error for w in writers]
        source_rows = _rows(db.engine)
        assert (tmp_path / "backup" / "manifest.json").exists()
        assert not list(tmp_path.glob("backup.partial-*"))

        # Put it back somewhere empty, as on a new machine.
        new_var = tmp_path / "restored-var"
        new_env = _env(fresh_url, new_var)
        done = _cli(new_env, "restore", str(tmp_path / "backup"))
        assert done.returncode == 0, done.stderr
        with pytest.raises(Conflict, match="--force"):  # never over what is there
            restore(
                Settings(**{k.removeprefix("TRACKLABEL_").lower(): v for k, v in new_env.items()}),
                tmp_path / "backup",
            )
        restored_db = Database(fresh_url)
        try:
            restored = _rows(restored_db.engine)
            # every row of every table is the source's row, unchanged
            for table, rows in restored.items():
                for key, row in rows.items():
                    assert source_rows[table].get(key) == row, (table, key)
            # ... and they are one moment's: each writer's acknowledged requests up to some
            # point, each request whole
            with restored_db.session() as s:
                keys = set(s.scalars(select(Phase1Answer.idempotency_key)))
                videos = list(s.scalars(select(Video)))
            for w in writers:
                present = [all(k in keys for k in b) for b in w.saved]
                partial = [
                    any(k in keys for k in b) and not p
                    for b, p in zip(w.saved, present, strict=True)
                ]
                assert not any(partial), f"{w.name}: a request restored in part"
                cut = present.index(False) if False in present else len(present)
                assert all(present[:cut]) and not any(present[cut:]), f"{w.name}: not a prefix"
                # the backup was taken while this writer was saving
                assert before <= cut < len(w.saved), (w.name, before, cut, len(w.saved))
            assert len(keys) == sum(len(b) for w in writers for b in w.saved if b[0] in keys)
            # every file is back, byte for byte, and every restored video has all of its own
            new_media = new_var / "media"
            restored_files = list(_media_files(new_media))
            assert restored_files
            for rel in restored_files:
                assert (new_media / rel).read_bytes() == (store.root / rel).read_bytes(), rel
            new_store = MediaStore(new_media)
            assert {v.id for v in videos} >= {vid}
            for v in videos:
                mine = sorted(_media_files(store.video_dir(v.storage_key)))
                assert mine and sorted(_media_files(new_store.video_dir(v.storage_key))) == mine
                assert len([p for p in mine if p.parts[0] == "frames"]) == v.num_frames
            # the restored copy serves: ready, the admin logs in, frames come back
            with (
                running_server(new_env, ready_path="/readyz") as restored_server,
                httpx.Client(base_url=restored_server.base, timeout=60) as c,
            ):
                r = c.post(
                    "/api/auth/login", json={"username": "admin", "password": ADMIN_PASSWORD}
                )
                assert r.status_code == 200, r.text
                last = max(videos, key=lambda v: v.id)
                frame = c.get(f"/api/videos/{last.id}/frames/{last.num_frames - 1}")
                assert frame.status_code == 200
                source_frame = store.frame_path(
                    last.storage_key, last.num_frames - 1, last.frame_format
                )
                assert frame.content == source_frame.read_bytes()
        finally:
            restored_db.dispose()
            db.dispose()


def test_backup_refuses_a_folder_in_use_and_restore_a_folder_that_is_no_backup(
    tmp_path: Path, settings: Settings, db: Database, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("TRACKLABEL_DATABASE_URL", settings.database_url)
    monkeypatch.setenv("TRACKLABEL_VAR_DIR", str(settings.var_dir))
    get_settings.cache_clear()
    try:
        (tmp_path / "full").mkdir()
        (tmp_path / "full" / "x").write_text("someone's file")
        done = CliRunner().invoke(cli.app, ["backup", str(tmp_path / "full")])
        assert done.exit_code == 1 and "not an empty folder" in done.stderr
        assert (tmp_path / "full" / "x").read_text() == "someone's file"
        done = CliRunner().invoke(cli.app, ["restore", str(tmp_path / "full")])
        assert done.exit_code == 1 and "is not a Tracklabel backup" in done.stderr
    finally:
        get_settings.cache_clear()
