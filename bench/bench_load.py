"""Load: hundreds of simulated crowd workers, and a few expert refiners, against real servers.

For each target — SQLite (one process), Postgres (one process), Postgres with two app
processes (behind deploy/nginx.conf as in docker-compose, which also serves the frames, when
nginx is installed; else clients spread over both) — and each number of
workers (100, 300, 500), the workers arrive over ``BENCH_LOAD_ARRIVAL`` seconds (entry
through the campaign link, a segment, its reference frame and the first frames prefetched),
then for ``BENCH_LOAD_SECONDS`` (default 60) each answers a frame every ~2 s (uniform
1.5–2.5 s: a realistic pace), fetching the next frame to prefetch after each answer,
submitting each finished segment and taking the next. Refiners (``BENCH_LOAD_REFINERS`` per
100 workers, default 5) take tracks from a phase-2 queue, load all the video's frames, and
autosave the whole track every ~2 s (8 saves a track, then submit). Only requests started
inside the measuring window count. Printed per kind: throughput, p50/p95/p99 latency and
errors (any status other than the expected one, a dropped connection, or 30 s without an
answer); and the number of workers at which the answer save's p99 passes 50 ms.

Then, per target, frame GETs at saturation beside a plain static file server serving the
same files (nginx if installed, else a bare Starlette StaticFiles app under uvicorn): closed
loop, ``BENCH_FRAMES_CONNECTIONS`` (16) keep-alive connections, ``BENCH_FRAMES_ROUNDS`` (5)
alternating rounds of ``BENCH_FRAMES_SECONDS`` (5) after a warm-up, medians compared; target
>= 50 % of the static server's throughput. Tracklabel's side is authenticated as a crowd
worker whose segment is in that video, exactly as the labelling page asks.

The load generator (bench/http1.py, a minimal asyncio client) shares the machine with the
servers, as do the other engineers' jobs on a shared machine: the load average is printed.
"""

from __future__ import annotations

import asyncio
import json
import os
import random
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import uuid
from collections.abc import Awaitable, Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from http1 import Connection, Reply
from server import ROOT, free_port, percentile

from tests import dbutil, servers

HERE = Path(__file__).resolve().parent
SECONDS = float(os.environ.get("BENCH_LOAD_SECONDS", "60"))
ARRIVAL = float(os.environ.get("BENCH_LOAD_ARRIVAL", "10"))
WORKERS = [int(n) for n in os.environ.get("BENCH_LOAD_WORKERS", "100,300,500").split(",")]
TARGETS = os.environ.get("BENCH_LOAD_TARGETS", "sqlite,postgres,postgres-2").split(",")
REFINERS_PER_100 = int(os.environ.get("BENCH_LOAD_REFINERS", "5"))
FRAME_CONNECTIONS = int(os.environ.get("BENCH_FRAMES_CONNECTIONS", "16"))
FRAME_SECONDS = float(os.environ.get("BENCH_FRAMES_SECONDS", "5"))
FRAME_ROUNDS = int(os.environ.get("BENCH_FRAMES_ROUNDS", "5"))
PACE = 2.0  # seconds between a worker's answers (and a refiner's autosaves), on average
PREFETCH = 4  # frames the labelling page keeps loaded ahead
FRAMES, SEGMENT, SIZE = 41, 20, (854, 480)  # DAVIS-sized frames; two segments per track
REFINE_SAVES = 8
TIMEOUT = 30.0
P99_LIMIT_MS = 50.0
FRAME_TARGET = 0.5
SECRET = "bench-load-secret-0123456789abcdefghijklmn"
PASSWORD = "bench-refiner-password"


# ---- what is measured -------------------------------------------------------------------


@dataclass
class Kind:
    latencies: list[float] = field(default_factory=list)
    errors: int = 0
    samples: list[str] = field(default_factory=list)


