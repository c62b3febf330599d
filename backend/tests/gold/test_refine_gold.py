"""Gold in refinement queues (issue 11 item 2, phase 2): the queue's own copies, their tasks
among the real ones, their crowd-like start, the draw per video, nothing a refiner receives
that sets a gold track apart, and the refiners' phase-2 accuracy in the quality report."""

from __future__ import annotations

import random
import uuid
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import func, select

from tests.conftest import REFINER_PASSWORD, login
from tests.gold.conftest import H, T, W, World, import_gold, json_shape
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role
from tracklabel.db import Database
from tracklabel.gold import assign, start
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.media.models import Dataset, Video
from tracklabel.media.storage import MediaStore
from tracklabel.metrics.accuracy import track_accuracy
from tracklabel.refine.models import RefineQueue
from tracklabel.synth import generate
from tracklabel.tasks.models import Task
from tracklabel.tracks.models import Track, TrackRevision
from tracklabel.tracks.points import decode_points


def refiner(app: FastAPI, db: Database, name: str) -> TestClient:
    with db.session() as s:
        auth_service.create_user(s, username=name, password=REFINER_PASSWORD, role=Role.refiner)
    c = TestClient(app)
    login(c, name, REFINER_PASSWORD)
    return c


def make_queue(admin: TestClient, **kw: Any) -> dict[str, Any]:
    r = admin.post("/api/refine/queues", json={"name": f"q-{uuid.uuid4().hex[:6]}", **kw})
    assert r.status_code == 201, r.text
    out: dict[str, Any] = r.json()
    return out


def enqueue(admin: TestClient, queue: dict[str, Any], video_ids: list[int]) -> dict[str, Any]:
    r = admin.post(f"/api/refine/queues/{queue['id']}/tracks", json={"video_ids": video_ids})
    assert r.status_code == 200, r.text
    out: dict[str, Any] = r.json()
    return out


def queue_task_kinds(db: Database, queue_id: int) -> list[tuple[int, int, bool]]:
    """(task id, video id, is gold) of the queue's tasks, in id order, from the database."""
    with db.session() as s:
        gold = set(s.scalars(select(GoldVideo.video_id)))
        rows = s.execute(
            select(Task.id, Track.video_id)
            .join(Track, Track.id == Task.track_id)
            .where(Task.queue_id == queue_id)
            .order_by(Task.id)
        ).all()
    return [(t, v, v in gold) for t, v in rows]


def truth_of(db: Database, track_id: int) -> np.ndarray:
    with db.session() as s:
        g = s.get(GoldTrack, track_id)
        assert g is not None
        return decode_points(g.points, g.num_frames)


def refine_to(
    c: TestClient, a: dict[str, Any], points: list[list[float | bool | None]]
) -> dict[str, Any]:
    """Save ``points`` as the assignment's revision and submit it (every frame viewed)."""
    r = c.post(
        f"/api/refine/assignments/{a['id']}/revisions",
        json={
            "idempotency_key": uuid.uuid4().hex,
            "parent_id": a["head_revision_id"],
            "editor_id": "ed",
            "points": points,
            "viewed": [[0, T - 1]],
        },
    )
    assert r.status_code == 201, r.text
    revision = r.json()["revision_id"]
    r = c.post(f"/api/refine/assignments/{a['id']}/submit", json={"revision_id": revision})
    assert r.status_code == 200, r.text
    out: dict[str, Any] = r.json()
    return out


def unchanged(a: dict[str, Any]) -> list[list[float | bool | None]]:
    return [list(p) for p in a["points"]]


def truth_plus(db: Database, a: dict[str, Any], offset: float) -> list[list[float | bool | None]]:
    """The ground truth moved ``offset`` px along x (inward at the right edge), hidden where it
    is hidden; the query frame stays the query point."""
    gt = truth_of(db, a["track_id"])
    out: list[list[float | bool | None]] = []
    for t, (x, y, v) in enumerate(gt):
        if t == a["query"]["frame"]:
            out.append([a["query"]["x"], a["query"]["y"], True])
        elif v > 0.5:
            nx = float(x) + offset if float(x) + offset < W else float(x) - offset
            out.append([nx, float(y), True])
        else:
            out.append([None, None, False])
    return out


