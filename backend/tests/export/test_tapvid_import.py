"""Importing TAP-Vid pickles: the exporter's pickle comes back, what is stored per track, and
bad or hostile pickles that must leave nothing behind (no row, no file, no code run)."""

from __future__ import annotations

import os
import pickle
import re
import tempfile
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from sqlalchemy import select
from typer.testing import CliRunner

from tests import dbutil
from tests.export.builder import OPTIONS, BuiltDataset
from tests.export.test_import import counts, media_files
from tests.videos import frame_image
from tracklabel import cli
from tracklabel.db import Database
from tracklabel.errors import InvalidInput, PayloadTooLarge
from tracklabel.export import service
from tracklabel.export.policy import RevisionPolicy
from tracklabel.export.tapvid_import import import_tapvid, read_pickle
from tracklabel.media import service as media_service
from tracklabel.media.decode import DEFAULT_FOLDER_FPS
from tracklabel.media.models import Dataset, Video
from tracklabel.media.storage import MediaStore
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import decode_points

W, H, T = 32, 24, 6
NOTHING = (0, 0, 0, 0, 0, 0)
Entry = dict[str, Any]


def entry(n: int = 3, frames: int = T) -> Entry:
    """``n`` tracks; row 1 is first visible at frame 2, row 2 is occluded at frame 3."""
    rng = np.random.default_rng(n)
    occluded = np.zeros((n, frames), bool)
    if n >= 3:
        occluded[1, :2] = True
        occluded[2, 3] = True
    return {
        "video": np.stack([frame_image(t, W, H)[..., ::-1] for t in range(frames)]),
        "points": rng.uniform(0.05, 0.95, (n, frames, 2)).astype(np.float32),
        "occluded": occluded,
    }


def write_pickle(path: Path, data: object, protocol: int = 4) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data if isinstance(data, bytes) else pickle.dumps(data, protocol=protocol))
    return path


def load(path: Path) -> dict[str, Entry]:
    with path.open("rb") as f:
        data: dict[str, Entry] = pickle.load(f)  # our own export: a plain load is fine here
    return data


class Call:
    """Pickles as a call of ``func(*args)``: what a hostile pickle does."""

    def __init__(self, func: Any, *args: object) -> None:
        self.reduced = (func, args)

    def __reduce__(self) -> tuple[Any, ...]:
        return self.reduced


def export_tapvid(db: Database, store: MediaStore, name: str, out: Path) -> Path:
    with db.session() as s:
        plan = service.plan_export(s, service.find_dataset(s, name), RevisionPolicy.accepted)
    return service.export_to_path(db.session, store, plan, service.ExportFormat.tapvid, out)


@pytest.fixture
def private_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The temporary directory the importer unpacks frames into, to see it is emptied."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


def test_round_trip_through_the_exporter(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    first_path = export_tapvid(db, store, "synth", tmp_path / "first")
    with db.session() as s:
        result = import_tapvid(s, store, first_path, OPTIONS, dataset_name="again", fps=12.0)
        assert [(v.name, v.fps, n) for v, n in result.videos] == [
            (name, 12.0, len(v.kinds)) for name, v in built.videos.items()
        ]
    second_path = export_tapvid(db, store, "again", tmp_path / "second")
    first, second = load(first_path), load(second_path)
    assert list(second) == list(first) == ["alpha", "beta"]
    eps = float(np.finfo(np.float32).eps)
    leading = 0
    for name, a in first.items():
        b = second[name]
        assert {k: (v.dtype, v.shape) for k, v in b.items()} == {
            k: (v.dtype, v.shape) for k, v in a.items()
        }
        np.testing.assert_array_equal(b["occluded"], a["occluded"])
        # Points survive p × W / W within float32 rounding from each track's first visible
        # frame on. Before it, an export carries the query point: TAP-Vid has no query, so the
        # import queries the first visible frame, and those occluded frames now hold that.
        visible = ~a["occluded"]
        seen = np.maximum.accumulate(visible, axis=1)
        np.testing.assert_allclose(b["points"][seen], a["points"][seen], rtol=0, atol=eps)
        n = len(visible)
        at_query = b["points"][np.arange(n), np.argmax(visible, axis=1)]
        np.testing.assert_array_equal(
            b["points"], np.where(seen[..., None], b["points"], at_query[:, None])
        )
        leading += int((~seen).sum())
        # Frames: the first export holds the decoded stored JPEGs; the import writes them
        # losslessly (PNG) and the ingest re-encodes them as JPEG, as every ingest does. So the
        # second export is exactly the first after one more JPEG encoding at the ingest's
        # quality. A tolerance alone would be loose: one generation moves pixels on these
        # sharp synthetic edges by up to ~35 levels, while the mean stays well under one.
        params = [cv2.IMWRITE_JPEG_QUALITY, OPTIONS.jpeg_quality]
        for t, rgb in enumerate(a["video"]):
            ok, jpeg = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), params)
            decoded = cv2.imdecode(jpeg, cv2.IMREAD_COLOR)
            assert ok and decoded is not None
            np.testing.assert_array_equal(b["video"][t], decoded[..., ::-1])
        assert np.abs(b["video"].astype(int) - a["video"].astype(int)).mean() < 1
    assert leading > 0  # the builder has tracks whose query frame is occluded


