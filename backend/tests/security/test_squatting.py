"""Squatting and sign-up floods (issue 9 item 7): one anonymous client claimed all 14 free tasks
of a campaign in 0.7 s with made-up worker ids, and the next real worker got "no work left" for
the 30-minute lease. Now: new entries per campaign and client address are limited (20 an hour,
429 with Retry-After), a worker holds at most 2 unfinished segments over all campaigns, a
campaign may require the platform's assignment/session ids, and a lease that saved no answer
lasts only the first-answer deadline (300 s by default, at most the lease time).

On main before these rules: the flood got 200 for every made-up id, leases lasted the full
lease time from the start, and entries without assignment ids were let in everywhere."""

from __future__ import annotations

import datetime as dt
import uuid
from pathlib import Path

from fastapi.testclient import TestClient
from sqlalchemy import select

from tests.security.crowd import browser, campaign, enter, next_
from tracklabel.auth.models import User
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore
from tracklabel.tasks.models import Lease


def seconds_left(a: dict) -> float:  # type: ignore[type-arg]
    expires = dt.datetime.fromisoformat(a["expires_at"])
    return (expires - dt.datetime.now(dt.UTC)).total_seconds()


def test_one_address_cannot_flood_a_campaign_with_made_up_ids(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    camp = campaign(admin_client, db, store, tmp_path, tracks=24)
    browsers = [browser(admin_client.app, "203.0.113.66") for _ in range(30)]
    flood = [enter(b, camp, workerId=f"FAKE{i}") for i, b in enumerate(browsers)]
    statuses = [r.status_code for r in flood]
    assert statuses[:20] == [200] * 20 and set(statuses[20:]) == {429}
    refused = flood[20]
    assert refused.json()["error"] == "entries_throttled"
    assert 3500 <= int(refused.headers["Retry-After"]) <= 3600
    # the refused made-up ids got no account
    with db.session() as s:
        names = set(s.scalars(select(User.external_id).where(User.external_id.like("FAKE%"))))
    assert len(names) == 20
    # a worker coming back in the same browser is no new entry: still let in
    assert enter(browsers[3], camp, workerId="FAKE3").status_code == 200
    # real workers elsewhere still get in and find work
    real = browser(admin_client.app, "198.51.100.77")
    assert enter(real, camp, workerId="REAL1", assignmentId="RA1", hitId="H").status_code == 200
    assert next_(real, camp).status_code == 200


def test_a_claim_that_never_answers_returns_its_task_after_the_first_answer_deadline(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    camp = campaign(admin_client, db, store, tmp_path, tracks=1, first_answer_seconds=60)
    assert camp["first_answer_seconds"] == 60 and camp["lease_seconds"] == 1800
    squatter = browser(admin_client.app, "203.0.113.5")
    enter(squatter, camp, workerId="SQUAT", assignmentId="SA", hitId="H")
    a = next_(squatter, camp).json()
    assert 50 <= seconds_left(a) <= 60
    # heartbeats alone do not extend it
    hb = squatter.post(f"/api/phase1/assignments/{a['id']}/heartbeat").json()
    assert hb["expires_at"] == a["expires_at"]
    real = browser(admin_client.app, "198.51.100.8")
    enter(real, camp, workerId="REAL", assignmentId="RA", hitId="H")
    assert next_(real, camp).status_code == 204  # the one task is held
    # 61 s later (the lease's times moved back), the task is free again for a real worker
    with db.session() as s:
        lease = s.get(Lease, a["id"])
        assert lease is not None
        for field in ("acquired_at", "heartbeat_at", "expires_at"):
            setattr(lease, field, getattr(lease, field) - dt.timedelta(seconds=61))
    got = next_(real, camp)
    assert got.status_code == 200 and got.json()["task_id"] == a["task_id"]
    # a worker who answers gets the full lease time from the first saved answer on
    mine = got.json()
    item = {"idempotency_key": uuid.uuid4().hex, "frame": mine["frames"][0], "visible": False}
    saved = real.post(f"/api/phase1/assignments/{mine['id']}/answers", json={"answers": [item]})
    assert saved.status_code == 200
    again = real.get(f"/api/phase1/assignments/{mine['id']}").json()
    assert 1790 <= seconds_left(again) <= 1800


def test_a_worker_holds_at_most_two_unfinished_segments(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    camps = [campaign(admin_client, db, store, tmp_path, tracks=1) for _ in range(3)]
    w = browser(admin_client.app)
    for c in camps:
        r = enter(w, c, workerId="HOARD", assignmentId=f"A-{c['id']}", hitId="H")
        assert r.status_code == 200
    user_id = r.json()["user"]["id"]
    first, second = next_(w, camps[0]), next_(w, camps[1])
    assert first.status_code == second.status_code == 200
    third = next_(w, camps[2])
    assert third.status_code == 409 and third.json()["error"] == "too_many_leases"
    # resuming one held is not a new claim
    assert next_(w, camps[0]).json()["id"] == first.json()["id"]
    with db.session() as s:
        assert len(s.scalars(select(Lease).where(Lease.user_id == user_id)).all()) == 2


def test_a_campaign_can_require_the_platforms_ids(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    camp = campaign(admin_client, db, store, tmp_path, require_platform_ids=True)
    assert camp["require_platform_ids"] is True
    for params in (
        {"workerId": "W"},
        {"workerId": "W", "assignmentId": "ASSIGNMENT_ID_NOT_AVAILABLE", "hitId": "H"},
        {"workerId": "W", "assignmentId": "A"},
        {"PROLIFIC_PID": "P", "SESSION_ID": "S"},
    ):
        r = enter(browser(admin_client.app), camp, **params)
        assert r.status_code == 400 and r.json()["error"] == "no_platform_ids", params
    ok = enter(browser(admin_client.app), camp, workerId="W", assignmentId="A", hitId="H")
    assert ok.status_code == 200
    p = enter(browser(admin_client.app), camp, PROLIFIC_PID="P", SESSION_ID="S", STUDY_ID="ST")
    assert p.status_code == 200
