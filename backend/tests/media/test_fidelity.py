"""Frame fidelity (issue 13): JPEG frames are stored byte for byte, frames decoded from a video
can be stored losslessly (TRACKLABEL_FRAME_FORMAT=png), and exports carry the source pixels."""

from __future__ import annotations

import pickle
import struct
import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest
from fastapi.testclient import TestClient

from tests.export.test_import import write_tree
from tests.videos import write_video
from tracklabel.db import Database
from tracklabel.export import service as export_service
from tracklabel.export.importer import import_itto
from tracklabel.export.policy import RevisionPolicy
from tracklabel.export.service import ExportFormat
from tracklabel.media import service
from tracklabel.media.decode import FrameOptions, decode_any
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings

OPTIONS = service.IngestOptions(92, 10**9)
LOSSLESS = service.IngestOptions(92, 10**9, frame_format="png")


def camera_frame(t: int, w: int = 96, h: int = 64) -> np.ndarray:
    """Texture and sharp colour edges: where re-encoding a JPEG visibly changes pixels."""
    rng = np.random.default_rng(t)
    img = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    img[h // 4 : h // 2, :, :] = (0, 0, 255)
    img[:, w // 3 : w // 3 + 5, :] = (255, 255, 0)
    return img


def jpeg_folder(folder: Path, n: int = 5, quality: int = 88) -> list[Path]:
    folder.mkdir(parents=True)
    paths = []
    for t in range(n):
        path = folder / f"{t:05d}.jpg"
        assert cv2.imwrite(str(path), camera_frame(t), [cv2.IMWRITE_JPEG_QUALITY, quality])
        paths.append(path)
    return paths


def stored_frames(store: MediaStore, video_id: int, db: Database) -> tuple[str, list[Path]]:
    with db.session() as s:
        v = service.get_video(s, video_id)
        return v.frame_format, [
            store.frame_path(v.storage_key, t, v.frame_format) for t in range(v.num_frames)
        ]


def ingest(
    db: Database,
    store: MediaStore,
    source: Path,
    options: service.IngestOptions = OPTIONS,
    name: str | None = None,
) -> int:
    with db.session() as s:
        ds = service.get_or_create_dataset(s, "fidelity")
        return service.ingest(s, store, ds, source, options, name=name).video.id


@pytest.mark.parametrize("options", [OPTIONS, LOSSLESS], ids=["jpeg", "png-setting"])
def test_a_folder_of_jpegs_is_stored_byte_for_byte(
    db: Database, store: MediaStore, tmp_path: Path, options: service.IngestOptions
) -> None:
    sources = jpeg_folder(tmp_path / "seq")
    fmt, stored = stored_frames(store, ingest(db, store, tmp_path / "seq", options), db)
    assert fmt == "jpeg"  # whatever the setting: the source is JPEG
    assert [p.name for p in stored] == [f"{t}.jpg" for t in range(5)]
    assert [p.read_bytes() for p in stored] == [p.read_bytes() for p in sources]


def test_a_zip_of_jpegs_is_stored_byte_for_byte(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    sources = jpeg_folder(tmp_path / "seq")
    archive = tmp_path / "seq.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for p in sources:
            z.write(p, f"JPEGImages/seq/{p.name}")
    _, stored = stored_frames(store, ingest(db, store, archive), db)
    assert [p.read_bytes() for p in stored] == [p.read_bytes() for p in sources]


def test_the_itto_and_tapvid_exports_carry_the_source_pixels(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    # An ITTO tree with JPEG frames (as the public release ships them), imported and exported.
    root = tmp_path / "tree"
    write_tree(root, "cat")
    sources = sorted((root / "frames" / "cat").iterdir())
    with db.session() as s:
        import_itto(s, store, root, OPTIONS, dataset_name="ds")
    with db.session() as s:
        plan = export_service.plan_export(
            s, export_service.find_dataset(s, "ds"), RevisionPolicy.newest
        )
    out = export_service.export_to_path(
        db.session, store, plan, ExportFormat.itto, tmp_path / "itto"
    )
    exported = [out / "frames" / "cat" / f"{t}.jpg" for t in range(len(sources))]
    assert [p.read_bytes() for p in exported] == [p.read_bytes() for p in sources]

    pkl = export_service.export_to_path(
        db.session, store, plan, ExportFormat.tapvid, tmp_path / "t.pkl"
    )
    with pkl.open("rb") as f:
        video = pickle.load(f)["cat"]["video"]  # our own export: a plain load is fine
    decoded = np.stack([cv2.imread(str(p), cv2.IMREAD_COLOR)[..., ::-1] for p in sources])
    assert video.dtype == np.uint8 and video.shape == decoded.shape
    assert np.array_equal(video, decoded)  # exactly, not within a PSNR


def test_the_png_setting_stores_decoded_video_frames_losslessly(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    src = write_video(tmp_path / "clip.avi", 6, 160, 120)
    cap = cv2.VideoCapture(str(src))
    decoded = []
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        decoded.append(frame)
    cap.release()
    fmt, stored = stored_frames(store, ingest(db, store, src, LOSSLESS), db)
    assert fmt == "png" and [p.suffix for p in stored] == [".png"] * 6
    for frame, path in zip(decoded, stored, strict=True):
        assert np.array_equal(cv2.imread(str(path), cv2.IMREAD_COLOR), frame)
    # The default stays JPEG (smaller, faster to serve), within JPEG's error of the decode.
    fmt, stored = stored_frames(store, ingest(db, store, src, OPTIONS, name="default"), db)
    assert fmt == "jpeg" and stored[0].suffix == ".jpg"


def test_a_folder_mixing_jpeg_and_png_under_the_png_setting_keeps_every_pixel(
    tmp_path: Path,
) -> None:
    folder = tmp_path / "mixed"
    jpeg_folder(folder, n=3)
    png = camera_frame(3)
    cv2.imwrite(str(folder / "00003.png"), png)
    out = tmp_path / "out"
    d = decode_any(folder, out, FrameOptions(frame_format="png"))
    assert d.frame_format == "png"
    assert sorted(p.name for p in (out / "frames").iterdir()) == [f"{t}.png" for t in range(4)]
    for t in range(3):  # the JPEGs stored before the PNG came were converted, pixel for pixel
        expected = cv2.imread(str(folder / f"{t:05d}.jpg"), cv2.IMREAD_COLOR)
        assert np.array_equal(cv2.imread(str(out / "frames" / f"{t}.png")), expected)
    assert np.array_equal(cv2.imread(str(out / "frames" / "3.png")), png)
    # Under the default, the JPEGs are kept as they are and the PNG is encoded as JPEG.
    d = decode_any(folder, tmp_path / "out2", FrameOptions())
    assert d.frame_format == "jpeg"
    assert (tmp_path / "out2" / "frames" / "0.jpg").read_bytes() == (
        folder / "00000.jpg"
    ).read_bytes()


def with_exif_orientation(jpeg: bytes, orientation: int) -> bytes:
    """Insert an APP1 Exif segment whose IFD0 holds the orientation tag."""
    tiff = b"II*\x00" + struct.pack("<I", 8) + struct.pack("<H", 1)
    tiff += struct.pack("<HHIHH", 0x0112, 3, 1, orientation, 0) + struct.pack("<I", 0)
    payload = b"Exif\x00\x00" + tiff
    app1 = b"\xff\xe1" + struct.pack(">H", len(payload) + 2) + payload
    return jpeg[:2] + app1 + jpeg[2:]


def test_a_rotated_jpeg_is_encoded_not_copied(tmp_path: Path) -> None:
    # A browser and OpenCV both apply EXIF rotation, but a copy would keep a file whose pixels
    # depend on who reads it; the decoded (rotated) pixels are stored instead.
    folder = tmp_path / "rot"
    folder.mkdir()
    ok, buf = cv2.imencode(".jpg", camera_frame(0, 96, 64))
    assert ok
    (folder / "0.jpg").write_bytes(with_exif_orientation(buf.tobytes(), 6))
    d = decode_any(folder, tmp_path / "out", FrameOptions())
    stored = (tmp_path / "out" / "frames" / "0.jpg").read_bytes()
    assert stored != (folder / "0.jpg").read_bytes()
    assert (d.width, d.height) == (64, 96)  # rotated by 90°, as OpenCV decodes it
    assert cv2.imread(str(tmp_path / "out" / "frames" / "0.jpg")).shape[:2] == (96, 64)


def test_png_frames_are_served_as_png(
    admin_client: TestClient, tmp_path: Path, settings: Settings
) -> None:
    settings.frame_format = "png"
    ds = admin_client.post("/api/datasets", json={"name": "lossless"}).json()["id"]
    src = write_video(tmp_path / "clip.avi", 3, 160, 120)
    with src.open("rb") as f:
        r = admin_client.post(f"/api/datasets/{ds}/videos", files={"file": ("clip.avi", f)})
    assert r.status_code == 201, r.text
    frame = admin_client.get(f"/api/videos/{r.json()['video']['id']}/frames/1")
    assert frame.status_code == 200 and frame.headers["content-type"] == "image/png"
    assert frame.content.startswith(b"\x89PNG")
