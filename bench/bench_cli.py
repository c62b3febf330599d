"""Benchmark: the CLI's start-up and `tracklabel ingest` against a plain OpenCV loop (issue 13).

1. Start-up: wall time of `tracklabel --help` and of `tracklabel ingest --help` beside a bare
   `python -c pass` (what any Python command costs here), alternating, median of --startup runs.
2. Ingest: a 795-frame 768×576 video (generated here with OpenCV, MPEG-4 Part 2 in an AVI like
   OpenCV's own vtest.avi; or --video FILE) ingested with `tracklabel ingest` into a fresh,
   migrated SQLite database, against a plain script that decodes the same file with OpenCV and
   writes each frame with cv2.imencode at the same JPEG quality (92) to a file — both as new
   processes (each pays its own imports), alternating, --rounds times. Prints the median of
   each and the median of the per-round ratios; the target is ingest ≤ 1.2 × the loop.

The machine's load average is printed with the figures: on a shared machine they move with it.
Usage: ``.venv/bin/python bench/bench_cli.py [--rounds 5] [--video FILE] [--frames 795]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
BIN = Path(sys.executable).parent
TARGET = 1.2

# The loop a user would write: decode, encode as JPEG, write the file.
PLAIN_LOOP = """
import sys
from pathlib import Path
import cv2
src, out, quality = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3])
out.mkdir(parents=True, exist_ok=True)
cap = cv2.VideoCapture(src)
n = 0
while True:
    ok, frame = cap.read()
    if not ok:
        break
    ok, data = cv2.imencode(".jpg", frame, [cv2.IMWRITE_JPEG_QUALITY, quality])
    (out / f"{n}.jpg").write_bytes(data.tobytes())
    n += 1
