"""Phase-1 answer saves under load: 100 simulated crowd workers against the real server.

Each worker enters through the campaign link, takes a segment and saves an answer about every
2 s (a realistic pace), as the browser does. Target (PRODUCT.md): save p99 <= 20 ms.
"""

from __future__ import annotations

import asyncio
import os
import random
import sys
import time
import uuid
from pathlib import Path

import httpx2 as httpx

sys.path.insert(0, str(Path(__file__).resolve().parent))
from server import bench_environment, percentile, running_server

WORKERS = int(os.environ.get("BENCH_WORKERS", "100"))
SECONDS = float(os.environ.get("BENCH_SECONDS", "40"))
PACE = 2.0
TARGET_P99_MS = 20.0
SERVER: list[float] = []


def seed(var: Path, url: str) -> str:
    """A synthetic video with one track per worker, and a campaign over it; returns its link."""
    from tracklabel.db import Database
    from tracklabel.media import service as media_service
    from tracklabel.media.storage import MediaStore
    from tracklabel.phase1 import campaigns as phase1
    from tracklabel.queries import service as queries
    from tracklabel.synth import generate, write_synthetic

    db = Database(url)
    store = MediaStore(var / "media")
    video = generate(3, 60, 320, 240, num_objects=2)
    paths = write_synthetic(video, var / "synth", name="bench")
    with db.session() as s:
        ds = media_service.create_dataset(s, "bench")
        v = media_service.ingest(
            s, store, ds, paths.frames_dir, media_service.IngestOptions(90, 10**9)
        ).video
        for i in range(WORKERS + 10):
            queries.add_manual(s, store, v, frame=0, x=10.5 + i % 300, y=20.5 + i // 300)
        c = phase1.create_campaign(
            s, phase1.CampaignSpec(name="bench", video_ids=[v.id], lease_seconds=3600), None
        ).campaign
        token = phase1.campaign_token(
            os.environ.get("TRACKLABEL_SECRET_KEY", "") or _default_secret(), c
        )
    db.dispose()
    return f"/api/phase1/enter/{token}"


def _default_secret() -> str:
    from tracklabel.settings import DEFAULT_SECRET

    return DEFAULT_SECRET


async def worker(
    base: str,
    enter: str,
    i: int,
    ready: asyncio.Barrier,
    start: list[float],
    latencies: list[float],
    entry: list[float],
) -> int:
    async with httpx.AsyncClient(base_url=base, timeout=30) as c:
        # Arrival: enter through the campaign link and take a segment (timed separately).
        await asyncio.sleep(random.uniform(0, PACE))
        t0 = time.perf_counter()
        try:
            r = await c.post(enter, json={"params": {"workerId": f"bench-{i}"}})
            r.raise_for_status()
            c.headers["X-CSRF-Token"] = r.json()["csrf_token"]
            cid = r.json()["campaign"]["id"]
            r = await c.post(f"/api/phase1/campaigns/{cid}/next")
            r.raise_for_status()
            a = r.json()
        except Exception:
            await ready.abort()  # nobody waits for a worker that never arrived
            raise
        entry.append((time.perf_counter() - t0) * 1000)
        await ready.wait()
        frames, n = a["frames"], 0
        await asyncio.sleep(random.uniform(0, PACE))
        while time.perf_counter() < start[0] + SECONDS:
            body = {
                "answers": [
                    {
                        "idempotency_key": uuid.uuid4().hex,
                        "frame": frames[n % len(frames)],
                        "visible": True,
                        "x": 100.0 + n % 100,
                        "y": 50.0,
                        "duration_ms": 2000,
                    }
                ]
            }
            t0 = time.perf_counter()
            r = await c.post(f"/api/phase1/assignments/{a['id']}/answers", json=body)
            latencies.append((time.perf_counter() - t0) * 1000)
            SERVER.append(float(r.headers["server-timing"].split("dur=")[1]))
            if r.status_code != 200:
                raise RuntimeError(f"save failed: {r.status_code} {r.text}")
            n += 1
            await asyncio.sleep(random.uniform(0.75 * PACE, 1.25 * PACE))
        return n


async def run(base: str, enter: str) -> tuple[list[float], list[float]]:
    latencies: list[float] = []
    entry: list[float] = []
    start = [0.0]
    ready = asyncio.Barrier(WORKERS + 1)
    tasks = [
        asyncio.create_task(worker(base, enter, i, ready, start, latencies, entry))
        for i in range(WORKERS)
    ]
    await ready.wait()
    start[0] = time.perf_counter()
    counts = await asyncio.gather(*tasks)
    print(
        f"workers: {WORKERS}, answers saved: {sum(counts)} in {SECONDS:.0f} s "
        f"({sum(counts) / SECONDS:.1f}/s, one every ~{PACE:.0f} s per worker)"
    )
    return latencies, entry


def main() -> int:
    random.seed(1)
    database = os.environ.get("BENCH_DATABASE_URL")
    with bench_environment(database) as (var, url):
        enter = seed(var, url)
        with running_server(var, url) as base:
            lat, entry = asyncio.run(run(base, enter))
    print(
        f"arrival (enter + take a segment), all {WORKERS} within {PACE:.0f} s: "
        f"p50 {percentile(entry, 50):.0f} ms, p99 {percentile(entry, 99):.0f} ms"
    )
    print(
        f"server time of saves: p50 {percentile(SERVER, 50):.1f} ms, "
        f"p99 {percentile(SERVER, 99):.1f} ms"
    )
    p50, p95, p99 = (percentile(lat, q) for q in (50, 95, 99))
    backend = "postgres" if database else "sqlite"
    print(
        f"save latency ({backend}): p50 {p50:.1f} ms, p95 {p95:.1f} ms, p99 {p99:.1f} ms, "
        f"max {max(lat):.1f} ms (n={len(lat)})"
    )
    ok = p99 <= TARGET_P99_MS
    print(f"target p99 <= {TARGET_P99_MS:.0f} ms: {'met' if ok else 'MISSED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
