"""Crash test (issue 9, "Keep it closed"; PRODUCT.md "Never lose work"): the real server as a
process, crowd workers' phase-1 answers and refiners' phase-2 revisions streamed at it, the
server killed with SIGKILL in the middle of the stream (no shutdown: a crash or the OOM killer)
and started again. Every save the server acknowledged is in the database, none twice; the
saves that were in flight at the kill are sent again with their idempotency keys, as the
browser's outbox does, and are then stored exactly once too.

Runs on the backend of the pass: SQLite with each durability setting (FULL, the default, and
NORMAL: both must survive a killed process; README "Operations"), or Postgres.
"""

from __future__ import annotations

import threading
import time
import uuid
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx2 as httpx
import numpy as np
import pytest
from sqlalchemy import func, select

from tests import dbutil, factories
from tests.conftest import ADMIN_PASSWORD
from tests.refine.conftest import add_phase1
from tests.servers import Killable, killable_server
from tracklabel import migrate
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore
from tracklabel.phase1 import campaigns
from tracklabel.refine import service as refine_service
from tracklabel.tasks.models import Phase1Answer
from tracklabel.tracks.models import TrackRevision

pytestmark = pytest.mark.db

SECRET = "crash-test-secret-0123456789abcdef0123"
FRAMES = 30
WORKERS = 6
REFINERS = 2
KILLS = 2
# Acknowledged saves between two kills (at least), so each kill lands mid-stream.
SAVES_BETWEEN_KILLS = 60


@dataclass
class Ledger:
    """What the clients sent and what the server acknowledged."""

    lock: threading.Lock = field(default_factory=threading.Lock)
    answers_acked: set[str] = field(default_factory=set)
    revisions_acked: dict[str, int] = field(default_factory=dict)  # key -> revision id
    resent: int = 0
    errors: list[str] = field(default_factory=list)

    def acked(self) -> int:
        with self.lock:
            return len(self.answers_acked) + len(self.revisions_acked)


@dataclass
class Seeded:
    url: str
    db: Database
    enter_path: str
    queue_id: int


@pytest.fixture
def seeded(tmp_path: Path) -> Iterator[Seeded]:
    with dbutil.fresh_database(tmp_path) as url:
        migrate.upgrade(url)
        db = Database(url)
        store = MediaStore(tmp_path / "var" / "media")
        store.root.mkdir(parents=True, exist_ok=True)
        vid, _s, _p = factories.synth_video(db, store, tmp_path, frames=FRAMES, name="crowd")
        factories.manual_queries(db, store, vid, [(0, 20.5 + 9 * i, 30.5) for i in range(WORKERS)])
        rid, _s, _p = factories.synth_video(db, store, tmp_path, frames=FRAMES, name="refine")
        tracks = factories.manual_queries(
            db, store, rid, [(0, 40.5 + 30 * i, 50.5) for i in range(REFINERS)]
        )
        for i, track in enumerate(tracks):
            xy = np.array([[40.5 + 30 * i + t, 50.5] for t in range(FRAMES)], np.float64)
            add_phase1(db, track, xy, np.ones(FRAMES, bool))
        with db.session() as s:
            admin = auth_service.create_user(
                s, username="admin", password=ADMIN_PASSWORD, role=Role.admin
            )
            for i in range(REFINERS):
                auth_service.create_user(
                    s, username=f"refiner-{i}", password=ADMIN_PASSWORD, role=Role.refiner
                )
            c = campaigns.create_campaign(
                s, campaigns.CampaignSpec(name="crash", video_ids=[vid], lease_seconds=3600), None
            ).campaign
            q = refine_service.create_queue(s, refine_service.QueueSpec(name="crash"), admin.id)
            refine_service.enqueue(s, q, video_ids=[rid])
            enter = f"/api/phase1/enter/{campaigns.campaign_token(SECRET, c)}"
            queue_id = q.id
        yield Seeded(url, db, enter, queue_id)
        db.dispose()


