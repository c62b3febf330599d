"""Managing what you made: rename and delete datasets and videos (frames on disk go with the
rows, in one transaction), close and delete campaigns; refused while people are working."""

from __future__ import annotations

from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import func, select

from tests import factories
from tests.conftest import ADMIN_PASSWORD, REFINER_PASSWORD, login
from tests.phase1.test_api import answer, label_all, make_campaign, next_, worker
from tracklabel.db import Database
from tracklabel.media import removal
from tracklabel.media import service as media_service
from tracklabel.media.models import Dataset, Video
from tracklabel.media.storage import MediaStore
from tracklabel.tasks.models import Campaign, CampaignVideo, Lease, Phase1Answer, Task
from tracklabel.tracks.models import Query, Track, TrackRevision

T = 6


def _video(db: Database, store: MediaStore, tmp_path: Path, name: str, dataset: str = "d") -> int:
    vid, _v, _p = factories.synth_video(
        db, store, tmp_path, frames=T, name=name, dataset=dataset, width=96, height=64
    )
    factories.manual_queries(db, store, vid, [(0, 20.5, 20.5), (2, 40.5, 30.5)])
    return vid


def _dir(db: Database, store: MediaStore, video_id: int) -> Path:
    with db.session() as s:
        return store.video_dir(media_service.get_video(s, video_id).storage_key)


def _count(db: Database, model: type, *where: object) -> int:
    with db.session() as s:
        return int(s.scalar(select(func.count()).select_from(model).where(*where)) or 0)  # type: ignore[arg-type]


