from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from fastapi.testclient import TestClient

from tests.conftest import ADMIN_PASSWORD, login
from tests.media.test_ingest import make_dataset, upload
from tests.videos import frame_image, write_video
from tracklabel.db import Database
from tracklabel.media.models import Video
from tracklabel.tasks.models import Lease, Task
from tracklabel.tracks.models import Query, Track

IMMUTABLE = "private, max-age=31536000, immutable"


def _video(client: TestClient, tmp_path: Path, frames: int = 6) -> dict:  # type: ignore[type-arg]
    ds = make_dataset(client)
    r = upload(client, ds, write_video(tmp_path / "v.avi", frames, 160, 120))
    assert r.status_code == 201, r.text
    return r.json()["video"]  # type: ignore[no-any-return]


def test_frame_is_the_requested_jpeg_with_strong_etag(
    admin_client: TestClient, tmp_path: Path
) -> None:
    v = _video(admin_client, tmp_path)
    seen = set()
    for t in range(v["num_frames"]):
        r = admin_client.get(f"/api/videos/{v['id']}/frames/{t}")
        assert r.status_code == 200
        assert r.headers["content-type"] == "image/jpeg"
        assert r.headers["cache-control"] == IMMUTABLE
        etag = r.headers["etag"]
        assert etag.startswith('"') and not etag.startswith("W/")
        seen.add(etag)
        img = cv2.imdecode(np.frombuffer(r.content, np.uint8), cv2.IMREAD_COLOR)
        assert np.abs(img.astype(int) - frame_image(t, 160, 120).astype(int)).mean() < 12
    assert len(seen) == v["num_frames"]


def test_if_none_match_gives_304(admin_client: TestClient, tmp_path: Path) -> None:
    v = _video(admin_client, tmp_path)
    url = f"/api/videos/{v['id']}/frames/2"
    etag = admin_client.get(url).headers["etag"]
    r = admin_client.get(url, headers={"If-None-Match": etag})
    assert r.status_code == 304 and r.content == b""
    assert r.headers["etag"] == etag
    other = admin_client.get(f"/api/videos/{v['id']}/frames/3").headers["etag"]
    assert admin_client.get(url, headers={"If-None-Match": other}).status_code == 200


def test_out_of_range_is_json_404(admin_client: TestClient, tmp_path: Path) -> None:
    v = _video(admin_client, tmp_path, frames=4)
    for t in (4, 100):
        r = admin_client.get(f"/api/videos/{v['id']}/frames/{t}")
        assert r.status_code == 404, t
        assert r.json()["error"] == "frame_out_of_range"
        assert "0 to 3" in r.json()["detail"]
    # A negative index is no frame number at all: refused at the edge (api.params).
    r = admin_client.get(f"/api/videos/{v['id']}/frames/-1")
    assert r.status_code == 422 and r.json()["error"] == "invalid_request"
    assert admin_client.get("/api/videos/999/frames/0").status_code == 404


def test_thumbnail(admin_client: TestClient, tmp_path: Path) -> None:
    v = _video(admin_client, tmp_path)
    r = admin_client.get(f"/api/videos/{v['id']}/thumbnail")
    assert r.status_code == 200 and r.headers["content-type"] == "image/jpeg"


def test_workers_see_only_videos_of_their_tasks(
    client: TestClient, admin: int, db: Database, tmp_path: Path
) -> None:
    login(client, "admin", ADMIN_PASSWORD)
    v = _video(client, tmp_path)
    link = client.post("/api/workers", json={"display_name": "w"}).json()["link"]
    worker_client = TestClient(client.app)
    r = worker_client.post("/api/auth/worker-link", json={"token": link.rsplit("/w/", 1)[1]})
    worker_id = r.json()["user"]["id"]
    url = f"/api/videos/{v['id']}/frames/0"
    assert worker_client.get(url).status_code == 403
    with db.session() as s:
        video = s.get(Video, v["id"])
        assert video is not None
        q = Query(video_id=video.id, kind="manual", frame=0, x=1.5, y=1.5)
        s.add(q)
        s.flush()
        tr = Track(query_id=q.id, video_id=video.id)
        s.add(tr)
        s.flush()
        task = Task(kind="phase1", track_id=tr.id)
        s.add(task)
        s.flush()
        from tracklabel.db import utcnow

        s.add(Lease(task_id=task.id, user_id=worker_id, expires_at=utcnow()))
    assert worker_client.get(url).status_code == 200
    # what the reverse proxy asks before it serves the files itself (deploy/nginx.conf)
    access = f"/api/videos/{v['id']}/frame-access"
    r = worker_client.get(access)
    assert r.status_code == 204 and r.content == b""
    with db.session() as s:
        key = s.get(Video, v["id"]).storage_key  # type: ignore[union-attr]
    assert (r.headers["X-Frame-Dir"], r.headers["X-Frame-Ext"]) == (f"videos/{key}/frames", ".jpg")
    root = client.app.state.store.root  # type: ignore[attr-defined]
    assert (root / r.headers["X-Frame-Dir"] / "0.jpg").read_bytes() == worker_client.get(
        url
    ).content
    # refusals are 401 or 403 only (all that nginx's auth_request passes on)
    assert TestClient(client.app).get(access).status_code == 401
    assert worker_client.get("/api/videos/999999/frame-access").status_code == 403
    outsider = TestClient(client.app)
    link = client.post("/api/workers", json={"display_name": "o"}).json()["link"]
    outsider.post("/api/auth/worker-link", json={"token": link.rsplit("/w/", 1)[1]})
    assert outsider.get(access).status_code == 403


def test_healthz(client: TestClient) -> None:
    r = client.get("/healthz")
    assert r.status_code == 200 and r.json()["database"] == "ok"
