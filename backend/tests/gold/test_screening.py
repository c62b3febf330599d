"""Screening candidate refiners on gold (issue 11 item 4): the screening queue only its candidate
gets, the result against the threshold, the gate on real work before and after the decision."""

from __future__ import annotations

import uuid
from typing import Any

from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import func, select

from tests.conftest import ADMIN_PASSWORD, REFINER_PASSWORD, login
from tests.gold.conftest import World
from tests.gold.test_refine_gold import (
    enqueue,
    make_queue,
    next_,
    refine_to,
    truth_plus,
)
from tracklabel.api.app import create_app
from tracklabel.auth.models import User
from tracklabel.db import Database
from tracklabel.gold import repository as gold_repository
from tracklabel.gold.models import GoldTrack, GoldVideo, Screening
from tracklabel.refine.models import RefineQueue
from tracklabel.settings import Settings
from tracklabel.tracks.points import decode_points


def candidate(admin: TestClient, app: FastAPI, name: str) -> tuple[int, TestClient]:
    """A refiner account made the usual way, signed in."""
    r = admin.post(
        "/api/users", json={"username": name, "password": REFINER_PASSWORD, "role": "refiner"}
    )
    assert r.status_code == 201, r.text
    c = TestClient(app)
    login(c, name, REFINER_PASSWORD)
    return int(r.json()["id"]), c


def screen(admin: TestClient, user_id: int, gold: list[int], **kw: Any) -> dict[str, Any]:
    r = admin.post("/api/screenings", json={"candidate_id": user_id, "gold_video_ids": gold, **kw})
    assert r.status_code == 201, r.text
    out: dict[str, Any] = r.json()
    return out


def take_screening(
    c: TestClient, s: dict[str, Any], db: Database, offset_of: Any
) -> list[dict[str, Any]]:
    """The candidate refines every track of the screening in the normal API, each off the
    truth by ``offset_of(assignment)`` px."""
    done = []
    queue = {"id": s["queue_id"]}
    while (r := next_(c, queue)).status_code == 200:
        a = r.json()
        refine_to(c, a, truth_plus(db, a, offset_of(a)))
        done.append(a)
    assert r.status_code == 204, r.text
    return done


def test_known_offsets_pass_and_fail_at_the_default_threshold(
    admin_client: TestClient, app: FastAPI, world: World, db: Database
) -> None:
    verdicts = {}
    for name, offset in (("near", 1.0), ("far", 3.0)):
        user_id, c = candidate(admin_client, app, name)
        s = screen(admin_client, user_id, world.gold_videos)
        assert s["threshold"] == 0.8 and s["candidate"]["screening_status"] == "candidate"
        assert s["tracks"] > 0 and s["submitted"] == 0 and s["passed"] is None
        assert s["link"].endswith("/refine") and s["gold_video_ids"] == sorted(world.gold_videos)
        # The candidate finds it on their refinement home like any queue, and only it.
        queues = c.get("/api/refine/home").json()["queues"]
        assert [(x["queue_id"], x["available"]) for x in queues] == [(s["queue_id"], s["tracks"])]
        done = take_screening(c, s, db, lambda _a, o=offset: o)
        assert len(done) == s["tracks"]
        verdicts[name] = admin_client.get(f"/api/screenings/{s['id']}").json()
        c.close()
    near, far = verdicts["near"], verdicts["far"]
    assert near["complete"] and far["complete"]
    assert round(near["mean_error"], 3) == 1.000 and round(far["mean_error"], 3) == 3.000
    assert near["within_2"] == 100.0 and far["within_2"] == 0.0
    assert near["visibility_accuracy"] == far["visibility_accuracy"] == 100.0
    assert near["passed"] is True and far["passed"] is False
    listed = admin_client.get("/api/screenings").json()
    assert {x["id"] for x in listed} == {near["id"], far["id"]}


def test_the_gate_before_and_after_promotion(
    admin_client: TestClient, app: FastAPI, world: World, db: Database
) -> None:
    real = make_queue(admin_client)
    enqueue(admin_client, real, world.real_videos)
    user_id, c = candidate(admin_client, app, "cand")
    # Made the usual way, an account is promoted: it may refine (nothing existing changes) ...
    assert c.get("/api/refine/home").json()["queues"][0]["queue_id"] == real["id"]
    s = screen(admin_client, user_id, world.gold_videos[:1])
    # ... until a screening makes it a candidate: no real work, not even listed.
    r = next_(c, real)
    assert r.status_code == 403 and r.json()["error"] == "not_screened"
    assert [x["queue_id"] for x in c.get("/api/refine/home").json()["queues"]] == [s["queue_id"]]
    # Nobody else gets the candidate's screening, nor sees it.
    _other_id, other = candidate(admin_client, app, "other")
    r = next_(other, {"id": s["queue_id"]})
    assert r.status_code == 403 and r.json()["error"] == "not_your_screening"
    assert s["queue_id"] not in [
        x["queue_id"] for x in other.get("/api/refine/home").json()["queues"]
    ]
    r = admin_client.post(f"/api/screenings/{s['id']}/decision", json={"action": "promote"})
    assert r.status_code == 409 and r.json()["error"] == "not_complete"
    take_screening(c, s, db, lambda _a: 1.0)
    r = admin_client.post(f"/api/screenings/{s['id']}/decision", json={"action": "promote"})
    assert r.status_code == 200, r.text
    assert (
        r.json()["decision"] == "promoted"
        and r.json()["candidate"]["screening_status"] == "promoted"
    )
    assert next_(c, real).status_code == 200  # real work from now on
    # Final: no second decision, nothing more from the screening queue.
    r = admin_client.post(f"/api/screenings/{s['id']}/decision", json={"action": "reject"})
    assert r.status_code == 409 and r.json()["error"] == "decided"
    r = next_(c, {"id": s["queue_id"]})
    assert r.status_code == 409 and r.json()["error"] == "screening_over"
    # Screening someone who already refines real work is refused.
    r = admin_client.post(
        "/api/screenings", json={"candidate_id": user_id, "gold_video_ids": world.gold_videos}
    )
    assert r.status_code == 409 and r.json()["error"] == "already_refining"
    c.close()
    other.close()


