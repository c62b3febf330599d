"""Per-frame provenance in every export format, and the option that leaves unconfirmed frames out.

The built dataset's track 0 of each video (row 0 of its gradient file) has frames 3, 4 as an
assist's unconfirmed proposals and 8, 9 as confirmed ones; every other frame is human. The point
is hidden at 3 and visible at 4 (and at 1, before them).
"""

from __future__ import annotations

import csv
import io
import json
import pickle
import zipfile
from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient

from tests.export.builder import OPTIONS, BuiltDataset, T
from tests.export.test_roundtrip import export, sidecar_tracks
from tracklabel.db import Database
from tracklabel.export.importer import import_itto
from tracklabel.export.policy import RevisionPolicy, Unconfirmed
from tracklabel.export.service import ExportFormat
from tracklabel.export.tapvid_import import import_tapvid
from tracklabel.media.storage import MediaStore
from tracklabel.tracks.models import TrackRevision

UNCONFIRMED, CONFIRMED = [3, 4], [8, 9]
EXPECTED = ["human"] * T
for f in UNCONFIRMED:
    EXPECTED[f] = "unconfirmed"
for f in CONFIRMED:
    EXPECTED[f] = "confirmed"


def omitted(db: Database, store: MediaStore, fmt: ExportFormat, out: Path) -> Path:
    return export_with(db, store, fmt, out, Unconfirmed.omit)


def export_with(
    db: Database, store: MediaStore, fmt: ExportFormat, out: Path, unconfirmed: Unconfirmed
) -> Path:
    from tracklabel.export import service

    with db.session() as s:
        dataset = service.find_dataset(s, "synth")
        plan = service.plan_export(s, dataset, RevisionPolicy.accepted, unconfirmed)
    return service.export_to_path(db.session, store, plan, fmt, out)


def itto_rows(root: Path, video: str) -> np.ndarray:
    ann = root / "annotations" / video
    files = [ann / f"{video}_{k}.npy" for k in ("gradient", "random", "background")]
    return np.concatenate([np.load(p) for p in files if p.exists()])


