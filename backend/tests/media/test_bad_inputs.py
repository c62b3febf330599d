"""The media part of the bad-input catalogue, end to end over HTTP: one test per case (video
uploads, frame zips, mask zips, gold .npz / pickle uploads). Each must answer a clear 4xx JSON
error naming the problem, store no row and leave no file (not even the upload's temporary copy).
The import commands' cases (ITTO .npy, TAP-Vid pickle) are in tests/export/test_bad_imports.py.
"""

from __future__ import annotations

import io
import pickle
import struct
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import func, select

from tests.media.bombs import jpeg_declaring, png_declaring
from tests.queries.pngs import SIGNATURE, chunk
from tests.videos import frame_image, truncate, write_video
from tracklabel.db import Database
from tracklabel.media.models import Dataset, Video, VideoObject
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings


def png(image: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(".png", image)
    assert ok
    return buf.tobytes()


def jpg(image: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(".jpg", image)
    assert ok
    return buf.tobytes()


def zipped(members: dict[str, bytes], compression: int = zipfile.ZIP_DEFLATED) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=compression) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return buf.getvalue()


FRAME = png(frame_image(0, 64, 48))


def frames(n: int = 3, ext: str = "png", **extra: bytes) -> dict[str, bytes]:
    encode = png if ext == "png" else jpg
    return {**{f"{i}.{ext}": encode(frame_image(i, 64, 48)) for i in range(n)}, **extra}


def damaged_zip() -> bytes:
    data = bytearray(zipped(frames(3), zipfile.ZIP_DEFLATED))
    start = data.find(b"1.png") + len(b"1.png")
    data[start + 10 : start + 40] = bytes(30)  # inside member 1's compressed data
    return bytes(data)


def truncated_idat() -> bytes:
    full = FRAME
    return full[: len(full) // 2]


def video_bytes(tmp: Path, frames_: int = 4, w: int = 160, h: int = 120) -> bytes:
    return write_video(tmp / "v.avi", frames_, w, h).read_bytes()


def cut_video(tmp: Path) -> bytes:
    path = write_video(tmp / "cut.avi", 10, 160, 120)
    truncate(path, 0.02)  # the header and nothing that decodes
    return path.read_bytes()


@dataclass(frozen=True)
class Case:
    filename: str
    make: Callable[[Path], bytes]
    status: int
    message: str
    fields: tuple[tuple[str, str], ...] = ()
    settings: tuple[tuple[str, int], ...] = ()


# ---- video uploads and frame zips: POST /api/datasets/{id}/videos -------------------------

UPLOADS: dict[str, Case] = {
    "text-as-mp4": Case("a.mp4", lambda _: b"hello, not a video", 400, "not a video OpenCV"),
    "random-bytes": Case(
        "r.avi", lambda _: np.random.default_rng(1).bytes(4000), 400, "not a video OpenCV"
    ),
    "empty-file": Case("e.avi", lambda _: b"", 400, "e.avi is empty"),
    "header-only-video": Case(
        "cut.avi", cut_video, 400, "cut.avi is not a video OpenCV can decode"
    ),
    "unsupported-suffix": Case("a.gif", lambda _: b"GIF89a", 415, "not a video or a frame archive"),
    "over-the-upload-limit": Case(
        "big.avi",
        lambda t: video_bytes(t, 30, 320, 240),
        413,
        "over the limit",
        settings=(("max_upload_bytes", 50_000),),
    ),
    "video-over-the-pixel-limit": Case(
        "wide.avi",
        video_bytes,
        400,
        "wide.avi is 160×120 (0.0 megapixels), over the limit",
        settings=(("max_frame_pixels", 160 * 120 - 1),),
    ),
    "video-over-the-frame-limit": Case(
        "long.avi",
        lambda t: video_bytes(t, 6),
        400,
        "more than 5 frames, the limit per video",
        settings=(("max_frames", 5),),
    ),
    "name-with-a-slash": Case(
        "v.avi", video_bytes, 400, "is not a valid name", fields=(("name", "a/b"),)
    ),
    "fps-not-a-number": Case(
        "v.avi", video_bytes, 400, "fps 'fast' is not a number", (("fps", "fast"),)
    ),
    "fps-nan": Case("v.avi", video_bytes, 400, "fps must be a finite number", (("fps", "nan"),)),
    "fps-out-of-range": Case(
        "v.avi", video_bytes, 400, "fps must be between 0 and 1000", (("fps", "1e9"),)
    ),
    "zip-not-a-zip": Case("f.zip", lambda _: b"PK\x03\x04 nope", 400, "not a readable zip"),
    "zip-empty": Case("f.zip", lambda _: zipped({}), 400, "has no frames"),
    "zip-without-frames": Case(
        "f.zip", lambda _: zipped({"readme.md": b"hi", "0.gif": b"GIF"}), 400, "has no frames"
    ),
    "zip-png-bomb-30000x30000": Case(
        "bomb.zip",
        lambda _: zipped(
            {"0.png": png_declaring(30000, 30000), "1.png": png_declaring(30000, 30000)}
        ),
        400,
        "0.png is 30000×30000 (900.0 megapixels), over the limit of 33.2 megapixels",
    ),
    "zip-jpeg-bomb-30000x30000": Case(
        "bomb.zip",
        lambda _: zipped({"0.jpg": jpeg_declaring(30000, 30000)}),
        400,
        "0.jpg is 30000×30000 (900.0 megapixels), over the limit",
    ),
    "zip-frame-of-another-declared-size": Case(
        "f.zip",
        lambda _: zipped(frames(2, **{"2.png": png_declaring(5000, 5000)})),
        400,
        "2.png is 5000×5000 but the first frame is 64×48",
    ),
    "zip-traversal-name": Case(
        "f.zip",
        lambda _: zipped(frames(2, **{"../2.png": FRAME})),
        400,
        "'../2.png', which points outside the archive or is absolute",
    ),
    "zip-absolute-name": Case(
        "f.zip",
        lambda _: zipped(frames(2, **{"/etc/2.png": FRAME})),
        400,
        "points outside the archive or is absolute",
    ),
    "zip-two-folders": Case(
        "f.zip",
        lambda _: zipped({"a/0.png": FRAME, "b/1.png": FRAME}),
        400,
        "the images are in more than one folder (a/, b/)",
    ),
    "zip-gap": Case(
        "gap.zip",
        lambda _: zipped({f"{i}.png": FRAME for i in (0, 1, 3, 4, 7)}),
        400,
        "gap.zip: no frame numbered 2, 5–6 (3 missing of 0–7)",
    ),
    "zip-numbered-from-1": Case(
        "one.zip",
        lambda _: zipped({f"{i:05d}.png": FRAME for i in range(1, 5)}),
        400,
        "numbered from 1: number them from 0",
    ),
    "zip-same-frame-twice": Case(
        "f.zip",
        lambda _: zipped({"0.png": FRAME, "1.png": FRAME, "01.jpg": jpg(frame_image(1, 64, 48))}),
        400,
        "are both frame 1",
    ),
    "zip-mixed-sizes": Case(
        "f.zip",
        lambda _: zipped(frames(2, **{"2.png": png(frame_image(2, 32, 48))})),
        400,
        "all frames of a video must have the same size",
    ),
    "zip-text-named-jpg": Case(
        "f.zip",
        lambda _: zipped(frames(2, **{"2.jpg": b"just text"})),
        400,
        "2.jpg is not a readable image (not a PNG or JPEG)",
    ),
    "zip-truncated-png": Case(
        "f.zip",
        lambda _: zipped(frames(2, **{"2.png": truncated_idat()})),
        400,
        "2.png is not a readable image",
    ),
    "zip-damaged-member": Case(
        "f.zip", lambda _: damaged_zip(), 400, "the archive is damaged at 1.png"
    ),
}


@pytest.fixture
def dataset(admin_client: TestClient) -> int:
    r = admin_client.post("/api/datasets", json={"name": "catalogue"})
    assert r.status_code == 201
    return int(r.json()["id"])


def files_under(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.is_file()) if root.exists() else []


def assert_clear_error(r, status: int, message: str) -> None:  # type: ignore[no-untyped-def]
    assert r.status_code == status, r.text
    body = r.json()
    assert set(body) == {"error", "detail"}, body
    assert message in body["detail"], body["detail"]
    assert len(body["detail"]) < 600  # a sentence, not a dump


@pytest.mark.parametrize("label", list(UPLOADS))
def test_a_bad_upload_is_refused_and_stores_nothing(
    label: str,
    admin_client: TestClient,
    dataset: int,
    db: Database,
    settings: Settings,
    tmp_path: Path,
) -> None:
    case = UPLOADS[label]
    for key, value in case.settings:
        setattr(settings, key, value)
    data = case.make(tmp_path)
    r = admin_client.post(
        f"/api/datasets/{dataset}/videos",
        files={"file": (case.filename, data, "application/octet-stream")},
        data=dict(case.fields),
    )
    assert_clear_error(r, case.status, case.message)
    with db.session() as s:
        assert s.scalar(select(func.count(Video.id))) == 0
    assert files_under(settings.media_root) == []


def test_an_upload_without_a_file_field(
    admin_client: TestClient, dataset: int, settings: Settings
) -> None:
    r = admin_client.post(
        f"/api/datasets/{dataset}/videos", data={"name": "x"}, files={"other": ("a", b"1")}
    )
    assert_clear_error(r, 400, "send the video in a form field named 'file'")
    assert files_under(settings.media_root) == []


# ---- mask zips: POST /api/videos/{id}/masks -----------------------------------------------

MW, MH = 64, 48


def mask_png(value: int = 1, w: int = MW, h: int = MH) -> bytes:
    m = np.zeros((h, w), np.uint8)
    m[5:20, 5:30] = value
    return png(m)


def grey_alpha_png() -> bytes:
    raw = b"".join(b"\x00" + bytes(MW * 2) for _ in range(MH))
    ihdr = struct.pack(">IIBBBBB", MW, MH, 8, 4, 0, 0, 0)
    return (
        SIGNATURE + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    )


MASKS: dict[str, Case] = {
    "not-a-zip": Case("m.zip", lambda _: b"not a zip", 400, "not a readable zip archive"),
    "no-pngs": Case(
        "m.zip", lambda _: zipped({"0.gif": b"GIF89a", "a.txt": b"x"}), 400, "holds no PNG masks"
    ),
    "wrong-size": Case(
        "m.zip",
        lambda _: zipped({"0.png": mask_png(w=MW + 1)}),
        400,
        "size 65x48, the video is 64x48",
    ),
    "bomb-30000x30000": Case(
        "m.zip",
        lambda _: zipped({"0.png": png_declaring(30000, 30000)}),
        400,
        "size 30000x30000, the video is 64x48",
    ),
    "rgb-png": Case(
        "m.zip",
        lambda _: zipped({"0.png": png(np.zeros((MH, MW, 3), np.uint8))}),
        400,
        "RGB PNG without a palette",
    ),
    "grey-with-alpha": Case(
        "m.zip", lambda _: zipped({"0.png": grey_alpha_png()}), 400, "grayscale PNG with alpha"
    ),
    "jpeg-mask": Case(
        "m.zip",
        lambda _: zipped({"0.png": mask_png(), "1.jpg": jpg(np.zeros((MH, MW, 3), np.uint8))}),
        400,
        "1.jpg: JPEG masks are lossy",
    ),
    "frame-beyond-the-video": Case(
        "m.zip",
        lambda _: zipped({"0.png": mask_png(), "9.png": mask_png()}),
        400,
        "frame 9 but the video has 3 frames",
    ),
    "name-not-a-number": Case(
        "m.zip",
        lambda _: zipped({"cat.png": mask_png()}),
        400,
        "file name is not <frame number>.png",
    ),
    "bad-name": Case(
        "m.zip",
        lambda _: zipped({"a b;.png": mask_png()}),
        400,
        "mask file name 'a b;.png' is not allowed",
    ),
    "truncated-png": Case(
        "m.zip", lambda _: zipped({"0.png": mask_png()[:40]}), 400, "0.png: truncated PNG"
    ),
    "traversal-name": Case(
        "m.zip",
        lambda _: zipped({"0.png": mask_png(), "../1.png": mask_png()}),
        400,
        "points outside the archive",
    ),
    "two-folders": Case(
        "m.zip",
        lambda _: zipped({"a/0.png": mask_png(), "b/1.png": mask_png()}),
        400,
        "more than one folder",
    ),
    "suffix-not-zip": Case("m.tar", lambda _: b"tar", 415, "m.tar is not accepted"),
}


@pytest.fixture
def small_video(admin_client: TestClient, dataset: int) -> int:
    data = zipped(frames(3))
    r = admin_client.post(
        f"/api/datasets/{dataset}/videos", files={"file": ("v.zip", data, "application/zip")}
    )
    assert r.status_code == 201, r.text
    return int(r.json()["video"]["id"])


@pytest.mark.parametrize("label", list(MASKS))
def test_a_bad_mask_zip_is_refused_and_stores_nothing(
    label: str,
    admin_client: TestClient,
    small_video: int,
    db: Database,
    settings: Settings,
    store: MediaStore,
    tmp_path: Path,
) -> None:
    case = MASKS[label]
    before = files_under(settings.media_root)
    r = admin_client.post(
        f"/api/videos/{small_video}/masks",
        files={"file": (case.filename, case.make(tmp_path), "application/zip")},
    )
    assert_clear_error(r, case.status, case.message)
    with db.session() as s:
        assert s.scalar(select(func.count(VideoObject.id))) == 0
        video = s.get(Video, small_video)
        assert video is not None and video.masks_imported_at is None
    assert files_under(settings.media_root) == before


# ---- gold uploads (.npz, pickle): POST /api/gold/import ----------------------------------


def npz_declaring(shape: tuple[int, ...]) -> bytes:
    """An .npz whose 'video' member's .npy header declares ``shape`` (uint8) but holds 16 bytes:
    what a forged header or a zip bomb looks like before numpy allocates it."""
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "|u1", "fortran_order": False, "shape": shape}
    )
    return zipped({"video.npy": header.getvalue() + bytes(16)})


