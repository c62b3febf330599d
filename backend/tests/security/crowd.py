"""Crowd workers' browsers for the security tests: campaigns over fresh videos, entries through
the campaign link as a platform sends them, from a chosen client address."""

from __future__ import annotations

import uuid
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from tests import factories
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore

T = 6


def campaign(
    admin: TestClient,
    db: Database,
    store: MediaStore,
    tmp_path: Path,
    tracks: int = 2,
    **spec: Any,
) -> dict[str, Any]:
    """A campaign over a fresh video with ``tracks`` tracks (one segment each by default)."""
    name = f"v{uuid.uuid4().hex[:6]}"
    vid, _v, _p = factories.synth_video(db, store, tmp_path, frames=T, name=name)
    factories.manual_queries(db, store, vid, [(0, 20.5 + 3 * i, 30.5) for i in range(tracks)])
    body = {"name": f"c-{name}", "video_ids": [vid], **spec}
    r = admin.post("/api/campaigns", json=body)
    assert r.status_code == 201, r.text
    return {**r.json(), "video_id": vid}


def browser(app: Any, address: str = "198.51.100.10") -> TestClient:
    return TestClient(app, client=(address, 50000))


def enter(c: TestClient, camp: dict[str, Any], **params: str) -> Any:
    token = camp["link"].rsplit("/c/", 1)[1]
    r = c.post(f"/api/phase1/enter/{token}", json={"params": params})
    if r.status_code == 200:
        c.headers["X-CSRF-Token"] = r.json()["csrf_token"]
    return r


def next_(c: TestClient, camp: dict[str, Any]) -> Any:
    return c.post(f"/api/phase1/campaigns/{camp['id']}/next")
