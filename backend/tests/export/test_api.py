"""The export download and the statistics endpoint."""

from __future__ import annotations

import csv
import io
import json
import pickle
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

from tests.conftest import REFINER_PASSWORD, login
from tests.export.builder import BuiltDataset, T, build_dataset
from tracklabel.db import Database
from tracklabel.export import sinks
from tracklabel.export.itto_layout import Entry
from tracklabel.media.storage import MediaStore


@pytest.fixture
def built(db: Database, store: MediaStore, tmp_path: Path) -> BuiltDataset:
    return build_dataset(db, store, tmp_path / "src")


def stream(client: TestClient, url: str) -> tuple[int, dict[str, str], list[bytes]]:
    with client.stream("GET", url) as r:
        return r.status_code, dict(r.headers), list(r.iter_bytes())


def test_itto_zip_streams_the_layout(admin_client: TestClient, built: BuiltDataset) -> None:
    status, headers, chunks = stream(
        admin_client, f"/api/datasets/{built.dataset_id}/export?format=itto"
    )
    assert status == 200, b"".join(chunks)
    assert headers["content-type"] == "application/zip"
    assert "content-length" not in headers  # streamed, not built whole first
    assert 'filename="synth_itto.zip"' in headers["content-disposition"]
    assert headers["x-tracklabel-skipped-tracks"] == "2"
    assert len(chunks) > 1
    with zipfile.ZipFile(io.BytesIO(b"".join(chunks))) as z:
        assert z.testzip() is None
        names = set(z.namelist())
        n_alpha = len(built.videos["alpha"].kinds)
        assert {f"synth/frames/alpha/{t}.jpg" for t in range(T)} <= names
        assert {f"synth/masks/alpha/{t}.png" for t in range(T)} <= names
        assert {
            "synth/metadata/alpha.json",
            "synth/annotations/alpha/alpha_gradient.npy",
            "synth/annotations/alpha/alpha_random.npy",
            "synth/annotations/alpha/alpha_background.npy",
            "synth/annotations/alpha/alpha_tracks.json",
            "synth/annotations/beta/beta_random.npy",
            "synth/export.json",
        } <= names
        empty = np.load(io.BytesIO(z.read("synth/annotations/beta/beta_background.npy")))
        assert empty.shape == (0, T, 4) and empty.dtype == np.float32
        assert z.getinfo("synth/frames/alpha/0.jpg").compress_type == zipfile.ZIP_STORED
        doc = json.loads(z.read("synth/annotations/alpha/alpha_tracks.json"))
        assert len(doc["tracks"]) == n_alpha
        gradient = np.load(io.BytesIO(z.read("synth/annotations/alpha/alpha_gradient.npy")))
        assert gradient.dtype == np.float32 and gradient.shape[1:] == (T, 4)


def test_csv_zip_and_tapvid_pickle(admin_client: TestClient, built: BuiltDataset) -> None:
    base = f"/api/datasets/{built.dataset_id}/export"
    status, headers, chunks = stream(admin_client, f"{base}?format=csv&revision=phase1")
    assert status == 200 and headers["content-type"] == "application/zip"
    with zipfile.ZipFile(io.BytesIO(b"".join(chunks))) as z:
        assert sorted(z.namelist()) == ["export.json", "synth.csv"]
        rows = list(csv.DictReader(io.StringIO(z.read("synth.csv").decode())))
        assert json.loads(z.read("export.json"))["revision_policy"] == "phase1"
    n = sum(len(v.kinds) for v in built.videos.values())
    assert len(rows) == n * T and {r["phase"] for r in rows} == {"1"}

    status, headers, chunks = stream(admin_client, f"{base}?format=tapvid")
    assert status == 200 and headers["content-type"] == "application/octet-stream"
    assert 'filename="synth_tapvid.pkl"' in headers["content-disposition"]
    data = pickle.loads(b"".join(chunks))
    assert list(data) == ["alpha", "beta"]
    assert data["beta"]["points"].shape == (len(built.videos["beta"].kinds), T, 2)


def test_export_needs_an_admin_and_a_dataset(
    client: TestClient, admin_client: TestClient, built: BuiltDataset, refiner: int
) -> None:
    r = admin_client.get("/api/datasets/999/export")
    assert r.status_code == 404 and r.json()["error"] == "not_found"
    r = admin_client.get(f"/api/datasets/{built.dataset_id}/export?format=mp4")
    assert r.status_code == 422
    login(client, "refiner", REFINER_PASSWORD)
    r = client.get(f"/api/datasets/{built.dataset_id}/export")
    assert r.status_code == 403 and r.json()["error"] == "forbidden"
    r = client.get(f"/api/datasets/{built.dataset_id}/stats")
    assert r.status_code == 403