def test_what_is_stored_per_track(
    db: Database, store: MediaStore, tmp_path: Path, private_tmp: Path
) -> None:
    cat = entry()
    cat["points"][2, 3] = np.nan  # occluded: TAP-Vid's positions there are no annotation
    path = write_pickle(tmp_path / "davis.pkl", {"cat": cat, "empty": entry(n=0)})
    with db.session() as s:
        result = import_tapvid(s, store, path, OPTIONS)
        assert result.dataset.name == "davis"
        videos = {
            v.name: (v.num_frames, v.width, v.height, v.fps, v.source_name, n)
            for v, n in result.videos
        }
        rows = s.execute(
            select(Query, TrackRevision)
            .join(Track, Track.query_id == Query.id)
            .join(TrackRevision, TrackRevision.id == Track.head_revision_id)
            .order_by(Query.id)
        ).all()
    assert videos == {
        "cat": (T, W, H, DEFAULT_FOLDER_FPS, "davis.pkl:cat", 3),
        "empty": (T, W, H, DEFAULT_FOLDER_FPS, "davis.pkl:empty", 0),
    }
    pixels = cat["points"] * np.array([W, H], np.float32)
    assert [q.frame for q, _ in rows] == [0, 2, 0]  # the first visible frame
    for k, (query, revision) in enumerate(rows):
        assert (query.kind, query.object_id, query.bbox, query.origin) == (
            "manual", None, None, "imported",
        )  # fmt: skip
        assert (query.x, query.y) == tuple(float(v) for v in pixels[k, query.frame])
        assert revision.phase == 2
        assert revision.meta == {
            "source": "import-tapvid",
            "imported_from": {"video": "cat", "row": k},
            "annotators": [],
        }
        stored = decode_points(revision.points, T)
        visible = ~cat["occluded"][k]
        np.testing.assert_array_equal(stored[:, 2], visible)
        np.testing.assert_array_equal(stored[visible, :2], pixels[k, visible])
    # Frames not visible carry the last visible position, or the query point before any.
    np.testing.assert_array_equal(decode_points(rows[1][1].points, T)[:2, :2], pixels[1, [2, 2]])
    np.testing.assert_array_equal(decode_points(rows[2][1].points, T)[3, :2], pixels[2, 2])
    assert list(private_tmp.iterdir()) == []


def test_pickle_protocols_and_numpy_module_paths(tmp_path: Path) -> None:
    data = {"cat": entry()}
    # Protocol 2 stores bytes through _codecs.encode; numpy < 2 names numpy.core.multiarray.
    old_numpy = pickle.dumps(data, protocol=2).replace(
        b"cnumpy._core.multiarray\n", b"cnumpy.core.multiarray\n"
    )
    assert b"numpy.core.multiarray" in old_numpy
    pickles = [pickle.dumps(data, protocol=p) for p in (2, 3, 4, 5)] + [old_numpy]
    for k, blob in enumerate(pickles):
        (video,) = read_pickle(write_pickle(tmp_path / f"{k}.pkl", blob))
        np.testing.assert_array_equal(video.frames, data["cat"]["video"])
        np.testing.assert_array_equal(video.visible, ~data["cat"]["occluded"])


