"""Phase 2/3 refinement through the HTTP API: queues, leases, saves, conflicts, submit, phase 3
and review."""

from __future__ import annotations

import datetime as dt
import math
import uuid
from collections.abc import Callable

import numpy as np
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import func, select, update

from tests.refine.conftest import Refinable, T, W, make_queue, points_of, queued, save
from tracklabel.db import Database, utcnow
from tracklabel.export import service as export_service
from tracklabel.export.policy import RevisionPolicy
from tracklabel.media.models import Dataset
from tracklabel.tasks.models import Lease, Task
from tracklabel.tracks.models import TrackRevision
from tracklabel.tracks.points import decode_points

Refiner = Callable[[str], TestClient]


def next_(c: TestClient, queue: dict) -> dict:  # type: ignore[type-arg]
    r = c.post(f"/api/refine/queues/{queue['id']}/next")
    assert r.status_code == 200, r.text
    return r.json()  # type: ignore[no-any-return]


def revision_count(db: Database) -> int:
    with db.session() as s:
        return int(s.scalar(select(func.count()).select_from(TrackRevision)) or 0)


def view_all(c: TestClient, a: dict) -> None:  # type: ignore[type-arg]
    r = c.post(f"/api/refine/assignments/{a['id']}/heartbeat", json={"viewed": [[0, T - 1]]})
    assert r.status_code == 200 and r.json()["viewed_frames"] == T, r.text


def test_enqueue_skips_what_cannot_be_refined(
    admin_client: TestClient, refinable: Refinable, db: Database
) -> None:
    q = make_queue(admin_client)
    r = admin_client.post(
        f"/api/refine/queues/{q['id']}/tracks", json={"track_ids": refinable.track_ids[:1]}
    )
    assert r.json() == {"queued": 1, "skipped": {}}
    # The whole dataset in one action: the track queued already is skipped, with the reason.
    r = admin_client.post(
        f"/api/refine/queues/{q['id']}/tracks", json={"dataset_ids": [refinable.dataset_id]}
    )
    assert r.json() == {"queued": 2, "skipped": {"already queued or being refined": 1}}
    # Unknown ids are a 404 and queue nothing.
    r = admin_client.post(f"/api/refine/queues/{q['id']}/tracks", json={"video_ids": [999999]})
    assert r.status_code == 404 and "video 999999" in r.json()["detail"]
    assert admin_client.post(f"/api/refine/queues/{q['id']}/tracks", json={}).status_code == 400
    detail = admin_client.get(f"/api/refine/queues/{q['id']}").json()
    assert detail["tasks"] == 3 and detail["open"] == 3 and detail["videos"][0]["tasks"] == 3


def test_next_gives_one_video_track_by_track_never_twice(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner
) -> None:
    q = queued(admin_client, refinable)
    alice, bob = make_refiner("alice"), make_refiner("bob")
    a1 = next_(alice, q)
    assert a1["track_id"] == refinable.track_ids[0]
    assert a1["base_revision_id"] == refinable.phase1_ids[0] == a1["head_revision_id"]
    assert np.allclose(np.array(points_of(a1), np.float32), refinable.phase1[0])
    assert a1["phase1_spread"] == [float(t) for t in range(T)]
    assert a1["phase1_answers"][2] == 1 and a1["phase1_answers"][3] == 1  # frame 3: hidden
    # Asking again resumes the same track; another refiner gets the next one.
    assert next_(alice, q)["id"] == a1["id"]
    b1 = next_(bob, q)
    assert b1["track_id"] == refinable.track_ids[1]
    view_all(alice, a1)
    assert (
        alice.post(
            f"/api/refine/assignments/{a1['id']}/submit",
            json={"revision_id": a1["head_revision_id"]},
        ).status_code
        == 200
    )
    a2 = next_(alice, q)
    assert a2["track_id"] == refinable.track_ids[2]
    # Nothing left for anyone: 204.
    assert make_refiner("carol").post(f"/api/refine/queues/{q['id']}/next").status_code == 204


