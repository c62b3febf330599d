"""Gold import: every accepted form (FORMATS.md "Kubric point tracks"), through the real importer
into the database, and every refusal stores nothing."""

from __future__ import annotations

import os
import pickle
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from sqlalchemy import func, select
from typer.testing import CliRunner

from tracklabel import cli
from tracklabel.db import Database
from tracklabel.errors import Conflict, InvalidInput
from tracklabel.gold import repository
from tracklabel.gold.importer import GoldOptions, import_kubric
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.media import service as media_service
from tracklabel.media.models import Dataset, Video, VideoObject
from tracklabel.media.storage import MediaStore
from tracklabel.synth import SynthVideo, generate, write_synthetic
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import decode_points

INGEST = media_service.IngestOptions(95, 10**9)


@pytest.fixture(scope="module")
def clip() -> SynthVideo:
    return generate(3, 10, 96, 80, num_objects=2, points_per_object=6, background_points=4)


def _import(db: Database, store: MediaStore, path: Path, **kw: Any) -> int:
    dataset = kw.pop("dataset", "gold")
    with db.session() as s:
        result = import_kubric(s, store, path, INGEST, dataset, GoldOptions(**kw))
        return result.dataset.id


def _stored(db: Database, dataset_id: int) -> list[tuple[Video, list[tuple[GoldTrack, Query]]]]:
    with db.session() as s:
        videos = list(s.scalars(select(Video).where(Video.dataset_id == dataset_id)))
        return [
            (v, [(g, q) for g, _t, q in repository.gold_tracks_of_video(s, v.id)]) for v in videos
        ]


def _gt(g: GoldTrack) -> np.ndarray:
    return decode_points(g.points, g.num_frames)


def _nothing_stored(db: Database, store: MediaStore) -> None:
    with db.session() as s:
        for model in (Dataset, Video, Track, GoldVideo, GoldTrack):
            assert s.scalar(select(func.count()).select_from(model)) == 0, model
    videos = store.root / "videos"
    assert not videos.exists() or not any(videos.iterdir())


def _kubric_dict(v: SynthVideo) -> dict[str, np.ndarray]:
    return {
        "video": v.frames,
        "target_points": v.target_points,
        "occluded": v.occluded,
        "query_points": v.query_points,
    }


def test_synth_output_imports_with_masks_objects_and_exact_ground_truth(
    db: Database, store: MediaStore, tmp_path: Path, clip: SynthVideo
) -> None:
    paths = write_synthetic(clip, tmp_path / "s", name="s")
    ds = _import(db, store, paths.root)
    [(video, tracks)] = _stored(db, ds)
    assert (video.name, video.width, video.height, video.num_frames) == ("s", 96, 80, 10)
    assert video.fps == clip.fps and video.masks_imported_at is not None
    assert len(tracks) == clip.target_points.shape[0]
    with db.session() as s:
        gold = s.get(GoldVideo, video.id)
        assert gold is not None and gold.source_format == "synth" and gold.meta["seed"] == 3
        labels = {o.id: o.label for o in s.scalars(select(VideoObject))}
        # Ground truth is never a revision (revisions are visible to every staff member).
        assert s.scalar(select(func.count()).select_from(TrackRevision)) == 0
    for g, q in tracks:
        k = g.source_row
        t, y, x = clip.query_points[k]
        assert (q.frame, q.x, q.y) == (int(t), pytest.approx(x), pytest.approx(y))
        pts = _gt(g)
        vis = ~clip.occluded[k]
        np.testing.assert_array_equal(pts[:, 2] > 0.5, vis)
        np.testing.assert_allclose(pts[vis, :2], clip.target_points[k][vis])
        obj = int(clip.point_object_ids[k])
        if obj:
            assert labels[q.object_id] == obj and q.kind == "random"
            x0, y0, x1, y1 = q.bbox
            assert x0 <= q.x < x1 and y0 <= q.y < y1  # the object's box at the query frame
        else:
            assert q.object_id is None and q.bbox is None and q.kind == "background"


def test_kubric_npz_query_points_are_t_y_x(
    db: Database, store: MediaStore, tmp_path: Path, clip: SynthVideo
) -> None:
    data = _kubric_dict(clip)
    # A track queried later than its first visible frame, so t is not always the same.
    k = int(np.flatnonzero((~clip.occluded).sum(axis=1) >= 3)[0])
    late = int(np.flatnonzero(~clip.occluded[k])[-1])
    x, y = clip.target_points[k, late]
    query = clip.query_points.copy()
    query[k] = (late, y, x)
    data["query_points"] = query
    path = tmp_path / "movi.npz"
    np.savez(path, **data)
    [(video, tracks)] = _stored(db, _import(db, store, path, name="movi-0"))
    assert video.name == "movi-0" and video.fps == 12.0
    by_row = {g.source_row: q for g, q in tracks}
    q = by_row[k]
    assert (q.frame, q.x, q.y) == (late, pytest.approx(float(x)), pytest.approx(float(y)))
    with db.session() as s:
        assert s.get(GoldVideo, video.id).source_format == "kubric-npz"  # type: ignore[union-attr]


