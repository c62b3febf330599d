"""Gold tasks in phase-1 campaigns: copies, interleaved task ids, the gold share, and nothing a
worker receives that sets a gold segment apart from a real one."""

from __future__ import annotations

import itertools
import random
import uuid
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select, update

from tests import factories
from tests.gold.conftest import GoldSetup, import_gold, json_shape
from tests.phase1.test_api import next_, worker
from tracklabel.db import Database
from tracklabel.gold import assign
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.synth import generate
from tracklabel.tasks.models import Campaign, Task
from tracklabel.tracks.models import Track, TrackRevision


def campaign(admin: TestClient, setup: GoldSetup, **kw: Any) -> dict[str, Any]:
    body = {
        "name": f"c-{uuid.uuid4().hex[:6]}",
        "video_ids": [setup.real_video],
        "gold_video_ids": [setup.gold_video],
        "gold_share": 0.5,
        **kw,
    }
    r = admin.post("/api/campaigns", json=body)
    assert r.status_code == 201, r.text
    out: dict[str, Any] = r.json()
    return out


def gold_task_ids(db: Database, campaign_id: int) -> tuple[list[int], list[int]]:
    """(real task ids, gold task ids) of a campaign, from the database."""
    with db.session() as s:
        gold_videos = set(s.scalars(select(GoldVideo.video_id)))
        rows = s.execute(
            select(Task.id, Track.video_id)
            .join(Track, Track.id == Task.track_id)
            .where(Task.campaign_id == campaign_id)
            .order_by(Task.id)
        ).all()
    return [t for t, v in rows if v not in gold_videos], [t for t, v in rows if v in gold_videos]


def test_interleave_spreads_gold_evenly_and_keeps_the_real_order() -> None:
    assert assign.interleave([1, 2, 3, 4, 5, 6], ["a", "b"]) == [1, "a", 2, 3, 4, "b", 5, 6]
    assert assign.interleave([1, 2], ["a", "b", "c", "d"]) == ["a", 1, "b", "c", 2, "d"]
    assert assign.interleave([], ["a"]) == ["a"]
    assert assign.interleave([1], []) == [1]


def test_gold_share_draws_at_the_share() -> None:
    rng = random.Random(4)
    draws = [assign.wants_gold(0.2, rng) for _ in range(20_000)]
    assert abs(sum(draws) / len(draws) - 0.2) < 0.01  # 3.5 binomial standard deviations
    assert not any(assign.wants_gold(0.0, rng) for _ in range(1000))