def test_stats_endpoint_is_self_describing(
    admin_client: TestClient, built: BuiltDataset, db: Database, store: MediaStore
) -> None:
    from tracklabel.export import service
    from tracklabel.export.policy import RevisionPolicy
    from tracklabel.export.stats import dataset_stats

    r = admin_client.get(f"/api/datasets/{built.dataset_id}/stats")
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["dataset"] == {"id": built.dataset_id, "name": "synth"}
    assert body["revision_policy"] == "accepted" and body["skipped_tracks"] == 2
    assert body["motion_bucket_labels"] == list(body["overall"]["motion_buckets"])
    assert {"static_share", "motion_buckets", "bor", "frame_to_frame"} <= set(body["definitions"])
    with db.session() as s:
        plan = service.plan_export(s, service.find_dataset(s, "synth"), RevisionPolicy.accepted)
    expected = json.loads(json.dumps(dataset_stats(db.session, plan).to_json_dict()))
    assert body["overall"] == expected
    rows = {v["name"]: v for v in body["videos"]}
    assert rows["alpha"]["has_masks"] and not rows["beta"]["has_masks"]
    assert rows["alpha"]["stats"]["bor"] is not None and rows["beta"]["stats"]["bor"] is None
    assert rows["alpha"]["stats"]["num_tracks"] == len(built.videos["alpha"].kinds)
    assert rows["alpha"]["skipped_tracks"] == 1
    total = sum(v["stats"]["num_tracks"] for v in body["videos"])
    assert total == body["overall"]["num_tracks"]


def test_stream_writer_stops_the_writer_when_the_reader_leaves() -> None:
    written: list[int] = []

    def endless(f: sinks.Writable) -> None:
        for i in range(10_000):
            f.write(b"x" * 10)
            written.append(i)

    chunks = sinks.stream_writer(endless, depth=2)
    assert next(chunks) == b"x" * 10
    chunks.close()  # what a dropped connection does to the response's iterator
    assert len(written) < 10_000

    def broken(f: sinks.Writable) -> None:
        f.write(b"a")
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError, match="disk on fire"):
        list(sinks.stream_writer(broken))


def test_stream_zip_handles_unsized_entries() -> None:
    entries = [
        Entry("a.txt", [b"hello"]),
        Entry("b.csv", iter([b"x,y\n", b"1,2\n"])),
        Entry("c.jpg", [b"\xff\xd8" * 10], compress=False),
    ]
    data = b"".join(sinks.stream_zip(entries, prefix="root/"))
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        assert z.read("root/a.txt") == b"hello" and z.read("root/b.csv") == b"x,y\n1,2\n"
        assert z.getinfo("root/c.jpg").compress_type == zipfile.ZIP_STORED


@pytest.mark.parametrize("fmt", ["itto", "csv", "tapvid"])
def test_an_export_of_no_track_is_refused_before_anything_is_written(
    admin_client: TestClient, built: BuiltDataset, fmt: str
) -> None:
    """Issue 10 item 6: a TAP-Vid export of 0 tracks wrote 1,006 MB and said "Saved". With no
    track to export (here: no track has a phase-3 revision) the answer is a 409 naming why,
    with no archive bytes."""
    r = admin_client.get(f"/api/datasets/{built.dataset_id}/export?format={fmt}&revision=phase3")
    assert r.status_code == 409, r.text[:200]
    assert r.headers["content-type"].startswith("application/json")
    body = r.json()
    assert body["error"] == "conflict"
    assert "nothing to export" in body["detail"] and "phase-3 revision" in body["detail"]
    assert "Nothing was written" in body["detail"]
    assert "content-disposition" not in r.headers


def test_an_export_of_a_dataset_without_tracks_is_refused(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    from tracklabel.errors import Conflict
    from tracklabel.export import service
    from tracklabel.export.policy import RevisionPolicy

    r = admin_client.post("/api/datasets", json={"name": "empty-one"})
    assert r.status_code == 201, r.text
    dataset_id = r.json()["id"]
    r = admin_client.get(f"/api/datasets/{dataset_id}/export?format=tapvid")
    assert r.status_code == 409 and "it has no tracks" in r.json()["detail"]
    # The command line refuses too, and leaves no file behind.
    out_dir = tmp_path / "exports"
    out_dir.mkdir()
    out = out_dir / "out.pkl"
    with db.session() as s:
        plan = service.plan_export(s, service.find_dataset(s, "empty-one"), RevisionPolicy.newest)
    with pytest.raises(Conflict, match="nothing to export"):
        service.export_to_path(db.session, store, plan, service.ExportFormat.tapvid, out)
    assert list(out_dir.iterdir()) == []