def test_query_points_in_x_y_order_are_refused_with_a_hint(
    db: Database, store: MediaStore, tmp_path: Path, clip: SynthVideo
) -> None:
    data = _kubric_dict(clip)
    data["query_points"] = clip.query_points[:, [0, 2, 1]]  # (t, x, y): wrong
    path = tmp_path / "swapped.npz"
    np.savez(path, **data)
    with pytest.raises(InvalidInput, match=r"look like \(t, x, y\).*\(t, y, x\)"):
        _import(db, store, path)
    _nothing_stored(db, store)


def test_kubric_pickle_with_a_float_video(
    db: Database, store: MediaStore, tmp_path: Path, clip: SynthVideo
) -> None:
    data = _kubric_dict(clip)
    data["video"] = clip.frames.astype(np.float32) / 127.5 - 1.0
    path = tmp_path / "movi.pkl"
    path.write_bytes(pickle.dumps(data, protocol=4))
    [(video, tracks)] = _stored(db, _import(db, store, path))
    assert video.name == "movi" and len(tracks) == clip.target_points.shape[0]
    with db.session() as s:
        assert s.get(GoldVideo, video.id).source_format == "kubric-pickle"  # type: ignore[union-attr]


def _cotracker(root: Path, v: SynthVideo, name: str = "seq0") -> Path:
    seq = root / name
    (seq / "frames").mkdir(parents=True)
    for t, rgb in enumerate(v.frames):
        cv2.imwrite(str(seq / "frames" / f"{t:03d}.png"), np.ascontiguousarray(rgb[..., ::-1]))
    # As CoTracker's data stores it: np.save of a dict; the flag means *occluded*.
    np.save(seq / f"{name}.npy", {"coords": v.target_points, "visibility": v.occluded})
    return seq


def test_cotracker_layout_stored_flag_means_occluded(
    db: Database, store: MediaStore, tmp_path: Path, clip: SynthVideo
) -> None:
    root = tmp_path / "cotracker"
    _cotracker(root, clip, "seq0")
    _cotracker(root, generate(4, 10, 96, 80, num_objects=1, points_per_object=3), "seq1")
    stored = _stored(db, _import(db, store, root))
    assert sorted(v.name for v, _ in stored) == ["seq0", "seq1"]
    video, tracks = next(item for item in stored if item[0].name == "seq0")
    assert len(tracks) == clip.target_points.shape[0]
    for g, q in tracks:
        k = g.source_row
        vis = ~clip.occluded[k]
        np.testing.assert_array_equal(_gt(g)[:, 2] > 0.5, vis)
        first = int(np.argmax(vis))  # no query points in this layout: the first visible frame
        assert q.frame == first
        assert (q.x, q.y) == tuple(pytest.approx(float(c)) for c in clip.target_points[k, first])
    with db.session() as s:
        assert s.get(GoldVideo, video.id).source_format == "cotracker"  # type: ignore[union-attr]