def next_(c: TestClient, queue: dict[str, Any]) -> Any:
    return c.post(f"/api/refine/queues/{queue['id']}/next")


# ---- the start of a gold track ------------------------------------------------------------


def test_a_simulated_crowd_start_is_near_the_truth_never_the_truth() -> None:
    clip = generate(5, 40, W, H, num_objects=1, points_per_object=8, background_points=4)
    visible = (~clip.occluded)[..., None]
    truth = np.concatenate([clip.target_points, visible], axis=2).astype(np.float32)
    errors, flips = [], []
    for row, gt in enumerate(truth):
        q = int(np.flatnonzero(gt[:, 2] > 0.5)[0])
        qxy = (float(gt[q, 0]), float(gt[q, 1]))
        track = start.simulated_consensus(gt, q, qxy, W, H, (1, 2, row), k=3)
        again = start.simulated_consensus(gt, q, qxy, W, H, (1, 2, row), k=3)
        other = start.simulated_consensus(gt, q, qxy, W, H, (9, 2, row), k=3)
        assert np.array_equal(track.positions(), again.positions())  # deterministic
        assert not np.array_equal(track.positions(), other.positions())  # per seed
        pts = np.concatenate([track.positions(), track.visibility()[:, None]], axis=1)
        frames = [t for t in range(len(gt)) if t != q]
        acc = track_accuracy(pts, gt, frames, q)
        if acc.mean_error() is not None:
            errors.append(acc.mean_error())
        flips.append(100 - (acc.visibility_accuracy() or 0))
        # Crowd-shaped: 3 answers a frame, none on the query frame, clicks inside the frame.
        assert [f.n_visible + f.n_hidden for f in track.frames] == [
            0 if t == q else 3 for t in range(len(gt))
        ]
        xy = track.positions()
        assert (xy[:, 0] >= 0).all() and (xy[:, 0] < W).all() and (xy[:, 1] < H).all()
    # The median of 3 clicks with σ = 4 px per axis: off by a few pixels, never exact.
    assert 1.5 < float(np.mean(errors)) < 6.0
    # Majority of 3 answers each flipped at 10 %: 2.8 % of frames wrong.
    assert 0.5 < float(np.mean(flips)) < 8.0


def test_typical_answers_is_the_most_common_count() -> None:
    assert start.typical_answers([[0, 1, 1], [0, 3, 3], [0, 3, 2], None]) == 3
    assert start.typical_answers([None, []]) is None


# ---- copies and tasks ---------------------------------------------------------------------


