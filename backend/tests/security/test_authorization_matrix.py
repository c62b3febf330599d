"""The authorization matrix (issue 9, "Keep it closed"): every operation of the route table,
called as each of eight roles, answers the status written for it here, once, as data.

The roles: nobody signed in; a crowd worker of campaign A with a lease; another worker of
campaign A with a lease of their own; a worker who entered only campaign B; a refiner with a
refinement lease; another refiner with one of their own; an admin; an admin whose account was
disabled while signed in (their session cookie is still presented). A request names the
crowd worker's or the refiner's own things (their lease, their campaign, their video), so the
other roles' rows say what happens when someone tries another person's work.

The table is keyed by the route table's (method, path template): a route added without a row
fails ``test_every_route_has_a_row``; a row without a route fails it too. Rows run in table
order, on one world; rows that change state (submit, delete, log out) come after the rows that
need that state, and target things created for them.
"""

from __future__ import annotations

import io
import uuid
import zipfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.routing import APIRoute
from fastapi.testclient import TestClient
from starlette.routing import Route

from tests import factories
from tests.conftest import ADMIN_PASSWORD
from tests.refine.conftest import add_phase1
from tracklabel.api.deps import SESSION_COOKIE
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore
from tracklabel.synth import generate, write_synthetic

ROLES = (
    "anonymous",
    "worker",
    "other_worker",
    "foreign_worker",
    "refiner",
    "other_refiner",
    "admin",
    "disabled",
)
# Within a row, the roles run in this order: the ones refused first, so that a refused call
# that did change something would show in the allowed call after it.
RUN_ORDER = (
    "anonymous",
    "disabled",
    "foreign_worker",
    "other_worker",
    "other_refiner",
    "refiner",
    "worker",
    "admin",
)
STAFF_PASSWORD = "staff-password-1"
T = 9  # frames of the phase-1 videos: query at 0, segments of 4


# ---- who may call what: each rule is one line of the table --------------------------------


def rule(default: int, **by_role: int) -> dict[str, int]:
    assert set(by_role) <= set(ROLES), set(by_role) - set(ROLES)
    return {role: by_role.get(role, default) for role in ROLES}


def public(ok: int = 200) -> dict[str, int]:
    """Anyone, signed in or not (a disabled account's cookie is simply ignored)."""
    return rule(ok)


def signed_in(ok: int = 200) -> dict[str, int]:
    return rule(ok, anonymous=401, disabled=401)


def admin_only(ok: int = 200) -> dict[str, int]:
    return rule(403, anonymous=401, disabled=401, admin=ok)


def staff(ok: int = 200) -> dict[str, int]:
    return rule(403, anonymous=401, disabled=401, admin=ok, refiner=ok, other_refiner=ok)


def workers_lease(ok: int = 200) -> dict[str, int]:
    """The crowd worker's own phase-1 lease: nobody else's, staff included."""
    return rule(403, anonymous=401, disabled=401, worker=ok)


def refiners_lease(ok: int = 200) -> dict[str, int]:
    """The refiner's own lease: not another refiner's, not an admin's, never a worker's."""
    return rule(403, anonymous=401, disabled=401, refiner=ok)


def workers_video(ok: int = 200) -> dict[str, int]:
    """The frames of campaign A's video: staff, and workers holding a lease on it."""
    return rule(ok, anonymous=401, disabled=401, foreign_worker=403)


# ---- the world the rows run in ------------------------------------------------------------


@dataclass
class World:
    app: FastAPI
    ids: dict[str, Any]
    # role -> (session cookie, CSRF token); anonymous has none
    creds: dict[str, tuple[str, str]] = field(default_factory=dict)
    client: TestClient | None = None

    def call(self, role: str, method: str, path: str, **kw: Any) -> Any:
        assert self.client is not None
        self.client.cookies.clear()  # nothing a previous answer set carries over
        headers = dict(kw.pop("headers", {}))
        if role in self.creds:
            cookie, csrf = self.creds[role]
            headers["Cookie"] = f"{SESSION_COOKIE}={cookie}"
            headers["X-CSRF-Token"] = csrf
        r = self.client.request(method, path, headers=headers, **kw)
        self.client.cookies.clear()
        return r