@dataclass
class Window:
    start: float
    stop: float
    kinds: dict[str, Kind] = field(default_factory=dict)

    @property
    def open(self) -> bool:
        return time.perf_counter() < self.stop

    async def call(
        self,
        kind: str,
        conn: Connection,
        method: str,
        path: str,
        body: Any = None,
        expect: tuple[int, ...] = (200,),
    ) -> Reply | None:
        """One request; its latency (or error) recorded if it started inside the window.
        None when it failed."""
        data = b"" if body is None else json.dumps(body).encode()
        t0 = time.perf_counter()
        error = None
        reply = None
        try:
            reply = await asyncio.wait_for(conn.request(method, path, data), TIMEOUT)
            if reply.status not in expect:
                error = f"{reply.status} {reply.body[:160]!r}"
        except (TimeoutError, OSError, asyncio.IncompleteReadError) as exc:
            conn.close()
            error = f"{type(exc).__name__} {exc}"[:200]
        if self.start <= t0 < self.stop:
            k = self.kinds.setdefault(kind, Kind())
            if error is None:
                k.latencies.append((time.perf_counter() - t0) * 1000)
            else:
                k.errors += 1
                if len(k.samples) < 3:
                    k.samples.append(error)
        return None if error is not None else reply


def _cookie(reply: Reply) -> str:
    raw = reply.headers.get(b"set-cookie", b"").decode()
    return raw.split(";", 1)[0]


async def _think() -> None:
    await asyncio.sleep(random.uniform(0.75 * PACE, 1.25 * PACE))


# ---- who makes the load -----------------------------------------------------------------


@dataclass(frozen=True)
class Step:
    workers: int
    campaign_id: int
    token: str
    queue_id: int
    refiners: list[str]  # usernames


async def crowd_worker(w: Window, conn: Connection, step: Step, i: int) -> None:
    await asyncio.sleep(random.uniform(0, ARRIVAL))
    r = await w.call(
        "enter",
        conn,
        "POST",
        f"/api/phase1/enter/{step.token}",
        {"params": {"workerId": f"load-{step.workers}-{i}"}},
    )
    if r is None:
        return
    conn.set_headers({"Cookie": _cookie(r), "X-CSRF-Token": json.loads(r.body)["csrf_token"]})
    while w.open:
        r = await w.call(
            "next",
            conn,
            "POST",
            f"/api/phase1/campaigns/{step.campaign_id}/next",
            expect=(200, 204),
        )
        if r is None or r.status == 204:
            await asyncio.sleep(max(0.0, w.stop - time.perf_counter()))
            return
        a = json.loads(r.body)
        frame = f"/api/videos/{a['video']['id']}/frames"
        frames = a["frames"]
        for t in [a["query"]["frame"], *frames[:PREFETCH]]:
            await w.call("frame", conn, "GET", f"{frame}/{t}")
        for n, t in enumerate(frames):
            await _think()
            if not w.open:
                return
            answer = {
                "idempotency_key": uuid.uuid4().hex,
                "frame": t,
                "visible": n % 7 != 0,
                "x": 100.0 + n if n % 7 else None,
                "y": 80.0 + n if n % 7 else None,
                "duration_ms": 2000,
            }
            path = f"/api/phase1/assignments/{a['id']}/answers"
            await w.call("save", conn, "POST", path, {"answers": [answer]})
            if n + PREFETCH < len(frames):
                await w.call("frame", conn, "GET", f"{frame}/{frames[n + PREFETCH]}")
        await w.call("submit", conn, "POST", f"/api/phase1/assignments/{a['id']}/submit")


async def refiner(w: Window, conn: Connection, step: Step, username: str) -> None:
    """Phase 2: an expert refines tracks of the queue, autosaving as they edit."""
    await asyncio.sleep(random.uniform(0, ARRIVAL))
    r = await w.call(
        "refine.login",
        conn,
        "POST",
        "/api/auth/login",
        {"username": username, "password": PASSWORD},
    )
    if r is None:
        return
    conn.set_headers({"Cookie": _cookie(r), "X-CSRF-Token": json.loads(r.body)["csrf_token"]})
    viewed = [[0, FRAMES - 1]]
    while w.open:
        r = await w.call(
            "refine.next",
            conn,
            "POST",
            f"/api/refine/queues/{step.queue_id}/next",
            expect=(200, 204),
        )
        if r is None or r.status == 204:
            await asyncio.sleep(max(0.0, w.stop - time.perf_counter()))
            return
        a = json.loads(r.body)
        for t in range(FRAMES):  # the player loads the whole video
            await w.call("refine.frame", conn, "GET", f"/api/videos/{a['video']['id']}/frames/{t}")
        points = [list(p) for p in a["points"]]
        parent = a["head_revision_id"]
        editable = [t for t in range(FRAMES) if t != a["query"]["frame"]]
        for n in range(REFINE_SAVES):
            await _think()
            if not w.open:
                return
            t = editable[n % len(editable)]
            points[t] = [100.0 + n, 60.0 + n, True]
            body = {
                "idempotency_key": uuid.uuid4().hex,
                "parent_id": parent,
                "editor_id": f"bench-{username}",
                "points": points,
                "viewed": viewed,
                "edited_frames": [t],
            }
            path = f"/api/refine/assignments/{a['id']}/revisions"
            saved = await w.call("refine.save", conn, "POST", path, body, expect=(201, 200))
            if saved is not None:
                parent = json.loads(saved.body)["revision_id"]
        await w.call(
            "refine.submit",
            conn,
            "POST",
            f"/api/refine/assignments/{a['id']}/submit",
            {"revision_id": parent, "viewed": viewed},
        )