def test_each_queue_gets_its_own_copies_and_gold_tasks_sit_among_the_real(
    admin_client: TestClient, world: World, db: Database
) -> None:
    q = make_queue(admin_client, gold_video_ids=world.gold_videos, gold_share=0.5)
    other = make_queue(admin_client, gold_video_ids=world.gold_videos[:1], gold_share=0.2)
    assert q["gold_video_ids"] == sorted(world.gold_videos) and q["kind"] == "work"
    with db.session() as s:
        copies = list(s.scalars(select(GoldVideo).where(GoldVideo.queue_id.is_not(None))))
        assert sorted((c.queue_id, c.source_video_id) for c in copies) == sorted(
            [(q["id"], g) for g in world.gold_videos] + [(other["id"], world.gold_videos[0])]
        )
        for c in copies:
            video, original = s.get(Video, c.video_id), s.get(Video, c.source_video_id)
            assert video is not None and original is not None
            # The name a refiner is shown is the original's (in a dataset of the queue's own).
            assert video.name == original.name and video.storage_key != original.storage_key
            dataset = s.get(Dataset, video.dataset_id)
            assert dataset is not None and dataset.name == f"gold copies · queue {c.queue_id}"
        # Nothing is queued before real work is.
        assert s.scalar(select(func.count(Task.id)).where(Task.queue_id == q["id"])) == 0
    out = enqueue(admin_client, q, world.real_videos)
    assert out["queued"] == 6
    tasks = queue_task_kinds(db, q["id"])
    # Video after video, the gold videos spread between the real ones: R G R G.
    runs = [tasks[0]]
    for task in tasks[1:]:
        if task[1] != runs[-1][1]:
            runs.append(task)
    assert [gold for _t, _v, gold in runs] == [True, False, True, False]
    with db.session() as s:
        for task_id, _video_id, gold in tasks:
            task = s.get(Task, task_id)
            assert task is not None
            head = s.get(TrackRevision, task.base_revision_id)
            assert head is not None and head.phase == 1 and head.author_id is None
            if not gold:
                continue
            # A crowd-like start: the real tracks' answer count (1), near the truth, not it.
            assert head.meta["source"] == "gold-start"
            assert head.meta["start"] == "simulated-crowd"
            answers = zip(head.meta["n_visible"], head.meta["n_hidden"], strict=True)
            assert max(a + b for a, b in answers) == 1
            gt = truth_of(db, task.track_id)
            start_xy = decode_points(head.points, T)[:, :2]
            assert not np.array_equal(start_xy, gt[:, :2])
            seen = gt[:, 2] > 0.5
            assert float(np.hypot(*(start_xy[seen] - gt[seen, :2]).T).mean()) < 12.0
    # The admin sees which videos are gold copies, and nothing that would tell them apart.
    detail = admin_client.get(f"/api/refine/queues/{q['id']}").json()
    gold_videos = {v for _t, v, g in tasks if g}
    assert {v["video_id"]: v["gold"] for v in detail["videos"]} == {
        v: v in gold_videos for _t, v, _g in tasks
    }
    assert detail["gold_warnings"] == []
    # A second enqueue places no gold twice.
    enqueue(admin_client, q, world.real_videos)
    assert len(queue_task_kinds(db, q["id"])) == len(tasks)


def test_a_campaign_crowds_consensus_is_the_start_where_there_is_one(
    admin_client: TestClient, world: World, db: Database
) -> None:
    from tests.phase1.test_api import next_ as next_segment
    from tests.phase1.test_api import worker

    body = {
        "name": "c",
        "video_ids": [world.phase1_video],
        "gold_video_ids": world.gold_videos[:1],
        "gold_share": 1.0,
    }
    r = admin_client.post("/api/campaigns", json=body)
    assert r.status_code == 201, r.text
    c = r.json()
    w = worker(admin_client.app, c["link"], "W1")
    a = next_segment(w).json()
    answers = [
        {"idempotency_key": uuid.uuid4().hex, "frame": f, "visible": False} for f in a["frames"]
    ]
    w.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": answers})
    assert w.post(f"/api/phase1/assignments/{a['id']}/submit").json()["consolidated"]
    with db.session() as s:
        gold_tracks = {g.track_id: g.source_row for g in s.scalars(select(GoldTrack))}
        [crowd] = [
            r
            for r in s.scalars(select(TrackRevision).where(TrackRevision.phase == 1))
            if r.track_id in gold_tracks
        ]
        source_row = gold_tracks[crowd.track_id]
    q = make_queue(admin_client, gold_video_ids=world.gold_videos[:1], gold_share=0.5)
    enqueue(admin_client, q, world.real_videos)
    with db.session() as s:
        starts = s.execute(
            select(GoldTrack.source_row, TrackRevision)
            .join(Track, Track.id == GoldTrack.track_id)
            .join(TrackRevision, TrackRevision.id == Track.head_revision_id)
            .join(GoldVideo, GoldVideo.video_id == GoldTrack.video_id)
            .where(GoldVideo.queue_id == q["id"])
        ).all()
        kinds = {row: rev.meta["start"] for row, rev in starts}
        assert kinds[source_row] == "campaign-consensus"
        assert {k for r, k in kinds.items() if r != source_row} <= {"simulated-crowd"}
        [(_r, copied)] = [(r, rev) for r, rev in starts if r == source_row]
        assert copied.points == crowd.points and copied.meta["spread_px"] == crowd.meta["spread_px"]


