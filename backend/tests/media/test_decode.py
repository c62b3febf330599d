"""Decoding real files made on the spot (no database)."""

from __future__ import annotations

import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest

from tests.videos import (
    claim_frames_in_avi_header,
    frame_image,
    truncate,
    write_frame_folder,
    write_video,
)
from tracklabel.media.decode import DecodeError, FrameOptions, decode_any, list_frame_files


def test_video_file_frames_are_written_as_jpeg(tmp_path: Path) -> None:
    src = write_video(tmp_path / "clip.avi", 12, 160, 120)
    out = tmp_path / "out"
    d = decode_any(src, out, FrameOptions(95))
    assert (d.num_frames, d.width, d.height, d.header_frames) == (12, 160, 120, 12)
    assert d.fps == pytest.approx(10.0)
    assert d.warnings == []
    assert sorted(p.name for p in (out / "frames").iterdir()) == sorted(
        f"{i}.jpg" for i in range(12)
    )
    frame5 = cv2.imread(str(out / "frames" / "5.jpg"))
    assert frame5.shape == (120, 160, 3)
    # the bright bar of frame 5 is where frame 5 put it (content check, not just counts)
    expected = frame_image(5, 160, 120)
    assert np.abs(frame5.astype(int) - expected.astype(int)).mean() < 12
    assert (out / "thumb.jpg").exists()


def test_lying_header_gives_the_decoded_count(tmp_path: Path) -> None:
    src = write_video(tmp_path / "liar.avi", 10, 160, 120)
    claim_frames_in_avi_header(src, 30)
    cap = cv2.VideoCapture(str(src))
    assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == 30  # the lie is really in the file
    cap.release()
    d = decode_any(src, tmp_path / "out", FrameOptions(90))
    assert d.num_frames == 10
    assert d.header_frames == 30
    assert len(d.warnings) == 1
    assert "30" in d.warnings[0] and "10" in d.warnings[0]


def test_truncated_file_keeps_the_frames_that_decode(tmp_path: Path) -> None:
    src = write_video(tmp_path / "cut.avi", 40, 160, 120)
    truncate(src, 0.6)
    d = decode_any(src, tmp_path / "out", FrameOptions(90))
    assert 0 < d.num_frames < 40
    assert d.header_frames == 40
    assert f"claims 40 frames but {d.num_frames} decode" in d.warnings[0]


def test_mp4_decodes(tmp_path: Path) -> None:
    src = write_video(tmp_path / "clip.mp4", 8, 128, 96, fourcc="mp4v")
    assert decode_any(src, tmp_path / "out", FrameOptions(90)).num_frames == 8


def test_frame_folder_sorted_by_integer_stem(tmp_path: Path) -> None:
    folder = tmp_path / "frames"
    folder.mkdir()
    # 10 must come after 9, which a string sort would get wrong
    for i in range(12):
        cv2.imwrite(str(folder / f"{i}.png"), frame_image(i, 64, 48))
    (folder / "notes.txt").write_text("ignored")
    d = decode_any(folder, tmp_path / "out", FrameOptions(95))
    assert d.num_frames == 12 and d.source_kind == "frames"
    tenth = cv2.imread(str(tmp_path / "out" / "frames" / "10.jpg"))
    assert np.abs(tenth.astype(int) - frame_image(10, 64, 48).astype(int)).mean() < 12


def test_zip_of_frames(tmp_path: Path) -> None:
    folder = write_frame_folder(tmp_path / "f", 5, ext="jpg")
    archive = tmp_path / "frames.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for p in folder.iterdir():
            z.write(p, f"some/dir/{p.name}")
        z.writestr("some/dir/notes.txt", "not a frame: ignored")
        z.writestr("__MACOSX/some/dir/._00001.jpg", "resource fork: ignored")
    d = decode_any(archive, tmp_path / "out", FrameOptions(90))
    assert d.num_frames == 5


def test_duplicate_stems_are_refused() -> None:
    with pytest.raises(DecodeError, match="both frame 1"):
        list_frame_files(["1.jpg", "01.png"], "f")


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: p.write_text("this is not a video"), "not a video"),
        (lambda p: p.write_bytes(b""), "not a video"),
        (lambda p: p.write_bytes(np.random.default_rng(0).bytes(5000)), "not a video"),
    ],
)
def test_not_a_video(tmp_path: Path, make, message: str) -> None:  # type: ignore[no-untyped-def]
    src = tmp_path / "fake.mp4"
    make(src)
    with pytest.raises(DecodeError, match=message):
        decode_any(src, tmp_path / "out", FrameOptions(90))


def test_mixed_sizes_in_a_folder(tmp_path: Path) -> None:
    folder = write_frame_folder(tmp_path / "f", 3, 96, 64)
    cv2.imwrite(str(folder / "00003.png"), frame_image(3, 80, 64))
    with pytest.raises(DecodeError, match="80×64 but the first frame is 96×64"):
        decode_any(folder, tmp_path / "out", FrameOptions(90))


def test_unreadable_frame_in_a_folder(tmp_path: Path) -> None:
    folder = write_frame_folder(tmp_path / "f", 3)
    (folder / "00003.png").write_bytes(b"\x89PNG broken")
    with pytest.raises(DecodeError, match=r"00003\.png is not a readable image"):
        decode_any(folder, tmp_path / "out", FrameOptions(90))


def test_empty_folder(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    with pytest.raises(DecodeError, match="has no frames"):
        decode_any(tmp_path / "empty", tmp_path / "out", FrameOptions(90))


def test_an_archive_member_that_expands_too_far_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from tracklabel.media import archives

    folder = write_frame_folder(tmp_path / "f", 2, ext="png")
    archive = tmp_path / "frames.zip"
    with zipfile.ZipFile(archive, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for p in folder.iterdir():
            z.write(p, p.name)
    monkeypatch.setattr(archives, "MAX_ARCHIVE_MEMBER_BYTES", 1000)  # the PNGs are bigger
    with pytest.raises(DecodeError, match="more than an image can be"):
        decode_any(archive, tmp_path / "out", FrameOptions(90))
