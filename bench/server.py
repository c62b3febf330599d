"""Start real Tracklabel servers on a fresh database for a benchmark, and stop them after
(the process handling is the tests' own: backend/tests/servers.py)."""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))
from tests import servers  # noqa: E402
from tests.servers import free_port  # noqa: E402

__all__ = ["ROOT", "bench_environment", "free_port", "percentile", "running_server", "wait_healthy"]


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


def server_env(var: Path, url: str) -> dict[str, str]:
    return {"TRACKLABEL_VAR_DIR": str(var), "TRACKLABEL_DATABASE_URL": url}


@contextmanager
def running_server(var: Path, url: str) -> Iterator[str]:
    """One `tracklabel serve` on ``var`` and ``url`` (stderr to $BENCH_SERVER_LOG if set);
    yields its base URL."""
    log = os.environ.get("BENCH_SERVER_LOG")
    with servers.running_server(server_env(var, url), log=Path(log) if log else None) as s:
        yield s.base


def wait_healthy(base: str) -> None:
    """Wait until ``base``/healthz answers 200."""
    servers.wait_ready(base, "/healthz", timeout=10)


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    if not ordered:
        return float("nan")
    k = min(len(ordered) - 1, max(0, round(q / 100 * (len(ordered) - 1))))
    return ordered[k]