def _session_of(r: Any) -> tuple[str, str]:
    assert r.status_code == 200, r.text
    return r.cookies[SESSION_COOKIE], r.json()["csrf_token"]


def _frames_zip(n: int, w: int = 64, h: int = 48) -> bytes:
    buf = io.BytesIO()
    rng = np.random.default_rng(3)
    with zipfile.ZipFile(buf, "w") as z:
        for t in range(n):
            img = rng.integers(0, 255, (h, w, 3), dtype=np.uint8)
            z.writestr(f"{t}.jpg", cv2.imencode(".jpg", img)[1].tobytes())
    return buf.getvalue()


def _masks_zip(n: int, w: int, h: int) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for t in range(n):
            mask = np.zeros((h, w), np.uint8)
            mask[10 + t : 60 + t, 20 + 2 * t : 90 + 2 * t] = 1
            z.writestr(f"{t}.png", cv2.imencode(".png", mask)[1].tobytes())
    return buf.getvalue()


def _gold_zip(tmp: Path) -> bytes:
    clip = generate(8, 6, 96, 64, num_objects=1, points_per_object=4, background_points=2)
    root = write_synthetic(clip, tmp / "gold-clip", name="gold-clip").root
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for p in sorted(root.rglob("*")):
            if p.is_file():
                z.write(p, f"{root.name}/{p.relative_to(root)}")
    return buf.getvalue()


def _staff_session(db: Database, client: TestClient, name: str, role: Role) -> tuple[str, str]:
    with db.session() as s:
        auth_service.create_user(s, username=name, password=STAFF_PASSWORD, role=role)
    r = client.post("/api/auth/login", json={"username": name, "password": STAFF_PASSWORD})
    client.cookies.clear()
    return _session_of(r)


def _campaign(admin: TestClient, video_ids: list[int], **kw: Any) -> dict[str, Any]:
    body = {"name": f"c-{uuid.uuid4().hex[:6]}", "video_ids": video_ids, **kw}
    r = admin.post("/api/campaigns", json=body)
    assert r.status_code == 201, r.text
    return r.json()  # type: ignore[no-any-return]


def _enter(client: TestClient, link: str, worker_id: str) -> tuple[str, str]:
    token = link.rsplit("/c/", 1)[1]
    r = client.post(
        f"/api/phase1/enter/{token}",
        json={"params": {"workerId": worker_id, "assignmentId": f"A-{worker_id}"}},
    )
    client.cookies.clear()
    return _session_of(r)


