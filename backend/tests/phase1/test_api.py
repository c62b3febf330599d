"""Phase-1 campaigns through the HTTP API: entry, leases, answers, submit, consensus."""

from __future__ import annotations

import datetime as dt
import uuid

import numpy as np
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import func, select, update

from tests.phase1.conftest import T
from tracklabel.auth.models import User
from tracklabel.db import Database, utcnow
from tracklabel.tasks.models import Lease, Phase1Answer
from tracklabel.tracks.models import Track, TrackRevision


def make_campaign(admin: TestClient, video_id: int, **kw) -> dict:  # type: ignore[no-untyped-def, type-arg]
    body = {"name": f"c-{uuid.uuid4().hex[:6]}", "video_ids": [video_id], **kw}
    r = admin.post("/api/campaigns", json=body)
    assert r.status_code == 201, r.text
    return r.json()  # type: ignore[no-any-return]


def worker(app, link: str, worker_id: str) -> TestClient:  # type: ignore[no-untyped-def]
    """A browser arriving from MTurk through the campaign link."""
    c = TestClient(app)
    token = link.rsplit("/c/", 1)[1]
    r = c.post(
        f"/api/phase1/enter/{token}",
        json={"params": {"workerId": worker_id, "assignmentId": "A1", "hitId": "H1"}},
    )
    assert r.status_code == 200, r.text
    c.headers["X-CSRF-Token"] = r.json()["csrf_token"]
    c.campaign_id = r.json()["campaign"]["id"]  # type: ignore[attr-defined]
    return c


def next_(c: TestClient):  # type: ignore[no-untyped-def]
    return c.post(f"/api/phase1/campaigns/{c.campaign_id}/next")  # type: ignore[attr-defined]


def answer(
    frame: int, visible: bool = True, x: float = 10.0, y: float = 12.0, key: str | None = None
) -> dict:  # type: ignore[type-arg]
    return {
        "idempotency_key": key or uuid.uuid4().hex,
        "frame": frame,
        "visible": visible,
        "x": x if visible else None,
        "y": y if visible else None,
        "duration_ms": 1500,
    }


def label_all(c: TestClient, a: dict, offset: float = 0.0) -> None:  # type: ignore[type-arg]
    items = [answer(f, visible=f % 3 != 0, x=20.0 + f + offset, y=30.0 + f) for f in a["frames"]]
    r = c.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": items})
    assert r.status_code == 200, r.text


def test_entry_finds_or_creates_the_worker(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid)
    a = worker(admin_client.app, camp["link"], "W1")
    b = worker(admin_client.app, camp["link"], "W1")
    assert a.get("/api/auth/me").json()["user"]["id"] == b.get("/api/auth/me").json()["user"]["id"]
    token = camp["link"].rsplit("/c/", 1)[1]
    r = TestClient(admin_client.app).post(f"/api/phase1/enter/{token}", json={"params": {}})
    assert r.status_code == 400 and r.json()["error"] == "no_worker_id"
    r = TestClient(admin_client.app).post(
        "/api/phase1/enter/forged.token", json={"params": {"workerId": "x"}}
    )
    assert r.status_code == 404
    p = TestClient(admin_client.app).post(
        f"/api/phase1/enter/{token}", json={"params": {"PROLIFIC_PID": "P9"}}
    )
    assert p.json()["user"]["display_name"] == "prolific:P9"


def test_lease_order_resume_and_no_segment_twice(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid, segment_length=4)
    w = worker(admin_client.app, camp["link"], "W1")
    first = next_(w).json()
    # frame order: query frame 0 -> chronological, without the query frame itself
    assert first["frames"] == [1, 2, 3, 4]
    assert first["query"]["frame"] == 0 and first["segment_count"] == 2
    # asking again resumes the same assignment, with the answers given so far
    w.post(f"/api/phase1/assignments/{first['id']}/answers", json={"answers": [answer(1)]})
    again = next_(w).json()
    assert again["id"] == first["id"] and [a["frame"] for a in again["answers"]] == [1]
    label_all(w, first)
    assert w.post(f"/api/phase1/assignments/{first['id']}/submit").status_code == 200
    seen = {first["task_id"]}
    while (r := next_(w)).status_code == 200:
        a = r.json()
        assert a["task_id"] not in seen
        seen.add(a["task_id"])
        label_all(w, a)
        assert w.post(f"/api/phase1/assignments/{a['id']}/submit").status_code == 200
    assert r.status_code == 204
    # second track (query frame 3): forward from 4 to the end, then backward to 0
    assert len(seen) == 4