def test_rename_dataset_and_video(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    vid = _video(db, store, tmp_path, "a")
    _video(db, store, tmp_path, "b")
    other = admin_client.post("/api/datasets", json={"name": "other"}).json()
    ds = admin_client.get(f"/api/videos/{vid}").json()["dataset_id"]
    r = admin_client.patch(f"/api/datasets/{ds}", json={"name": "  street scenes  "})
    assert r.status_code == 200 and r.json()["name"] == "street scenes"
    assert r.json()["video_count"] == 2
    assert admin_client.patch(f"/api/datasets/{ds}", json={"name": "other"}).status_code == 409
    assert (
        admin_client.patch(f"/api/datasets/{other['id']}", json={"name": "a/b"}).status_code == 400
    )
    r = admin_client.patch(f"/api/videos/{vid}", json={"name": "crossing"})
    assert r.status_code == 200 and r.json()["name"] == "crossing"
    assert admin_client.patch(f"/api/videos/{vid}", json={"name": "b"}).status_code == 409
    # Renaming to its own name is no conflict.
    assert admin_client.patch(f"/api/videos/{vid}", json={"name": "crossing"}).status_code == 200
    assert admin_client.patch("/api/videos/999999", json={"name": "x"}).status_code == 404


def test_delete_video_removes_rows_and_frames(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    vid = _video(db, store, tmp_path, "a")
    keep = _video(db, store, tmp_path, "b")
    camp = make_campaign(admin_client, vid)
    w = worker(admin_client.app, camp["link"], "W1")
    a = next_(w).json()
    label_all(w, a)
    assert w.post(f"/api/phase1/assignments/{a['id']}/submit").status_code == 200
    assert _count(db, TrackRevision) == 1
    frames = _dir(db, store, vid)
    assert (frames / "frames" / "0.jpg").exists()

    r = admin_client.delete(f"/api/videos/{vid}")
    assert r.status_code == 204, r.text
    assert not frames.exists()
    assert admin_client.get(f"/api/videos/{vid}").status_code == 404
    for model in (Query, Track, TrackRevision, Phase1Answer, Lease):
        assert _count(db, model) == (2 if model in (Query, Track) else 0), model
    assert _count(db, Task) == 0 and _count(db, CampaignVideo) == 0
    # The other video and its frames are untouched.
    assert admin_client.get(f"/api/videos/{keep}").status_code == 200
    assert (_dir(db, store, keep) / "frames" / "0.jpg").exists()
    assert admin_client.delete(f"/api/videos/{vid}").status_code == 404


def test_a_failed_transaction_keeps_rows_and_frames(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    vid = _video(db, store, tmp_path, "a")
    frames = _dir(db, store, vid)
    with pytest.raises(RuntimeError), db.session() as s:
        removal.delete_video(s, store, media_service.get_video(s, vid), force=False)
        assert frames.exists()  # nothing on disk goes before the commit
        raise RuntimeError("the request failed after the delete")
    assert frames.exists() and (frames / "frames" / "0.jpg").exists()
    assert _count(db, Video, Video.id == vid) == 1 and _count(db, Track) == 2


def test_deletes_are_refused_while_a_worker_holds_a_lease_unless_forced(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    vid = _video(db, store, tmp_path, "a")
    camp = make_campaign(admin_client, vid)
    w = worker(admin_client.app, camp["link"], "W1")
    a = next_(w).json()
    w.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": [answer(a["frames"][0])]})
    ds = admin_client.get(f"/api/videos/{vid}").json()["dataset_id"]
    for url in (f"/api/videos/{vid}", f"/api/datasets/{ds}", f"/api/campaigns/{camp['id']}"):
        r = admin_client.delete(url)
        assert r.status_code == 409, (url, r.text)
        assert r.json()["error"] == "active_leases"
        detail = r.json()["detail"]
        assert detail.startswith("1 person is working on ")
        assert f"campaign {camp['name']!r}" in detail and "delete anyway (force)" in detail
    # Nothing went: the worker goes on.
    assert _dir(db, store, vid).exists()
    ok = w.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": [answer(1)]})
    assert ok.status_code == 200
    frames = _dir(db, store, vid)
    assert admin_client.delete(f"/api/datasets/{ds}", params={"force": True}).status_code == 204
    assert not frames.exists()
    assert _count(db, Dataset) == 0 and _count(db, Video) == 0 and _count(db, Lease) == 0
    # The worker's next save finds nothing (a clear 404, not a 500).
    gone = w.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": [answer(2)]})
    assert gone.status_code == 404


def test_delete_dataset_takes_all_its_videos(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    a = _video(db, store, tmp_path, "a", dataset="one")
    b = _video(db, store, tmp_path, "b", dataset="one")
    c = _video(db, store, tmp_path, "c", dataset="two")
    dirs = [_dir(db, store, v) for v in (a, b, c)]
    ds = admin_client.get(f"/api/videos/{a}").json()["dataset_id"]
    assert admin_client.delete(f"/api/datasets/{ds}").status_code == 204
    assert [d.exists() for d in dirs] == [False, False, True]
    assert [d["name"] for d in admin_client.get("/api/datasets").json()] == ["two"]


def test_close_a_campaign_then_delete_it(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    vid = _video(db, store, tmp_path, "a")
    camp = make_campaign(admin_client, vid)
    w1 = worker(admin_client.app, camp["link"], "W1")
    a = next_(w1).json()
    r = admin_client.patch(f"/api/campaigns/{camp['id']}", json={"status": "closed"})
    assert r.status_code == 200 and r.json()["status"] == "closed"
    assert (
        admin_client.patch(f"/api/campaigns/{camp['id']}", json={"status": "x"}).status_code == 422
    )
    # No new work for anyone...
    w2 = worker(admin_client.app, camp["link"], "W2")
    refused = next_(w2)
    assert refused.status_code == 409 and refused.json()["error"] == "closed"
    assert "ended" in refused.json()["detail"]
    # ...but the worker holding a segment finishes it: nothing typed is lost.
    assert next_(w1).json()["id"] == a["id"]
    label_all(w1, a)
    assert w1.post(f"/api/phase1/assignments/{a['id']}/submit").status_code == 200
    assert _count(db, TrackRevision) == 1
    # Deleted: its segments, assignments and answers go; the track's revision stays.
    assert admin_client.delete(f"/api/campaigns/{camp['id']}").status_code == 204
    assert _count(db, Campaign) == 0 and _count(db, Task) == 0
    assert _count(db, Lease) == 0 and _count(db, Phase1Answer) == 0
    assert _count(db, TrackRevision) == 1 and _count(db, Track) == 2
    assert admin_client.get(f"/api/campaigns/{camp['id']}").status_code == 404
    assert _dir(db, store, vid).exists()


def test_only_admins_manage(
    client: TestClient, admin: int, refiner: int, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    vid = _video(db, store, tmp_path, "a")
    with db.session() as s:
        video = s.get(Video, vid)
        assert video is not None
        ds = video.dataset_id
    login(client, "refiner", REFINER_PASSWORD)
    for method, url, body in [
        ("PATCH", f"/api/datasets/{ds}", {"name": "x"}),
        ("DELETE", f"/api/datasets/{ds}", None),
        ("PATCH", f"/api/videos/{vid}", {"name": "x"}),
        ("DELETE", f"/api/videos/{vid}", None),
        ("DELETE", "/api/campaigns/1", None),
    ]:
        r = client.request(method, url, json=body)
        assert r.status_code == 403, (method, url, r.text)
    assert _dir(db, store, vid).exists()
    login(client, "admin", ADMIN_PASSWORD)
    for url in (f"/api/videos/{2**40}", f"/api/datasets/{2**40}", "/api/campaigns/0"):
        assert client.delete(url).status_code == 422