def build_world(
    app: FastAPI, db: Database, store: MediaStore, tmp: Path, admin_c: TestClient
) -> World:
    ids: dict[str, Any] = {}
    # Campaign A (the worker's) and B (the foreign worker's), each on a video of its own.
    va, _s, _p = factories.synth_video(db, store, tmp, frames=T, name="va", dataset="crowd")
    vb, _s, _p = factories.synth_video(db, store, tmp, frames=T, name="vb", dataset="crowd")
    factories.manual_queries(db, store, va, [(0, 50.5, 60.5), (0, 120.5, 90.5), (0, 30.5, 40.5)])
    factories.manual_queries(db, store, vb, [(0, 40.5, 50.5), (0, 100.5, 70.5)])
    ca = _campaign(admin_c, [va], segment_length=4)
    cb = _campaign(admin_c, [vb], segment_length=4)
    ids.update(video_a=va, video_b=vb, campaign_a=ca["id"], campaign_b=cb["id"])
    ids["campaign_token"] = ca["link"].rsplit("/c/", 1)[1]

    # Refinement: a video whose tracks have a phase-1 consensus, in a queue with assist.
    vr, _s, _p = factories.synth_video(db, store, tmp, frames=T, name="vr", dataset="refine")
    tracks = factories.manual_queries(
        db, store, vr, [(0, 50.5, 60.5), (0, 120.5, 90.5), (0, 200.5, 150.5), (0, 90.5, 30.5)]
    )
    revs = []
    for i, track in enumerate(tracks):
        xy = np.array([[50.5 + 10 * i + t, 60.5 + t] for t in range(T)], np.float64)
        revs.append(add_phase1(db, track, xy, np.ones(T, bool)))
    r = admin_c.post("/api/refine/queues", json={"name": "q", "assist_enabled": True})
    assert r.status_code == 201, r.text
    queue = r.json()["id"]
    r = admin_c.post(f"/api/refine/queues/{queue}/tracks", json={"video_ids": [vr]})
    assert r.status_code == 200, r.text
    ids.update(video_r=vr, queue=queue, dataset_r=_dataset_of(db, vr))

    # A video, query and dataset that rows may delete; the crowd dataset rows may rename.
    vx, _s, _p = factories.synth_video(db, store, tmp, frames=4, name="vx", dataset="spare")
    factories.manual_queries(db, store, vx, [(0, 20.5, 20.5)])
    ids.update(spare_video=vx, spare_dataset=_dataset_of(db, vx), crowd_dataset=_dataset_of(db, va))
    ids["spare_campaign"] = _campaign(admin_c, [vx])["id"]
    # Added after the campaigns: a query nobody labels, and a track a new campaign can take.
    [spare_track] = factories.manual_queries(db, store, vx, [(0, 30.5, 25.5)])
    ids["spare_query"] = _query_of(db, spare_track)
    factories.manual_queries(db, store, vb, [(0, 60.5, 60.5)])
    r = admin_c.post("/api/datasets", json={"name": "empty"})
    ids["empty_dataset"] = r.json()["id"]

    client = TestClient(app)
    world = World(app, ids, client=client)
    world.creds["admin"] = (admin_c.cookies[SESSION_COOKIE], admin_c.headers["X-CSRF-Token"])
    world.creds["refiner"] = _staff_session(db, client, "refiner-1", Role.refiner)
    world.creds["other_refiner"] = _staff_session(db, client, "refiner-2", Role.refiner)
    world.creds["disabled"] = _staff_session(db, client, "ex-admin", Role.admin)
    world.creds["worker"] = _enter(client, ca["link"], "W-ONE")
    world.creds["other_worker"] = _enter(client, ca["link"], "W-TWO")
    world.creds["foreign_worker"] = _enter(client, cb["link"], "W-THREE")

    for role, key, path in (
        ("worker", "worker_lease", f"/api/phase1/campaigns/{ca['id']}/next"),
        ("other_worker", "other_worker_lease", f"/api/phase1/campaigns/{ca['id']}/next"),
        ("foreign_worker", "foreign_lease", f"/api/phase1/campaigns/{cb['id']}/next"),
        ("refiner", "refiner_lease", f"/api/refine/queues/{queue}/next"),
        ("other_refiner", "other_refiner_lease", f"/api/refine/queues/{queue}/next"),
    ):
        r = world.call(role, "POST", path)
        assert r.status_code == 200, r.text
        ids[key] = r.json()["id"]
        if role == "worker":
            ids["worker_frames"] = r.json()["frames"]
        if role == "refiner":
            a = r.json()
            ids.update(refine_track=a["track_id"], refine_head=a["head_revision_id"])
            ids["refine_points"] = a["points"]
    # A track nobody refines, for the admin's review.
    leased = {ids["refine_track"]}
    r = world.call("other_refiner", "GET", f"/api/refine/assignments/{ids['other_refiner_lease']}")
    leased.add(r.json()["track_id"])
    free = [(t, rev) for t, rev in zip(tracks, revs, strict=True) if t not in leased]
    ids["review_track"], ids["review_revision"] = free[-1]

    # A worker with a personal link (for the worker-link sign-in row).
    r = admin_c.post("/api/workers", json={"display_name": "personal"})
    ids["worker_link_token"] = r.json()["link"].rsplit("/w/", 1)[1]
    spare = {"username": "spare", "password": "x" * 12, "role": "refiner"}
    r = admin_c.post("/api/users", json=spare)
    ids["spare_user"] = r.json()["id"]

    # The disabled account: signed in above, then disabled by the admin.
    disabled_id = _user_id(world, "disabled")
    r = admin_c.patch(f"/api/users/{disabled_id}", json={"is_active": False})
    assert r.status_code == 200, r.text
    ids["frames_zip"] = _frames_zip(5)
    ids["masks_zip"] = _masks_zip(4, 256, 192)
    ids["gold_zip"] = _gold_zip(tmp)
    return world


