"""ITTO export → import → export gives the same files; TAP-Vid and CSV hold the same tracks."""

from __future__ import annotations

import csv
import json
import pickle
from pathlib import Path

import cv2
import numpy as np
from sqlalchemy import func, select

from tests.export.builder import OPTIONS, BuiltDataset, H, T, W
from tracklabel.db import Database
from tracklabel.export import service
from tracklabel.export.importer import import_itto
from tracklabel.export.plan import ExportPlan
from tracklabel.export.policy import RevisionPolicy
from tracklabel.export.service import ExportFormat
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.tracks.models import TrackRevision


def export(
    db: Database,
    store: MediaStore,
    name: str,
    fmt: ExportFormat,
    out: Path,
    policy: RevisionPolicy = RevisionPolicy.accepted,
) -> tuple[Path, ExportPlan]:
    with db.session() as s:
        plan = service.plan_export(s, service.find_dataset(s, name), policy)
    return service.export_to_path(db.session, store, plan, fmt, out), plan


def sidecar_tracks(root: Path, video: str) -> list[dict[str, object]]:
    doc = json.loads((root / "annotations" / video / f"{video}_tracks.json").read_text())
    assert doc["video"] == video and (doc["width"], doc["height"], doc["num_frames"]) == (W, H, T)
    tracks: list[dict[str, object]] = doc["tracks"]
    return tracks


