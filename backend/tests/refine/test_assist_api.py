"""Track assist through the refinement API (issue 12): who may call it, what it answers, and
saves that carry per-frame provenance into the revision and the exports."""

from __future__ import annotations

import uuid
from collections.abc import Callable
from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient

from tests.refine.conftest import Refinable, T, points_of, queued
from tracklabel.db import Database
from tracklabel.export import service as export_service
from tracklabel.export.policy import RevisionPolicy, Unconfirmed
from tracklabel.export.service import ExportFormat
from tracklabel.media.models import Dataset
from tracklabel.media.storage import MediaStore
from tracklabel.tracks.models import TrackRevision

Refiner = Callable[[str], TestClient]


def next_(c: TestClient, queue: dict) -> dict:  # type: ignore[type-arg]
    r = c.post(f"/api/refine/queues/{queue['id']}/next")
    assert r.status_code == 200, r.text
    return r.json()  # type: ignore[no-any-return]


def keyframe(frame: int, x: float, y: float, visible: bool = True) -> dict:  # type: ignore[type-arg]
    return {"frame": frame, "x": x, "y": y, "visible": visible}


def assist(c: TestClient, a: dict, body: dict):  # type: ignore[no-untyped-def, type-arg]
    return c.post(f"/api/refine/assignments/{a['id']}/assist", json=body)


def test_assist_needs_a_queue_with_assist_enabled(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner
) -> None:
    q = queued(admin_client, refinable)
    assert q["assist_enabled"] is False  # off by default
    alice = make_refiner("alice")
    a = next_(alice, q)
    body = {"keyframes": [keyframe(0, 10, 10), keyframe(4, 20, 20)], "start": 0, "end": 4}
    r = assist(alice, a, body)
    assert r.status_code == 403 and r.json()["error"] == "assist_disabled"
    assert "an admin can enable it" in r.json()["detail"]
    # An admin enables it for the queue: now it answers.
    r = admin_client.patch(f"/api/refine/queues/{q['id']}", json={"assist_enabled": True})
    assert r.status_code == 200 and r.json()["assist_enabled"] is True
    r = assist(alice, a, {**body, "mode": "linear"})
    assert r.status_code == 200, r.text
    frames = r.json()["frames"]
    assert [f["frame"] for f in frames] == [0, 1, 2, 3, 4]
    assert [f["status"] for f in frames] == ["keyframe"] + ["proposed"] * 3 + ["keyframe"]
    assert [(f["x"], f["y"]) for f in frames] == [(10 + 2.5 * t, 10 + 2.5 * t) for t in range(5)]


def test_only_the_refiner_holding_the_track_may_call_it(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner
) -> None:
    q = queued(admin_client, refinable, assist_enabled=True)
    alice, bob = make_refiner("alice"), make_refiner("bob")
    a = next_(alice, q)
    body = {"keyframes": [keyframe(0, 10, 10), keyframe(4, 20, 20)], "start": 0, "end": 4}
    r = assist(bob, a, body)
    assert r.status_code == 403 and r.json()["error"] == "forbidden"
    r = assist(alice, {"id": 999999}, body)
    assert r.status_code == 404
    # Submitted: read-only, no more assist.
    alice.post(f"/api/refine/assignments/{a['id']}/heartbeat", json={"viewed": [[0, T - 1]]})
    sub = alice.post(
        f"/api/refine/assignments/{a['id']}/submit", json={"revision_id": a["head_revision_id"]}
    )
    assert sub.status_code == 200, sub.text
    r = assist(alice, a, body)
    assert r.status_code == 409 and r.json()["error"] == "submitted"


def test_bad_requests_get_clear_errors(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner
) -> None:
    q = queued(admin_client, refinable, assist_enabled=True)
    alice = make_refiner("alice")
    a = next_(alice, q)
    two = [keyframe(0, 10, 10), keyframe(4, 20, 20)]
    cases = [
        ({"keyframes": two, "start": 0, "end": 5}, 400, "frame 5 is not a keyframe"),
        ({"keyframes": two, "start": 4, "end": 0}, 400, "to a later one"),
        (
            {"keyframes": [keyframe(0, 10, 10), keyframe(T, 20, 20)], "start": 0, "end": T},
            400,
            "outside the video",
        ),
        (
            {"keyframes": [keyframe(0, 10, 10), keyframe(4, 999, 20)], "start": 0, "end": 4},
            400,
            "outside the 256×192 frame",
        ),
        ({"keyframes": two, "start": 0, "end": 4, "mode": "magic"}, 422, ""),
        ({"keyframes": two[:1], "start": 0, "end": 4}, 422, ""),
    ]
    for body, status, message in cases:
        r = assist(alice, a, body)
        assert r.status_code == status, (body, r.text)
        assert message in r.json()["detail"], r.json()