def _post(c: httpx.Client, path: str, body: Any) -> httpx.Response | None:
    """None when the server did not answer (killed, or not up again yet)."""
    try:
        return c.post(path, json=body)
    except httpx.TransportError:
        return None


def _until_answered(c: httpx.Client, path: str, body: Any, stop: threading.Event) -> Any:
    while True:
        r = _post(c, path, body)
        if r is not None:
            return r
        if stop.is_set():
            return None
        time.sleep(0.05)


def _crowd_worker(base: str, seeded: Seeded, i: int, ledger: Ledger, stop: threading.Event) -> None:
    with httpx.Client(base_url=base, timeout=30) as c:
        r = _until_answered(c, seeded.enter_path, {"params": {"workerId": f"W{i}"}}, stop)
        assert r is not None and r.status_code == 200, r
        c.headers["X-CSRF-Token"] = r.json()["csrf_token"]
        cid = r.json()["campaign"]["id"]
        r = _until_answered(c, f"/api/phase1/campaigns/{cid}/next", None, stop)
        assert r is not None and r.status_code == 200, r.text
        lease, frames = r.json()["id"], r.json()["frames"]
        n = 0
        while not stop.is_set():
            key = uuid.uuid4().hex
            body = {
                "answers": [
                    {
                        "idempotency_key": key,
                        "frame": frames[n % len(frames)],
                        "visible": n % 5 != 0,
                        "x": 10.5 + n % 200,
                        "y": 20.5,
                    }
                ]
            }
            path = f"/api/phase1/assignments/{lease}/answers"
            r = _post(c, path, body)
            while r is None:  # not answered: the outbox keeps it and sends it again
                with ledger.lock:
                    ledger.resent += 1
                time.sleep(0.05)
                r = _post(c, path, body)
            if r.status_code != 200 or [a["idempotency_key"] for a in r.json()["saved"]] != [key]:
                with ledger.lock:
                    ledger.errors.append(f"answer save: {r.status_code} {r.text[:200]}")
                return
            with ledger.lock:
                ledger.answers_acked.add(key)
            n += 1


def _refiner(base: str, seeded: Seeded, i: int, ledger: Ledger, stop: threading.Event) -> None:
    with httpx.Client(base_url=base, timeout=30) as c:
        creds = {"username": f"refiner-{i}", "password": ADMIN_PASSWORD}
        r = _until_answered(c, "/api/auth/login", creds, stop)
        assert r is not None and r.status_code == 200, r
        c.headers["X-CSRF-Token"] = r.json()["csrf_token"]
        r = _until_answered(c, f"/api/refine/queues/{seeded.queue_id}/next", None, stop)
        assert r is not None and r.status_code == 200, r.text
        a = r.json()
        head, points = a["head_revision_id"], a["points"]
        n = 0
        while not stop.is_set():
            key = uuid.uuid4().hex
            moved = [[x + (t > 0) * (n % 7) * 0.25, y, v] for t, (x, y, v) in enumerate(points)]
            body = {
                "idempotency_key": key,
                "parent_id": head,
                "editor_id": f"editor-{i}",
                "points": moved,
                "viewed": [[0, FRAMES - 1]],
            }
            path = f"/api/refine/assignments/{a['id']}/revisions"
            r = _post(c, path, body)
            while r is None:
                with ledger.lock:
                    ledger.resent += 1
                time.sleep(0.05)
                r = _post(c, path, body)
            if r.status_code not in (200, 201):
                with ledger.lock:
                    ledger.errors.append(f"revision save: {r.status_code} {r.text[:200]}")
                return
            head = r.json()["revision_id"]
            with ledger.lock:
                ledger.revisions_acked[key] = head
            n += 1


