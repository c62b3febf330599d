"""Who may work where, and as whom (issue 9 items 5 and 6; phase1.entries).

Item 5: a worker who entered campaign 1 got a lease in campaign 2 by calling its `next` (ids
are sequential), and with it that campaign's frames. Item 6: entering the link with someone
else's workerId logged in as them, with their assignment, answers and pay. On main before
phase1.entries, test_next_needs_the_campaigns_link got 200 with a lease in campaign 2, and
test_a_copied_worker_id_is_someone_else got the victim's user id and assignment.
"""

from __future__ import annotations

import uuid
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import func, select

from tests.security.crowd import browser, campaign, enter
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore
from tracklabel.tasks.models import Lease, Phase1Answer


@pytest.fixture
def two_campaigns(admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path):  # type: ignore[no-untyped-def]
    return [campaign(admin_client, db, store, tmp_path) for _ in range(2)]


def lease_count(db: Database, **where: int) -> int:
    with db.session() as s:
        stmt = select(func.count(Lease.id))
        for k, v in where.items():
            stmt = stmt.where(getattr(Lease, k) == v)
        return int(s.scalar(stmt) or 0)


def test_next_needs_the_campaigns_link(
    admin_client: TestClient,
    two_campaigns: list[dict],
    db: Database,  # type: ignore[type-arg]
) -> None:
    one, two = two_campaigns
    w = browser(admin_client.app)
    assert enter(w, one, workerId="W1", assignmentId="A1", hitId="H1").status_code == 200
    assert w.post(f"/api/phase1/campaigns/{one['id']}/next").status_code == 200
    # campaign 2 by its (sequential) id, without its link: refused, nothing leased
    r = w.post(f"/api/phase1/campaigns/{two['id']}/next")
    assert r.status_code == 403 and r.json()["error"] == "not_entered", r.text
    assert lease_count(db) == 1
    assert w.get(f"/api/videos/{two['video_id']}/frames/0").status_code == 403
    # a made-up campaign id is the same refusal's kin: not found
    assert w.post("/api/phase1/campaigns/987654/next").status_code == 404
    # with campaign 2's link the worker may work there too
    assert enter(w, two, workerId="W1", assignmentId="A2", hitId="H2").status_code == 200
    a = w.post(f"/api/phase1/campaigns/{two['id']}/next")
    assert a.status_code == 200
    assert w.get(f"/api/videos/{two['video_id']}/frames/0").status_code == 200
    # staff never entered it either
    assert admin_client.post(f"/api/phase1/campaigns/{two['id']}/next").status_code == 403


def test_a_personal_link_opens_only_its_campaign(
    admin_client: TestClient,
    two_campaigns: list[dict],  # type: ignore[type-arg]
) -> None:
    one, two = two_campaigns
    r = admin_client.post(f"/api/campaigns/{one['id']}/workers", json={"display_name": "Ann"})
    assert r.status_code == 201, r.text
    token = r.json()["link"].split("/w/", 1)[1].split("?", 1)[0]
    w = browser(admin_client.app)
    s = w.post("/api/auth/worker-link", json={"token": token})
    assert s.status_code == 200
    w.headers["X-CSRF-Token"] = s.json()["csrf_token"]
    assert w.post(f"/api/phase1/campaigns/{one['id']}/next").status_code == 200
    assert w.post(f"/api/phase1/campaigns/{two['id']}/next").status_code == 403
    # resolving campaign 2's link is no entry into it
    ctoken = two["link"].rsplit("/c/", 1)[1]
    assert w.get(f"/api/phase1/campaigns/resolve/{ctoken}").status_code == 200
    assert w.post(f"/api/phase1/campaigns/{two['id']}/next").status_code == 403


def test_a_copied_worker_id_is_someone_else(
    admin_client: TestClient,
    two_campaigns: list[dict],
    db: Database,  # type: ignore[type-arg]
) -> None:
    one, _two = two_campaigns
    victim = browser(admin_client.app, "198.51.100.1")
    v = enter(victim, one, workerId="VICTIM", assignmentId="ASSIGN-V", hitId="H1")
    victim_id = v.json()["user"]["id"]
    a = victim.post(f"/api/phase1/campaigns/{one['id']}/next").json()
    answer = {"idempotency_key": uuid.uuid4().hex, "frame": a["frames"][0], "visible": False}
    assert (
        victim.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": [answer]})
    ).status_code == 200
    # the attacker knows the worker id (not the assignment id the platform gave the victim)
    for params in (
        {"workerId": "VICTIM"},
        {"workerId": "VICTIM", "assignmentId": "ASSIGN-GUESS", "hitId": "H1"},
        {"workerId": "VICTIM", "assignmentId": "ASSIGNMENT_ID_NOT_AVAILABLE"},
    ):
        attacker = browser(admin_client.app, "203.0.113.9")
        r = enter(attacker, one, **params)
        assert r.status_code == 200, r.text
        assert r.json()["user"]["id"] != victim_id
        assert r.json()["user"]["display_name"].startswith("mturk:VICTIM #")
        # not the victim's assignment, its answers, or its submission
        assert attacker.get(f"/api/phase1/assignments/{a['id']}").status_code == 403
        assert attacker.post(f"/api/phase1/assignments/{a['id']}/submit").status_code == 403
        mine = attacker.post(f"/api/phase1/campaigns/{one['id']}/next")
        assert mine.status_code in (200, 204)
        if mine.status_code == 200:
            assert mine.json()["id"] != a["id"] and mine.json()["answers"] == []
    with db.session() as s:
        victims = s.scalars(select(Phase1Answer.user_id)).all()
    assert victims == [victim_id]
    # the victim, back in the same browser (another HIT of the campaign), is still the victim
    again = enter(victim, one, workerId="VICTIM", assignmentId="ASSIGN-V2", hitId="H2")
    assert again.json()["user"]["id"] == victim_id
    # and on another device with the assignment id the platform gave them
    other_device = browser(admin_client.app, "198.51.100.2")
    r = enter(other_device, one, workerId="VICTIM", assignmentId="ASSIGN-V", hitId="H1")
    assert r.json()["user"]["id"] == victim_id
    resumed = other_device.post(f"/api/phase1/campaigns/{one['id']}/next").json()
    assert resumed["id"] == a["id"] and len(resumed["answers"]) == 1


def test_prolific_session_id_binds_like_an_assignment(
    admin_client: TestClient,
    two_campaigns: list[dict],  # type: ignore[type-arg]
) -> None:
    one, _two = two_campaigns
    first = enter(browser(admin_client.app), one, PROLIFIC_PID="P1", SESSION_ID="S1")
    same = enter(browser(admin_client.app), one, PROLIFIC_PID="P1", SESSION_ID="S1")
    other = enter(browser(admin_client.app), one, PROLIFIC_PID="P1", SESSION_ID="S2")
    assert first.json()["user"]["id"] == same.json()["user"]["id"]
    assert other.json()["user"]["id"] != first.json()["user"]["id"]