def test_itto_sidecar_records_provenance_and_omit_marks_frames_unlabelled(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    kept, _ = export(db, store, "synth", ExportFormat.itto, tmp_path / "kept")
    left = omitted(db, store, ExportFormat.itto, tmp_path / "omitted")
    first = sidecar_tracks(kept, "alpha")[0]
    assert first["machine_frames"] == UNCONFIRMED and first["confirmed_frames"] == CONFIRMED
    manifest = json.loads((left / "export.json").read_text())
    assert manifest["unconfirmed"] == "omitted"
    assert "left out" in manifest["notes"]["unconfirmed"]
    assert json.loads((kept / "export.json").read_text())["unconfirmed"] == "kept"

    tracks = sidecar_tracks(left, "alpha")
    assert tracks[0]["unlabelled_frames"] == UNCONFIRMED
    assert tracks[0]["machine_frames"] == UNCONFIRMED  # still says what they were
    assert all(t["unlabelled_frames"] == [] for t in tracks[1:])
    a, b = itto_rows(kept, "alpha"), itto_rows(left, "alpha")
    visible = built.videos["alpha"].visible[0]
    # Exactly the unconfirmed frames change: not visible, the position carried from frame 1
    # (the last visible one before), as for any occluded frame.
    assert visible.tolist()[1:5] == [True, False, False, True]
    changed = np.flatnonzero((a != b).any(axis=-1)[0])
    assert changed.tolist() == [4]  # frame 3 was hidden anyway
    assert (b[0, UNCONFIRMED, 2] == 0).all() and a[0, 4, 2] == 1
    np.testing.assert_array_equal(b[0, 4, :2], a[0, 1, :2])
    np.testing.assert_array_equal(a[1:], b[1:])
    np.testing.assert_array_equal(a[0, :, 3], b[0, :, 3])


def test_csv_has_a_provenance_column_and_omit_drops_exactly_those_rows(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    def rows(path: Path) -> list[dict[str, str]]:
        with path.open(newline="") as f:
            return list(csv.DictReader(f))

    kept = rows(export_with(db, store, ExportFormat.csv, tmp_path / "k.csv", Unconfirmed.keep))
    left = rows(omitted(db, store, ExportFormat.csv, tmp_path / "o.csv"))
    first_track = kept[0]["track_id"]
    for video in ("alpha", "beta"):
        mine = [r for r in kept if r["video"] == video][:T]
        assert [r["provenance"] for r in mine] == EXPECTED
    others = {r["provenance"] for r in kept if r["track_id"] != first_track}
    assert others <= {"human", "confirmed", "unconfirmed"}

    def key(r: dict[str, str]) -> tuple[str, str, str]:
        return r["video"], r["track_id"], r["frame"]

    gone = {key(r) for r in kept} - {key(r) for r in left}
    track0 = {v: next(r for r in kept if r["video"] == v)["track_id"] for v in ("alpha", "beta")}
    assert gone == {(v, tid, str(f)) for v, tid in track0.items() for f in UNCONFIRMED}
    assert len(left) == len(kept) - 2 * len(UNCONFIRMED)
    assert all(r["provenance"] != "unconfirmed" for r in left)
    by_key = {key(r): r for r in kept}

    def hidden_xy_aside(r: dict[str, str]) -> dict[str, str]:
        # A hidden frame after an omitted one carries the last *exported* visible position.
        return {k: v for k, v in r.items() if r["visible"] == "1" or k not in ("x", "y")}

    assert all(hidden_xy_aside(r) == hidden_xy_aside(by_key[key(r)]) for r in left)
    assert sum(r != by_key[key(r)] for r in left) == 3  # beta's track 0 at frames 5, 6, 7


def load_like_tapnet_and_cotracker(path: Path) -> dict[str, tuple[np.ndarray, ...]]:
    """What both loaders do with the pickle: tapnet's create_davis_dataset iterates the outer
    keys as video names, CoTracker's TapVidDataset takes ``list(keys())``; both index each
    video by 'video', 'points' and 'occluded' and nothing else."""
    with path.open("rb") as f:
        data = pickle.load(f)
    out = {}
    for name in list(data.keys()):
        video = data[name]
        out[name] = (video["video"], video["points"], video["occluded"])
    return out


def test_tapvid_pickle_has_an_extra_key_per_video_the_loaders_ignore(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    kept = export_with(db, store, ExportFormat.tapvid, tmp_path / "k.pkl", Unconfirmed.keep)
    left = omitted(db, store, ExportFormat.tapvid, tmp_path / "o.pkl")
    loaded = load_like_tapnet_and_cotracker(kept)
    assert list(loaded) == ["alpha", "beta"]  # no extra outer key posing as a video
    with kept.open("rb") as f:
        data = pickle.load(f)
    codes = data["alpha"]["provenance"]
    assert codes.dtype == np.uint8 and codes.shape == data["alpha"]["occluded"].shape
    assert codes[0].tolist() == [
        {"human": 0, "confirmed": 1, "unconfirmed": 2}[p] for p in EXPECTED
    ]
    assert not codes[1:].any()
    _, points_k, occ_k = loaded["alpha"]
    _, points_o, occ_o = load_like_tapnet_and_cotracker(left)["alpha"]
    assert occ_o[0, UNCONFIRMED].all()
    assert np.flatnonzero(occ_k[0] != occ_o[0]).tolist() == [4]
    np.testing.assert_array_equal(occ_k[1:], occ_o[1:])
    np.testing.assert_array_equal(points_k[1:], points_o[1:])


def test_provenance_survives_import_of_both_formats(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    root, _ = export(db, store, "synth", ExportFormat.itto, tmp_path / "itto")
    pkl = export_with(db, store, ExportFormat.tapvid, tmp_path / "t.pkl", Unconfirmed.keep)
    with db.session() as s:
        import_itto(s, store, root, OPTIONS, dataset_name="from-itto")
        import_tapvid(s, store, pkl, OPTIONS, dataset_name="from-tapvid")
    again, _ = export(db, store, "from-itto", ExportFormat.itto, tmp_path / "again")
    assert sidecar_tracks(again, "alpha") != []
    first = sidecar_tracks(again, "alpha")[0]
    assert first["machine_frames"] == UNCONFIRMED and first["confirmed_frames"] == CONFIRMED
    with db.session() as s:
        metas = [
            r.meta
            for r in s.query(TrackRevision).filter(
                TrackRevision.meta.is_not(None)  # every imported revision has a meta
            )
            if isinstance(r.meta, dict) and r.meta.get("source") == "import-tapvid"
        ]
    with_provenance = [m for m in metas if "machine_frames" in m or "confirmed_frames" in m]
    assert len(with_provenance) == 2  # track 0 of alpha and of beta
    assert all(
        m["machine_frames"] == UNCONFIRMED and m["confirmed_frames"] == CONFIRMED
        for m in with_provenance
    )


def test_sidecar_provenance_that_makes_no_sense_is_refused(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    import pytest

    from tracklabel.errors import InvalidInput

    root, _ = export(db, store, "synth", ExportFormat.itto, tmp_path / "itto")
    path = root / "annotations" / "alpha" / "alpha_tracks.json"
    doc = json.loads(path.read_text())
    doc["tracks"][0]["confirmed_frames"] = [3]  # also in machine_frames
    path.write_text(json.dumps(doc))
    with pytest.raises(InvalidInput, match="frame 3 is in both"), db.session() as s:
        import_itto(s, store, root, OPTIONS, dataset_name="bad")


def test_api_export_and_stats_take_the_option(
    admin_client: TestClient, built: BuiltDataset
) -> None:
    base = f"/api/datasets/{built.dataset_id}"
    with admin_client.stream("GET", f"{base}/export?format=csv&unconfirmed=omit") as r:
        assert r.status_code == 200
        body = b"".join(r.iter_bytes())
    with zipfile.ZipFile(io.BytesIO(body)) as z:
        rows = list(csv.DictReader(io.StringIO(z.read("synth.csv").decode())))
        assert json.loads(z.read("export.json"))["unconfirmed"] == "omitted"
    n = sum(len(v.kinds) for v in built.videos.values())
    assert len(rows) == n * T - 2 * len(UNCONFIRMED)
    r = admin_client.get(f"{base}/export?unconfirmed=maybe")
    assert r.status_code == 422

    kept = admin_client.get(f"{base}/stats").json()
    left = admin_client.get(f"{base}/stats?unconfirmed=omit").json()
    assert kept["unconfirmed"] == "keep" and left["unconfirmed"] == "omit"
    assert kept["provenance_frames"] == {
        "human": n * T - 2 * len(UNCONFIRMED) - 2 * len(CONFIRMED),
        "confirmed": 2 * len(CONFIRMED),
        "unconfirmed": 2 * len(UNCONFIRMED),
    }
    alpha = next(v for v in kept["videos"] if v["name"] == "alpha")
    assert alpha["provenance_frames"]["unconfirmed"] == len(UNCONFIRMED)
    # Leaving frames out changes the statistics that depend on visibility.
    assert left["overall"]["occlusion_rate_mean"] > kept["overall"]["occlusion_rate_mean"]
    assert left["overall"]["num_tracks"] == kept["overall"]["num_tracks"]
