"""Two app processes on one database and one media directory, with clients spread over both,
as behind the reverse proxy of docker-compose.yml: sessions, CSRF, entries, leases,
idempotency and consensus hold across processes. Nothing in one process (such as the SQLite
writers' in-process queue of tracklabel.db) can keep the other in line: only the database can.

Runs on the backend of the pass (Postgres in `make test-postgres`, SQLite in the other).
Races are provoked, not timed: requests that could conflict are released together from a
barrier, one to each process, and the test checks the outcome, never how long anything took.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import threading
import time
import uuid
from collections import Counter
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import httpx2 as httpx
import numpy as np
import pytest
from sqlalchemy import func, select, update

from tests import dbutil, factories
from tests.conftest import ADMIN_PASSWORD
from tests.servers import CLI, Server, nginx_binary, running_proxy, running_servers
from tracklabel import migrate
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role, User
from tracklabel.db import Database, utcnow
from tracklabel.media.models import Video
from tracklabel.media.service import frame_path
from tracklabel.media.storage import MediaStore
from tracklabel.tasks.models import Lease, Phase1Answer, Task
from tracklabel.tracks.models import TrackRevision
from tracklabel.tracks.points import decode_points

pytestmark = pytest.mark.db

SECRET = "two-processes-test-secret-0123456789abcdef"
FRAMES = 9  # query at frame 0: frames 1..8 to label, two segments of 4


@dataclass
class Deployment:
    url: str
    db: Database
    store: MediaStore
    tmp: Path
    servers: list[Server]
    video_id: int
    upgrades: list[subprocess.CompletedProcess[str]]
    request_ids: dict[str, int] = field(default_factory=dict)  # id -> status, as answered
    lock: threading.Lock = field(default_factory=threading.Lock)


@pytest.fixture(scope="module")
def deployment(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Deployment]:
    tmp = tmp_path_factory.mktemp("two-processes")
    with dbutil.fresh_database(tmp) as url:
        env = {
            "TRACKLABEL_ENV": "test",
            "TRACKLABEL_SECRET_KEY": SECRET,
            "TRACKLABEL_DATABASE_URL": url,
            "TRACKLABEL_VAR_DIR": str(tmp / "var"),
            "TRACKLABEL_FRONTEND_DIST": str(tmp / "no-frontend"),
            # Every client here is 127.0.0.1: the per-address entry limit (phase1.entries)
            # would count all the test's workers as one client.
            "TRACKLABEL_ENTRIES_PER_ADDRESS": "100000",
        }
        # Two replicas starting at once both migrate the empty database.
        procs = [
            subprocess.Popen(
                [*CLI, "db", "upgrade"],
                env={**os.environ, **env},
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
            )
            for _ in range(2)
        ]
        upgrades = []
        for p in procs:
            out, err = p.communicate(timeout=120)
            upgrades.append(subprocess.CompletedProcess(p.args, p.returncode, out, err))
        if any(u.returncode for u in upgrades):
            migrate.upgrade(url)  # so that the other tests can still run
        db = Database(url)
        store = MediaStore(tmp / "var" / "media")
        store.root.mkdir(parents=True, exist_ok=True)
        vid, _v, _p = factories.synth_video(db, store, tmp, frames=FRAMES)
        with db.session() as s:
            auth_service.create_user(s, username="admin", password=ADMIN_PASSWORD, role=Role.admin)
        with running_servers(2, env, log_dir=tmp, ready_path="/readyz", timeout=60) as servers:
            yield Deployment(url, db, store, tmp, servers, vid, upgrades)
        db.dispose()


class Browser:
    """One person's browser: their session cookie and CSRF token, sent to either process."""

    def __init__(self, dep: Deployment) -> None:
        self.dep = dep
        self.http = httpx.Client(timeout=60)
        self.cookie = ""
        self.csrf = ""

    def call(self, server: int, method: str, path: str, **kw: Any) -> httpx.Response:
        headers = {"X-CSRF-Token": self.csrf} if self.csrf else {}
        if self.cookie:
            headers["Cookie"] = f"tracklabel_session={self.cookie}"
        base = self.dep.servers[server % len(self.dep.servers)].base
        r = self.http.request(
            method, base + path, headers={**headers, **kw.pop("headers", {})}, **kw
        )
        if "tracklabel_session" in r.cookies:
            self.cookie = r.cookies["tracklabel_session"]
        assert "X-Request-ID" in r.headers, (r.status_code, r.headers, r.text[:500])
        with self.dep.lock:
            self.dep.request_ids[r.headers["X-Request-ID"]] = r.status_code
        return r

    def signed_in(self, r: httpx.Response) -> httpx.Response:
        assert r.status_code == 200, r.text
        self.csrf = r.json()["csrf_token"]
        return r