class _Exploit:
    """Pickles as a call to os.system; unpickling it with pickle.load would run the command."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[Any, tuple[str]]:
        return (os.system, (f"touch {self.marker}",))


def test_malicious_pickle_is_refused_before_anything_runs(
    db: Database, store: MediaStore, tmp_path: Path, clip: SynthVideo
) -> None:
    marker = tmp_path / "pwned"
    data: dict[str, Any] = _kubric_dict(clip)
    data["extra"] = _Exploit(marker)
    path = tmp_path / "evil.pkl"
    path.write_bytes(pickle.dumps(data, protocol=4))
    with pytest.raises(InvalidInput, match=r"posix.system|os.system|only numpy arrays"):
        _import(db, store, path)
    assert not marker.exists()
    _nothing_stored(db, store)


def test_malicious_cotracker_npy_is_refused_before_anything_runs(
    db: Database, store: MediaStore, tmp_path: Path, clip: SynthVideo
) -> None:
    marker = tmp_path / "pwned"
    seq = _cotracker(tmp_path / "ct", clip, "evil")
    np.save(seq / "evil.npy", {"coords": clip.target_points, "visibility": _Exploit(marker)})
    with pytest.raises(InvalidInput, match="only numpy arrays"):
        _import(db, store, seq)
    assert not marker.exists()
    _nothing_stored(db, store)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"occluded": "all"}, r"row 0 is occluded at its query frame"),
        ({"query_t": 2.5}, r"query frame 2.5, not a frame index"),
        ({"normalised": True}, r"in \[-1, 1\]; Kubric tracks must be in pixels"),
        ({"far": True}, r"outside the 96×80 frame"),
        ({"nan": True}, r"visible at frame .* not finite"),
    ],
)
def test_bad_files_are_refused_with_a_clear_message(
    db: Database,
    store: MediaStore,
    tmp_path: Path,
    clip: SynthVideo,
    change: dict[str, Any],
    message: str,
) -> None:
    data = _kubric_dict(clip)
    data = {k: v.copy() for k, v in data.items()}
    if change.get("occluded"):
        data["occluded"][0] = True
    if "query_t" in change:
        data["query_points"][0, 0] = change["query_t"]
    if change.get("normalised"):
        data["target_points"] /= 1000.0
        data["query_points"][:, 1:] /= 1000.0
    if change.get("far"):
        t = int(data["query_points"][0, 0])
        data["target_points"][0, t, 0] = 200.0
        data["query_points"][0, 2] = 200.0
    if change.get("nan"):
        vis = np.flatnonzero(~data["occluded"][0])
        data["target_points"][0, vis[-1]] = np.nan
    path = tmp_path / "bad.npz"
    np.savez(path, **data)
    with pytest.raises(InvalidInput, match=message):
        _import(db, store, path)
    _nothing_stored(db, store)


def test_fit_to_size_crops_and_scales_the_ground_truth_exactly(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    """A 96×96 clip fitted to 160×90: scale 5/3, crop 10 px off the top and bottom."""
    v = generate(11, 8, 96, 96, num_objects=2, points_per_object=8, background_points=8)
    path = tmp_path / "sq.npz"
    np.savez(path, **_kubric_dict(v))
    [(video, tracks)] = _stored(db, _import(db, store, path, size=(160, 90)))
    assert (video.width, video.height) == (160, 90)
    s = 160 / 96
    for g, q in tracks:
        k = g.source_row
        expect = v.target_points[k] * s - np.array([0.0, 35.0])  # (160 - 90) / 2 = 35
        inside = (expect[:, 1] >= 0) & (expect[:, 1] < 90)
        vis = ~v.occluded[k] & inside
        pts = _gt(g)
        np.testing.assert_array_equal(pts[:, 2] > 0.5, vis)
        np.testing.assert_allclose(pts[vis, :2], expect[vis], atol=1e-3)
        assert 0 <= q.y < 90
    # The frames show the same content where it was: the crop of the scaled source.
    scaled = cv2.resize(v.frames[0], (160, 160), interpolation=cv2.INTER_CUBIC)[35:125]
    jpeg = cv2.imread(str(store.frame_path(video.storage_key, 0, video.frame_format)))[..., ::-1]
    assert np.abs(jpeg.astype(int) - scaled.astype(int)).mean() < 6


def test_gold_goes_in_a_dataset_without_real_videos(
    db: Database, store: MediaStore, tmp_path: Path, clip: SynthVideo
) -> None:
    paths = write_synthetic(clip, tmp_path / "s", name="s")
    with db.session() as s:
        ds = media_service.create_dataset(s, "real")
        media_service.ingest(s, store, ds, paths.frames_dir, INGEST, name="r")
    with pytest.raises(Conflict, match="holds real videos"):
        _import(db, store, paths.root, dataset="real")
    # An existing gold dataset takes more gold videos; the same name twice is refused.
    _import(db, store, paths.root, dataset="gold")
    _import(db, store, paths.root, dataset="gold", name="s2")
    with pytest.raises(Conflict, match="already has a video named 's'"):
        _import(db, store, paths.root, dataset="gold")


def test_cli_import_kubric(cli_env: None, db: Database, tmp_path: Path, clip: SynthVideo) -> None:
    paths = write_synthetic(clip, tmp_path / "clip", name="clip")
    result = CliRunner().invoke(cli.app, ["import-kubric", str(paths.root), "--dataset", "g"])
    assert result.exit_code == 0, result.stderr
    assert f"clip (id 1): 10 frames, {clip.target_points.shape[0]} tracks" in result.stdout
    bad = tmp_path / "x.npz"
    bad.write_bytes(b"PK\x03\x04 not a zip")
    result = CliRunner().invoke(cli.app, ["import-kubric", str(bad), "--dataset", "g2"])
    assert result.exit_code == 1 and "cannot read x.npz: not a readable .npz" in result.stderr
    with db.session() as s:
        assert [d.name for d in s.scalars(select(Dataset))] == ["g"]