def _user_id(world: World, role: str) -> int:
    r = world.call(role, "GET", "/api/auth/me")
    assert r.status_code == 200, r.text
    return int(r.json()["user"]["id"])


def _dataset_of(db: Database, video_id: int) -> int:
    from tracklabel.media.models import Video

    with db.session() as s:
        v = s.get(Video, video_id)
        assert v is not None
        return v.dataset_id


def _query_of(db: Database, track_id: int) -> int:
    from tracklabel.tracks.models import Track

    with db.session() as s:
        t = s.get(Track, track_id)
        assert t is not None
        return t.query_id


# ---- the table ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Row:
    path: str  # the path to call: the template with the world's ids put in (str.format)
    expect: dict[str, int]
    json: Callable[[dict[str, Any], str], Any] | None = None  # (ids, role) -> body
    files: Callable[[dict[str, Any], str], Any] | None = None  # (ids, role) -> multipart files
    data: dict[str, str] | None = None
    # What a row's allowed call answered that later rows need: (ids, body) -> None.
    keep: Callable[[dict[str, Any], Any], None] | None = None


def _key() -> str:
    return uuid.uuid4().hex


def _answers(ids: dict[str, Any], _role: str) -> Any:
    frames = ids["worker_frames"]
    return {
        "answers": [
            {"idempotency_key": _key(), "frame": f, "visible": True, "x": 30.5, "y": 40.5}
            for f in frames
        ]
    }


def _revision(ids: dict[str, Any], _role: str) -> Any:
    # The phase-1 points, every frame but the query frame (fixed) moved by a pixel.
    points = [[x + (t > 0), y, v] for t, (x, y, v) in enumerate(ids["refine_points"])]
    return {
        "idempotency_key": _key(),
        "parent_id": ids["refine_head"],
        "editor_id": "ed",
        "points": points,
        "viewed": [[0, T - 1]],
    }


def _assist(_ids: dict[str, Any], _role: str) -> Any:
    return {
        "keyframes": [
            {"frame": 0, "x": 60.5, "y": 61.5, "visible": True},
            {"frame": T - 1, "x": 68.5, "y": 69.5, "visible": True},
        ],
        "start": 0,
        "end": T - 1,
    }


def _body(value: Any) -> Callable[[dict[str, Any], str], Any]:
    return lambda _ids, _role: value


def _unique(make: Callable[[str], Any]) -> Callable[[dict[str, Any], str], Any]:
    return lambda _ids, role: make(f"{role}-{uuid.uuid4().hex[:6]}")


def _upload(key: str, filename: str) -> Callable[[dict[str, Any], str], Any]:
    return lambda ids, _role: {"file": (filename, ids[key])}