def test_expired_lease_returns_the_track_and_the_old_holder_cannot_save(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    q = queued(admin_client, refinable, lease_seconds=60)
    alice, bob = make_refiner("alice"), make_refiner("bob")
    a = next_(alice, q)
    r = alice.post(f"/api/refine/assignments/{a['id']}/heartbeat", json={"viewed": [[0, 2]]})
    assert r.status_code == 200 and r.json()["viewed_frames"] == 3
    with db.session() as s:
        s.execute(update(Lease).values(expires_at=utcnow() - dt.timedelta(seconds=1)))
    b = next_(bob, q)
    assert b["track_id"] == a["track_id"]  # the expired track went back to the queue first
    r = save(alice, a, points_of(a), a["head_revision_id"])
    assert r.status_code == 409 and r.json()["error"] == "lease_expired"
    assert revision_count(db) == 3


def test_saves_chain_revisions_and_are_idempotent(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    q = queued(admin_client, refinable)
    alice = make_refiner("alice")
    a = next_(alice, q)
    pts = points_of(a)
    pts[5] = [77.25, 66.75, True]
    key = uuid.uuid4().hex
    r1 = save(alice, a, pts, a["head_revision_id"], key=key, viewed=[[0, 4]])
    assert r1.status_code == 201, r1.text
    first = r1.json()
    assert first["parent_id"] == refinable.phase1_ids[0] and first["viewed_frames"] == 5
    # The same request again (a retry): the same revision, nothing new stored.
    again = save(alice, a, pts, a["head_revision_id"], key=key)
    assert again.status_code == 200 and again.json()["revision_id"] == first["revision_id"]
    assert revision_count(db) == 4
    pts[6] = [1.5, 2.5, False]
    r2 = save(alice, a, pts, first["revision_id"])
    assert r2.status_code == 201 and r2.json()["parent_id"] == first["revision_id"]
    with db.session() as s:
        stored = s.get(TrackRevision, r2.json()["revision_id"])
        assert stored is not None and stored.phase == 2 and stored.author_id is not None
        got = decode_points(stored.points, stored.num_frames)
    assert got[5].tolist() == [77.25, 66.75, 1.0] and got[6].tolist() == [1.5, 2.5, 0.0]
    # Reloading the page resumes from the newest revision.
    resumed = alice.get(f"/api/refine/assignments/{a['id']}").json()
    assert resumed["head_revision_id"] == r2.json()["revision_id"]
    assert resumed["viewed"] == [[0, 4]]


def test_a_stale_parent_is_a_conflict_and_nothing_is_overwritten(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    q = queued(admin_client, refinable)
    alice = make_refiner("alice")
    a = next_(alice, q)
    base = a["head_revision_id"]
    mine = points_of(a)
    mine[2] = [10.5, 10.5, True]
    r1 = save(alice, a, mine, base, editor="tab-1")
    assert r1.status_code == 201
    # A second tab (another editor) that also started from the base: 409 with the head.
    theirs = points_of(a)
    theirs[2] = [20.5, 20.5, True]
    r2 = save(alice, a, theirs, base, editor="tab-2")
    assert r2.status_code == 409, r2.text
    body = r2.json()
    assert body["error"] == "stale_parent" and body["head"]["id"] == r1.json()["revision_id"]
    assert body["head"]["author"] == "alice"
    # The same editor whose answer was lost may chain on its own revision.
    mine[3] = [11.5, 11.5, True]
    r3 = save(alice, a, mine, base, editor="tab-1")
    assert r3.status_code == 201 and r3.json()["parent_id"] == r1.json()["revision_id"]
    # "Keep mine": the second tab saves on top of the head it was told about.
    r4 = save(alice, a, theirs, r3.json()["revision_id"], editor="tab-2")
    assert r4.status_code == 201
    with db.session() as s:
        revs = list(
            s.scalars(
                select(TrackRevision)
                .where(TrackRevision.track_id == a["track_id"])
                .order_by(TrackRevision.id)
            )
        )
    assert [r.id for r in revs] == [
        base,
        r1.json()["revision_id"],
        r3.json()["revision_id"],
        r4.json()["revision_id"],
    ]
    assert decode_points(revs[1].points, T)[2].tolist() == [10.5, 10.5, 1.0]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda p: p.__setitem__(5, [float("nan"), 3.0, True]), "finite"),
        (lambda p: p.__setitem__(5, [float("inf"), 3.0, True]), "finite"),
        (lambda p: p.__setitem__(5, [W + 0.5, 3.0, True]), "outside"),
        (lambda p: p.__setitem__(5, [-0.5, 3.0, True]), "outside"),
        (lambda p: p.__setitem__(5, [None, None, True]), "needs x and y"),
        (lambda p: p.pop(), "one per frame"),
        (lambda p: p.append([1.0, 1.0, True]), "one per frame"),
        (lambda p: p.__setitem__(0, [51.5, 60.5, True]), "query frame"),
        (lambda p: p.__setitem__(0, [50.5, 60.5, False]), "query frame"),
    ],
)
def test_bad_points_store_nothing(
    admin_client: TestClient,
    refinable: Refinable,
    make_refiner: Refiner,
    db: Database,
    change: Callable[[list], None],  # type: ignore[type-arg]
    message: str,
) -> None:
    q = queued(admin_client, refinable)
    alice = make_refiner("alice")
    a = next_(alice, q)
    pts = points_of(a)
    change(pts)
    r = save(alice, a, pts, a["head_revision_id"])
    assert r.status_code == 400, r.text
    assert message in r.json()["detail"]
    assert revision_count(db) == 3