def test_refused_gold_choices_store_nothing(
    admin_client: TestClient, world: World, db: Database
) -> None:
    r = admin_client.post(
        "/api/campaigns",
        json={
            "name": "c",
            "video_ids": [world.phase1_video],
            "gold_video_ids": world.gold_videos[:1],
            "gold_share": 0.5,
        },
    )
    assert r.status_code == 201, r.text
    campaign = r.json()
    q = make_queue(admin_client, gold_video_ids=world.gold_videos[:1], gold_share=0.5)
    with db.session() as s:
        campaign_copy = s.scalar(
            select(GoldVideo.video_id).where(GoldVideo.campaign_id == campaign["id"])
        )
        queue_copy = s.scalar(select(GoldVideo.video_id).where(GoldVideo.queue_id == q["id"]))

    def counts() -> tuple[int, int, int, int]:
        with db.session() as s:
            return (
                int(s.scalar(select(func.count(RefineQueue.id))) or 0),
                int(s.scalar(select(func.count(GoldVideo.video_id))) or 0),
                int(s.scalar(select(func.count(Video.id))) or 0),
                int(s.scalar(select(func.count(Dataset.id))) or 0),
            )

    before = counts()

    def post(**kw: Any) -> Any:
        return admin_client.post("/api/refine/queues", json={"name": uuid.uuid4().hex[:8], **kw})

    for kw, status, code in [
        ({"gold_video_ids": [world.real_videos[0]], "gold_share": 0.5}, 400, "not_gold"),
        ({"gold_video_ids": [campaign_copy], "gold_share": 0.5}, 400, "not_gold"),
        ({"gold_video_ids": [queue_copy], "gold_share": 0.5}, 400, "not_gold"),
        ({"gold_video_ids": [world.gold_videos[1], 99_999], "gold_share": 0.5}, 400, "not_gold"),
        ({"gold_video_ids": world.gold_videos, "gold_share": 0}, 400, "invalid_input"),
        ({"gold_share": 0.3}, 400, "invalid_input"),
        ({"gold_video_ids": world.gold_videos, "gold_share": 1.5}, 422, None),
        ({"gold_video_ids": world.gold_videos, "gold_share": -0.1}, 422, None),
    ]:
        r = post(**kw)
        assert r.status_code == status, (kw, r.text)
        assert r.json()["detail"]
        if code:
            assert r.json()["error"] == code, (kw, r.text)
    for kw, code in [
        ({"gold_video_ids": [world.real_videos[1]]}, "not_gold"),
        ({"gold_video_ids": [world.gold_videos[1], 0x7FFFFFFF]}, "not_gold"),
        ({"gold_video_ids": [world.gold_videos[1]], "gold_share": 0}, "invalid_input"),
    ]:
        r = admin_client.patch(f"/api/refine/queues/{q['id']}", json=kw)
        assert r.status_code == 400 and r.json()["error"] == code, (kw, r.text)
    plain = make_queue(admin_client)
    r = admin_client.patch(f"/api/refine/queues/{plain['id']}", json={"gold_share": 0.4})
    assert r.status_code == 400 and "needs gold videos" in r.json()["detail"]
    # A gold video is never queued as work, named or in its dataset.
    r = admin_client.post(
        f"/api/refine/queues/{q['id']}/tracks", json={"video_ids": [world.gold_videos[0]]}
    )
    assert r.status_code == 400 and r.json()["error"] == "gold_video"
    assert counts() == (before[0] + 1, before[1], before[2], before[3])
    with db.session() as s:
        assert s.scalar(select(func.count(Task.id)).where(Task.queue_id == q["id"])) == 0
        assert s.get(RefineQueue, q["id"]).gold_share == 0.5  # type: ignore[union-attr]
    # Adding gold later makes the new copies only.
    r = admin_client.patch(
        f"/api/refine/queues/{q['id']}", json={"gold_video_ids": world.gold_videos}
    )
    assert r.status_code == 200 and r.json()["gold_video_ids"] == sorted(world.gold_videos)
    assert counts()[1] == before[1] + 1