# One entry per kind of user; a new phase's load is one more coroutine here.
Actor = Callable[[Window, Connection, Step, Any], Awaitable[None]]


def actors(step: Step) -> list[tuple[Actor, Any]]:
    return [(crowd_worker, i) for i in range(step.workers)] + [
        (refiner, name) for name in step.refiners
    ]


async def run_step(ports: list[int], step: Step) -> Window:
    now = time.perf_counter()
    w = Window(start=now + ARRIVAL, stop=now + ARRIVAL + SECONDS)
    conns = [Connection("127.0.0.1", ports[i % len(ports)]) for i in range(len(actors(step)))]
    random.seed(step.workers)
    try:
        await asyncio.gather(
            *(actor(w, c, step, arg) for (actor, arg), c in zip(actors(step), conns, strict=True))
        )
    finally:
        for c in conns:
            c.close()
    return w


# ---- the data ---------------------------------------------------------------------------


@dataclass
class Seeded:
    video_id: int
    storage_key: str
    frame_format: str
    steps: list[Step]


def _new_tracks(s: Any, store: Any, video: Any, count: int, row: int) -> list[int]:
    """``count`` manual queries at frame 0 (row ``row`` of a grid), their track ids."""
    from tracklabel.queries import repository as query_repository
    from tracklabel.queries import service as query_service

    queries = [
        query_service.add_manual(
            s, store, video, frame=0, x=5.5 + (i % 800), y=5.5 + row + i // 800
        )
        for i in range(count)
    ]
    return [query_repository.query_state(s, q.id)[0] for q in queries]