def bad_pickles(tmp_path: Path) -> list[tuple[str, Path, str]]:
    cases = []

    def case(label: str, message: str, b: object = None, *, raw: object = None) -> None:
        # A good first video "a", so that the failure is not on the first entry.
        path = tmp_path / f"{label}.pkl"
        write_pickle(path, {"a": entry(), "b": b} if raw is None else raw)
        cases.append((label, path, message))

    def changed(**arrays: Any) -> Entry:
        return {**entry(), **arrays}

    good = entry()
    points, occluded, video = good["points"], good["occluded"], good["video"]
    case("text", "text.pkl is not a TAP-Vid pickle: invalid load key", raw=b"not a pickle\n")
    case("empty", "empty.pkl is not a TAP-Vid pickle: Ran out of input", raw=b"")
    whole = pickle.dumps({"a": good}, protocol=4)
    case("truncated", "truncated.pkl is not a TAP-Vid pickle", raw=whole[: len(whole) // 2])
    latin1 = pickle.dumps({"a": good}, protocol=2)
    case(
        "codec",
        "_codecs.encode is allowed for latin-1 byte strings only",
        raw=latin1.replace(b"X\x06\x00\x00\x00latin1", b"X\x06\x00\x00\x00utf_16"),
    )
    case(
        "list", "holds a list, not a dict of videos (TAP-Vid-RGB-Stacking", raw=pickle.dumps([good])
    )
    case("none", "none.pkl holds no videos", raw=pickle.dumps({}))
    case("not-a-dict", "b: holds a list, not a dict with 'video', 'points', 'occluded'", [1])
    case(
        "keys",
        "b: has the keys 'occluded', 'points', 'query_points', 'video', expected 'video', "
        "'points', 'occluded' (and optionally 'provenance')",
        {**good, "query_points": np.zeros((3, 3), np.float32)},
    )
    shape = list(good["occluded"].shape)
    case(
        "provenance-shape",
        f"b: 'provenance' must be integers of shape {shape} like 'occluded'",
        {**good, "provenance": np.zeros((1, 1), np.uint8)},
    )
    case(
        "provenance-dtype",
        "b: 'provenance' must be integers",
        {**good, "provenance": np.zeros(shape, np.float32)},
    )
    case(
        "provenance-code",
        "b: 'provenance' holds codes other than 0, 1, 2",
        {**good, "provenance": np.full(shape, 3, np.uint8)},
    )
    case(
        "not-an-array", "b: 'points' is a list, not a numpy array", changed(points=points.tolist())
    )
    case(
        "float-video",
        "b: 'video' is float32; only uint8 RGB frames are accepted",
        changed(video=video.astype(np.float32) / 255),
    )
    case(
        "grey",
        "b: 'video' has shape (6, 24, 32), expected [T, H, W, 3]",
        changed(video=video[..., 0]),
    )
    case(
        "float64", "b: 'points' is float64, expected float32", changed(points=points.astype(float))
    )
    case(
        "points-shape",
        "b: 'points' has shape (3, 5, 2), expected [N, 6, 2] (the video has 6 frames)",
        changed(points=points[:, :-1]),
    )
    case(
        "occluded-dtype",
        "b: 'occluded' is uint8, expected bool",
        changed(occluded=occluded.astype(np.uint8)),
    )
    case(
        "occluded-shape",
        "b: 'occluded' has shape (3, 5), expected (3, 6) like 'points'",
        changed(occluded=occluded[:, :-1]),
    )
    never = occluded.copy()
    never[1] = True
    case("never-visible", "b: row 1 is never visible", changed(occluded=never))
    nan = points.copy()
    nan[0, 2, 0] = np.nan
    case("nan", "b: row 0 is visible at frame 2 but its point is not finite", changed(points=nan))
    case(
        "pixels",
        "b: row 0 at frame 0 is visible at (",
        changed(points=points * np.array([W, H], np.float32)),
    )
    for k, name in enumerate(["../b", "a/b", "a\\b", ".", "..", " b", "", "x" * 129, "a\nb"]):
        case(f"name-{k}", f"video name {name!r} cannot be used", raw=pickle.dumps({name: good}))
    case("name-int", "video name 3 is not a string but int", raw=pickle.dumps({3: good}))
    return cases


def test_bad_pickles_store_nothing(
    db: Database, store: MediaStore, tmp_path: Path, private_tmp: Path
) -> None:
    for label, path, message in bad_pickles(tmp_path / "in"):
        with pytest.raises(InvalidInput) as caught, db.session() as s:
            import_tapvid(s, store, path, OPTIONS)
        assert message in caught.value.detail, (label, caught.value.detail)
        assert caught.value.code == "invalid_tapvid", label
        assert counts(db) == NOTHING, label
        assert media_files(store) == [] and list(private_tmp.iterdir()) == [], label


@pytest.mark.parametrize("protocol", [0, 2, 4])
def test_a_pickle_that_would_run_code_is_refused_unrun(
    db: Database, store: MediaStore, tmp_path: Path, protocol: int
) -> None:
    marker = tmp_path / "ran"
    hostile = {
        "a": entry(),
        "b": {**entry(), "points": Call(os.system, f"touch {marker}")},
        "c": Call(eval, f"open({str(marker)!r}, 'w')"),
    }
    path = write_pickle(tmp_path / "evil.pkl", hostile, protocol)
    with pytest.raises(InvalidInput) as caught, db.session() as s:
        import_tapvid(s, store, path, OPTIONS)
    assert re.search(
        r"refers to (posix|os|nt)\.system; only numpy arrays are allowed", caught.value.detail
    )
    assert not marker.exists()
    assert counts(db) == NOTHING and media_files(store) == []
    pickle.loads(path.read_bytes())  # the payload is real: an unrestricted load runs it
    assert marker.exists()


def test_a_failure_after_an_ingest_removes_its_frames(
    db: Database, store: MediaStore, tmp_path: Path, private_tmp: Path
) -> None:
    # The second video's frames exceed the upload limit; the first was ingested by then.
    small, large = entry(n=1, frames=2), entry(frames=T)
    png = sum(len(cv2.imencode(".png", f[..., ::-1])[1]) for f in small["video"])
    path = write_pickle(tmp_path / "t.pkl", {"a": small, "b": large})
    options = media_service.IngestOptions(OPTIONS.jpeg_quality, png + 100)
    with pytest.raises(PayloadTooLarge, match="over the upload limit"), db.session() as s:
        import_tapvid(s, store, path, options)
    assert counts(db) == NOTHING
    assert media_files(store) == [] and list(private_tmp.iterdir()) == []


def run(*args: str | Path) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli.app, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def test_command(cli_env: None, db: Database, tmp_path: Path) -> None:
    path = write_pickle(tmp_path / "small.pkl", {"cat": entry(), "dog": entry(n=2)})
    code, out, err = run("import-tapvid", path, "--dataset", "imported", "--fps", "12")
    assert code == 0, err
    lines = out.splitlines()
    assert len(lines) == 2
    assert re.fullmatch(r"cat \(id \d+\): 6 frames, 3 tracks", lines[0])
    assert re.fullmatch(r"dog \(id \d+\): 6 frames, 2 tracks", lines[1])
    assert "imported 2 videos, 5 tracks into dataset 'imported'" in err
    code, _, err = run("import-tapvid", path, "-d", "imported")
    assert code == 1 and "a dataset named 'imported' already exists" in err
    code, _, err = run("import-tapvid", path)
    assert code == 0 and "into dataset 'small'" in err

    write_pickle(tmp_path / "junk.pkl", b"\x00junk")
    marker = tmp_path / "ran"
    evil = write_pickle(tmp_path / "evil.pkl", {"x": Call(os.system, f"touch {marker}")})
    for args, message in [
        (["junk.pkl"], "junk.pkl is not a TAP-Vid pickle"),
        (["evil.pkl"], "only numpy arrays are allowed"),
        (["missing.pkl"], "is not a file"),
        (["small.pkl", "-d", "other", "--fps", "0"], "fps must be in (0, 1000], got 0"),
    ]:
        code, out, err = run("import-tapvid", tmp_path / args[0], *args[1:])
        assert (code, out) == (1, ""), (args, err)
        assert message in err, (args, err)
    assert not marker.exists() and evil.is_file()
    assert run("import-tapvid")[0] == 2
    assert run("import-tapvid", path, "--fps", "fast")[0] == 2
    with db.session() as s:
        assert sorted(s.scalars(select(Dataset.name))) == ["imported", "small"]
        query = select(Video.name, Video.fps).join(Dataset).where(Dataset.name == "imported")
        fps = {name: rate for name, rate in s.execute(query)}
    assert fps == {"cat": 12.0, "dog": 12.0}


def test_the_import_writes_nothing_while_it_decodes(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    # As test_import.py's ITTO case: while any video is unpacked and decoded, another
    # connection can take SQLite's write lock at once.
    path = dbutil.sqlite_file_or_skip(db.url)
    pkl = write_pickle(tmp_path / "two.pkl", {"a": entry(), "b": entry()})
    seen: list[str] = []

    def progress(what: str, done: int, total: int | None) -> None:
        if done != 1:
            return
        dbutil.assert_writable_now(path)
        seen.append(what)

    with db.session() as s:
        result = import_tapvid(s, store, pkl, OPTIONS, progress=progress)
        assert [v.name for v, _ in result.videos] == ["a", "b"]
    assert seen == ["unpack a", "frames a", "unpack b", "frames b"]
