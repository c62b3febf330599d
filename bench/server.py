"""Start a real Tracklabel server on a fresh database for a benchmark, and stop it after."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def bench_environment(database_url: str | None = None) -> Iterator[tuple[Path, str]]:
    """A temporary var dir and database URL (SQLite unless one is given), migrated."""
    from tracklabel import migrate

    with tempfile.TemporaryDirectory(prefix="tracklabel-bench-") as tmp:
        var = Path(tmp)
        url = database_url or f"sqlite:///{var / 'bench.sqlite3'}"
        migrate.upgrade(url)
        os.environ["TRACKLABEL_VAR_DIR"] = str(var)
        os.environ["TRACKLABEL_DATABASE_URL"] = url
        yield var, url


@contextmanager
def running_server(var: Path, url: str, port: int | None = None) -> Iterator[str]:
    port = port or free_port()
    env = {**os.environ, "TRACKLABEL_VAR_DIR": str(var), "TRACKLABEL_DATABASE_URL": url}
    proc = subprocess.Popen(
        [str(ROOT / ".venv" / "bin" / "tracklabel"), "serve", "--port", str(port)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=open(os.environ.get("BENCH_SERVER_LOG", os.devnull), "w"),  # noqa: SIM115
    )
    base = f"http://127.0.0.1:{port}"
    try:
        wait_healthy(base)
        yield base
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def wait_healthy(base: str) -> None:
    """Wait until ``base``/healthz answers 200 (10 s at most)."""
    for _ in range(200):
        try:
            with urllib.request.urlopen(f"{base}/healthz", timeout=1) as r:
                if r.status == 200:
                    return
        except OSError:
            time.sleep(0.05)
    raise RuntimeError(f"the server at {base} did not start")


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    if not ordered:
        return float("nan")
    k = min(len(ordered) - 1, max(0, round(q / 100 * (len(ordered) - 1))))
    return ordered[k]