def test_a_rejected_candidate_gets_no_real_work(
    admin_client: TestClient, app: FastAPI, world: World, db: Database
) -> None:
    real = make_queue(admin_client)
    enqueue(admin_client, real, world.real_videos)
    user_id, c = candidate(admin_client, app, "cand")
    s = screen(admin_client, user_id, world.gold_videos[:1])
    take_screening(c, s, db, lambda _a: 3.0)
    verdict = admin_client.get(f"/api/screenings/{s['id']}").json()
    assert verdict["passed"] is False
    r = admin_client.post(f"/api/screenings/{s['id']}/decision", json={"action": "reject"})
    assert r.status_code == 200 and r.json()["candidate"]["screening_status"] == "rejected"
    for queue in (real, {"id": s["queue_id"]}):
        assert next_(c, queue).status_code in (403, 409)
    assert next_(c, real).json()["error"] == "not_screened"
    assert [x["queue_id"] for x in c.get("/api/refine/home").json()["queues"]] == [s["queue_id"]]
    # Rejection is final: no new screening either.
    r = admin_client.post(
        "/api/screenings", json={"candidate_id": user_id, "gold_video_ids": world.gold_videos}
    )
    assert r.status_code == 409 and r.json()["error"] == "rejected"
    c.close()


def test_refused_screenings_store_nothing(
    admin_client: TestClient, app: FastAPI, world: World, db: Database, admin: int
) -> None:
    user_id, c = candidate(admin_client, app, "cand")

    def counts() -> tuple[int, int, int]:
        with db.session() as s:
            return (
                int(s.scalar(select(func.count(Screening.id))) or 0),
                int(s.scalar(select(func.count(RefineQueue.id))) or 0),
                int(s.scalar(select(func.count(GoldVideo.video_id))) or 0),
            )

    before = counts()
    for body, status, code in [
        ({"candidate_id": admin, "gold_video_ids": world.gold_videos}, 400, "not_a_refiner"),
        ({"candidate_id": 99_999, "gold_video_ids": world.gold_videos}, 400, "not_a_refiner"),
        ({"candidate_id": user_id, "gold_video_ids": world.real_videos}, 400, "not_gold"),
        ({"candidate_id": user_id, "gold_video_ids": []}, 422, None),
        ({"candidate_id": user_id, "gold_video_ids": world.gold_videos, "threshold": 0}, 422, None),
        (
            {"candidate_id": user_id, "gold_video_ids": world.gold_videos, "threshold": 1.2},
            422,
            None,
        ),
    ]:
        r = admin_client.post("/api/screenings", json=body)
        assert r.status_code == status, (body, r.text)
        assert r.json()["detail"]
        if code:
            assert r.json()["error"] == code
    assert counts() == before
    with db.session() as s:
        assert s.get(User, user_id).screening_status == "promoted"  # type: ignore[union-attr]
    assert admin_client.get("/api/screenings/12345").status_code == 404
    r = admin_client.post("/api/screenings/12345/decision", json={"action": "promote"})
    assert r.status_code == 404
    r = c.post(
        "/api/screenings", json={"candidate_id": user_id, "gold_video_ids": world.gold_videos}
    )
    assert r.status_code == 403  # a refiner cannot screen themselves
    c.close()


def test_the_threshold_is_configurable(
    admin_client: TestClient,
    app: FastAPI,
    world: World,
    db: Database,
    settings: Settings,
) -> None:
    # Every track of the first gold video at 1 px but source row 0's at 3 px: a share p
    # within 2 px, known from the ground truth before anyone refines.
    visible = {}
    with db.session() as s:
        rows = gold_repository.gold_tracks_of_video(s, world.gold_videos[0])
        for g, _track, q in rows:
            # Scored: the visible frames but the query frame (its answer is the query point).
            vis = decode_points(g.points, g.num_frames)[:, 2] > 0.5
            vis[q.frame] = False
            visible[g.source_row] = int(vis.sum())
    assert len(visible) >= 2
    p = 100.0 * sum(n for r, n in visible.items() if r != 0) / sum(visible.values())
    assert 0 < p < 100

    def offset(a: dict[str, Any]) -> float:
        with db.session() as s:
            g = s.get(GoldTrack, a["track_id"])
            assert g is not None
            return 3.0 if g.source_row == 0 else 1.0

    verdicts = []
    for name, threshold in (("lenient", p / 100 - 0.01), ("strict", p / 100 + 0.01)):
        user_id, c = candidate(admin_client, app, name)
        s = screen(admin_client, user_id, world.gold_videos[:1], threshold=threshold)
        take_screening(c, s, db, offset)
        verdicts.append(admin_client.get(f"/api/screenings/{s['id']}").json())
        c.close()
    assert [round(v["within_2"], 6) for v in verdicts] == [round(p, 6)] * 2
    assert [v["passed"] for v in verdicts] == [True, False]
    # The default comes from the settings (TRACKLABEL_SCREENING_THRESHOLD).
    other = create_app(settings.model_copy(update={"screening_threshold": 0.5}), db=db)
    with TestClient(other) as admin2:
        login(admin2, "admin", ADMIN_PASSWORD)
        user_id, c = candidate(admin2, other, f"c-{uuid.uuid4().hex[:6]}")
        assert screen(admin2, user_id, world.gold_videos[:1])["threshold"] == 0.5
        c.close()