def npz_bomb() -> bytes:
    """A real one: 'video' holds 300 MB of zeros, compressed to a few hundred kB."""
    buf = io.BytesIO()
    with (
        zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z,
        z.open("video.npy", "w", force_zip64=True) as f,
    ):
        shape = (300, 1000, 1000, 1)
        header = io.BytesIO()
        np.lib.format.write_array_header_1_0(
            header, {"descr": "|u1", "fortran_order": False, "shape": shape}
        )
        f.write(header.getvalue())
        block = bytes(10**6)
        for _ in range(300):
            f.write(block)
    return buf.getvalue()


class _RunsCode:
    def __reduce__(self):  # type: ignore[no-untyped-def]
        import os

        return (os.system, ("true",))


GOLD: dict[str, Case] = {
    "npz-forged-header": Case(
        "g.npz",
        lambda _: npz_declaring((10**6, 1024, 1024, 3)),
        400,
        "more than the 4.3 GB an array may take",
    ),
    "npz-truncated-array": Case(
        "g.npz", lambda _: npz_declaring((10, 64, 64, 3)), 400, "holds only 16 bytes of data"
    ),
    "npz-bomb": Case(
        "g.npz",
        lambda _: npz_bomb(),
        400,
        "expands to 0.3 GB, more than the 0.1 GB its arrays may take",
        settings=(("array_budget", 100_000_000),),
    ),
    "npz-object-array": Case(
        "g.npz",
        lambda _: zipped({"video.npy": _object_npy()}),
        400,
        "holds Python objects",
    ),
    "pickle-that-runs-code": Case(
        "g.pkl",
        lambda _: pickle.dumps({"video": _RunsCode()}),
        400,
        "only numpy arrays are allowed",
    ),
    "pickle-truncated": Case(
        "g.pkl",
        lambda _: pickle.dumps({"video": np.zeros((2, 4, 4, 3), np.uint8)})[:50],
        400,
        "g.pkl",
    ),
}


def _object_npy() -> bytes:
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "|O", "fortran_order": False, "shape": (1,)}
    )
    return header.getvalue() + pickle.dumps([1])


@pytest.mark.parametrize("label", list(GOLD))
def test_a_bad_gold_upload_is_refused_and_stores_nothing(
    label: str,
    admin_client: TestClient,
    db: Database,
    settings: Settings,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from tracklabel import npyfiles

    case = GOLD[label]
    for key, value in case.settings:
        if key == "array_budget":
            monkeypatch.setattr(npyfiles, "MAX_ARRAY_BYTES", value)
        else:
            setattr(settings, key, value)
    settings.max_upload_bytes = 8 * 1024 * 1024
    r = admin_client.post(
        "/api/gold/import",
        files={"file": (case.filename, case.make(tmp_path))},
        data={"dataset": "gold"},
    )
    assert_clear_error(r, case.status, case.message)
    with db.session() as s:
        assert s.scalar(select(func.count(Dataset.id))) == 0
        assert s.scalar(select(func.count(Video.id))) == 0
    assert files_under(settings.media_root) == []