def _wait_for_acks(ledger: Ledger, at_least: int, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while ledger.acked() < at_least:
        assert not ledger.errors, ledger.errors
        assert time.monotonic() < deadline, f"only {ledger.acked()} saves acknowledged"
        time.sleep(0.02)


@pytest.mark.parametrize("synchronous", ["FULL", "NORMAL"])
def test_sigkill_mid_stream_loses_no_acknowledged_save_and_doubles_none(
    seeded: Seeded, tmp_path: Path, synchronous: str
) -> None:
    if synchronous != "FULL" and not seeded.url.startswith("sqlite"):
        pytest.skip("a SQLite setting: PostgreSQL runs once")
    env = {
        "TRACKLABEL_SQLITE_SYNCHRONOUS": synchronous,
        "TRACKLABEL_ENV": "test",
        "TRACKLABEL_SECRET_KEY": SECRET,
        "TRACKLABEL_DATABASE_URL": seeded.url,
        "TRACKLABEL_VAR_DIR": str(tmp_path / "var"),
        "TRACKLABEL_FRONTEND_DIST": str(tmp_path / "no-frontend"),
        "TRACKLABEL_LOG_FORMAT": "text",
    }
    ledger = Ledger()
    stop = threading.Event()
    log = tmp_path / "server.log"
    with killable_server(env, log=log) as server:
        clients = [
            threading.Thread(
                target=_crowd_worker, args=(server.server.base, seeded, i, ledger, stop)
            )
            for i in range(WORKERS)
        ] + [
            threading.Thread(target=_refiner, args=(server.server.base, seeded, i, ledger, stop))
            for i in range(REFINERS)
        ]
        for t in clients:
            t.start()
        try:
            for k in range(KILLS):
                _wait_for_acks(ledger, SAVES_BETWEEN_KILLS * (k + 1))
                server.kill()  # mid-stream: every client has a save in flight or about to
                at_kill = ledger.acked()
                server.start()
                _wait_for_acks(ledger, at_kill + 10)
            _wait_for_acks(ledger, ledger.acked() + SAVES_BETWEEN_KILLS // 2)
        finally:
            stop.set()
            for t in clients:
                t.join(timeout=60)
        _check_stored(seeded.db, ledger, server, synchronous)


def _check_stored(db: Database, ledger: Ledger, server: Killable, synchronous: str) -> None:
    assert not ledger.errors, ledger.errors
    with db.session() as s:
        answer_keys = Counter(s.scalars(select(Phase1Answer.idempotency_key)))
        revision_keys = Counter(
            k for k in s.scalars(select(TrackRevision.idempotency_key)) if k is not None
        )
        revision_ids = dict(
            s.execute(
                select(TrackRevision.idempotency_key, TrackRevision.id).where(
                    TrackRevision.idempotency_key.is_not(None)
                )
            ).all()
        )
        stored_answers = s.scalar(select(func.count()).select_from(Phase1Answer))
    missing_answers = ledger.answers_acked - set(answer_keys)
    missing_revisions = {
        k for k, rid in ledger.revisions_acked.items() if revision_ids.get(k) != rid
    }
    doubled = [k for k, n in (answer_keys + revision_keys).items() if n > 1]
    acked = len(ledger.answers_acked) + len(ledger.revisions_acked)
    kind = f"sqlite, synchronous={synchronous}" if db.url.startswith("sqlite") else "postgres"
    print(
        f"crash test ({kind}): {KILLS} SIGKILLs; "
        f"acknowledged {len(ledger.answers_acked)} answers + {len(ledger.revisions_acked)} "
        f"revisions = {acked}; present {acked - len(missing_answers) - len(missing_revisions)}; "
        f"doubled {len(doubled)}; sends retried while the server was down {ledger.resent}"
    )
    assert len(ledger.revisions_acked) >= KILLS and len(ledger.answers_acked) >= KILLS
    assert ledger.resent >= 1, "no save was in flight at a kill: the test did not test"
    assert not missing_answers and not missing_revisions
    assert not doubled
    # Nothing stored that no client sent (every row is one of the acknowledged saves).
    assert stored_answers == len(ledger.answers_acked)
    assert set(revision_keys) == set(ledger.revisions_acked)
    assert server.proc is not None and server.proc.poll() is None  # it was up to the end