def admin(dep: Deployment, server: int = 0) -> Browser:
    b = Browser(dep)
    b.signed_in(
        b.call(
            server,
            "POST",
            "/api/auth/login",
            json={"username": "admin", "password": ADMIN_PASSWORD},
        )
    )
    return b


def new_campaign(dep: Deployment, tracks: int, **spec: Any) -> tuple[int, str]:
    """Fresh tracks on the test video, and a campaign over them made through process 1."""
    factories.manual_queries(
        dep.db, dep.store, dep.video_id, [(0, 20.5 + i, 30.5 + i) for i in range(tracks)]
    )
    r = admin(dep, 1).call(
        1,
        "POST",
        "/api/campaigns",
        json={"name": f"c-{uuid.uuid4().hex[:8]}", "video_ids": [dep.video_id], **spec},
    )
    assert r.status_code == 201, r.text
    return int(r.json()["id"]), r.json()["link"].rsplit("/c/", 1)[1]


def together(*calls: Callable[[], Any]) -> list[Any]:
    """Run the calls at the same moment, each in its own thread; their results in order."""
    barrier = threading.Barrier(len(calls))

    def run(call: Callable[[], Any]) -> Any:
        barrier.wait()
        return call()

    with ThreadPoolExecutor(len(calls)) as pool:
        return list(pool.map(run, calls))


def enter(
    b: Browser, server: int, token: str, worker_id: str, assignment_id: str | None = None
) -> httpx.Response:
    params = {"workerId": worker_id}
    if assignment_id is not None:
        params["assignmentId"] = assignment_id
    return b.call(server, "POST", f"/api/phase1/enter/{token}", json={"params": params})


def test_replicas_that_start_together_both_migrate(deployment: Deployment) -> None:
    for u in deployment.upgrades:
        assert u.returncode == 0, u.stderr[-2000:]
    assert migrate.current_heads(deployment.url) == migrate.head_revisions()


def test_a_session_made_on_one_process_works_on_the_other(deployment: Deployment) -> None:
    b = admin(deployment, 0)
    me = b.call(1, "GET", "/api/auth/me")
    assert me.status_code == 200 and me.json()["user"]["username"] == "admin"
    assert me.json()["csrf_token"] == b.csrf
    # CSRF: the token issued by process 0 is the one process 1 asks for, and only that one
    body = {"name": f"d-{uuid.uuid4().hex[:6]}"}
    assert (
        b.call(1, "POST", "/api/datasets", json=body, headers={"X-CSRF-Token": ""}).status_code
        == 403
    )
    assert (
        b.call(
            1, "POST", "/api/datasets", json=body, headers={"X-CSRF-Token": "x" * 32}
        ).status_code
        == 403
    )
    assert b.call(1, "POST", "/api/datasets", json=body).status_code == 201
    # logging out on one process ends the session on both
    assert b.call(1, "POST", "/api/auth/logout").status_code == 204
    assert b.call(0, "GET", "/api/auth/me").status_code == 401
    assert b.call(1, "GET", "/api/auth/me").status_code == 401


def test_failed_sign_ins_count_across_processes(deployment: Deployment) -> None:
    """The sign-in throttle (auth.throttle) keeps its count in the database: 5 wrong passwords
    spread over both processes lock the account on both, the right password included."""
    with deployment.db.session() as s:
        auth_service.create_user(
            s, username="guessed", password="guessed-password-1", role=Role.refiner
        )
    b = Browser(deployment)
    wrong = [
        b.call(i, "POST", "/api/auth/login", json={"username": "guessed", "password": f"no-{i}"})
        for i in range(5)
    ]
    assert [r.status_code for r in wrong] == [401] * 5
    for server in (0, 1):
        r = b.call(
            server,
            "POST",
            "/api/auth/login",
            json={"username": "guessed", "password": "guessed-password-1"},
        )
        assert r.status_code == 429 and int(r.headers["Retry-After"]) > 0, r.text


