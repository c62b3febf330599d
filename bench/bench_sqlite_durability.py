"""What SQLite's synchronous=FULL costs against NORMAL (WAL mode), at BENCH_WORKERS crowd
workers saving answers (bench_phase1_save.py, each run a fresh database and server).

The two settings alternate in one run (NORMAL, FULL, NORMAL, FULL, ...; BENCH_ROUNDS pairs),
so a machine whose load changes during the run treats both alike; the load average is printed
before each run. README "Operations" states the promise each setting gives.
"""

from __future__ import annotations

import os
import re
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROUNDS = int(os.environ.get("BENCH_ROUNDS", "3"))
LINE = re.compile(r"save latency \(sqlite\): p50 ([\d.]+) ms, p95 ([\d.]+) ms, p99 ([\d.]+) ms")
SERVER = re.compile(r"server time of saves: p50 ([\d.]+) ms, p99 ([\d.]+) ms")


def one(setting: str, attempts: int = 3) -> tuple[float, float, float, float, float]:
    """One run of bench_phase1_save.py; a run a client lost to a connection closed under it
    (uvicorn's keep-alive race, on a loaded machine) is run again."""
    for attempt in range(attempts):
        try:
            return _run(setting)
        except RuntimeError as exc:
            if attempt == attempts - 1:
                raise
            print(f"  synchronous={setting}: run failed ({str(exc).splitlines()[-1]}), again")
    raise AssertionError("unreachable")


def _run(setting: str) -> tuple[float, float, float, float, float]:
    env = {**os.environ, "TRACKLABEL_SQLITE_SYNCHRONOUS": setting}
    env.pop("BENCH_DATABASE_URL", None)
    run = subprocess.run(
        [sys.executable, str(HERE / "bench_phase1_save.py")],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    out = run.stdout
    m, s = LINE.search(out), SERVER.search(out)
    if m is None or s is None:
        raise RuntimeError(
            f"bench_phase1_save.py printed no latency line:\n{out}{run.stderr[-3000:]}"
        )
    p50, p95, p99 = (float(g) for g in m.groups())
    return p50, p95, p99, float(s.group(1)), float(s.group(2))


def main() -> int:
    results: dict[str, list[tuple[float, float, float, float, float]]] = {"NORMAL": [], "FULL": []}
    for i in range(ROUNDS):
        for setting in ("NORMAL", "FULL"):
            load = " ".join(f"{x:.2f}" for x in os.getloadavg())
            r = one(setting)
            results[setting].append(r)
            print(
                f"round {i + 1} synchronous={setting:6s} load {load}: save p50 {r[0]:.1f} ms, "
                f"p95 {r[1]:.1f} ms, p99 {r[2]:.1f} ms; "
                f"server p50 {r[3]:.1f} ms, p99 {r[4]:.1f} ms",
                flush=True,
            )
    for setting, rows in results.items():
        med = [statistics.median(col) for col in zip(*rows, strict=True)]
        print(
            f"median of {ROUNDS} synchronous={setting}: save p50 {med[0]:.1f} ms, p95 {med[1]:.1f}"
            f" ms, p99 {med[2]:.1f} ms; server p50 {med[3]:.1f} ms, p99 {med[4]:.1f} ms"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