TABLE: dict[str, Row] = {
    # -- always open
    "GET /healthz": Row("/healthz", public()),
    "GET /readyz": Row("/readyz", public()),
    "GET /api/openapi.json": Row("/api/openapi.json", public()),
    "GET /api/docs": Row("/api/docs", public()),
    "GET /docs/oauth2-redirect": Row("/docs/oauth2-redirect", public()),
    # The built frontend (none in the tests: 503 says how to build it).
    "GET /{path:path}": Row("/campaigns/1", public(503)),
    "POST /api/auth/login": Row(
        "/api/auth/login", public(), json=_body({"username": "admin", "password": ADMIN_PASSWORD})
    ),
    "POST /api/auth/worker-link": Row(
        "/api/auth/worker-link", public(), json=lambda ids, _r: {"token": ids["worker_link_token"]}
    ),
    "POST /api/phase1/enter/{token}": Row(
        "/api/phase1/enter/{campaign_token}",
        public(),
        json=lambda _ids, role: {"params": {"workerId": f"NEW-{role}", "assignmentId": role}},
    ),
    "GET /api/auth/me": Row("/api/auth/me", signed_in()),
    "GET /api/phase1/campaigns/resolve/{token}": Row(
        "/api/phase1/campaigns/resolve/{campaign_token}", signed_in()
    ),
    # -- phase 1: a worker works only in the campaigns they entered, only on their own lease
    "GET /api/videos/{video_id}/frames/{t}": Row("/api/videos/{video_a}/frames/1", workers_video()),
    "GET /api/videos/{video_id}/frame-access": Row(
        "/api/videos/{video_a}/frame-access", workers_video(204)
    ),
    "GET /api/videos/{video_id}/thumbnail": Row("/api/videos/{video_a}/thumbnail", workers_video()),
    "POST /api/phase1/campaigns/{campaign_id}/next": Row(
        "/api/phase1/campaigns/{campaign_a}/next",
        rule(403, anonymous=401, disabled=401, worker=200, other_worker=200),
    ),
    "GET /api/phase1/assignments/{lease_id}": Row(
        "/api/phase1/assignments/{worker_lease}", workers_lease()
    ),
    "POST /api/phase1/assignments/{lease_id}/heartbeat": Row(
        "/api/phase1/assignments/{worker_lease}/heartbeat", workers_lease()
    ),
    "POST /api/phase1/assignments/{lease_id}/answers": Row(
        "/api/phase1/assignments/{worker_lease}/answers", workers_lease(), json=_answers
    ),
    "POST /api/phase1/assignments/{lease_id}/submit": Row(
        "/api/phase1/assignments/{worker_lease}/submit", workers_lease()
    ),
    # -- refinement: staff; a lease only its refiner's
    "GET /api/refine/home": Row("/api/refine/home", staff()),
    "POST /api/refine/queues/{queue_id}/next": Row("/api/refine/queues/{queue}/next", staff()),
    "GET /api/refine/assignments/{lease_id}": Row(
        "/api/refine/assignments/{refiner_lease}", refiners_lease()
    ),
    "POST /api/refine/assignments/{lease_id}/heartbeat": Row(
        "/api/refine/assignments/{refiner_lease}/heartbeat",
        refiners_lease(),
        json=_body({"viewed": [[0, T - 1]]}),
    ),
    "POST /api/refine/assignments/{lease_id}/assist": Row(
        "/api/refine/assignments/{refiner_lease}/assist", refiners_lease(), json=_assist
    ),
    "POST /api/refine/assignments/{lease_id}/revisions": Row(
        "/api/refine/assignments/{refiner_lease}/revisions",
        refiners_lease(201),
        json=_revision,
        keep=lambda ids, body: ids.update(refine_saved=body["revision_id"]),
    ),
    "POST /api/refine/assignments/{lease_id}/submit": Row(
        "/api/refine/assignments/{refiner_lease}/submit",
        refiners_lease(),
        json=lambda ids, _r: {"revision_id": ids["refine_saved"], "viewed": [[0, T - 1]]},
    ),
    "GET /api/refine/queues": Row("/api/refine/queues", admin_only()),
    "POST /api/refine/queues": Row(
        "/api/refine/queues", admin_only(201), json=_unique(lambda n: {"name": n})
    ),
    "GET /api/refine/queues/{queue_id}": Row("/api/refine/queues/{queue}", admin_only()),
    "PATCH /api/refine/queues/{queue_id}": Row(
        "/api/refine/queues/{queue}", admin_only(), json=_body({"assist_enabled": True})
    ),
    "POST /api/refine/queues/{queue_id}/tracks": Row(
        "/api/refine/queues/{queue}/tracks",
        admin_only(),
        json=lambda ids, _r: {"video_ids": [ids["video_r"]]},
    ),
    "PUT /api/videos/{video_id}/challenging": Row(
        "/api/videos/{video_a}/challenging", admin_only(), json=_body({"challenging": True})
    ),
    "GET /api/videos/{video_id}/review": Row("/api/videos/{video_r}/review", admin_only()),
    "GET /api/tracks/{track_id}/history": Row("/api/tracks/{refine_track}/history", admin_only()),
    "GET /api/tracks/{track_id}/revisions/{revision_id}": Row(
        "/api/tracks/{review_track}/revisions/{review_revision}", admin_only()
    ),
    "GET /api/tracks/{track_id}/compare": Row(
        "/api/tracks/{review_track}/compare?a={review_revision}&b={review_revision}",
        admin_only(),
    ),
    "POST /api/tracks/{track_id}/review": Row(
        "/api/tracks/{review_track}/review",
        admin_only(),
        json=lambda ids, _r: {"action": "accept", "revision_id": ids["review_revision"]},
    ),
    "GET /api/tracks/{track_id}/revisions": Row(
        "/api/tracks/{review_track}/revisions", admin_only()
    ),
    # -- datasets, videos, masks, queries, tracks: admins only (what they show of a video would
    # tell a refiner which videos are gold)
    "GET /api/datasets": Row("/api/datasets", admin_only()),
    "POST /api/datasets": Row(
        "/api/datasets", admin_only(201), json=_unique(lambda n: {"name": n})
    ),
    "GET /api/datasets/{dataset_id}": Row("/api/datasets/{crowd_dataset}", admin_only()),
    "PATCH /api/datasets/{dataset_id}": Row(
        "/api/datasets/{crowd_dataset}", admin_only(), json=_unique(lambda n: {"name": n})
    ),
    "GET /api/datasets/{dataset_id}/videos": Row(
        "/api/datasets/{crowd_dataset}/videos", admin_only()
    ),
    "POST /api/datasets/{dataset_id}/videos": Row(
        "/api/datasets/{empty_dataset}/videos",
        admin_only(201),
        files=_upload("frames_zip", "clip.zip"),
    ),
    "GET /api/videos/{video_id}": Row("/api/videos/{video_a}", admin_only()),
    "PATCH /api/videos/{video_id}": Row(
        "/api/videos/{video_a}", admin_only(), json=_unique(lambda n: {"name": n})
    ),
    "POST /api/videos/{video_id}/masks": Row(
        "/api/videos/{spare_video}/masks", admin_only(), files=_upload("masks_zip", "masks.zip")
    ),
    "GET /api/videos/{video_id}/objects": Row("/api/videos/{spare_video}/objects", admin_only()),
    "GET /api/videos/{video_id}/masks/{t}": Row("/api/videos/{spare_video}/masks/0", admin_only()),
    "GET /api/videos/{video_id}/queries": Row("/api/videos/{video_a}/queries", admin_only()),
    "POST /api/videos/{video_id}/queries": Row(
        "/api/videos/{spare_video}/queries",
        admin_only(201),
        json=_body({"frame": 0, "x": 40.5, "y": 30.5}),
    ),
    "POST /api/videos/{video_id}/sampling": Row(
        "/api/videos/{spare_video}/sampling", admin_only(), json=_body({"seed": 1})
    ),
    "POST /api/videos/{video_id}/sampling/boxes": Row(
        "/api/videos/{spare_video}/sampling/boxes",
        admin_only(),
        json=_body({"n": 3, "frame_boxes": [{"frame": 0, "foreground": [[10, 10, 90, 70]]}]}),
    ),
    "PATCH /api/queries/{query_id}": Row(
        "/api/queries/{spare_query}", admin_only(), json=_body({"x": 21.5})
    ),
    "GET /api/videos/{video_id}/tracks": Row("/api/videos/{video_a}/tracks", admin_only()),
    "GET /api/datasets/{dataset_id}/export": Row("/api/datasets/{dataset_r}/export", admin_only()),
    "GET /api/datasets/{dataset_id}/stats": Row("/api/datasets/{dataset_r}/stats", admin_only()),
    # -- campaigns, workers, accounts, gold, quality: admins only
    "GET /api/campaigns": Row("/api/campaigns", admin_only()),
    "POST /api/campaigns": Row(
        "/api/campaigns",
        admin_only(201),
        json=lambda ids, role: {"name": f"new-{role}", "video_ids": [ids["video_b"]]},
    ),
    "GET /api/campaigns/{campaign_id}": Row("/api/campaigns/{campaign_a}", admin_only()),
    "PATCH /api/campaigns/{campaign_id}": Row(
        "/api/campaigns/{spare_campaign}", admin_only(), json=_body({"status": "paused"})
    ),
    "GET /api/campaigns/{campaign_id}/progress": Row(
        "/api/campaigns/{campaign_a}/progress", admin_only()
    ),
    "GET /api/campaigns/{campaign_id}/workers.csv": Row(
        "/api/campaigns/{campaign_a}/workers.csv", admin_only()
    ),
    "GET /api/campaigns/{campaign_id}/payments.csv": Row(
        "/api/campaigns/{campaign_a}/payments.csv", admin_only()
    ),
    "POST /api/campaigns/{campaign_id}/workers": Row(
        "/api/campaigns/{campaign_a}/workers",
        admin_only(201),
        json=_body({"display_name": "personal-2"}),
    ),
    "GET /api/campaigns/{campaign_id}/answers": Row(
        "/api/campaigns/{campaign_a}/answers", admin_only()
    ),
    "GET /api/workers": Row("/api/workers", admin_only()),
    "POST /api/workers": Row("/api/workers", admin_only(201), json=_body({"display_name": "w"})),
    "GET /api/users": Row("/api/users", admin_only()),
    "POST /api/users": Row(
        "/api/users",
        admin_only(201),
        json=_unique(lambda n: {"username": n, "password": "p" * 12, "role": "refiner"}),
    ),
    "PATCH /api/users/{user_id}": Row(
        "/api/users/{spare_user}", admin_only(), json=_body({"display_name": "renamed"})
    ),
    "GET /api/gold/videos": Row("/api/gold/videos", admin_only()),
    "POST /api/gold/import": Row(
        "/api/gold/import",
        admin_only(201),
        files=_upload("gold_zip", "gold-clip.zip"),
        data={"dataset": "gold"},
        keep=lambda ids, body: ids.update(gold_video=body["videos"][0]["id"]),
    ),
    # Screening the spare refiner account (made the usual way, never refined) on that gold.
    "POST /api/screenings": Row(
        "/api/screenings",
        admin_only(201),
        json=lambda ids, _r: {
            "candidate_id": ids["spare_user"],
            "gold_video_ids": [ids["gold_video"]],
        },
        keep=lambda ids, body: ids.update(screening=body["id"]),
    ),
    "GET /api/screenings": Row("/api/screenings", admin_only()),
    "GET /api/screenings/{screening_id}": Row("/api/screenings/{screening}", admin_only()),
    "POST /api/screenings/{screening_id}/decision": Row(
        "/api/screenings/{screening}/decision", admin_only(), json=_body({"action": "reject"})
    ),
    "GET /api/quality/campaigns/{campaign_id}": Row(
        "/api/quality/campaigns/{campaign_a}", admin_only()
    ),
    "GET /api/quality/datasets/{dataset_id}": Row(
        "/api/quality/datasets/{crowd_dataset}", admin_only()
    ),
    "GET /api/quality/campaigns/{campaign_id}/plots/{plot}.svg": Row(
        "/api/quality/campaigns/{campaign_a}/plots/histogram.svg", admin_only()
    ),
    "GET /api/quality/datasets/{dataset_id}/plots/{plot}.svg": Row(
        "/api/quality/datasets/{crowd_dataset}/plots/histogram.svg", admin_only()
    ),
    # -- deletions, on things made for them, then signing out
    "DELETE /api/queries/{query_id}": Row("/api/queries/{spare_query}", admin_only(204)),
    "DELETE /api/campaigns/{campaign_id}": Row(
        "/api/campaigns/{spare_campaign}?force=true", admin_only(204)
    ),
    "DELETE /api/videos/{video_id}": Row("/api/videos/{spare_video}?force=true", admin_only(204)),
    "DELETE /api/datasets/{dataset_id}": Row(
        "/api/datasets/{spare_dataset}?force=true", admin_only(204)
    ),
    "POST /api/auth/logout": Row("/api/auth/logout", signed_in(204)),
}