def test_the_same_worker_arriving_on_both_processes_at_once_is_one_person(
    deployment: Deployment,
) -> None:
    """Two tabs opening the platform's link at once (no cookie yet, the same worker and
    assignment id) make one identity; two browsers with the same worker id but without that
    assignment id are two (phase1.entries), never one person's work in another's hands."""
    _cid, token = new_campaign(deployment, tracks=1)
    for i in range(12):
        a, b = Browser(deployment), Browser(deployment)
        ra, rb = together(
            partial(enter, a, 0, token, f"both-{i}", f"A-{i}"),
            partial(enter, b, 1, token, f"both-{i}", f"A-{i}"),
        )
        assert (ra.status_code, rb.status_code) == (200, 200), (ra.text, rb.text)
        assert ra.json()["user"]["id"] == rb.json()["user"]["id"]
    with deployment.db.session() as s:
        n = s.scalar(select(func.count(User.id)).where(User.external_id.like("both-%")))
    assert n == 12
    for i in range(6):
        a, b = Browser(deployment), Browser(deployment)
        ra, rb = together(
            partial(enter, a, 0, token, f"two-{i}"), partial(enter, b, 1, token, f"two-{i}")
        )
        assert (ra.status_code, rb.status_code) == (200, 200), (ra.text, rb.text)
        assert ra.json()["user"]["id"] != rb.json()["user"]["id"]


def test_claims_from_both_processes_never_overfill_a_segment(deployment: Deployment) -> None:
    cid, token = new_campaign(deployment, tracks=3, segment_length=4, redundancy=2)
    workers = [Browser(deployment) for _ in range(16)]
    for i, w in enumerate(workers):
        w.signed_in(enter(w, i, token, f"claim-{i}"))
    # every worker asks twice at once, once on each process (two tabs behind the proxy)
    calls = [
        (lambda w=w, s=s: w.call(s, "POST", f"/api/phase1/campaigns/{cid}/next"))
        for w in workers
        for s in (0, 1)
    ]
    results = together(*calls)
    for r0, r1 in zip(results[::2], results[1::2], strict=True):
        assert r0.status_code == r1.status_code, (r0.text, r1.text)
        if r0.status_code == 200:
            assert r0.json()["id"] == r1.json()["id"], "one person got two leases at once"
        else:
            assert r0.status_code == 204
    with deployment.db.session() as s:
        rows = s.execute(
            select(Lease.task_id, Lease.user_id).join(Task).where(Task.campaign_id == cid)
        ).all()
    per_task = Counter(t for t, _u in rows)
    # 3 tracks x 2 segments x 2 slots = 12 places for 16 workers: all filled, none twice
    assert len(per_task) == 6 and set(per_task.values()) == {2}
    assert len({u for _t, u in rows}) == 12
    assert sum(r.status_code == 200 for r in results[::2]) == 12


def test_a_lapsed_lease_is_revived_or_reassigned_never_both(deployment: Deployment) -> None:
    for round_ in range(4):
        cid, token = new_campaign(deployment, tracks=1, redundancy=1)
        first, second = Browser(deployment), Browser(deployment)
        first.signed_in(enter(first, 0, token, f"lapse-a-{round_}"))
        second.signed_in(enter(second, 1, token, f"lapse-b-{round_}"))
        lease = first.call(0, "POST", f"/api/phase1/campaigns/{cid}/next").json()
        with deployment.db.session() as s:
            s.execute(
                update(Lease)
                .where(Lease.id == lease["id"])
                .values(expires_at=utcnow().replace(year=2000))
            )
        beat, claim = together(
            partial(first.call, 0, "POST", f"/api/phase1/assignments/{lease['id']}/heartbeat"),
            partial(second.call, 1, "POST", f"/api/phase1/campaigns/{cid}/next"),
        )
        assert (beat.status_code, claim.status_code) in ((200, 204), (409, 200)), (
            beat.text,
            claim.text,
        )
        with deployment.db.session() as s:
            live = s.scalar(
                select(func.count(Lease.id))
                .join(Task)
                .where(Task.campaign_id == cid, Lease.expires_at > utcnow())
            )
        assert live == 1


def _answers(frames: list[int], worker: int) -> list[dict[str, Any]]:
    """Worker 0 clicks at x = 40 + f, worker 1 two pixels to the right; both call every
    frame divisible by 4 hidden. Consensus: x = 41 + f, hidden on those frames."""
    out = []
    for f in frames:
        visible = f % 4 != 0
        out.append(
            {
                "idempotency_key": uuid.uuid4().hex,
                "frame": f,
                "visible": visible,
                "x": 40.0 + f + 2 * worker if visible else None,
                "y": 50.0 if visible else None,
                "duration_ms": 900,
            }
        )
    return out


