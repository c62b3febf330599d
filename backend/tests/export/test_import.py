"""Importing ITTO trees written by others: fallbacks without a sidecar, and bad input that must
leave nothing behind (no row, no file)."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from sqlalchemy import func, select

from tests import dbutil
from tests.evaluation.itto_tree import write_video
from tests.videos import frame_image
from tracklabel.db import Database
from tracklabel.errors import Conflict, DomainError, InvalidInput
from tracklabel.export.importer import import_itto
from tracklabel.media import service as media_service
from tracklabel.media.models import Dataset, Video, VideoObject
from tracklabel.media.storage import MediaStore
from tracklabel.tracks.models import Query, Track, TrackRevision

OPTIONS = media_service.IngestOptions(95, 10**9)
W, H, T = 96, 64, 6


def write_tree(
    root: Path, name: str, *, sidecar: bool = True, frames: int = T, masks: bool = False
) -> None:
    """Three tracks (gradient, random, background) of a video with ``frames`` JPEG frames."""
    line = np.stack([np.linspace(5, 40, T)] * 2, axis=-1)
    tracks = line[None] + np.array([[[0, 0]], [[9, 1]], [[20, 2]]])
    visible = np.ones((3, T), bool)
    visible[1, :2] = False  # first visible at 2: the fallback query frame
    visible[2, 3] = False
    write_video(
        root, name, tracks, visible, ["gradient", "random", "background"], width=W, height=H,
        object_ids=[1, 1, None], query_frames=[0, None if not sidecar else 2, 0], sidecar=sidecar,
    )  # fmt: skip
    folder = root / "frames" / name
    folder.mkdir(parents=True)
    for t in range(frames):
        cv2.imwrite(str(folder / f"{t:05d}.jpg"), frame_image(t, W, H))
    if masks:
        (root / "masks" / name).mkdir(parents=True)
        for t in range(T):
            mask = np.zeros((H, W), np.uint8)
            mask[10:30, 10 + t : 40 + t] = 1
            cv2.imwrite(str(root / "masks" / name / f"{t}.png"), mask)


def counts(db: Database) -> tuple[int, ...]:
    with db.session() as s:
        return tuple(
            int(s.scalar(select(func.count()).select_from(m)) or 0)
            for m in (Dataset, Video, VideoObject, Query, Track, TrackRevision)
        )


def media_files(store: MediaStore) -> list[Path]:
    return [p for p in store.root.rglob("*") if p.is_file()]


def test_import_without_sidecar_uses_the_fallbacks(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    root = tmp_path / "public"
    write_tree(root, "cat", sidecar=False)
    (root / "metadata" / "cat.json").unlink()
    with db.session() as s:
        result = import_itto(s, store, root, OPTIONS)
        assert result.dataset.name == "public"
        video, n = result.videos[0]
        assert (video.name, video.num_frames, video.width, video.height, n) == ("cat", T, W, H, 3)
        rows = s.execute(
            select(Query.kind, Query.frame, Query.x, Query.y, Query.object_id, TrackRevision.phase)
            .join(Track, Track.query_id == Query.id)
            .join(TrackRevision, TrackRevision.id == Track.head_revision_id)
            .order_by(Query.id)
        ).all()
    # column 3 where it marks one frame, else the first visible frame; phase 2; no objects
    assert [(k, f, o, p) for k, f, _, _, o, p in rows] == [
        ("gradient", 0, None, 2),
        ("random", 2, None, 2),
        ("background", 0, None, 2),
    ]
    assert rows[1][2:4] == pytest.approx((5 + 9 + 2 * 7, 5 + 1 + 2 * 7))


def test_import_with_sidecar_and_masks(db: Database, store: MediaStore, tmp_path: Path) -> None:
    root = tmp_path / "tree"
    write_tree(root, "dog", masks=True)
    sidecar = root / "annotations" / "dog" / "dog_tracks.json"
    doc = json.loads(sidecar.read_text())
    doc["tracks"][0].update(phase=3, annotators=["Ann"], query_xy=[5.25, 5.75])
    doc["tracks"][2]["object_id"] = 7  # a label the masks do not have
    sidecar.write_text(json.dumps(doc))
    with db.session() as s:
        import_itto(s, store, root, OPTIONS, dataset_name="named")
        queries = s.scalars(select(Query).order_by(Query.id)).all()
        labels = {o.id: o.label for o in s.scalars(select(VideoObject))}
        revisions = s.scalars(select(TrackRevision).order_by(TrackRevision.id)).all()
        video = s.scalars(select(Video)).one()
    assert video.masks_imported_at is not None
    assert [labels.get(q.object_id) for q in queries] == [1, 1, 7]  # type: ignore[arg-type]
    assert (queries[0].x, queries[0].y) == (5.25, 5.75)
    assert queries[0].bbox == [10.0, 10.0, 40.0, 30.0]  # the mask's box at the query frame
    assert [r.phase for r in revisions] == [3, 2, 2]
    assert revisions[0].meta["annotators"] == ["Ann"]
    assert revisions[0].meta["imported_from"]["track_id"] == "dog-0"


def bad_trees(tmp_path: Path) -> list[tuple[str, Path, str]]:
    cases = []

    def case(label: str, message: str) -> Path:
        root = tmp_path / label
        write_tree(root, "a")  # a good first video: its ingest must be undone too
        cases.append((label, root, message))
        return root

    root = case("no-frames", "no frames folder frames/b/")
    write_tree(root, "b")
    for p in (root / "frames" / "b").iterdir():
        p.unlink()
    (root / "frames" / "b").rmdir()
    root = case("frame-count", "the .npy files have 6 frames, frames/b/ 5")
    write_tree(root, "b", frames=T - 1)
    root = case("nan", "contains 1 NaN/inf values")
    write_tree(root, "b")
    path = root / "annotations" / "b" / "b_random.npy"
    data = np.load(path)
    data[0, 3, 0] = np.nan
    np.save(path, data)
    root = case("phase", "sidecar track 1 phase must be 1, 2 or 3, got 7")
    write_tree(root, "b")
    sidecar = root / "annotations" / "b" / "b_tracks.json"
    doc = json.loads(sidecar.read_text())
    doc["tracks"][1]["phase"] = 7
    sidecar.write_text(json.dumps(doc))
    # Only found after "a" and "b" were ingested: the frames are not the annotated size.
    root = case("size", "the annotations are for 200×64, the frames are 96×64")
    write_tree(root, "b")
    meta = root / "metadata" / "b.json"
    meta.write_text(json.dumps({**json.loads(meta.read_text()), "width": 200}))
    root = case("masks", "0.png: size 96x65, the video is 96x64")  # checked after the ingest
    write_tree(root, "b", masks=True)
    cv2.imwrite(str(root / "masks" / "b" / "0.png"), np.zeros((H + 1, W), np.uint8))
    return cases


def test_bad_input_stores_nothing(db: Database, store: MediaStore, tmp_path: Path) -> None:
    for label, root, message in bad_trees(tmp_path):
        with pytest.raises(InvalidInput) as caught, db.session() as s:
            import_itto(s, store, root, OPTIONS)
        assert message in caught.value.detail, (label, caught.value.detail)
        assert counts(db) == (0, 0, 0, 0, 0, 0), label
        assert media_files(store) == [], label


def test_refusals(db: Database, store: MediaStore, tmp_path: Path) -> None:
    with pytest.raises(InvalidInput, match="not a folder"), db.session() as s:
        import_itto(s, store, tmp_path / "nothing", OPTIONS)
    (tmp_path / "empty" / "annotations").mkdir(parents=True)
    with pytest.raises(InvalidInput, match="holds no video folders"), db.session() as s:
        import_itto(s, store, tmp_path / "empty", OPTIONS)
    root = tmp_path / "ok"
    write_tree(root, "a")
    with db.session() as s:
        media_service.create_dataset(s, "taken")
    with pytest.raises(Conflict), db.session() as s:
        import_itto(s, store, root, OPTIONS, dataset_name="taken")
    assert counts(db)[1:] == (0, 0, 0, 0, 0) and media_files(store) == []
    assert issubclass(InvalidInput, DomainError)


def test_the_import_writes_nothing_while_it_decodes(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    # On SQLite one writer holds the whole file: an import that wrote first and then decoded
    # for minutes would make every phase-1 save wait. While frames and masks of every video
    # are being read, another connection must be able to write at once (no busy wait).
    path = dbutil.sqlite_file_or_skip(db.url)
    for name in ("a", "b"):
        write_tree(tmp_path / "itto", name, masks=True)
    seen: list[str] = []

    def progress(what: str, done: int, total: int | None) -> None:
        if done != 1:
            return
        dbutil.assert_writable_now(path)
        seen.append(what)

    with db.session() as s:
        result = import_itto(s, store, tmp_path / "itto", OPTIONS, progress=progress)
        assert [v.name for v, _ in result.videos] == ["a", "b"]
    assert seen == ["frames a", "masks a", "frames b", "masks b"]
    assert counts(db)[:2] == (1, 2)
