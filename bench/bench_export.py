"""Benchmark: exporting a dataset from the database in every format, and its statistics.

Builds, in a temporary directory (SQLite + media folder, not timed), 6 synthetic videos of
100 frames at 640×360 with masks and ~100 tracks each (a phase-1 and a phase-2 revision per
track), then times: the plan, the ITTO folder, the streamed ITTO zip, the TAP-Vid pickle (written
through the streaming pipe, as the API does), the CSV, the DB statistics, import-itto of the
exported folder and import-tapvid of the exported pickle. For the streamed downloads it also
reports the peak traced memory next to the size of what was streamed, which shows that neither
archive is ever held whole.
Usage: ``.venv/bin/python bench/bench_export.py [--videos 6] [--frames 100]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))

from tracklabel import migrate
from tracklabel.db import Database
from tracklabel.export import service
from tracklabel.export.importer import import_itto
from tracklabel.export.policy import RevisionPolicy
from tracklabel.export.stats import dataset_stats
from tracklabel.export.tapvid_import import import_tapvid
from tracklabel.media import service as media_service
from tracklabel.media.storage import MediaStore
from tracklabel.queries import mask_import
from tracklabel.queries import repository as query_repository
from tracklabel.synth import generate, write_synthetic
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import encode_points

W, H = 640, 360
OPTIONS = media_service.IngestOptions(90, 10**10)


def build(db: Database, store: MediaStore, tmp: Path, videos: int, frames: int) -> None:
    with db.session() as s:
        dataset = media_service.create_dataset(s, "bench")
    for k in range(videos):
        synth = generate(k, frames, W, H, num_objects=3, points_per_object=28, background_points=16)
        paths = write_synthetic(synth, tmp / f"v{k}", name=f"v{k}")
        with db.session() as s:
            ds = media_service.get_dataset(s, dataset.id)
            video = media_service.ingest(
                s, store, ds, paths.frames_dir, OPTIONS, name=f"v{k}"
            ).video
            mask_import.import_mask_dir(s, store, video, paths.masks_dir)
            objects = query_repository.objects_by_label(s, video.id)
            visible = ~synth.occluded
            for i, label in enumerate(synth.point_object_ids):
                qf = int(synth.query_points[i, 0])
                obj = objects.get(int(label)) if label else None
                kind = "background" if label == 0 else ("gradient", "random")[i % 2]
                q = Query(
                    video_id=video.id,
                    object_id=obj.id if obj else None,
                    kind=kind,
                    frame=qf,
                    x=float(synth.target_points[i, qf, 0]),
                    y=float(synth.target_points[i, qf, 1]),
                )
                s.add(q)
                s.flush()
                track = Track(query_id=q.id, video_id=video.id)
                s.add(track)
                s.flush()
                for phase, noise in ((1, 2.0), (2, 0.0)):
                    points = encode_points(synth.target_points[i] + noise, visible[i])
                    s.add(
                        TrackRevision(
                            track_id=track.id, phase=phase, num_frames=frames, points=points
                        )
                    )
            s.flush()


def timed(label: str, run: Callable[[], object]) -> object:
    start = time.perf_counter()
    result = run()
    print(f"  {label:<28} {time.perf_counter() - start:6.2f} s")
    return result


def drain(chunks: Iterator[bytes]) -> int:
    return sum(len(c) for c in chunks)


def streamed(label: str, make: Callable[[], Iterator[bytes]]) -> None:
    tracemalloc.start()
    start = time.perf_counter()
    size = drain(make())
    elapsed = time.perf_counter() - start
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(
        f"  {label:<28} {elapsed:6.2f} s  {size / 1e6:8.1f} MB streamed, "
        f"peak traced memory {peak / 1e6:.1f} MB (tracing slows this run)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--videos", type=int, default=6)
    parser.add_argument("--frames", type=int, default=100)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        url = f"sqlite:///{tmp / 'bench.sqlite3'}"
        migrate.upgrade(url)
        db = Database(url)
        store = MediaStore(tmp / "media")
        start = time.perf_counter()
        build(db, store, tmp / "src", args.videos, args.frames)
        print(f"built {args.videos} videos × {args.frames} frames in ", end="")
        print(f"{time.perf_counter() - start:.1f} s (not timed)")

        def plan() -> service.ExportPlan:
            with db.session() as s:
                return service.plan_export(
                    s, service.find_dataset(s, "bench"), RevisionPolicy.accepted
                )

        p = timed("plan", plan)
        assert isinstance(p, service.ExportPlan)
        print(f"  ({p.num_tracks} tracks, {p.total_frames} frames)")
        F = service.ExportFormat
        timed(
            "ITTO folder",
            lambda: service.export_to_path(db.session, store, p, F.itto, tmp / "itto"),
        )
        timed(
            "CSV file", lambda: service.export_to_path(db.session, store, p, F.csv, tmp / "t.csv")
        )
        timed("TAP-Vid file", lambda: service.export_to_path(db.session, store, p, F.tapvid, tmp))
        for fmt in (F.itto, F.tapvid):

            def download(fmt: service.ExportFormat = fmt) -> Iterator[bytes]:
                with db.session() as s:
                    d = service.download(s, db.session, store, p.dataset_id, fmt, p.policy)
                return d.chunks

            streamed(f"{fmt.value} download", download)
        timed("DB statistics", lambda: dataset_stats(db.session, p))

        def reimport() -> None:
            with db.session() as s:
                import_itto(s, store, tmp / "itto", OPTIONS, dataset_name="again")

        timed("import-itto of the folder", reimport)

        def reimport_tapvid() -> None:
            with db.session() as s:
                import_tapvid(s, store, tmp / "bench_tapvid.pkl", OPTIONS, dataset_name="again-tv")

        timed("import-tapvid of the pickle", reimport_tapvid)
        np.testing.assert_equal(
            np.load(tmp / "itto/annotations/v0/v0_gradient.npy").shape[1], args.frames
        )
        db.dispose()


if __name__ == "__main__":
    main()