def test_answers_and_consensus_hold_across_processes(deployment: Deployment) -> None:
    tracks = 4
    cid, token = new_campaign(deployment, tracks=tracks, segment_length=4, redundancy=2)
    workers = [Browser(deployment) for _ in range(2 * tracks * 2)]
    for i, w in enumerate(workers):
        w.signed_in(enter(w, i, token, f"label-{i}"))
    leases = together(
        *[
            (lambda w=w, i=i: w.call(i + 1, "POST", f"/api/phase1/campaigns/{cid}/next"))
            for i, w in enumerate(workers)
        ]
    )
    assert all(r.status_code == 200 for r in leases)
    by_task: dict[int, list[int]] = {}
    for i, r in enumerate(leases):
        by_task.setdefault(r.json()["task_id"], []).append(i)
    assert sorted(len(v) for v in by_task.values()) == [2] * (2 * tracks)
    sent: list[str] = []

    def label(i: int) -> None:
        a = leases[i].json()
        rank = by_task[a["task_id"]].index(i)  # which of the task's two workers
        items = _answers(a["frames"], rank)
        sent.extend(x["idempotency_key"] for x in items)
        path = f"/api/phase1/assignments/{a['id']}/answers"
        for n, item in enumerate(items):
            # one answer per request, alternating processes; every other one is also sent to
            # both processes at once (a retry racing the original)
            if n % 2:
                r0, r1 = together(
                    partial(workers[i].call, 0, "POST", path, json={"answers": [item]}),
                    partial(workers[i].call, 1, "POST", path, json={"answers": [item]}),
                )
                assert (r0.status_code, r1.status_code) == (200, 200), (r0.text, r1.text)
                assert r0.json()["saved"] == r1.json()["saved"]
            else:
                r = workers[i].call(i + n, "POST", path, json={"answers": [item]})
                assert r.status_code == 200, r.text

    with ThreadPoolExecutor(8) as pool:
        list(pool.map(label, range(len(workers))))
    # Every segment's two workers, and all segments of a track, submit at the same moment,
    # on alternating processes: whoever is last must see the others and write the consensus.
    submits = together(
        *[
            (
                lambda i=i: workers[i].call(
                    i, "POST", f"/api/phase1/assignments/{leases[i].json()['id']}/submit"
                )
            )
            for i in range(len(workers))
        ]
    )
    assert all(r.status_code == 200 for r in submits), [
        r.text for r in submits if r.status_code != 200
    ]
    assert sum(r.json()["consolidated"] for r in submits) == tracks
    with deployment.db.session() as s:
        stored = Counter(
            s.scalars(
                select(Phase1Answer.idempotency_key).where(Phase1Answer.idempotency_key.in_(sent))
            )
        )
        track_ids = {
            t for (t,) in s.execute(select(Task.track_id).where(Task.campaign_id == cid)).all()
        }
        revisions = list(
            s.scalars(
                select(TrackRevision).where(
                    TrackRevision.track_id.in_(track_ids), TrackRevision.phase == 1
                )
            )
        )
    assert len(sent) == len(set(sent)) == 2 * tracks * (FRAMES - 1)
    assert set(stored) == set(sent) and set(stored.values()) == {1}, (
        "an answer stored twice or lost"
    )
    assert sorted(r.track_id for r in revisions) == sorted(track_ids), "one consensus per track"
    for rev in revisions:
        points = decode_points(rev.points, FRAMES)
        for f in range(1, FRAMES):
            if f % 4:
                assert points[f, 2] == 1 and points[f, 0] == pytest.approx(41.0 + f), (f, points[f])
                assert points[f, 1] == pytest.approx(50.0)
            else:
                assert points[f, 2] == 0
        assert len(rev.meta["workers"]) == 4  # two per segment