def test_each_campaign_gets_its_own_copy_with_interleaved_task_ids(
    admin_client: TestClient, gold_setup: GoldSetup, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    a = campaign(admin_client, gold_setup, segment_length=4)
    other, _v, _p = factories.synth_video(db, store, tmp_path, name="other", dataset="real")
    factories.manual_queries(db, store, other, [(0, 20.5, 20.5)])
    b = campaign(admin_client, gold_setup, video_ids=[other])
    assert a["video_ids"] == [gold_setup.real_video]
    assert a["gold_video_ids"] == [gold_setup.gold_video] and a["warnings"] == []
    assert a["tasks"] == 6 * 3 and a["gold_tasks"] == 14 * 3  # 11 frames in segments of 4
    with db.session() as s:
        copies = list(s.scalars(select(GoldVideo).where(GoldVideo.campaign_id.is_not(None))))
        assert {c.campaign_id for c in copies} == {a["id"], b["id"]}
        assert {c.source_video_id for c in copies} == {gold_setup.gold_video}
        videos = [s.get(Video, c.video_id) for c in copies]
        keys = {v.storage_key for v in videos if v is not None}
        assert len(keys) == 2 and gold_setup.gold_video not in {c.video_id for c in copies}
        # The copy's tracks carry the same ground truth as the original's.
        originals = s.scalars(select(GoldTrack).where(GoldTrack.video_id == gold_setup.gold_video))
        truth = {g.source_row: g.points for g in originals}
        for c in copies:
            for g in s.scalars(select(GoldTrack).where(GoldTrack.video_id == c.video_id)):
                assert g.points == truth[g.source_row]
        # Frames are hard links of the original's (no extra disk), under a new key.
        orig = s.get(Video, gold_setup.gold_video)
        assert orig is not None
        src = store.frame_path(orig.storage_key, 0, orig.frame_format)
        assert all(
            store.frame_path(k, 0, orig.frame_format).stat().st_ino == src.stat().st_ino
            for k in keys
        )
    # Gold task ids are spread among the real ones, not a block after them.
    real, gold = gold_task_ids(db, a["id"])
    assert min(gold) < max(real) and max(gold) > min(real)
    runs = sum(1 for x, y in itertools.pairwise(real) if y != x + 1)
    assert runs >= len(real) - 2  # between almost every two real tasks there is gold


def test_gold_choices_are_checked(admin_client: TestClient, gold_setup: GoldSetup) -> None:
    def post(**kw: Any) -> Any:
        body = {"name": uuid.uuid4().hex[:8], "video_ids": [gold_setup.real_video], **kw}
        return admin_client.post("/api/campaigns", json=body)

    r = post(gold_share=0.2)
    assert r.status_code == 400 and "needs gold videos" in r.json()["detail"]
    r = post(gold_video_ids=[gold_setup.gold_video])
    assert r.status_code == 400 and "gold share above 0" in r.json()["detail"]
    r = post(gold_video_ids=[gold_setup.real_video], gold_share=0.2)
    assert r.status_code == 400 and r.json()["error"] == "not_gold"
    r = admin_client.post(
        "/api/campaigns",
        json={"name": "x1", "video_ids": [gold_setup.gold_video], "gold_share": 0},
    )
    assert r.status_code == 400 and "is a gold video" in r.json()["detail"]
    assert admin_client.get("/api/campaigns").json() == []


def test_warnings_name_what_would_give_gold_away(
    admin_client: TestClient, gold_setup: GoldSetup, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    square = import_gold(db, store, tmp_path, generate(2, 30, 128, 128), name="movi", dataset="k")
    c = campaign(admin_client, gold_setup, gold_video_ids=[square])
    [warning] = c["warnings"]
    assert "it is 128×128, the real videos 256×192" in warning
    assert "it has 30 frames, the real videos 12" in warning


def test_a_worker_cannot_tell_a_gold_assignment_from_a_real_one(
    admin_client: TestClient, gold_setup: GoldSetup, db: Database, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(assign, "_rng", random.Random(1))
    c = campaign(admin_client, gold_setup, gold_share=0.5)
    w = worker(admin_client.app, c["link"], "W-gold")
    got: dict[bool, Any] = {}
    frames: dict[bool, Any] = {}
    _real_ids, gold_ids = gold_task_ids(db, c["id"])
    for _ in range(10):
        r = next_(w)
        assert r.status_code == 200
        a = r.json()
        is_gold = a["task_id"] in gold_ids
        got.setdefault(is_gold, (r, a))
        url = f"/api/videos/{a['video']['id']}/frames/{a['frames'][0]}"
        frames.setdefault(is_gold, w.get(url))
        if is_gold:
            assert a["video"]["id"] != gold_setup.gold_video  # the campaign's copy
        # Every video a worker can reach: nothing but frames (the video's name, dataset,
        # source and hash are staff-only).
        assert w.get(f"/api/videos/{a['video']['id']}").status_code == 403
        assert w.get(f"/api/videos/{a['video']['id']}/tracks").status_code == 403
        assert w.get("/api/gold/videos").status_code == 403
        # Answer and submit the segment, so the next draw is a new assignment.
        body = {
            "answers": [
                {"idempotency_key": uuid.uuid4().hex, "frame": f, "visible": False}
                for f in a["frames"]
            ]
        }
        assert w.post(f"/api/phase1/assignments/{a['id']}/answers", json=body).status_code == 200
        assert w.post(f"/api/phase1/assignments/{a['id']}/submit").status_code == 200
    assert set(got) == {True, False}
    (rg, gold), (rr, real) = got[True], got[False]
    # A box iff the point is on an object, for real and gold alike; the rest has one shape.
    for a in (gold, real):
        bbox = a["query"].pop("bbox")
        assert bbox is None or (len(bbox) == 4 and all(isinstance(v, float) for v in bbox))
    assert json_shape(gold) == json_shape(real)
    assert set(rg.headers) == set(rr.headers)
    fg, fr = frames[True], frames[False]
    assert fg.status_code == fr.status_code == 200
    assert set(fg.headers) == set(fr.headers)
    assert fg.headers["cache-control"] == fr.headers["cache-control"]
    assert len(fg.headers["etag"]) == len(fr.headers["etag"])  # "<32 hex>-<t>"


def test_share_one_gives_gold_while_real_work_is_left(
    admin_client: TestClient, gold_setup: GoldSetup, db: Database
) -> None:
    c = campaign(admin_client, gold_setup, gold_share=1.0)
    real_ids, gold_ids = gold_task_ids(db, c["id"])
    w = worker(admin_client.app, c["link"], "W1")
    a = next_(w).json()
    assert a["task_id"] in gold_ids
    # The first gold task after the first free real one (not the oldest gold task).
    assert a["task_id"] == min(g for g in gold_ids if g > real_ids[0])
    body = {
        "answers": [
            {"idempotency_key": uuid.uuid4().hex, "frame": f, "visible": False} for f in a["frames"]
        ]
    }
    w.post(f"/api/phase1/assignments/{a['id']}/answers", json=body)
    w.post(f"/api/phase1/assignments/{a['id']}/submit")
    # A second worker takes the real work; the first then gets the gold near it, not the
    # oldest gold task left.
    w2 = worker(admin_client.app, c["link"], "W2")
    with db.session() as s:
        s.execute(update(Campaign).where(Campaign.id == c["id"]).values(gold_share=0.0))
    taken = []
    for _ in range(4):
        b = next_(w2).json()
        taken.append(b["task_id"])
        w2.post(
            f"/api/phase1/assignments/{b['id']}/answers",
            json={
                "answers": [
                    {"idempotency_key": uuid.uuid4().hex, "frame": f, "visible": False}
                    for f in b["frames"]
                ]
            },
        )
        w2.post(f"/api/phase1/assignments/{b['id']}/submit")
    assert set(taken) <= set(real_ids)
    with db.session() as s:
        s.execute(update(Campaign).where(Campaign.id == c["id"]).values(gold_share=1.0))
    frontier = min(set(real_ids) - set(taken))
    got = next_(w).json()["task_id"]
    assert got == min(g for g in gold_ids if g > frontier) and got > a["task_id"] + 1


def test_gold_consensus_stays_on_the_copy_and_out_of_exports(
    admin_client: TestClient, gold_setup: GoldSetup, db: Database
) -> None:
    c = campaign(admin_client, gold_setup, gold_share=1.0)
    w = worker(admin_client.app, c["link"], "W1")
    a = next_(w).json()
    body = {
        "answers": [
            {"idempotency_key": uuid.uuid4().hex, "frame": f, "visible": False} for f in a["frames"]
        ]
    }
    w.post(f"/api/phase1/assignments/{a['id']}/answers", json=body)
    assert w.post(f"/api/phase1/assignments/{a['id']}/submit").json()["consolidated"]
    with db.session() as s:
        [rev] = s.scalars(select(TrackRevision))
        track = s.get(Track, rev.track_id)
        assert track is not None and track.video_id == a["video"]["id"]
        copy = s.get(GoldVideo, track.video_id)
        assert copy is not None and copy.campaign_id == c["id"]
        gold_dataset = s.get(Video, gold_setup.gold_video).dataset_id  # type: ignore[union-attr]
    r = admin_client.get(f"/api/datasets/{gold_dataset}/export?format=csv")
    # Gold videos are never exported: not the originals, not the copies with their consensus
    # (with no track left to export, the export is refused rather than written empty).
    assert r.status_code == 409 and "nothing to export" in r.json()["detail"], r.text


@pytest.mark.parametrize("share", [0.0])
def test_without_gold_nothing_changes(
    admin_client: TestClient, gold_setup: GoldSetup, share: float
) -> None:
    r = admin_client.post(
        "/api/campaigns",
        json={"name": "plain", "video_ids": [gold_setup.real_video], "gold_share": share},
    )
    assert r.status_code == 201 and r.json()["gold_tasks"] == 0


def test_tell_warnings_name_each_difference() -> None:
    from tracklabel.gold.campaigns import tell_warnings

    def video(name: str, w: int, h: int, fps: float, n: int, fmt: str) -> Video:
        return Video(name=name, width=w, height=h, fps=fps, num_frames=n, frame_format=fmt)

    real = [video("a", 854, 480, 30, 200, "jpeg"), video("b", 854, 480, 25, 90, "jpeg")]
    assert tell_warnings(real, [video("ok", 854, 480, 30, 100, "jpeg")]) == []
    [w] = tell_warnings(real, [video("movi", 256, 256, 12, 24, "png")])
    assert "it is 256×256, the real videos 854×480" in w
    assert "it plays at 12 fps, the real videos at 25–30" in w
    assert "it has 24 frames, the real videos 90–200" in w
    assert "its frames are served as png, the real videos' as jpeg" in w
    assert tell_warnings([], [video("x", 1, 1, 1, 1, "jpeg")]) == []