# ---- what a refiner sees ------------------------------------------------------------------


def test_a_refiner_cannot_tell_gold_from_real(
    admin_client: TestClient, app: FastAPI, world: World, db: Database
) -> None:
    q = make_queue(admin_client, gold_video_ids=world.gold_videos[:1], gold_share=1.0)
    enqueue(admin_client, q, world.real_videos)
    kinds = {t: gold for t, _v, gold in queue_task_kinds(db, q["id"])}
    c = refiner(app, db, "r1")
    got: dict[bool, list[tuple[Any, dict[str, Any]]]] = {True: [], False: []}
    videos: list[tuple[int, bool]] = []
    while (r := next_(c, q)).status_code == 200:
        a = r.json()
        got[kinds[a["task_id"]]].append((r, a))
        videos.append((a["video"]["id"], kinds[a["task_id"]]))
        refine_to(c, a, unchanged(a))
    assert r.status_code == 204
    # Share 1: the gold video first (real work was left), then the real ones; a video's tracks
    # one after another, gold or not.
    order = [g for i, (v, g) in enumerate(videos) if i == 0 or v != videos[i - 1][0]]
    assert order == [True, False, False]
    (rg, gold), (rr, real) = got[True][0], got[False][0]
    for a in (gold, real):
        bbox = a["query"].pop("bbox")
        assert bbox is None or (len(bbox) == 4 and all(isinstance(v, float) for v in bbox))
        assert a["query"].pop("kind") in {"manual", "random", "background", "gradient"}
    assert json_shape(gold) == json_shape(real)
    assert gold["queue"] == real["queue"]
    assert {k: gold["video"][k] for k in ("width", "height", "num_frames", "fps")} == {
        k: real["video"][k] for k in ("width", "height", "num_frames", "fps")
    }
    assert gold["video"]["name"] == "clip-0" and gold["video"]["id"] != world.gold_videos[0]
    assert len(gold["phase1_spread"]) == len(real["phase1_spread"]) == T
    assert set(rg.headers) == set(rr.headers)
    # Every task was handed out once, and the gold ids sit between the real ones.
    ids = {side: [a["task_id"] for _r, a in got[side]] for side in (True, False)}
    assert sorted(ids[True] + ids[False]) == sorted(kinds)
    assert min(ids[False]) < min(ids[True]) and max(ids[True]) < max(ids[False])
    # Frames and thumbnails: same headers, cache policy and ETag form.
    for path in ("frames/0", f"frames/{T - 1}", "thumbnail"):
        fg = c.get(f"/api/videos/{gold['video']['id']}/{path}")
        fr = c.get(f"/api/videos/{real['video']['id']}/{path}")
        assert fg.status_code == fr.status_code == 200
        assert set(fg.headers) == set(fr.headers)
        assert fg.headers["cache-control"] == fr.headers["cache-control"]
        assert fg.headers["content-type"] == fr.headers["content-type"]
        assert len(fg.headers["etag"]) == len(fr.headers["etag"])
    # The refiner's home lists the work alike.
    items = c.get("/api/refine/home").json()["items"]
    assert {json_shape(i) == json_shape(items[0]) for i in items} == {True}
    # Nothing about videos, datasets or tracks beyond the assignment: those are admins'.
    for url in (
        "/api/datasets",
        f"/api/videos/{gold['video']['id']}",
        f"/api/videos/{gold['video']['id']}/tracks",
        f"/api/videos/{gold['video']['id']}/queries",
        f"/api/tracks/{gold['track_id']}/revisions",
        "/api/gold/videos",
    ):
        assert c.get(url).status_code == 403, url
    c.close()