def test_itto_layout(built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path) -> None:
    root, plan = export(db, store, "synth", ExportFormat.itto, tmp_path / "out")
    assert [(s.video, s.reason) for s in plan.skipped] == [
        ("alpha", "no revision"),
        ("beta", "no revision"),
    ]
    alpha = built.videos["alpha"]
    with db.session() as s:
        key = s.get(Video, alpha.video_id).storage_key  # type: ignore[union-attr]
    for t in range(T):  # the stored JPEGs, byte for byte
        assert (root / f"frames/alpha/{t}.jpg").read_bytes() == store.frame_path(
            key, t, "jpeg"
        ).read_bytes()
    ann = root / "annotations"
    assert sorted(p.name for p in (ann / "alpha").iterdir()) == [
        "alpha_background.npy",
        "alpha_gradient.npy",
        "alpha_random.npy",
        "alpha_tracks.json",
    ]
    # All three files always (FORMATS.md), an empty [0, T, 4] one for a kind without tracks:
    # a reader that opens all three must not fail.
    empty = np.load(ann / "beta" / "beta_background.npy", allow_pickle=False)
    assert empty.shape == (0, T, 4) and empty.dtype == np.float32
    assert not (root / "masks" / "beta").exists()
    masks = sorted((root / "masks" / "alpha").iterdir(), key=lambda p: int(p.stem))
    assert [p.name for p in masks] == [f"{t}.png" for t in range(T)]
    mask0 = cv2.imread(str(masks[0]), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(mask0, alpha.synth.masks[0])

    meta = json.loads((root / "metadata" / "alpha.json").read_text())
    assert set(meta) == {"fps", "width", "height", "num_frames", "source", "frames_sha256"}
    assert (meta["width"], meta["height"], meta["num_frames"]) == (W, H, T)
    manifest = json.loads((root / "export.json").read_text())
    assert manifest["revision_policy"] == "accepted" and len(manifest["skipped_tracks"]) == 2

    # Rows: gradient, random (+ manual), background; each kind's rows in query order.
    kinds = alpha.kinds
    order = [
        i
        for f in ("gradient", "random", "background")
        for i in range(len(kinds))
        if {"manual": "random"}.get(kinds[i], kinds[i]) == f
    ]
    arrays = [
        np.load(ann / "alpha" / f"alpha_{k}.npy") for k in ("gradient", "random", "background")
    ]
    data = np.concatenate(arrays)
    assert data.dtype == np.float32 and data.shape == (len(kinds), T, 4)
    synth = alpha.synth
    visible = alpha.visible[order]
    np.testing.assert_array_equal(data[..., 2], visible)
    np.testing.assert_array_equal(data[..., :2][visible], synth.target_points[order][visible])
    assert np.isfinite(data).all()
    query_frames = alpha.query_frames[order]
    np.testing.assert_array_equal(np.argmax(data[..., 3], axis=1), query_frames)
    assert data[..., 3].sum() == len(kinds)
    # Occluded frames carry the last visible position (the synthetic truth moves on under
    # them), or the query point before the first visible frame.
    carried = 0
    for n in range(len(order)):
        qxy = synth.target_points[order[n], query_frames[n]]
        for t in range(T):
            if visible[n, t]:
                continue
            seen = [s for s in range(t) if visible[n, s]]
            expected = data[n, seen[-1], :2] if seen else qxy
            np.testing.assert_array_equal(data[n, t, :2], expected)
            carried += 1
    assert carried >= 10 and not visible[order.index(2), :3].any()

    tracks = sidecar_tracks(root, "alpha")
    assert [t["kind"] for t in tracks] == [kinds[i] for i in order]
    assert [t["row"] for t in tracks[: len(arrays[0])]] == list(range(len(arrays[0])))
    first = tracks[0]
    assert first["phase"] == 2 and first["annotators"] == ["Crowd Worker", "expert"]
    assert first["machine_frames"] == [3, 4]  # from the revision's meta
    assert first["confirmed_frames"] == [8, 9]
    assert "machine_frames" not in tracks[1] and "confirmed_frames" not in tracks[1]
    assert "unlabelled_frames" not in first  # unconfirmed frames are kept by default
    objects = [t["object_id"] for t in tracks]
    assert objects == [int(synth.point_object_ids[i]) or None for i in order]
    for n in (0, order.index(2)):
        assert tracks[n]["query_frame"] == query_frames[n]
        assert tracks[n]["query_xy"] == [
            float(v) for v in synth.target_points[order[n], query_frames[n]]
        ]


def test_itto_round_trip_is_exact(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    first, _ = export(db, store, "synth", ExportFormat.itto, tmp_path / "first")
    with db.session() as s:
        result = import_itto(s, store, first, OPTIONS, dataset_name="again")
        assert [(v.name, n) for v, n in result.videos] == [
            ("alpha", len(built.videos["alpha"].kinds)),
            ("beta", len(built.videos["beta"].kinds)),
        ]
    again, plan = export(db, store, "again", ExportFormat.itto, tmp_path / "again")
    assert plan.skipped == []
    for video in ("alpha", "beta"):
        folder = first / "annotations" / video
        for npy in sorted(folder.glob("*.npy")):
            assert npy.read_bytes() == (again / "annotations" / video / npy.name).read_bytes()
        ids = {"track_id", "revision_id"}
        a = [{k: v for k, v in t.items() if k not in ids} for t in sidecar_tracks(first, video)]
        b = [{k: v for k, v in t.items() if k not in ids} for t in sidecar_tracks(again, video)]
        assert a == b
        m1, m2 = (
            json.loads((r / "metadata" / f"{video}.json").read_text()) for r in (first, again)
        )
        assert {k: m1[k] for k in ("fps", "width", "height", "num_frames")} == {
            k: m2[k] for k in ("fps", "width", "height", "num_frames")
        }
    for t in range(T):
        mask_a, mask_b = (
            cv2.imread(str(r / f"masks/alpha/{t}.png"), cv2.IMREAD_UNCHANGED)
            for r in (first, again)
        )
        np.testing.assert_array_equal(mask_a, mask_b)
    with db.session() as s:
        metas = s.scalars(select(TrackRevision.meta).order_by(TrackRevision.id.desc())).first()
        assert metas is not None and metas["source"] == "import-itto"


def test_tapvid_pickle(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    root, _ = export(db, store, "synth", ExportFormat.itto, tmp_path / "itto")
    path, _ = export(db, store, "synth", ExportFormat.tapvid, tmp_path)
    assert path == tmp_path / "synth_tapvid.pkl"
    with path.open("rb") as f:
        assert f.read(2) == b"\x80\x04"  # protocol 4
        f.seek(0)
        data = pickle.load(f)
    assert list(data) == ["alpha", "beta"]
    for name, entry in data.items():
        assert set(entry) == {"video", "points", "occluded", "provenance"}
        video, points, occluded = entry["video"], entry["points"], entry["occluded"]
        assert video.dtype == np.uint8 and video.shape == (T, H, W, 3)
        synth = built.videos[name].synth
        assert np.abs(video.astype(int) - synth.frames.astype(int)).mean() < 3  # RGB, JPEG-close
        assert points.dtype == np.float32 and occluded.dtype == np.bool_
        itto = np.concatenate(
            [
                np.load(p)
                for k in ("gradient", "random", "background")
                if (p := root / "annotations" / name / f"{name}_{k}.npy").exists()
            ]
        )
        np.testing.assert_allclose(points * np.array([W, H]), itto[..., :2], rtol=0, atol=1e-4)
        np.testing.assert_array_equal(occluded, itto[..., 2] == 0)
        assert occluded.sum() == (~built.videos[name].visible).sum()


def test_csv_rows(built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path) -> None:
    root, _ = export(db, store, "synth", ExportFormat.itto, tmp_path / "itto")
    path, plan = export(db, store, "synth", ExportFormat.csv, tmp_path / "tracks.csv")
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == plan.num_tracks * T
    assert list(rows[0]) == [
        "video", "track_id", "kind", "object_id", "frame", "x", "y", "visible", "phase",
        "revision_id", "provenance",
    ]  # fmt: skip
    tracks = sidecar_tracks(root, "alpha")
    itto = np.concatenate(
        [
            np.load(root / f"annotations/alpha/alpha_{k}.npy")
            for k in ("gradient", "random", "background")
        ]
    )
    alpha = [r for r in rows if r["video"] == "alpha"]
    for n, track in enumerate(tracks):
        mine = alpha[n * T : (n + 1) * T]
        assert {r["track_id"] for r in mine} == {track["track_id"]}
        assert [int(r["frame"]) for r in mine] == list(range(T))
        assert mine[0]["kind"] == track["kind"] and mine[0]["phase"] == "2"
        assert mine[0]["object_id"] == (
            "" if track["object_id"] is None else str(track["object_id"])
        )
        xs = np.array([np.float32(r["x"]) for r in mine])
        np.testing.assert_array_equal(xs, itto[n, :, 0])  # the shortest decimal reads back exactly
        assert [int(r["visible"]) for r in mine] == itto[n, :, 2].astype(int).tolist()


def test_policy_through_the_database(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    track_id = built.videos["alpha"].track_ids[0]
    with db.session() as s:
        phase1 = s.scalar(
            select(TrackRevision.id).where(
                TrackRevision.track_id == track_id, TrackRevision.phase == 1
            )
        )
        from tracklabel.tracks.models import Track

        track = s.get(Track, track_id)
        assert track is not None
        track.accepted_revision_id = phase1
    with db.session() as s:
        ds = service.find_dataset(s, "synth")
        accepted = service.plan_export(s, ds, RevisionPolicy.accepted)
        only3 = service.plan_export(s, ds, RevisionPolicy.phase3)
        only1 = service.plan_export(s, ds, RevisionPolicy.phase1)
        total = s.scalar(select(func.count()).select_from(TrackRevision))
    picked = {t.track_id: t for v in accepted.videos for t in v.tracks}
    assert picked[track_id].revision_id == phase1 and picked[track_id].phase == 1
    assert picked[track_id].annotators == ("Crowd Worker",)  # the chain ends at phase 1
    assert only3.num_tracks == 0 and {s.reason for s in only3.skipped} == {
        "no revision",
        "no phase-3 revision",
    }
    assert only1.num_tracks == accepted.num_tracks and total == 2 * accepted.num_tracks