def test_hidden_frames_without_a_position_carry_the_last_known(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    q = queued(admin_client, refinable)
    alice = make_refiner("alice")
    a = next_(alice, q)
    pts = points_of(a)
    pts[6] = [None, None, False]
    r = save(alice, a, pts, a["head_revision_id"])
    assert r.status_code == 201
    with db.session() as s:
        rev = s.get(TrackRevision, r.json()["revision_id"])
        assert rev is not None
        got = decode_points(rev.points, T)
    assert got[6, :2].tolist() == pytest.approx(pts[5][:2]) and got[6, 2] == 0


def test_bad_bodies_are_refused(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    q = queued(admin_client, refinable)
    alice = make_refiner("alice")
    a = next_(alice, q)
    url = f"/api/refine/assignments/{a['id']}"
    good = {
        "idempotency_key": uuid.uuid4().hex,
        "parent_id": a["head_revision_id"],
        "editor_id": "e",
        "points": points_of(a),
    }
    for body in (
        {**good, "idempotency_key": "short"},
        {**good, "points": []},
        {**good, "viewed": [[5, 2]]},
        {**good, "viewed": [[0, T]]},
        {**good, "edited_frames": [T + 3]},
        {k: v for k, v in good.items() if k != "parent_id"},
    ):
        r = alice.post(f"{url}/revisions", json=body)
        assert 400 <= r.status_code < 500 and r.status_code != 409, (body, r.text)
    # A negative frame is refused at the edge (api.params.FrameIndex): 422, not the service's 400.
    assert alice.post(f"{url}/heartbeat", json={"viewed": [[-1, 3]]}).status_code == 422
    assert revision_count(db) == 3


def test_others_cannot_read_or_write_the_track(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database, app
) -> None:  # type: ignore[no-untyped-def]
    q = queued(admin_client, refinable)
    alice, bob = make_refiner("alice"), make_refiner("bob")
    a = next_(alice, q)
    url = f"/api/refine/assignments/{a['id']}"
    body = {
        "idempotency_key": uuid.uuid4().hex,
        "parent_id": a["head_revision_id"],
        "editor_id": "e",
        "points": points_of(a),
    }
    assert bob.get(url).status_code == 403
    assert bob.post(f"{url}/revisions", json=body).status_code == 403
    assert bob.post(f"{url}/heartbeat", json={}).status_code == 403
    assert bob.post(f"{url}/submit", json={"revision_id": a["head_revision_id"]}).status_code == 403
    assert bob.get("/api/refine/assignments/987654").status_code == 404
    # A crowd worker (phase 1) and an anonymous client have no business here at all.
    link = admin_client.post("/api/workers", json={"display_name": "crowd"}).json()["link"]
    w = TestClient(app)
    r = w.post("/api/auth/worker-link", json={"token": link.rsplit("/w/", 1)[1]})
    assert r.status_code == 200, r.text
    w.headers["X-CSRF-Token"] = r.json()["csrf_token"]
    assert w.get(url).status_code == 403
    assert w.post(f"{url}/revisions", json=body).status_code == 403
    assert w.post(f"/api/refine/queues/{q['id']}/next").status_code == 403
    assert w.get(f"/api/videos/{refinable.video_id}/review").status_code == 403
    assert TestClient(app).get(url).status_code == 401
    # Refiners cannot run the admin side: queues, review.
    assert alice.post("/api/refine/queues", json={"name": "mine"}).status_code == 403
    assert alice.get(f"/api/videos/{refinable.video_id}/review").status_code == 403
    assert (
        alice.post(
            f"/api/tracks/{a['track_id']}/review",
            json={"action": "accept", "revision_id": a["head_revision_id"]},
        ).status_code
        == 403
    )
    assert revision_count(db) == 3


def test_submit_needs_every_frame_viewed_and_makes_the_track_read_only(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    q = queued(admin_client, refinable)
    alice = make_refiner("alice")
    a = next_(alice, q)
    url = f"/api/refine/assignments/{a['id']}"
    pts = points_of(a)
    pts[7] = [30.5, 40.5, True]
    saved = save(alice, a, pts, a["head_revision_id"], viewed=[[0, 3], [5, T - 1]]).json()
    r = alice.post(f"{url}/submit", json={"revision_id": saved["revision_id"]})
    assert r.status_code == 400 and r.json()["error"] == "not_viewed"
    assert r.json()["first_unviewed"] == 4 and r.json()["unviewed_frames"] == 1
    # A submit naming an older revision than the head is refused too.
    r = alice.post(f"{url}/submit", json={"revision_id": a["head_revision_id"], "viewed": [[4, 4]]})
    assert r.status_code == 409 and r.json()["head"]["id"] == saved["revision_id"]
    # (A refused request stores nothing, its views neither.)
    r = alice.post(f"{url}/submit", json={"revision_id": saved["revision_id"], "viewed": [[4, 4]]})
    assert r.status_code == 200 and r.json() == {
        "revision_id": saved["revision_id"],
        "phase3_queued": False,
    }
    # Read-only now: saves are refused, reading shows what was submitted, submitting again
    # is idempotent.
    r = save(alice, a, pts, saved["revision_id"])
    assert r.status_code == 409 and r.json()["error"] == "submitted"
    got = alice.get(url).json()
    assert got["submitted"] and got["head_revision_id"] == saved["revision_id"]
    assert (
        alice.post(f"{url}/submit", json={"revision_id": saved["revision_id"]}).status_code == 200
    )
    assert alice.post(f"{url}/heartbeat", json={}).status_code == 409


def test_submitting_without_changes_still_records_a_phase_2_revision(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    q = queued(admin_client, refinable)
    alice = make_refiner("alice")
    a = next_(alice, q)
    view_all(alice, a)
    r = alice.post(
        f"/api/refine/assignments/{a['id']}/submit", json={"revision_id": a["head_revision_id"]}
    )
    assert r.status_code == 200
    with db.session() as s:
        rev = s.get(TrackRevision, r.json()["revision_id"])
        assert rev is not None and rev.phase == 2 and rev.parent_id == a["head_revision_id"]
        assert rev.meta["unchanged"] is True
        parent = s.get(TrackRevision, a["head_revision_id"])
        assert parent is not None and rev.points == parent.points


def test_phase_3_goes_to_a_different_refiner(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    q = queued(admin_client, refinable)
    alice, bob = make_refiner("alice"), make_refiner("bob")
    a = next_(alice, q)
    view_all(alice, a)
    alice.post(
        f"/api/refine/assignments/{a['id']}/submit", json={"revision_id": a["head_revision_id"]}
    )
    r = admin_client.put(
        f"/api/videos/{refinable.video_id}/challenging", json={"challenging": True}
    )
    assert r.status_code == 200 and r.json()["phase3_tasks"] == 1
    # Flagging twice queues nothing twice.
    assert (
        admin_client.put(
            f"/api/videos/{refinable.video_id}/challenging", json={"challenging": True}
        ).json()["phase3_tasks"]
        == 0
    )
    # Alice finishes her phase-2 tracks (on a challenging video: each one goes on to phase 3).
    for _ in range(2):
        nxt = next_(alice, q)
        assert nxt["phase"] == 2
        view_all(alice, nxt)
        r = alice.post(
            f"/api/refine/assignments/{nxt['id']}/submit",
            json={"revision_id": nxt["head_revision_id"]},
        )
        assert r.json()["phase3_queued"] is True
    assert alice.post(f"/api/refine/queues/{q['id']}/next").status_code == 204
    b = next_(bob, q)
    assert b["phase"] == 3 and b["track_id"] == a["track_id"]
    pts = points_of(b)
    pts[1] = [60.25, 70.75, True]
    saved = save(bob, b, pts, b["head_revision_id"]).json()
    with db.session() as s:
        rev = s.get(TrackRevision, saved["revision_id"])
        assert rev is not None and rev.phase == 3
    with db.session() as s:
        ds = s.get(Dataset, refinable.dataset_id)
        assert ds is not None
        plan = export_service.plan_export(s, ds, RevisionPolicy.phase3)
    assert {t.track_id for v in plan.videos for t in v.tracks} == {a["track_id"]}


def test_review_accept_and_return_with_a_comment(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    q = queued(admin_client, refinable)
    alice, bob = make_refiner("alice"), make_refiner("bob")
    a = next_(alice, q)
    pts = points_of(a)
    pts[8] = [99.5, 88.5, True]
    first = save(alice, a, pts, a["head_revision_id"]).json()
    pts[9] = [101.5, 89.5, False]
    second = save(alice, a, pts, first["revision_id"]).json()
    view_all(alice, a)
    alice.post(
        f"/api/refine/assignments/{a['id']}/submit", json={"revision_id": second["revision_id"]}
    )
    track = a["track_id"]
    # History: who, when, phase; comparison of the phase-1 and the submitted revision.
    hist = admin_client.get(f"/api/tracks/{track}/history").json()
    assert [(r["phase"], r["author"]) for r in hist["revisions"]] == [
        (1, None),
        (2, "alice"),
        (2, "alice"),
    ]
    cmp_ = admin_client.get(
        f"/api/tracks/{track}/compare",
        params={"a": a["head_revision_id"], "b": second["revision_id"]},
    ).json()
    before = refinable.phase1[0]
    assert cmp_["moved_px"][8] == pytest.approx(
        math.hypot(99.5 - before[8, 0], 88.5 - before[8, 1]), abs=1e-4
    )
    assert cmp_["moved_px"][9] is None and cmp_["flips"][9] == 1 and cmp_["flips_to_hidden"] == 1
    assert cmp_["frames_moved"] == 1
    assert (
        admin_client.get(
            f"/api/tracks/{track}/compare",
            params={"a": refinable.phase1_ids[1], "b": second["revision_id"]},
        ).status_code
        == 404
    )
    # Return with a comment: alice sees it and gets the track back; bob does not.
    r = admin_client.post(
        f"/api/tracks/{track}/review",
        json={"action": "return", "revision_id": second["revision_id"]},
    )
    assert r.status_code == 400  # a return needs a comment
    r = admin_client.post(
        f"/api/tracks/{track}/review",
        json={
            "action": "return",
            "revision_id": second["revision_id"],
            "comment": "frame 9 is visible",
        },
    )
    assert r.status_code == 200, r.text
    home = alice.get("/api/refine/home").json()
    returned = [i for i in home["items"] if i["state"] == "returned"]
    assert (
        returned
        and returned[0]["comment"] == "frame 9 is visible"
        and returned[0]["track_id"] == track
    )
    b = next_(bob, q)
    assert b["track_id"] != track
    again = next_(alice, q)
    assert again["track_id"] == track and again["review"]["comment"] == "frame 9 is visible"
    assert again["head_revision_id"] == second["revision_id"] and not again["submitted"]
    pts[9] = [101.5, 89.5, True]
    fixed = save(alice, again, pts, again["head_revision_id"]).json()
    view_all(alice, again)
    alice.post(
        f"/api/refine/assignments/{again['id']}/submit", json={"revision_id": fixed["revision_id"]}
    )
    # Accept the fixed revision; an export with the "accepted" policy carries it.
    r = admin_client.post(
        f"/api/tracks/{track}/review",
        json={"action": "accept", "revision_id": fixed["revision_id"]},
    )
    assert r.status_code == 200 and r.json()["reviewer"] == "admin"
    with db.session() as s:
        ds = s.get(Dataset, refinable.dataset_id)
        assert ds is not None
        plan = export_service.plan_export(s, ds, RevisionPolicy.accepted)
    chosen = {t.track_id: t.revision_id for v in plan.videos for t in v.tracks}
    assert chosen[track] == fixed["revision_id"]
    review = admin_client.get(f"/api/videos/{refinable.video_id}/review").json()
    row = next(t for t in review["tracks"] if t["track_id"] == track)
    assert row["accepted_revision_id"] == fixed["revision_id"] and row["status"] == "accepted"
    assert len(row["points"]) == T and row["points"][9] == [101.5, 89.5, True]
    hist = admin_client.get(f"/api/tracks/{track}/history").json()
    assert [e["action"] for e in hist["reviews"]] == ["return", "accept"]


def test_paused_queue_gives_no_new_work(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner
) -> None:
    q = queued(admin_client, refinable)
    alice = make_refiner("alice")
    a = next_(alice, q)
    assert (
        admin_client.patch(f"/api/refine/queues/{q['id']}", json={"status": "paused"}).status_code
        == 200
    )
    assert next_(alice, q)["id"] == a["id"]  # the current track can be finished
    r = make_refiner("bob").post(f"/api/refine/queues/{q['id']}/next")
    assert r.status_code == 409 and r.json()["error"] == "paused"


def test_one_refiner_per_track_under_concurrency(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner, db: Database
) -> None:
    from concurrent.futures import ThreadPoolExecutor

    q = queued(admin_client, refinable)
    refiners = [make_refiner(f"r{i}") for i in range(8)]

    def claim(c: TestClient) -> int | None:
        r = c.post(f"/api/refine/queues/{q['id']}/next")
        return r.json()["track_id"] if r.status_code == 200 else None

    with ThreadPoolExecutor(8) as pool:
        got = list(pool.map(claim, refiners))
    taken = [t for t in got if t is not None]
    assert sorted(taken) == sorted(refinable.track_ids)  # each track once, the rest got 204
    with db.session() as s:
        assert s.scalar(select(func.count()).select_from(Lease)) == 3
        assert s.scalar(select(func.count()).select_from(Task).where(Task.queue_id == q["id"])) == 3


def test_video_review_carries_the_phase1_spread_of_each_track(
    admin_client: TestClient, refinable: Refinable
) -> None:
    """The admin's video page draws the spread of the workers' clicks around each consensus
    point: the review listing carries it per track and frame, with the number of answers."""
    review = admin_client.get(f"/api/videos/{refinable.video_id}/review").json()
    rows = {t["track_id"]: t for t in review["tracks"]}
    for track_id in refinable.track_ids:
        row = rows[track_id]
        assert row["phase1_spread"] == [float(t) for t in range(T)]
        assert len(row["phase1_answers"]) == T and row["phase1_answers"][2] == 1
