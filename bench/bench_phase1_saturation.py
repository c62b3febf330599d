"""Phase-1 saves at saturation, against a bare FastAPI endpoint that inserts one row.

Target (PRODUCT.md, experience targets): at saturation the save endpoint keeps >= 50 % of the
throughput of a bare FastAPI endpoint that inserts one row, measured in the same run.

Both servers run as one uvicorn process on a fresh database of the same kind (SQLite unless
``BENCH_DATABASE_URL`` names a Postgres database; the bare table is created next to Tracklabel's
tables). The load is closed-loop: ``BENCH_CONNECTIONS`` keep-alive connections (default 32),
each sending its next request as soon as the previous one is answered, for
``BENCH_SATURATION_SECONDS`` (default 8) after a 1 s warm-up, in ``BENCH_ROUNDS`` (default 3)
rounds that alternate between the two servers; the ratio is that of the medians. For
Tracklabel each connection is a crowd worker with their own segment (session cookie, CSRF
token, a fresh idempotency key per answer), exactly as the browser saves; the bare endpoint
gets the same JSON body. The load
generator is a minimal asyncio HTTP/1.1 client, so that it costs far less CPU than either
server: on two cores it shares the machine with them.
"""

from __future__ import annotations

import asyncio
import json
import os
import statistics
import subprocess
import sys
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx2 as httpx

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_phase1_save import seed
from server import ROOT, bench_environment, free_port, percentile, running_server, wait_healthy

HERE = Path(__file__).resolve().parent

CONNECTIONS = int(os.environ.get("BENCH_CONNECTIONS", "32"))
SECONDS = float(os.environ.get("BENCH_SATURATION_SECONDS", "8"))
ROUNDS = int(os.environ.get("BENCH_ROUNDS", "3"))
WARMUP = 1.0
TARGET_RATIO = 0.5

Request = Callable[[int], bytes]


def _request(path: str, headers: dict[str, str], frames: list[int]) -> Request:
    """Builds the n-th request of one connection: the same body the browser sends."""
    head = "".join(f"{k}: {v}\r\n" for k, v in headers.items())

    def build(n: int) -> bytes:
        body = json.dumps(
            {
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
        ).encode()
        return (
            f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
            f"{head}Content-Length: {len(body)}\r\n\r\n"
        ).encode() + body

    return build


async def _connection(
    port: int, build: Request, start: float, stop: float, latencies: list[float]
) -> int:
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    n = done = 0
    try:
        while time.perf_counter() < stop:
            t0 = time.perf_counter()
            writer.write(build(n))
            await writer.drain()
            status_line = await reader.readline()
            length = 0
            while (line := await reader.readline()) not in (b"\r\n", b""):
                name, _, value = line.partition(b":")
                if name.strip().lower() == b"content-length":
                    length = int(value)
            body = await reader.readexactly(length)
            status = int(status_line.split()[1])
            if status != 200:
                raise RuntimeError(f"request failed: {status} {body[:300]!r}")
            n += 1
            t1 = time.perf_counter()
            if t0 >= start:  # after the warm-up
                done += 1
                latencies.append((t1 - t0) * 1000)
    finally:
        writer.close()
    return done


async def _saturate(port: int, requests: list[Request]) -> tuple[float, list[float]]:
    latencies: list[float] = []
    start = time.perf_counter() + WARMUP
    stop = start + SECONDS
    counts = await asyncio.gather(
        *(_connection(port, build, start, stop, latencies) for build in requests)
    )
    return sum(counts) / SECONDS, latencies


def _tracklabel_requests(base: str, enter: str) -> list[Request]:
    """One worker per connection: enter through the campaign link and take a segment."""
    requests = []
    with httpx.Client(base_url=base, timeout=30) as c:
        for i in range(CONNECTIONS):
            c.cookies.clear()
            r = c.post(enter, json={"params": {"workerId": f"saturate-{i}"}})
            r.raise_for_status()
            csrf, cid = r.json()["csrf_token"], r.json()["campaign"]["id"]
            cookie = "; ".join(f"{k}={v}" for k, v in c.cookies.items())
            r = c.post(f"/api/phase1/campaigns/{cid}/next", headers={"X-CSRF-Token": csrf})
            r.raise_for_status()
            a = r.json()
            headers = {"Cookie": cookie, "X-CSRF-Token": csrf}
            path = f"/api/phase1/assignments/{a['id']}/answers"
            requests.append(_request(path, headers, a["frames"]))
    return requests


@contextmanager
def _bare_server(url: str) -> Iterator[int]:
    port = free_port()
    env = {**os.environ, "BARE_DATABASE_URL": url}
    proc = subprocess.Popen(
        [
            *(str(ROOT / ".venv/bin/python"), "-m", "uvicorn", "bare_app:app"),
            *("--app-dir", str(HERE), "--port", str(port)),
            *("--log-level", "warning", "--no-access-log"),
        ],
        env=env,
    )
    try:
        wait_healthy(f"http://127.0.0.1:{port}")
        yield port
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def main() -> int:
    database = os.environ.get("BENCH_DATABASE_URL")
    backend = "postgres" if database else "sqlite"
    rates: dict[str, list[float]] = {"save": [], "bare": []}
    latencies: dict[str, list[float]] = {"save": [], "bare": []}
    with bench_environment(database) as (var, url):
        enter = seed(var, url)
        with running_server(var, url) as base, _bare_server(url) as bare_port:
            load = {
                "save": (int(base.rsplit(":", 1)[1]), _tracklabel_requests(base, enter)),
                "bare": (bare_port, [_request("/rows", {}, [0]) for _ in range(CONNECTIONS)]),
            }
            # Alternating rounds, so a neighbour's burst on the machine hits both alike.
            for r in range(ROUNDS):
                for name, (port, requests) in load.items():
                    rate, lat = asyncio.run(_saturate(port, requests))
                    rates[name].append(rate)
                    latencies[name].extend(lat)
                save, bare = rates["save"][-1], rates["bare"][-1]
                print(
                    f"round {r + 1}: save {save:.0f}/s, bare {bare:.0f}/s ({save / bare:.0%})",
                    flush=True,
                )
    for name, label in (("save", "Tracklabel save endpoint"), ("bare", "bare FastAPI insert")):
        lat = latencies[name]
        print(
            f"{label} ({backend}): median {statistics.median(rates[name]):.0f} saves/s "
            f"({CONNECTIONS} connections, {ROUNDS} rounds of {SECONDS:.0f} s); latency "
            f"p50 {percentile(lat, 50):.1f} ms, p99 {percentile(lat, 99):.1f} ms"
        )
    ratio = statistics.median(rates["save"]) / statistics.median(rates["bare"])
    ok = ratio >= TARGET_RATIO
    print(
        f"save throughput = {ratio:.0%} of the bare endpoint's; target >= {TARGET_RATIO:.0%}: "
        f"{'met' if ok else 'MISSED'}"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