# Calls that answer otherwise on main today, each a hole that a change under way closes. The
# test checks that each is still open, so an entry cannot outlive its fix (then delete it).
OPEN_HOLES: set[tuple[str, str]] = set()


def route_table(app: FastAPI) -> set[str]:
    """'METHOD /template' of every route the app answers (hidden ones and the frontend's
    catch-all included), from the router itself rather than the OpenAPI."""
    found: set[str] = set()

    def walk(routes: list[Any], prefix: str) -> None:
        for route in routes:
            if isinstance(route, APIRoute | Route):
                for method in route.methods or ():
                    if method != "HEAD":
                        found.add(f"{method} {prefix}{route.path}")
            elif hasattr(route, "original_router"):  # an included router (FastAPI >= 0.16x)
                walk(route.original_router.routes, prefix + route.include_context.prefix)
            elif hasattr(route, "routes"):
                walk(route.routes, prefix + getattr(route, "path", ""))

    walk(app.routes, "")
    return found


@pytest.fixture
def world(
    app: FastAPI, db: Database, store: MediaStore, admin_client: TestClient, tmp_path: Path
) -> Iterator[World]:
    w = build_world(app, db, store, tmp_path, admin_client)
    yield w
    assert w.client is not None
    w.client.close()


def test_every_route_has_a_row(app: FastAPI) -> None:
    routes = route_table(app)
    assert len(routes) >= 75
    missing = sorted(routes - set(TABLE))
    assert not missing, f"routes without a row in the authorization matrix: {missing}"
    assert not set(TABLE) - routes, f"rows without a route: {sorted(set(TABLE) - routes)}"


