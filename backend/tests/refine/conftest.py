"""Refinement fixtures: a synthetic video whose tracks have a phase-1 revision, refiners."""

from __future__ import annotations

import json
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

from tests import factories
from tests.conftest import REFINER_PASSWORD, login
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore
from tracklabel.synth import SynthVideo
from tracklabel.tracks.models import Track, TrackRevision
from tracklabel.tracks.points import encode_points

T = 10
W, H = 256, 192


@dataclass
class Refinable:
    video_id: int
    dataset_id: int
    track_ids: list[int]
    phase1_ids: list[int]
    synth: SynthVideo
    # The phase-1 points of each track: float32 [T, 3].
    phase1: list[np.ndarray]


def add_phase1(db: Database, track_id: int, xy: np.ndarray, visible: np.ndarray) -> int:
    """A phase-1 consensus revision, as phase1.revisions.consolidate_track writes it."""
    with db.session() as s:
        track = s.get(Track, track_id)
        assert track is not None
        rev = TrackRevision(
            track_id=track_id,
            phase=1,
            num_frames=len(visible),
            points=encode_points(xy, visible),
            meta={
                "source": "phase1-consensus",
                "spread_px": [1.0 * t for t in range(len(visible))],
                "n_visible": [int(v) for v in visible],
                "n_hidden": [int(not v) for v in visible],
            },
        )
        s.add(rev)
        s.flush()
        track.head_revision_id = rev.id
        track.status = "phase1"
        return rev.id


@pytest.fixture
def refinable(db: Database, store: MediaStore, tmp_path: Path) -> Refinable:
    vid, synth, _paths = factories.synth_video(db, store, tmp_path, frames=T, width=W, height=H)
    queries = [(0, 50.5, 60.5), (0, 120.5, 90.5), (4, 200.5, 150.5)]
    tracks = factories.manual_queries(db, store, vid, queries)
    phase1_ids, pts = [], []
    for track_id, (qf, qx, qy) in zip(tracks, queries, strict=True):
        xy = np.array([[qx + t - qf, qy + 0.5 * (t - qf)] for t in range(T)], np.float64)
        visible = np.array([t % 4 != 3 or t == qf for t in range(T)])
        phase1_ids.append(add_phase1(db, track_id, xy, visible))
        out = np.empty((T, 3), np.float32)
        out[:, :2], out[:, 2] = xy, visible
        pts.append(out)
    from tracklabel.media.models import Video

    with db.session() as s:
        v = s.get(Video, vid)
        assert v is not None
        ds_id = v.dataset_id
    return Refinable(vid, ds_id, tracks, phase1_ids, synth, pts)


@pytest.fixture
def make_refiner(db: Database, app) -> Callable[[str], TestClient]:  # type: ignore[no-untyped-def]
    """A logged-in refiner client (a new account per name)."""

    def make(name: str) -> TestClient:
        with db.session() as s:
            auth_service.create_user(s, username=name, password=REFINER_PASSWORD, role=Role.refiner)
        c = TestClient(app)
        login(c, name, REFINER_PASSWORD)
        return c

    return make


def make_queue(admin: TestClient, **kw) -> dict:  # type: ignore[no-untyped-def, type-arg]
    r = admin.post("/api/refine/queues", json={"name": f"q-{uuid.uuid4().hex[:6]}", **kw})
    assert r.status_code == 201, r.text
    return r.json()  # type: ignore[no-any-return]


def queued(admin: TestClient, refinable: Refinable, **kw) -> dict:  # type: ignore[no-untyped-def, type-arg]
    q = make_queue(admin, **kw)
    r = admin.post(f"/api/refine/queues/{q['id']}/tracks", json={"video_ids": [refinable.video_id]})
    assert r.status_code == 200 and r.json()["queued"] == len(refinable.track_ids), r.text
    return q


def points_of(assignment: dict) -> list[list[float | bool]]:  # type: ignore[type-arg]
    return [list(p) for p in assignment["points"]]


def save(
    c: TestClient,
    a: dict,
    points: list,
    parent: int,
    *,
    editor: str = "ed-1",
    key: str | None = None,
    viewed: list | None = None,
):  # type: ignore[no-untyped-def, type-arg]
    # json.dumps writes NaN and Infinity (as browsers never would, but a client might).
    return c.post(
        f"/api/refine/assignments/{a['id']}/revisions",
        headers={"Content-Type": "application/json"},
        content=json.dumps(
            {
                "idempotency_key": key or uuid.uuid4().hex,
                "parent_id": parent,
                "editor_id": editor,
                "points": points,
                "viewed": viewed or [],
                "edited_frames": [],
            }
        ),
    )
