"""Benchmark: track assist (issue 12) against exact ground truth, and its speed at 1080p.

1. Accuracy. ``tracklabel synth`` videos (several seeds, 96 frames at 512×384, objects that
   occlude each other and leave the frame), and a real-looking video made of photographs
   (assist_scenes.py), both stored as ingest stores them (JPEG, quality 92) and decoded from
   those JPEGs. For every track, simulated keyframes every K frames (K = 5, 10, 20, plus the
   last frame) taken from the ground truth with 1 px Gaussian noise per axis; every span
   between two consecutive keyframes is proposed alone, as a refiner's request would be, by
   the service's own span logic (search window, crop, retry on whole frames). For each K, over
   the in-between frames where the ground truth is visible, in spans whose two keyframes are
   visible: the share within 2 px (an uncertain frame counts as a miss), the mean and median
   error of the proposed frames, the share proposed but more than 5 px off (the silent
   errors), the share left uncertain, and the compute time per span. Linear interpolation and
   the flow assist side by side. Target: flow beats linear at every K, ≥ 80 % within 2 px at
   K = 10 on the synthetic videos.
2. Speed. A 1080p synthetic video ingested into a media folder; ``assist_span`` (reading and
   decoding the stored JPEGs, as the API does) on spans of 100 frames. Target: well under a
   second.
Usage: ``.venv/bin/python bench/bench_assist.py [--seeds 3] [--quick]``.
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import assist_scenes

from tracklabel import migrate
from tracklabel.assist import frames, service
from tracklabel.assist.engine import Gray, Keyframe, Mode, Status
from tracklabel.db import Database
from tracklabel.media import service as media_service
from tracklabel.media.models import Video as VideoRow
from tracklabel.media.storage import MediaStore
from tracklabel.synth import generate, write_synthetic

KS = (5, 10, 20)
NOISE_PX = 1.0
JPEG_QUALITY = 92  # ingest's default (settings.jpeg_quality)
TARGET_WITHIN_2PX_AT_10 = 80.0


@dataclass
class Tally:
    frames: int = 0
    within: int = 0
    uncertain: int = 0
    wrong: int = 0
    errors: list[float] = field(default_factory=list)
    seconds: list[float] = field(default_factory=list)

    def row(self) -> str:
        n = max(self.frames, 1)
        err = np.array(self.errors) if self.errors else np.array([np.nan])
        return (
            f"{100 * self.within / n:6.1f} % {err.mean():6.2f} {np.median(err):6.2f} "
            f"{100 * self.wrong / n:6.2f} % {100 * self.uncertain / n:6.1f} % "
            f"{1000 * np.mean(self.seconds):7.2f} ms"
        )


@dataclass
class Video:
    name: str
    gray: list[Gray]
    tracks: NDArray[np.floating]  # [N, T, 2]
    occluded: NDArray[np.bool_]  # [N, T]

    @property
    def size(self) -> tuple[int, int]:
        h, w = self.gray[0].shape
        return w, h


def stored_gray(rgb: NDArray[np.uint8]) -> list[Gray]:
    """The frames as ingest stores them (JPEG) and assist reads them (grayscale decode)."""
    out = []
    for frame in rgb:
        ok, buf = cv2.imencode(".jpg", frame[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        assert ok
        out.append(np.asarray(cv2.imdecode(buf, cv2.IMREAD_GRAYSCALE), np.uint8))
    return out


def evaluate(video: Video, rng: np.random.Generator, tallies: dict[tuple[int, Mode], Tally]) -> int:
    """Adds the video's spans to ``tallies``; returns the in-between visible frames of spans
    with a hidden keyframe (neither mode fills those)."""
    w, h = video.size
    t = len(video.gray)

    def read(first: int, last: int, window: frames.Window) -> list[Gray]:
        return [window.crop(video.gray[k]) for k in range(first, last + 1)]

    unfillable = 0
    for k in KS:
        frames = sorted(set(range(0, t, k)) | {t - 1})
        for n in range(len(video.tracks)):
            gt, vis = video.tracks[n], ~video.occluded[n]
            noisy = gt[frames] + rng.normal(0.0, NOISE_PX, (len(frames), 2))
            for (i, a), (j, b) in itertools.pairwise(enumerate(frames)):
                inner = np.arange(a + 1, b)
                seen = inner[vis[inner]]
                if not (vis[a] and vis[b]):
                    unfillable += len(seen)
                    continue
                keys = [
                    Keyframe(a, float(noisy[i, 0]), float(noisy[i, 1]), True),
                    Keyframe(b, float(noisy[j, 0]), float(noisy[j, 1]), True),
                ]
                for mode in Mode:
                    began = time.perf_counter()
                    parts, _ = service.propose_span(read, w, h, keys, a, b, mode)
                    tally = tallies.setdefault((k, mode), Tally())
                    tally.seconds.append(time.perf_counter() - began)
                    part = parts[0]
                    rows = seen - a
                    proposed = part.status[rows] == Status.proposed
                    err = np.linalg.norm(part.xy[rows][proposed] - gt[seen][proposed], axis=1)
                    tally.frames += len(seen)
                    tally.within += int((err < 2.0).sum())
                    tally.wrong += int((err > 5.0).sum())
                    tally.uncertain += int((~proposed).sum())
                    tally.errors += err.tolist()
    return unfillable


def report(title: str, tallies: dict[tuple[int, Mode], Tally], unfillable: int) -> None:
    print(f"\n{title}")
    print(
        f"{'K':>3} {'mode':<7} {'frames':>7} {'≤2 px':>8} {'mean':>6} {'median':>6} "
        f"{'>5 px':>8} {'uncert.':>8} {'per span':>10}"
    )
    for k in KS:
        for mode in Mode:
            tally = tallies[(k, mode)]
            print(f"{k:>3} {mode.value:<7} {tally.frames:>7} {tally.row()}")
    print(
        f"(in-between visible frames in spans with a hidden keyframe, filled by neither: "
        f"{unfillable})"
    )


def verdict(tallies: dict[tuple[int, Mode], Tally]) -> bool:
    def share(k: int, mode: Mode) -> float:
        t = tallies[(k, mode)]
        return 100 * t.within / max(t.frames, 1)

    beats = all(share(k, Mode.flow) > share(k, Mode.linear) for k in KS)
    at10 = share(10, Mode.flow)
    ok = beats and at10 >= TARGET_WITHIN_2PX_AT_10
    print(
        f"target: flow beats linear at every K: {'yes' if beats else 'NO'}; "
        f"≥ {TARGET_WITHIN_2PX_AT_10:.0f} % within 2 px at K = 10: {at10:.1f} % → "
        f"{'met' if ok else 'MISSED'}"
    )
    return ok


@dataclass(frozen=True)
class HdVideo:
    name: str
    frames_dir: Path
    tracks: NDArray[np.floating]  # [N, T, 2]
    occluded: NDArray[np.bool_]
    slow: NDArray[np.bool_]  # [N] background points: followed through the whole span


def hd_synth(tmp: Path) -> HdVideo:
    synth = generate(11, 101, 1920, 1080, num_objects=3, points_per_object=8, background_points=8)
    paths = write_synthetic(synth, tmp / "hd-synth", name="hd-synth")
    slow = synth.point_object_ids == 0
    return HdVideo("synth", paths.frames_dir, synth.target_points, synth.occluded, slow)


def hd_photos(tmp: Path) -> HdVideo:
    scene = assist_scenes.render(1, num_frames=101, width=1920, height=1080, points=8)
    folder = tmp / "hd-photos"
    folder.mkdir()
    for t, frame in enumerate(scene.frames):
        cv2.imwrite(str(folder / f"{t}.png"), frame[..., ::-1], [cv2.IMWRITE_PNG_COMPRESSION, 1])
    return HdVideo("photos", folder, scene.tracks, scene.occluded, scene.layer == 0)


def speed_1080p(tmp: Path, spans: int, videos: list[HdVideo]) -> None:
    """assist_span on stored (ingested) 1080p JPEGs, 100-frame spans (101 frames read each)."""
    url = f"sqlite:///{tmp / 'bench.sqlite'}"
    migrate.upgrade(url)
    db = Database(url)
    store = MediaStore(tmp / "media")
    with db.session() as s:
        ds = media_service.create_dataset(s, "bench-assist")
    for hd in videos:
        with db.session() as s:
            options = media_service.IngestOptions(JPEG_QUALITY, 10**11)
            dataset = media_service.get_dataset(s, ds.id)
            video = media_service.ingest(
                s, store, dataset, hd.frames_dir, options, name=hd.name
            ).video
            s.expunge(video)
        size = np.mean(
            [
                store.frame_path(video.storage_key, t, video.frame_format).stat().st_size
                for t in range(101)
            ]
        )
        print(f"\n1080p {hd.name}: stored JPEGs {size / 1024:.0f} KB a frame on average")
        _time_spans(store, video, hd, spans)
    db.dispose()


def _time_spans(store: MediaStore, video: VideoRow, hd: HdVideo, spans: int) -> None:
    vis = ~hd.occluded
    ends = [n for n in range(len(vis)) if vis[n, 0] and vis[n, 100]]
    # Points that are followed through the whole span (more tracking work) and points on fast,
    # turning objects (chains often cut early), half and half.
    slow = [n for n in ends if hd.slow[n]][: spans // 2]
    tracks = slow + [n for n in ends if n not in slow][: spans - len(slow)]
    runs = (
        ("flow, cold", Mode.flow, True),
        ("flow, warm", Mode.flow, False),
        ("linear", Mode.linear, True),
    )
    for label, mode, cold in runs:
        times, cpu, proposed = [], [], []
        for n in tracks:
            gt = hd.tracks[n]
            keys = [
                Keyframe(0, float(gt[0, 0]), float(gt[0, 1]), True),
                Keyframe(100, float(gt[100, 0]), float(gt[100, 1]), True),
            ]
            if cold:  # nothing decoded yet (the first request on a span)
                frames.cache.clear()
            began = time.process_time()  # every thread of the process: the work, whatever the load
            result = service.assist_span(store, video, keys, (0, 100), mode)
            cpu.append(time.process_time() - began)
            times.append(result.seconds)
            proposed.append(int((result.status == Status.proposed).sum()))
        t, c = np.array(times) * 1000, np.array(cpu) * 1000
        print(
            f"  100-frame span, {label:<10}: p50 {np.median(t):6.1f} ms, max {t.max():6.1f} ms "
            f"wall; CPU p50 {np.median(c):6.1f} ms; {len(t)} spans, proposed frames per span: "
            f"{proposed}"
        )
    print(
        "  (cold: 101 stored JPEGs read and decoded; warm: the same span again, frames decoded "
        "by the previous request; CPU counts every thread: on an idle 2-core machine the wall "
        "time of a cold span is about CPU / 2, decoding being most of it)"
    )


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="2 seeds, no real-looking video")
    args = parser.parse_args()
    seeds = 2 if args.quick else args.seeds
    load = os.getloadavg()
    print(
        f"load average at start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} ({os.cpu_count()} cores)"
    )
    began = time.perf_counter()

    tallies: dict[tuple[int, Mode], Tally] = {}
    unfillable = 0
    for seed in range(seeds):
        synth = generate(seed, 96, 512, 384)
        video = Video(
            f"synth-{seed}", stored_gray(synth.frames), synth.target_points, synth.occluded
        )
        unfillable += evaluate(video, np.random.default_rng(1000 + seed), tallies)
    report(
        f"synthetic: {seeds} videos × 96 frames at 512×384 (tracklabel synth, seeds "
        f"0..{seeds - 1})",
        tallies,
        unfillable,
    )
    ok = verdict(tallies)

    if not args.quick:
        if assist_scenes.available():
            real: dict[tuple[int, Mode], Tally] = {}
            scene = assist_scenes.render(0)
            video = Video("photos", stored_gray(scene.frames), scene.tracks, scene.occluded)
            left = evaluate(video, np.random.default_rng(2000), real)
            report(
                f"real-looking: photographs, 96 frames at 640×480, {len(scene.tracks)} tracks",
                real,
                left,
            )
        else:
            print(f"\nreal-looking video skipped: {assist_scenes.DATA} is missing")

    with tempfile.TemporaryDirectory() as tmp:
        hd = [hd_synth(Path(tmp))]
        if not args.quick and assist_scenes.available():
            hd.append(hd_photos(Path(tmp)))
        speed_1080p(Path(tmp), 4 if args.quick else 10, hd)
    load = os.getloadavg()
    print(
        f"load average at end: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; "
        f"{time.perf_counter() - began:.0f} s"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