def test_authorization_matrix(world: World) -> None:
    wrong: list[str] = []
    calls = 0
    for key, row in TABLE.items():
        method = key.split(" ", 1)[0]
        path = row.path.format(**world.ids)
        for role in RUN_ORDER:
            kw: dict[str, Any] = {}
            if row.json is not None:
                kw["json"] = row.json(world.ids, role)
            if row.files is not None:
                kw["files"] = row.files(world.ids, role)
                kw["data"] = row.data or {}
            r = world.call(role, method, path, **kw)
            calls += 1
            if (key, role) in OPEN_HOLES:
                if r.status_code == row.expect[role]:
                    wrong.append(f"{key} as {role}: closed now, delete it from OPEN_HOLES")
                continue
            if r.status_code != row.expect[role]:
                wrong.append(
                    f"{key} as {role}: {r.status_code}, expected {row.expect[role]}: {r.text[:160]}"
                )
            elif r.status_code >= 400:
                body = r.json()
                assert body.get("detail"), f"{key} as {role}: an error without a detail"
            elif row.keep is not None:
                row.keep(world.ids, r.json())
    assert calls == len(TABLE) * len(ROLES)
    assert not wrong, f"{len(wrong)} of {calls} calls answered otherwise:\n" + "\n".join(wrong)