def test_every_request_is_logged_once_as_json_by_the_process_that_served_it(
    deployment: Deployment,
) -> None:
    b = admin(deployment, 0)
    for s in range(4):
        b.call(s, "GET", "/api/auth/me")
    expected = dict(deployment.request_ids)
    seen: dict[str, list[int]] = {}
    deadline = time.monotonic() + 30  # the log lines are written by a thread of their own
    while time.monotonic() < deadline:
        seen = {}
        for n, server in enumerate(deployment.servers):
            for line in server.log_lines():
                row = json.loads(line)  # every line is JSON, uvicorn's own too
                assert {"ts", "level", "logger", "msg"} <= set(row)
                if row["msg"] == "http.request":
                    seen.setdefault(row["request_id"], []).append(n)
                    if row["request_id"] in expected:
                        assert row["status"] == expected[row["request_id"]]
        if set(expected) <= set(seen):
            break
        time.sleep(0.2)
    missing = set(expected) - set(seen)
    assert not missing, f"{len(missing)} of {len(expected)} requests not logged"
    assert all(len(v) == 1 for k, v in seen.items() if k in expected)
    served = Counter(seen[k][0] for k in expected)
    assert served[0] > 20 and served[1] > 20  # both processes took a good share
    assert np.all(np.array(list(expected.values())) < 500), "a 500 in the run"


def test_behind_the_proxy_of_docker_compose(deployment: Deployment, tmp_path: Path) -> None:
    if nginx_binary() is None:
        pytest.skip("nginx is not installed here: deploy/nginx.conf is not exercised")
    cid, token = new_campaign(deployment, tracks=1)
    with running_proxy(
        [s.port for s in deployment.servers], deployment.store.root, tmp_path
    ) as proxy:
        dep = Deployment(
            deployment.url,
            deployment.db,
            deployment.store,
            deployment.tmp,
            [proxy],
            deployment.video_id,
            [],
        )
        b = admin(dep)  # logs in through the proxy: the cookie and CSRF token pass through
        for _ in range(12):
            assert b.call(0, "GET", "/api/auth/me").status_code == 200
        created = b.call(0, "POST", "/api/datasets", json={"name": f"p-{uuid.uuid4().hex[:6]}"})
        assert created.status_code == 201, created.text
        # the id nginx made for a request is the one the app answered with and logged
        rid = created.headers["X-Request-ID"]
        assert re.fullmatch(r"[0-9a-f]{32}", rid)
        deadline = time.monotonic() + 30
        while not any(rid in line for s in deployment.servers for line in s.log_lines()):
            assert time.monotonic() < deadline, "the proxied request was not logged by the app"
            time.sleep(0.2)

        # Frames come from nginx itself once the app has said who may see them.
        w = Browser(dep)
        w.signed_in(enter(w, 0, token, "proxy-frames"))
        assert w.call(0, "POST", f"/api/phase1/campaigns/{cid}/next").status_code == 200
        with deployment.db.session() as s:
            video = s.get(Video, deployment.video_id)
            assert video is not None
            files = [frame_path(deployment.store, video, t) for t in range(FRAMES)]
        for t in [*range(FRAMES), 0, 1]:
            r = w.call(0, "GET", f"/api/videos/{deployment.video_id}/frames/{t}")
            assert r.status_code == 200 and r.content == files[t].read_bytes()
            assert r.headers["Content-Type"] == "image/jpeg"
            assert "server-timing" not in r.headers  # not the app's answer
            assert "immutable" in r.headers["Cache-Control"]
        # refusals and mistakes are the app's own JSON errors, and none is cached
        frame = f"/api/videos/{deployment.video_id}/frames"
        outsider = Browser(dep)
        outsider.signed_in(enter(outsider, 0, token, "proxy-outsider"))
        for who, path, status, error in (
            (Browser(dep), f"{frame}/0", 401, "not_authenticated"),
            (outsider, f"{frame}/0", 403, "forbidden"),
            (w, f"{frame}/{FRAMES}", 404, "frame_out_of_range"),
            (w, "/api/videos/999999/frames/0", 404, "not_found"),
            # ids past nginx's pattern go to the app, which answers them itself
            (w, "/api/videos/2147483647/frames/0", 404, "not_found"),
            (w, "/api/videos/999999999999/frames/0", 422, "invalid_request"),
            (w, f"{frame}/99999999999", 422, "invalid_request"),
        ):
            for _ in range(2):
                r = who.call(0, "GET", path)
                assert (r.status_code, r.json()["error"]) == (status, error), (path, r.text)
        # one app request opened the video for the worker: the other frames never reached it
        access = [
            line for s in deployment.servers for line in s.log_lines() if "frame-access" in line
        ]
        assert len([x for x in access if '"status":204' in x]) == 1, access
    # the proxy spread the requests over both replicas
    upstreams = Counter(
        json.loads(line)["upstream"] for line in (tmp_path / "access.log").read_text().splitlines()
    )
    assert {f"127.0.0.1:{s.port}" for s in deployment.servers} <= set(upstreams), upstreams