def test_query_frame_order_forward_then_backward(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid)
    w = worker(admin_client.app, camp["link"], "W1")
    a = next_(w).json()
    label_all(w, a)
    w.post(f"/api/phase1/assignments/{a['id']}/submit")
    b = next_(w).json()
    assert b["query"]["frame"] == 3
    assert b["frames"] == [4, 5, 6, 7, 2, 1, 0]


def test_redundancy_limits_workers_per_segment(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid, redundancy=2)
    ws = [worker(admin_client.app, camp["link"], f"W{i}") for i in range(5)]
    got = [next_(w) for w in ws]
    tasks = [r.json()["task_id"] for r in got if r.status_code == 200]
    # 2 tracks x 2 slots: four workers get work, the fifth gets none
    assert len(tasks) == 4 and [r.status_code for r in got].count(204) == 1
    assert all(tasks.count(t) == 2 for t in set(tasks))


def test_expired_lease_returns_to_the_pool(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]], db: Database
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid, lease_seconds=60)
    a, b, c = (worker(admin_client.app, camp["link"], f"W{i}") for i in range(3))
    la, lb = next_(a).json(), next_(b).json()
    assert next_(c).status_code == 204
    # heartbeat extends an active lease
    before = la["expires_at"]
    hb = a.post(f"/api/phase1/assignments/{la['id']}/heartbeat")
    assert hb.status_code == 200 and hb.json()["expires_at"] >= before
    with db.session() as s:
        s.execute(
            update(Lease)
            .where(Lease.id == la["id"])
            .values(expires_at=utcnow() - dt.timedelta(seconds=1))
        )
    lc = next_(c).json()
    assert lc["task_id"] == la["task_id"]
    # the first worker's lease is gone: heartbeat says so, and they get no second copy
    r = a.post(f"/api/phase1/assignments/{la['id']}/heartbeat")
    assert r.status_code == 409 and r.json()["error"] == "lease_expired"
    assert next_(a).status_code == 204
    assert lb["task_id"] != lc["task_id"]


def test_saves_are_idempotent(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]], db: Database
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid)
    w = worker(admin_client.app, camp["link"], "W1")
    a = next_(w).json()
    item = answer(2, key="fixed-key-0001")
    url = f"/api/phase1/assignments/{a['id']}/answers"
    first = w.post(url, json={"answers": [item]}).json()
    for _ in range(3):
        again = w.post(url, json={"answers": [item]}).json()
        assert again["saved"] == first["saved"]
    with db.session() as s:
        assert s.scalar(select(func.count(Phase1Answer.id))) == 1
    # a batch with an already-saved answer stores only the new one
    w.post(url, json={"answers": [item, answer(3)]})
    with db.session() as s:
        assert s.scalar(select(func.count(Phase1Answer.id))) == 2


def test_bad_answers_store_nothing(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]], db: Database
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid)
    w = worker(admin_client.app, camp["link"], "W1")
    a = next_(w).json()
    url = f"/api/phase1/assignments/{a['id']}/answers"
    bad = [
        [answer(0)],  # the query frame is not asked
        [answer(1), answer(99)],  # out of the segment, in a batch with a good one
        [answer(1, x=1e6)],
        [{**answer(1), "x": None}],
    ]
    for items in bad:
        r = w.post(url, json={"answers": items})
        assert r.status_code == 400, r.text
        assert set(r.json()) == {"error", "detail"}
    with db.session() as s:
        assert s.scalar(select(func.count(Phase1Answer.id))) == 0