def test_gold_is_drawn_per_video_at_the_share_and_only_while_real_work_is_left(
    admin_client: TestClient,
    app: FastAPI,
    world: World,
    db: Database,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    q = make_queue(admin_client, gold_video_ids=world.gold_videos, gold_share=1.0)
    enqueue(admin_client, q, world.real_videos[:1])
    kinds = {t: gold for t, _v, gold in queue_task_kinds(db, q["id"])}
    # Nobody but a first refiner takes the real work (share 0 for them) ...
    admin_client.patch(f"/api/refine/queues/{q['id']}", json={"gold_share": 0.0})
    first = refiner(app, db, "first")
    while (r := next_(first, q)).status_code == 200:
        a = r.json()
        assert not kinds[a["task_id"]]
        refine_to(first, a, unchanged(a))
    # ... then, with gold left and no real work, nobody gets gold, and the home page says so.
    admin_client.patch(f"/api/refine/queues/{q['id']}", json={"gold_share": 1.0})
    late = refiner(app, db, "late")
    assert next_(late, q).status_code == 204
    [listed] = [
        x for x in late.get("/api/refine/home").json()["queues"] if x["queue_id"] == q["id"]
    ]
    assert listed["available"] == 0
    # The draw: at share 0.3, new videos are gold about 30 % of the time.
    rng = random.Random(3)
    monkeypatch.setattr(assign, "_rng", rng)
    draws = [assign.wants_gold(0.3) for _ in range(5000)]
    assert abs(sum(draws) / len(draws) - 0.3) < 0.025
    first.close()
    late.close()


# ---- accuracy -----------------------------------------------------------------------------


def test_the_quality_report_scores_each_refiner_on_gold_as_phase_2(
    admin_client: TestClient, app: FastAPI, world: World, db: Database
) -> None:
    q = make_queue(admin_client, gold_video_ids=world.gold_videos, gold_share=1.0)
    enqueue(admin_client, q, world.real_videos)
    tasks = queue_task_kinds(db, q["id"])
    per_video = {v: sum(1 for _t, w, _g in tasks if w == v) for _t, v, _g in tasks}
    kinds = {t: gold for t, _v, gold in tasks}
    people: dict[str, float] = {"one-px": 1.0, "three-px": 3.0}
    for name, offset in people.items():
        c = refiner(app, db, name)
        # Each is given one gold video (share 1), refines its tracks one after another off by
        # ``offset`` px, and stops there.
        a = next_(c, q).json()
        video = a["video"]["id"]
        for i in range(per_video[video]):
            if i:
                a = next_(c, q).json()
            assert kinds[a["task_id"]] and a["video"]["id"] == video
            refine_to(c, a, truth_plus(db, a, offset))
        c.close()
    with db.session() as s:
        gold_dataset = s.get(Video, world.gold_videos[0]).dataset_id  # type: ignore[union-attr]
    report = admin_client.get(f"/api/quality/datasets/{gold_dataset}").json()
    scores = {(a["name"], a["phase"]): a for a in report["annotators"]}
    assert set(scores) == {("one-px", 2), ("three-px", 2)}
    one, three = scores[("one-px", 2)]["accuracy"], scores[("three-px", 2)]["accuracy"]
    assert round(one["mean_error"], 3) == 1.000 and round(three["mean_error"], 3) == 3.000
    assert one["within"]["2"] == 100.0 and three["within"]["2"] == 0.0
    assert one["visibility_accuracy"] == three["visibility_accuracy"] == 100.0
    # The queue copies' starting revisions are nobody's phase 1: only phase 2 is reported.
    assert [p["phase"] for p in report["phases"]] == [2]


def test_the_queue_page_warns_of_what_would_tell_gold_apart(
    admin_client: TestClient, world: World, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    odd = import_gold(db, store, tmp_path, generate(3, 20, 128, 128), name="movi-0003", dataset="k")
    q = make_queue(admin_client, gold_video_ids=[odd], gold_share=0.5)
    enqueue(admin_client, q, world.real_videos)
    warnings = admin_client.get(f"/api/refine/queues/{q['id']}").json()["gold_warnings"]
    assert len(warnings) == 2, warnings
    assert "it is 128×128, the real videos 256×192" in warnings[0]
    assert "it has 20 frames, the real videos 12" in warnings[0]
    assert "'movi-0003': refiners are shown its name" in warnings[1]
