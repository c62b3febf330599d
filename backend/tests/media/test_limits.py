"""Decompression bombs and archives that would lose data: refused from what the files declare,
before anything is decoded (no database here; the end-to-end cases are in test_bad_inputs.py)."""

from __future__ import annotations

import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest

from tests.media.bombs import jpeg_declaring, png_declaring
from tests.videos import frame_image, write_frame_folder, write_video
from tracklabel.media.decode import DecodeError, FrameOptions, decode_any, list_frame_files
from tracklabel.media.images import ImageHeader, image_header


def zip_of(path: Path, members: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return path


def never_decode(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*_args: object, **_kwargs: object) -> None:
        raise AssertionError("a frame was decoded before its declared size was checked")

    monkeypatch.setattr(cv2, "imdecode", refuse)


def encoded(ext: str, image: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(ext, image)
    assert ok
    return buf.tobytes()


# ---- headers -------------------------------------------------------------------------------


@pytest.mark.parametrize("progressive", [False, True])
def test_jpeg_and_png_headers_give_the_declared_size(progressive: bool) -> None:
    assert image_header(png_declaring(30000, 30000)) == ImageHeader("png", 30000, 30000)
    header = image_header(jpeg_declaring(30000, 20000, progressive))
    assert header is not None and (header.kind, header.width, header.height) == (
        "jpeg",
        30000,
        20000,
    )
    real = image_header(encoded(".jpg", frame_image(0, 64, 48)))
    assert real is not None and (real.width, real.height) == (64, 48)
    assert image_header(b"GIF89a....") is None
    assert image_header(b"\xff\xd8\xff\xe0\x00") is None  # truncated before any frame header


# ---- bombs ---------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["png", "jpeg"])
def test_a_zip_of_frames_declaring_30000x30000_is_refused_before_decoding(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, kind: str
) -> None:
    bomb = png_declaring(30000, 30000) if kind == "png" else jpeg_declaring(30000, 30000)
    ext = "png" if kind == "png" else "jpg"
    archive = zip_of(tmp_path / "bomb.zip", {f"0.{ext}": bomb, f"1.{ext}": bomb})
    assert archive.stat().st_size < 20_000
    never_decode(monkeypatch)
    with pytest.raises(DecodeError, match=r"0\.\w+ is 30000×30000 \(900\.0 megapixels\), over"):
        decode_any(archive, tmp_path / "out", FrameOptions())
    assert not (tmp_path / "out" / "frames" / "0.jpg").exists()


def test_a_frame_folder_over_the_limit_is_refused_before_decoding(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = write_frame_folder(tmp_path / "f", 3, 96, 64)
    never_decode(monkeypatch)
    with pytest.raises(DecodeError, match=r"00000\.png is 96×64 .* limit of 0\.0 megapixels"):
        decode_any(folder, tmp_path / "out", FrameOptions(max_frame_pixels=96 * 64 - 1))


def test_a_later_frame_of_another_declared_size_is_refused_before_decoding_it(
    tmp_path: Path,
) -> None:
    folder = write_frame_folder(tmp_path / "f", 3, 96, 64)
    (folder / "00002.png").write_bytes(png_declaring(20000, 20000))
    with pytest.raises(DecodeError, match=r"00002\.png is 20000×20000"):
        decode_any(folder, tmp_path / "out", FrameOptions())


def test_a_video_over_the_pixel_limit_is_refused_before_its_first_frame(tmp_path: Path) -> None:
    src = write_video(tmp_path / "wide.avi", 4, 320, 240)
    with pytest.raises(DecodeError, match=r"wide\.avi is 320×240 \(0\.1 megapixels\), over"):
        decode_any(src, tmp_path / "out", FrameOptions(max_frame_pixels=320 * 240 - 1))
    assert not (tmp_path / "out" / "frames" / "0.jpg").exists()
    assert decode_any(src, tmp_path / "ok", FrameOptions(max_frame_pixels=320 * 240)).num_frames


def test_a_video_with_more_frames_than_the_limit_is_refused(tmp_path: Path) -> None:
    src = write_video(tmp_path / "long.avi", 6)
    with pytest.raises(DecodeError, match=r"more than 5 frames, the limit per video"):
        decode_any(src, tmp_path / "out", FrameOptions(max_frames=5))
    assert decode_any(src, tmp_path / "ok", FrameOptions(max_frames=6)).num_frames == 6


# ---- frame numbers -------------------------------------------------------------------------


def test_a_gap_in_the_frame_numbers_is_refused_naming_the_missing_frames() -> None:
    names = [f"{i:05d}.jpg" for i in range(20) if i not in (3, 7, 8, 9)]
    with pytest.raises(DecodeError) as info:
        list_frame_files(names, "seq")
    message = str(info.value)
    assert "seq: no frame numbered 3, 7–9 (4 missing of 0–19)" in message
    assert "must run from 0 without gaps" in message


def test_frames_numbered_from_one_are_refused_with_a_hint() -> None:
    with pytest.raises(DecodeError, match="numbered from 1: number them from 0"):
        list_frame_files([f"{i:06d}.jpg" for i in range(1, 11)], "mot")


def test_a_huge_frame_number_costs_nothing() -> None:
    with pytest.raises(DecodeError, match=r"no frame numbered 1–99999999999999 "):
        list_frame_files(["0.jpg", "100000000000000.jpg"], "seq")


def test_the_index_is_the_number_in_the_name(tmp_path: Path) -> None:
    folder = tmp_path / "seq"
    folder.mkdir()
    for i in (2, 0, 1, 10, 9, 8, 7, 6, 5, 4, 3):
        cv2.imwrite(str(folder / f"{i}.png"), frame_image(i, 64, 48))
    decode_any(folder, tmp_path / "out", FrameOptions(100))
    for i in (3, 10):
        got = cv2.imread(str(tmp_path / "out" / "frames" / f"{i}.jpg"))
        assert np.abs(got.astype(int) - frame_image(i, 64, 48).astype(int)).mean() < 6


# ---- archive names -------------------------------------------------------------------------

FRAME = encoded(".png", frame_image(0, 32, 24))


@pytest.mark.parametrize(
    "bad",
    [
        "../1.png",
        "seq/../../1.png",
        "/abs/1.png",
        "/1.png",
        "\\\\server\\1.png",
        "C:/frames/1.png",
        "seq\\..\\1.png",
        "../evil.txt",  # not even a frame: the archive is still refused
    ],
)
def test_a_frames_zip_with_a_traversal_name_is_refused(tmp_path: Path, bad: str) -> None:
    members = {f"seq/{i}.png": FRAME for i in range(3)}
    members[bad] = FRAME
    archive = zip_of(tmp_path / "t.zip", members)
    with pytest.raises(DecodeError, match="points outside the archive or is absolute"):
        decode_any(archive, tmp_path / "out", FrameOptions())
    assert not (tmp_path / "out" / "frames" / "0.jpg").exists()


def test_frames_in_two_folders_are_refused_not_merged(tmp_path: Path) -> None:
    archive = zip_of(
        tmp_path / "two.zip",
        {"a/0.png": FRAME, "a/1.png": FRAME, "b/2.png": FRAME, "b/3.png": FRAME},
    )
    with pytest.raises(DecodeError, match=r"more than one folder \(a/, b/\)"):
        decode_any(archive, tmp_path / "out", FrameOptions())


def test_the_same_frame_name_twice_is_refused(tmp_path: Path) -> None:
    with zipfile.ZipFile(tmp_path / "dup.zip", "w") as z:
        z.writestr("0.png", FRAME)
        z.writestr("1.png", FRAME)
        with pytest.warns(UserWarning, match="Duplicate name"):
            z.writestr("1.png", FRAME)
    with pytest.raises(DecodeError, match="have the same name"):
        decode_any(tmp_path / "dup.zip", tmp_path / "out", FrameOptions())


def test_a_frames_zip_with_a_gap_is_refused(tmp_path: Path) -> None:
    archive = zip_of(tmp_path / "gap.zip", {f"{i}.png": FRAME for i in (0, 1, 2, 4, 5)})
    with pytest.raises(DecodeError, match=r"gap\.zip: no frame numbered 3 \(1 missing of 0–5\)"):
        decode_any(archive, tmp_path / "out", FrameOptions())


def test_dot_prefixed_folders_and_dot_slash_names(tmp_path: Path) -> None:
    archive = zip_of(
        tmp_path / "ok.zip",
        {"./seq/0.png": FRAME, "./seq/1.png": FRAME, "seq/.hidden/5.png": FRAME},
    )
    assert decode_any(archive, tmp_path / "out", FrameOptions()).num_frames == 2