def test_workers_cannot_touch_each_others_assignments(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid)
    a, b = (
        worker(admin_client.app, camp["link"], "W1"),
        worker(admin_client.app, camp["link"], "W2"),
    )
    la = next_(a).json()
    for method, path in [("get", ""), ("post", "/heartbeat"), ("post", "/submit")]:
        r = getattr(b, method)(f"/api/phase1/assignments/{la['id']}{path}")
        assert r.status_code == 403, path
    r = b.post(f"/api/phase1/assignments/{la['id']}/answers", json={"answers": [answer(1)]})
    assert r.status_code == 403
    assert b.get("/api/phase1/assignments/99999").status_code == 404
    assert a.get("/api/campaigns").status_code == 403  # admin pages are not for workers


def test_a_save_checks_session_csrf_account_and_assignment(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]], db: Database
) -> None:
    # Saves look up the session and the assignment in one query (phase1.repository.
    # save_context); every refusal of the general path must still happen, and store nothing.
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid)
    w = worker(admin_client.app, camp["link"], "W1")
    a = next_(w).json()
    path = f"/api/phase1/assignments/{a['id']}/answers"
    body = {"answers": [answer(a["frames"][0])]}

    anonymous = TestClient(admin_client.app)
    r = anonymous.post(path, json=body)
    assert r.status_code == 401 and r.json()["error"] == "not_authenticated"
    r = w.post(path, json=body, headers={"X-CSRF-Token": "wrong"})
    assert r.status_code == 403 and r.json()["error"] == "csrf_failed"
    r = w.post("/api/phase1/assignments/99999/answers", json=body)
    assert r.status_code == 404 and "99999" in r.json()["detail"]
    with db.session() as s:
        assert s.scalar(select(func.count(Phase1Answer.id))) == 0
        lease = s.get(Lease, a["id"])
        assert lease is not None
        user_id = lease.user_id
    assert w.post(path, json=body).status_code == 200
    with db.session() as s:
        s.execute(update(User).where(User.id == user_id).values(is_active=False))
    r = w.post(path, json={"answers": [answer(a["frames"][1])]})
    assert r.status_code == 401
    with db.session() as s:
        assert s.scalar(select(func.count(Phase1Answer.id))) == 1


def test_submitted_segment_is_read_only(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid, completion_code="DONE-42")
    w = worker(admin_client.app, camp["link"], "W1")
    a = next_(w).json()
    r = w.post(f"/api/phase1/assignments/{a['id']}/submit")
    assert r.status_code == 400 and r.json()["error"] == "incomplete"
    label_all(w, a)
    r = w.post(f"/api/phase1/assignments/{a['id']}/submit")
    assert r.status_code == 200 and r.json()["completion_code"] == "DONE-42"
    r = w.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": [answer(1)]})
    assert r.status_code == 409 and r.json()["error"] == "submitted"
    assert w.get(f"/api/phase1/assignments/{a['id']}").json()["submitted"] is True


def test_consensus_revision_with_three_workers(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]], db: Database
) -> None:
    vid, tracks = video_with_tracks
    camp = make_campaign(admin_client, vid, redundancy=3, segment_length=3)
    clicks = {0: (20.0, 30.0), 1: (22.0, 31.0), 2: (90.0, 90.0)}  # worker 2 is off
    hidden_by = {0: {5}, 1: {5, 6}, 2: {6}}
    for i in range(3):
        w = worker(admin_client.app, camp["link"], f"W{i}")
        while (r := next_(w)).status_code == 200:
            a = r.json()
            if a["query"]["frame"] != 0:
                break  # only the first track in this test
            items = [
                answer(f, visible=f not in hidden_by[i], x=clicks[i][0] + f, y=clicks[i][1])
                for f in a["frames"]
            ]
            w.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": items})
            assert w.post(f"/api/phase1/assignments/{a['id']}/submit").status_code == 200
    with db.session() as s:
        track = s.get(Track, tracks[0])
        assert track is not None and track.head_revision_id is not None
        rev = s.get(TrackRevision, track.head_revision_id)
        assert rev is not None and rev.phase == 1
        pts = np.frombuffer(rev.points, "<f4").reshape(T, 3)
        assert tuple(pts[0]) == (50.5, 60.5, 1.0)  # the query point itself
        assert pts[1, 0] == pytest.approx(22.0 + 1) and pts[1, 1] == pytest.approx(31.0)
        assert pts[5, 2] == 0.0  # 2 of 3 said hidden
        assert pts[6, 2] == 0.0
        assert pts[6, :2].tolist() == pts[5, :2].tolist() == pts[4, :2].tolist()
        assert rev.meta["n_visible"][5] == 1 and rev.meta["n_hidden"][5] == 2
        assert rev.meta["spread_px"][1] > 60
        assert len(rev.meta["workers"]) == 3