def seed(url: str, media: Path, synth_dir: Path) -> Seeded:
    """One DAVIS-sized video; per step, a campaign over fresh tracks (two segments each) and
    a phase-2 queue of tracks with a phase-1 revision to start from."""
    import numpy as np

    from tracklabel.auth import service as auth_service
    from tracklabel.auth.models import Role
    from tracklabel.db import Database
    from tracklabel.media import service as media_service
    from tracklabel.media.storage import MediaStore
    from tracklabel.phase1 import campaigns
    from tracklabel.refine import service as refine_service
    from tracklabel.synth import generate, write_synthetic
    from tracklabel.tracks.models import Query, Track, TrackRevision
    from tracklabel.tracks.points import encode_points

    db = Database(url)
    store = MediaStore(media)
    video = generate(5, FRAMES, *SIZE, num_objects=3)
    paths = write_synthetic(video, synth_dir, name="load")
    steps = []
    with db.session() as s:
        ds = media_service.create_dataset(s, "load")
        v = media_service.ingest(
            s, store, ds, paths.frames_dir, media_service.IngestOptions(90, 10**10)
        ).video
        vid, key, frame_format = v.id, v.storage_key, v.frame_format
        refiners = [f"refiner{i}" for i in range(max(WORKERS) * REFINERS_PER_100 // 100)]
        for name in refiners:
            auth_service.create_user(s, username=name, password=PASSWORD, role=Role.refiner)
    for n in WORKERS:
        with db.session() as s:
            v = media_service.get_video(s, vid)

            _new_tracks(s, store, v, n + n // 10 + 5, 3 * len(steps))  # for the crowd
            c = campaigns.create_campaign(
                s,
                campaigns.CampaignSpec(
                    f"load-{n}", [vid], segment_length=SEGMENT, lease_seconds=3600
                ),
                None,
            ).campaign
            token = campaigns.campaign_token(SECRET, c)
            n_refiners = n * REFINERS_PER_100 // 100
            refined = _new_tracks(s, store, v, n_refiners * 6, 3 * len(steps) + 1)
            line = np.stack([np.linspace(50, 400, FRAMES), np.full(FRAMES, 200.0)], axis=1)
            for track_id in refined:
                track = s.get(Track, track_id)
                assert track is not None
                q = s.get(Query, track.query_id)
                assert q is not None
                xy = line.copy()
                xy[q.frame] = (q.x, q.y)
                rev = TrackRevision(
                    track_id=track_id,
                    phase=1,
                    num_frames=FRAMES,
                    meta={"source": "bench"},
                    points=encode_points(xy, np.ones(FRAMES, bool)),
                )
                s.add(rev)
                s.flush()
                track.head_revision_id = rev.id
            queue = refine_service.create_queue(
                s, refine_service.QueueSpec(f"load-{n}", lease_seconds=3600), None
            )
            if refined:
                refine_service.enqueue(s, queue, track_ids=refined)
            steps.append(Step(n, c.id, token, queue.id, refiners[:n_refiners]))
    db.dispose()
    return Seeded(vid, key, frame_format, steps)


# ---- servers ----------------------------------------------------------------------------


@contextmanager
def database(target: str, tmp: Path) -> Iterator[str]:
    if target == "sqlite":
        yield f"sqlite:///{tmp / 'load.sqlite3'}"
    else:
        with dbutil.fresh_postgres() as url:
            yield url


@contextmanager
def static_server(root: Path, tmp: Path) -> Iterator[tuple[str, int]]:
    """nginx (Debian's, if installed) serving ``root`` as files, or a bare StaticFiles app."""
    port = free_port()
    nginx = shutil.which("nginx") or (
        "/usr/sbin/nginx" if Path("/usr/sbin/nginx").exists() else None
    )
    if nginx:
        temp = "".join(
            f"{k}_temp_path {tmp / k}; "
            for k in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi")
        )
        conf = tmp / "static-nginx.conf"
        conf.write_text(
            f"worker_processes auto; pid {tmp / 'nginx.pid'};\n"
            f"error_log {tmp / 'nginx-error.log'};\n"
            "events { worker_connections 4096; }\n"
            f"http {{ access_log off; sendfile on; tcp_nopush on; {temp}\n"
            f"  server {{ listen 127.0.0.1:{port}; root {root}; }} }}\n"
        )
        cmd = [nginx, "-c", str(conf), "-g", "daemon off;"]
        name = (
            "nginx "
            + subprocess.run([nginx, "-v"], capture_output=True, text=True)
            .stderr.strip()
            .split("/")[-1]
        )
    else:
        cmd = [
            str(ROOT / ".venv/bin/python"),
            "-m",
            "uvicorn",
            "static_app:app",
            "--app-dir",
            str(HERE),
            "--port",
            str(port),
            "--log-level",
            "warning",
            "--no-access-log",
        ]
        name = "Starlette StaticFiles under uvicorn (nginx is not installed)"
    proc = subprocess.Popen(cmd, env={**os.environ, "STATIC_ROOT": str(root)})
    try:
        deadline = time.monotonic() + 15
        while True:
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=1):
                    break
            except OSError:
                if time.monotonic() > deadline:
                    raise RuntimeError("the static file server did not start") from None
                time.sleep(0.05)
        yield name, port
    finally:
        proc.terminate()
        proc.wait(timeout=10)


async def _saturate(
    ports: list[int],
    paths: list[str],
    sizes: list[int],
    headers: dict[str, str],
    warm_up: bool = False,
) -> float:
    """Frame GETs per second, back to back on FRAME_CONNECTIONS connections; each answer
    must be the whole file (``sizes``)."""
    seconds = 1.0 if warm_up else FRAME_SECONDS
    stop = time.perf_counter() + seconds
    done = 0

    async def loop(i: int) -> None:
        nonlocal done
        conn = Connection("127.0.0.1", ports[i % len(ports)], headers)
        k = i * 7
        try:
            while time.perf_counter() < stop:
                r = await conn.request("GET", paths[k % len(paths)])
                if r.status != 200 or len(r.body) != sizes[k % len(paths)]:
                    raise RuntimeError(f"frame GET answered {r.status}: {r.body[:200]!r}")
                done += 1
                k += 1
        finally:
            conn.close()

    await asyncio.gather(*(loop(i) for i in range(FRAME_CONNECTIONS)))
    return done / seconds


async def _frame_user(port: int, step: Step) -> dict[str, str]:
    """A crowd worker of the first campaign with a segment of the video: their headers."""
    conn = Connection("127.0.0.1", port)
    try:
        r = await conn.request(
            "POST",
            f"/api/phase1/enter/{step.token}",
            json.dumps({"params": {"workerId": "frames-bench"}}).encode(),
        )
        headers = {"Cookie": _cookie(r), "X-CSRF-Token": json.loads(r.body)["csrf_token"]}
        conn.set_headers(headers)
        r = await conn.request("POST", f"/api/phase1/campaigns/{step.campaign_id}/next")
        if r.status not in (200, 204):
            raise RuntimeError(f"no segment for the frames benchmark: {r.status}")
        return {"Cookie": headers["Cookie"]}
    finally:
        conn.close()


def frames_vs_static(ports: list[int], seeded: Seeded, media: Path, tmp: Path) -> dict[str, Any]:
    from tracklabel.media.storage import MediaStore

    store = MediaStore(media)
    files = [store.frame_path(seeded.storage_key, t, seeded.frame_format) for t in range(FRAMES)]
    static_paths = ["/" + str(f.relative_to(media)) for f in files]
    app_paths = [f"/api/videos/{seeded.video_id}/frames/{t}" for t in range(FRAMES)]
    sizes = [f.stat().st_size for f in files]
    size = statistics.mean(sizes)
    headers = asyncio.run(_frame_user(ports[0], seeded.steps[0]))
    rates: dict[str, list[float]] = {"app": [], "static": []}
    with static_server(media, tmp) as (name, static_port):
        asyncio.run(_saturate(ports, app_paths, sizes, headers, warm_up=True))
        asyncio.run(_saturate([static_port], static_paths, sizes, {}, warm_up=True))
        for _ in range(FRAME_ROUNDS):  # alternating, so a neighbour's burst hits both alike
            rates["app"].append(asyncio.run(_saturate(ports, app_paths, sizes, headers)))
            rates["static"].append(asyncio.run(_saturate([static_port], static_paths, sizes, {})))
    app, static = statistics.median(rates["app"]), statistics.median(rates["static"])
    return {"server": name, "app": app, "static": static, "ratio": app / static, "kb": size / 1000}


# ---- the run ----------------------------------------------------------------------------


def _line(kind: str, k: Kind) -> str:
    lat = k.latencies
    rate = (len(lat) + k.errors) / SECONDS
    if not lat:
        return f"  {kind:14s} {rate:7.1f}/s  no successful request, {k.errors} errors {k.samples}"
    p50, p95, p99 = (percentile(lat, q) for q in (50, 95, 99))
    errs = f", {k.errors} errors {k.samples}" if k.errors else ", 0 errors"
    return f"  {kind:14s} {rate:7.1f}/s  p50 {p50:6.1f}  p95 {p95:6.1f}  p99 {p99:7.1f} ms{errs}"


def run_target(target: str) -> tuple[list[tuple[int, Window]], dict[str, Any]]:
    processes = 2 if target.endswith("-2") else 1
    with tempfile.TemporaryDirectory(prefix="tracklabel-load-") as tmp_name, ExitStack() as stack:
        tmp = Path(tmp_name)
        os.chmod(tmp, 0o755)  # the static server's workers read the media too
        url = stack.enter_context(database(target.split("-")[0], tmp))
        from tracklabel import migrate

        migrate.upgrade(url)
        media = tmp / "var" / "media"
        t0 = time.perf_counter()
        seeded = seed(url, media, tmp / "synth")
        print(f"{target}: seeded in {time.perf_counter() - t0:.0f} s", flush=True)
        env = {
            "TRACKLABEL_ENV": "test",
            "TRACKLABEL_SECRET_KEY": SECRET,
            "TRACKLABEL_DATABASE_URL": url,
            "TRACKLABEL_VAR_DIR": str(tmp / "var"),
            # Every simulated worker comes from 127.0.0.1: lift the per-address entry limit
            # (issue 9: 20 an hour), which would otherwise let only 20 of them in.
            "TRACKLABEL_ENTRIES_PER_ADDRESS": "1000000",
        }
        log = os.environ.get("BENCH_SERVER_LOG")
        procs = stack.enter_context(
            servers.running_servers(
                processes, env, log_dir=Path(log) if log else None, ready_path="/readyz", timeout=60
            )
        )
        ports = [p.port for p in procs]
        if processes > 1 and servers.nginx_binary():
            # as in docker-compose: the processes behind deploy/nginx.conf, which serves frames
            proxy = stack.enter_context(servers.running_proxy(ports, media, tmp))
            ports = [proxy.port]
            print(f"{target}: {processes} processes behind deploy/nginx.conf", flush=True)
        elif processes > 1:
            print(f"{target}: {processes} processes, clients spread over them", flush=True)
        results = []
        for step in seeded.steps:
            w = asyncio.run(run_step(ports, step))
            load = os.getloadavg()
            total = sum(len(k.latencies) + k.errors for k in w.kinds.values()) / SECONDS
            print(
                f"{target}, {step.workers} workers + {len(step.refiners)} refiners, "
                f"{SECONDS:.0f} s: {total:.0f} requests/s (load average {load[0]:.1f})",
                flush=True,
            )
            for kind in sorted(w.kinds):
                print(_line(kind, w.kinds[kind]), flush=True)
            results.append((step.workers, w))
        if log and (tmp / "error.log").exists():
            shutil.copy(tmp / "error.log", Path(log) / f"{target}-nginx-error.log")
        frames = frames_vs_static(ports, seeded, media, tmp)
        print(
            f"{target}: frame GETs at saturation ({FRAME_CONNECTIONS} connections, "
            f"{frames['kb']:.0f} kB JPEGs): Tracklabel {frames['app']:.0f}/s, {frames['server']} "
            f"{frames['static']:.0f}/s = {frames['ratio']:.0%} (target >= {FRAME_TARGET:.0%})",
            flush=True,
        )
    return results, frames


def _rate_and_ps(w: Window, kind: str) -> tuple[float, str]:
    k = w.kinds.get(kind, Kind())
    if not k.latencies:
        return 0.0, "–"
    return len(k.latencies) / SECONDS, " / ".join(
        f"{percentile(k.latencies, q):.1f}" for q in (50, 95, 99)
    )


def crossing(results: list[tuple[int, Window]]) -> str:
    below = None
    for n, w in results:
        save = w.kinds.get("save")
        p99 = percentile(save.latencies, 99) if save and save.latencies else float("inf")
        if p99 > P99_LIMIT_MS:
            return f"passes {P99_LIMIT_MS:.0f} ms at {n} workers" + (
                f" (below it at {below})" if below else " (already at the first step)"
            )
        below = n
    return f"stays under {P99_LIMIT_MS:.0f} ms up to {below} workers"


def main() -> int:
    # Stopped from outside: still stop the servers (they run in process groups of their own)
    # and drop the databases.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    print(f"uptime: {subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}")
    summary = []
    ok = True
    for target in TARGETS:
        results, frames = run_target(target)
        summary.append((target, results, frames))
        ok &= frames["ratio"] >= FRAME_TARGET
    print(f"\nuptime: {subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}")
    print(
        "\n| target | workers | requests/s | saves/s | save p50 / p95 / p99 ms | frames/s | "
        "frame p50 / p95 / p99 ms | refine saves/s, p99 ms | errors |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for target, results, _frames in summary:
        for n, w in results:
            total = sum(len(k.latencies) + k.errors for k in w.kinds.values()) / SECONDS
            errors = sum(k.errors for k in w.kinds.values())
            (sr, sp), (fr, fp) = _rate_and_ps(w, "save"), _rate_and_ps(w, "frame")
            rk = w.kinds.get("refine.save", Kind())
            rp = "–"
            if rk.latencies:
                rp = f"{len(rk.latencies) / SECONDS:.1f}, {percentile(rk.latencies, 99):.0f}"
            cells = [target, n, f"{total:.0f}", f"{sr:.0f}", sp, f"{fr:.0f}", fp, rp, errors]
            print("| " + " | ".join(str(c) for c in cells) + " |")
    print()
    for target, results, frames in summary:
        print(
            f"{target}: answer-save p99 {crossing(results)}; frame GETs {frames['ratio']:.0%} of "
            f"{frames['server']} ({frames['app']:.0f}/s vs {frames['static']:.0f}/s)"
        )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