print(n)
"""


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f}, {five:.2f}, {fifteen:.2f} on {os.cpu_count()} CPUs"


def make_video(path: Path, frames: int, width: int, height: int) -> Path:
    """A textured scene with moving shapes (so that decoding and JPEG encoding do real work)."""
    import cv2
    import numpy as np

    rng = np.random.default_rng(0)
    texture = rng.integers(0, 256, (height * 2, width * 2, 3), dtype=np.uint8)
    texture = cv2.GaussianBlur(texture, (0, 0), 3)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"XVID"), 10.0, (width, height))
    if not writer.isOpened():
        raise SystemExit("OpenCV cannot write an XVID AVI here")
    try:
        for t in range(frames):
            x, y = (3 * t) % width, (2 * t) % height
            frame = np.ascontiguousarray(texture[y : y + height, x : x + width])
            for k in range(6):
                cx = int((width / 2) + (width / 3) * np.cos(t / (20 + 3 * k) + k))
                cy = int((height / 2) + (height / 3) * np.sin(t / (25 + 2 * k) + k))
                colour = (40 * k % 256, 255 - 30 * k, 90 + 25 * k)
                cv2.circle(frame, (cx, cy), 30 + 5 * k, colour, -1)
            cv2.putText(frame, str(t), (20, 60), cv2.FONT_HERSHEY_SIMPLEX, 2, (255, 255, 255), 3)
            writer.write(frame)
    finally:
        writer.release()
    return path


def timed(cmd: list[str], env: dict[str, str]) -> float:
    return timed_cpu(cmd, env)[0]


def timed_cpu(cmd: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall seconds, CPU seconds: user + system of the process and its threads)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{done.stdout}{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return elapsed, cpu


def startup(runs: int, env: dict[str, str]) -> None:
    commands = {
        "python -c pass": [sys.executable, "-c", "pass"],
        "tracklabel --help": [str(BIN / "tracklabel"), "--help"],
        "tracklabel ingest --help": [str(BIN / "tracklabel"), "ingest", "--help"],
    }
    times: dict[str, list[float]] = {name: [] for name in commands}
    for _ in range(runs):
        for name, cmd in commands.items():
            times[name].append(timed(cmd, env))
    base = statistics.median(times["python -c pass"])
    for name, values in times.items():
        median = statistics.median(values)
        extra = "" if name.startswith("python") else f"  ({median - base:.3f} s over python)"
        print(f"  {name:<26} median {median:.3f} s of {runs}{extra}", flush=True)


def ingest_rounds(video: Path, rounds: int, tmp: Path, env: dict[str, str]) -> None:
    import cv2

    cap = cv2.VideoCapture(str(video))
    size = (int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)))
    claimed = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    cap.release()
    print(f"  video: {video.name}, {size[0]}×{size[1]}, {claimed} frames (header)", flush=True)
    var = tmp / "var"
    ingest_env = {
        **env,
        "TRACKLABEL_VAR_DIR": str(var),
        "TRACKLABEL_MAX_UPLOAD_BYTES": "10000000000",
    }
    ingest_env.pop("TRACKLABEL_DATABASE_URL", None)
    ingest_env.pop("TRACKLABEL_MEDIA_DIR", None)
    subprocess.run(
        [str(BIN / "tracklabel"), "db", "upgrade"], env=ingest_env, check=True, capture_output=True
    )
    plain: list[float] = []
    ours: list[float] = []
    ratios: list[float] = []
    cpu_ratios: list[float] = []
    for k in range(rounds):
        out = tmp / f"plain{k}"
        loop, loop_cpu = timed_cpu(
            [sys.executable, "-c", PLAIN_LOOP, str(video), str(out), "92"], env
        )
        shutil.rmtree(out)
        ingest, ingest_cpu = timed_cpu(
            [str(BIN / "tracklabel"), "ingest", str(video), "--dataset", f"bench{k}"], ingest_env
        )
        shutil.rmtree(var / "media" / "videos")  # the disk holds one copy at a time
        plain.append(loop)
        ours.append(ingest)
        ratios.append(ingest / loop)
        cpu_ratios.append(ingest_cpu / loop_cpu)
        print(
            f"  round {k + 1}: plain loop {loop:.2f} s (CPU {loop_cpu:.2f} s), tracklabel ingest "
            f"{ingest:.2f} s (CPU {ingest_cpu:.2f} s), ratio {ingest / loop:.2f} (CPU "
            f"{ingest_cpu / loop_cpu:.2f})  ({load()})",
            flush=True,
        )
    ratio = statistics.median(ratios)
    verdict = "meets" if ratio <= TARGET else "misses"
    print(
        f"  median: plain loop {statistics.median(plain):.2f} s, tracklabel ingest "
        f"{statistics.median(ours):.2f} s; ratio {ratio:.2f} (best {min(ratios):.2f}, worst "
        f"{max(ratios):.2f}); {verdict} the target of ≤ {TARGET}; CPU-time ratio "
        f"{statistics.median(cpu_ratios):.2f}",
        flush=True,
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--startup", type=int, default=7, help="runs of each start-up command")
    parser.add_argument("--video", type=Path, help="a video file instead of the generated one")
    parser.add_argument("--frames", type=int, default=795)
    args = parser.parse_args()
    env = {k: v for k, v in os.environ.items() if not k.startswith("TRACKLABEL_")}
    print(f"machine: {os.uname().nodename}, {load()}", flush=True)
    print("start-up (no work):", flush=True)
    startup(args.startup, env)
    with tempfile.TemporaryDirectory(prefix="bench-cli-") as tmp_name:
        tmp = Path(tmp_name)
        if args.video is not None:
            video = args.video.resolve()
        else:
            start = time.perf_counter()
            video = make_video(tmp / "moving.avi", args.frames, 768, 576)
            print(f"  generated {video.name} in {time.perf_counter() - start:.1f} s", flush=True)
        print("ingest against a plain OpenCV decode + JPEG loop (new processes, alternating):")
        ingest_rounds(video, args.rounds, tmp, env)
    print(f"machine after: {load()}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