def test_progress_and_payment_csv(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid)
    w = worker(admin_client.app, camp["link"], "W7")
    a = next_(w).json()
    label_all(w, a)
    w.post(f"/api/phase1/assignments/{a['id']}/submit")
    next_(w)
    p = admin_client.get(f"/api/campaigns/{camp['id']}/progress").json()
    assert p["videos"][0]["tracks"] == 2 and p["videos"][0]["tracks_done"] == 1
    (wp,) = p["workers"]
    assert (wp["answers"], wp["segments_submitted"], wp["active_leases"]) == (T - 1, 1, 1)
    assert wp["median_seconds_per_answer"] == 1.5
    r = admin_client.get(f"/api/campaigns/{camp['id']}/workers.csv")
    assert r.headers["content-type"].startswith("text/csv")
    lines = r.text.strip().splitlines()
    assert lines[0].startswith("worker_id,display_name,platform,external_id")
    assert ",mturk,W7,1," in lines[1]


def test_admin_reads_answers_and_revisions(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, tracks = video_with_tracks
    camp = make_campaign(admin_client, vid)
    w = worker(admin_client.app, camp["link"], "W1")
    a = next_(w).json()
    label_all(w, a)
    w.post(f"/api/phase1/assignments/{a['id']}/submit")
    answers = admin_client.get(
        f"/api/campaigns/{camp['id']}/answers", params={"track_id": tracks[0]}
    ).json()
    assert [x["frame"] for x in answers] == a["frames"]
    assert all(x["track_id"] == tracks[0] for x in answers)
    assert answers[1]["x"] == 22.0 and answers[0]["visible"] is True
    listed = admin_client.get(f"/api/videos/{vid}/tracks").json()
    assert [t["id"] for t in listed] == tracks
    assert listed[0]["head_revision_id"] is not None
    (rev,) = admin_client.get(f"/api/tracks/{tracks[0]}/revisions").json()
    assert rev["phase"] == 1 and len(rev["points"]) == T
    assert rev["points"][0] == [50.5, 60.5, True]
    assert rev["points"][2] == [22.0, 32.0, True] and rev["points"][3][2] is False
    # workers see neither
    assert w.get(f"/api/tracks/{tracks[0]}/revisions").status_code == 403
    assert w.get(f"/api/campaigns/{camp['id']}/answers").status_code == 403


def test_personal_link_opens_the_campaign(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid)
    r = admin_client.post(f"/api/campaigns/{camp['id']}/workers", json={"display_name": "Ada"})
    assert r.status_code == 201
    link = r.json()["link"]
    token, ctoken = link.split("/w/", 1)[1].split("?campaign=")
    w = TestClient(admin_client.app)
    login = w.post("/api/auth/worker-link", json={"token": token})
    assert login.status_code == 200 and login.json()["user"]["display_name"] == "Ada"
    w.headers["X-CSRF-Token"] = login.json()["csrf_token"]
    ref = w.get(f"/api/phase1/campaigns/resolve/{ctoken}").json()
    assert ref["id"] == camp["id"]
    assert w.post(f"/api/phase1/campaigns/{ref['id']}/next").status_code == 200