def test_flow_on_the_stored_frames(
    admin_client: TestClient, refinable: Refinable, make_refiner: Refiner
) -> None:
    # A background point of the synthetic video (a slow pan): flow follows it.
    synth = refinable.synth
    visible = ~synth.occluded
    n = next(int(i) for i in np.flatnonzero(synth.point_object_ids == 0) if visible[i].all())
    gt = synth.target_points[n]
    q = queued(admin_client, refinable, assist_enabled=True)
    alice = make_refiner("alice")
    a = next_(alice, q)
    keys = [keyframe(0, float(gt[0, 0]), float(gt[0, 1])), keyframe(T - 1, *map(float, gt[T - 1]))]
    r = assist(alice, a, {"keyframes": keys, "start": 0, "end": T - 1})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["mode"] == "flow" and body["seconds"] >= 0 and body["not_filled"] == []
    proposed = [f for f in body["frames"] if f["status"] == "proposed"]
    assert len(proposed) >= T - 4
    err = [np.hypot(f["x"] - gt[f["frame"], 0], f["y"] - gt[f["frame"], 1]) for f in proposed]
    assert max(err) < 1.0
    # A hidden keyframe: the span is not filled, and the answer says why.
    hidden = [keys[0], {**keys[1], "visible": False}]
    body = assist(alice, a, {"keyframes": hidden, "start": 0, "end": T - 1}).json()
    assert body["not_filled"] == [{"start": 0, "end": T - 1, "reason": "occluded"}]
    assert {f["status"] for f in body["frames"][1:-1]} == {"not_filled"}
    assert all(f["x"] is None for f in body["frames"][1:-1])


def test_saves_carry_provenance_into_the_revision_and_the_exports(
    admin_client: TestClient,
    refinable: Refinable,
    make_refiner: Refiner,
    db: Database,
    store: MediaStore,
    tmp_path: Path,
) -> None:
    q = queued(admin_client, refinable, assist_enabled=True)
    alice = make_refiner("alice")
    a = next_(alice, q)
    assert a["machine_frames"] == [] and a["confirmed_frames"] == []
    url = f"/api/refine/assignments/{a['id']}/revisions"
    base = {
        "parent_id": a["head_revision_id"],
        "editor_id": "ed-1",
        "points": points_of(a),
        "viewed": [],
        "edited_frames": [],
    }
    # Refused: a frame both confirmed and not, a frame outside the video. Nothing stored.
    for bad, message in (
        ({"machine_frames": [2], "confirmed_frames": [2]}, "frame 2 is in both"),
        ({"machine_frames": [T]}, f"machine_frames must be frame indices in [0, {T})"),
    ):
        r = alice.post(url, json={**base, **bad, "idempotency_key": uuid.uuid4().hex})
        assert r.status_code == 400 and r.json()["error"] == "invalid_provenance", r.text
        assert message in r.json()["detail"]
    with db.session() as s:
        assert s.query(TrackRevision).filter(TrackRevision.phase == 2).count() == 0
    r = alice.post(
        url,
        json={
            **base,
            "idempotency_key": uuid.uuid4().hex,
            "machine_frames": [2, 1],
            "confirmed_frames": [5],
        },
    )
    assert r.status_code == 201, r.text
    with db.session() as s:
        stored = s.get(TrackRevision, r.json()["revision_id"])
        assert stored is not None
        assert stored.meta["machine_frames"] == [1, 2]
        assert stored.meta["confirmed_frames"] == [5]
    resumed = alice.get(f"/api/refine/assignments/{a['id']}").json()
    assert resumed["machine_frames"] == [1, 2] and resumed["confirmed_frames"] == [5]

    with db.session() as s:
        ds = s.get(Dataset, refinable.dataset_id)
        assert ds is not None
        plan = export_service.plan_export(s, ds, RevisionPolicy.newest, Unconfirmed.omit)
    out = export_service.export_to_path(db.session, store, plan, ExportFormat.csv, tmp_path)
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    mine = [r for r in rows if r[1] == str(a["track_id"])]
    assert [int(r[4]) for r in mine] == [t for t in range(T) if t not in (1, 2)]
    assert {r[4]: r[-1] for r in mine}["5"] == "confirmed"
