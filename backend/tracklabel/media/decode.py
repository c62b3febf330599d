"""Decoding video files and frame folders into JPEG frames on disk.

The frame count is what decoding yields, never what the container's header claims.
"""

from __future__ import annotations

import hashlib
import math
import re
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

VIDEO_SUFFIXES = frozenset({".mp4", ".avi", ".webm", ".mov", ".mkv", ".m4v", ".mpg", ".mpeg"})
FRAME_NAME_RE = re.compile(r"^(\d+)\.(jpe?g|png)$", re.IGNORECASE)
DEFAULT_FOLDER_FPS = 30.0
THUMB_WIDTH = 320
# One image inside an uploaded archive, uncompressed: far above any real frame or mask (an 8K
# RGB PNG is ~100 MB), far below what a zip bomb expands to.
MAX_ARCHIVE_MEMBER_BYTES = 512 * 1024 * 1024

# (frames done, frames expected or None)
Progress = Callable[[int, int | None], None]


class DecodeError(Exception):
    """The input cannot be ingested; the message says why, for the person who gave it."""


@dataclass
class Decoded:
    source_kind: str  # "file" or "frames"
    width: int
    height: int
    fps: float
    num_frames: int
    header_frames: int | None
    sha256: str
    warnings: list[str] = field(default_factory=list)


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


class _FrameWriter:
    def __init__(self, out_dir: Path, quality: int) -> None:
        self.frames_dir = out_dir / "frames"
        self.frames_dir.mkdir(parents=True, exist_ok=True)
        self.out_dir = out_dir
        self.params = [cv2.IMWRITE_JPEG_QUALITY, quality]
        self.count = 0
        self.size: tuple[int, int] | None = None

    def write(self, bgr: np.ndarray, origin: str) -> None:
        h, w = bgr.shape[:2]
        if self.size is None:
            self.size = (w, h)
            self._write_thumbnail(bgr)
        elif self.size != (w, h):
            raise DecodeError(
                f"{origin} is {w}×{h} but the first frame is {self.size[0]}×{self.size[1]}; "
                "all frames of a video must have the same size"
            )
        if not cv2.imwrite(str(self.frames_dir / f"{self.count}.jpg"), bgr, self.params):
            raise DecodeError(f"could not write frame {self.count} to the media directory")
        self.count += 1

    def _write_thumbnail(self, bgr: np.ndarray) -> None:
        h, w = bgr.shape[:2]
        scale = min(1.0, THUMB_WIDTH / w)
        thumb = cv2.resize(
            bgr, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA
        )
        cv2.imwrite(str(self.out_dir / "thumb.jpg"), thumb, [cv2.IMWRITE_JPEG_QUALITY, 85])


def decode_video_file(
    path: Path, out_dir: Path, *, quality: int, progress: Progress | None = None
) -> Decoded:
    cap = cv2.VideoCapture(str(path))
    try:
        if not cap.isOpened():
            raise DecodeError(f"{path.name} is not a video OpenCV can decode")
        header = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        header_frames = header if header > 0 else None
        fps = float(cap.get(cv2.CAP_PROP_FPS))
        writer = _FrameWriter(out_dir, quality)
        while True:
            ok, frame = cap.read()
            if not ok or frame is None:
                break
            if frame.ndim == 2:
                frame = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
            writer.write(frame, f"frame {writer.count} of {path.name}")
            if progress is not None:
                progress(writer.count, header_frames)
    finally:
        cap.release()
    if writer.count == 0:
        if header_frames:
            raise DecodeError(
                f"{path.name}: the header claims {header_frames} frames but none decode"
            )
        raise DecodeError(f"{path.name} is not a video OpenCV can decode (no frames)")
    assert writer.size is not None
    warnings = []
    if header_frames is not None and header_frames != writer.count:
        warnings.append(
            f"{path.name}: the header claims {header_frames} frames but {writer.count} decode; "
            f"ingested {writer.count} frames"
        )
    if not math.isfinite(fps) or fps <= 0 or fps > 1000:
        warnings.append(f"{path.name}: no usable frame rate in the file; assumed 30 fps")
        fps = DEFAULT_FOLDER_FPS
    return Decoded(
        source_kind="file",
        width=writer.size[0],
        height=writer.size[1],
        fps=fps,
        num_frames=writer.count,
        header_frames=header_frames,
        sha256=_sha256_file(path),
        warnings=warnings,
    )


def list_frame_files(names: list[str], origin: str) -> list[tuple[int, str]]:
    """(index stem, name) of frame images, sorted by integer stem; other names are ignored."""
    found: dict[int, str] = {}
    for name in names:
        m = FRAME_NAME_RE.match(name)
        if m is None:
            continue
        stem = int(m.group(1))
        if stem in found:
            raise DecodeError(f"{origin}: {found[stem]} and {name} are both frame {stem}")
        found[stem] = name
    if not found:
        raise DecodeError(f"{origin} has no frames (expected files named <integer>.jpg or .png)")
    return sorted(found.items())


def _decode_frame_sources(
    items: list[tuple[str, Callable[[], bytes]]],
    origin: str,
    out_dir: Path,
    quality: int,
    fps: float | None,
    progress: Progress | None,
) -> Decoded:
    writer = _FrameWriter(out_dir, quality)
    h = hashlib.sha256()
    for name, read in items:
        data = read()
        h.update(name.encode() + b"\0" + data)
        image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
        if image is None:
            raise DecodeError(f"{origin}: {name} is not a readable image")
        writer.write(image, f"{origin}: {name}")
        if progress is not None:
            progress(writer.count, len(items))
    assert writer.size is not None
    return Decoded(
        source_kind="frames",
        width=writer.size[0],
        height=writer.size[1],
        fps=fps or DEFAULT_FOLDER_FPS,
        num_frames=writer.count,
        header_frames=None,
        sha256=h.hexdigest(),
    )


def decode_frame_folder(
    folder: Path,
    out_dir: Path,
    *,
    quality: int,
    fps: float | None = None,
    progress: Progress | None = None,
) -> Decoded:
    names = [p.name for p in folder.iterdir() if p.is_file()]
    frames = list_frame_files(names, folder.name)
    items = [(name, (folder / name).read_bytes) for _, name in frames]
    return _decode_frame_sources(items, folder.name, out_dir, quality, fps, progress)


def decode_frame_zip(
    path: Path,
    out_dir: Path,
    *,
    quality: int,
    fps: float | None = None,
    progress: Progress | None = None,
) -> Decoded:
    # Members are read by name from the archive, never extracted: no path from the
    # archive ever reaches the file system.
    try:
        archive = zipfile.ZipFile(path)
    except zipfile.BadZipFile as exc:
        raise DecodeError(f"{path.name} is not a readable zip archive") from exc
    with archive:
        members = {
            Path(info.filename).name: info
            for info in archive.infolist()
            if not info.is_dir() and not Path(info.filename).name.startswith(".")
        }
        frames = list_frame_files(list(members), path.name)

        def reader(info: zipfile.ZipInfo) -> Callable[[], bytes]:
            return lambda: read_archive_member(archive, info, path.name)

        items = [(name, reader(members[name])) for _, name in frames]
        try:
            return _decode_frame_sources(items, path.name, out_dir, quality, fps, progress)
        except (zipfile.BadZipFile, OSError) as exc:
            raise DecodeError(f"{path.name}: the archive is damaged ({exc})") from exc


def read_archive_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo, origin: str) -> bytes:
    """A member's bytes, refusing one that would expand beyond any real image."""
    if info.file_size > MAX_ARCHIVE_MEMBER_BYTES:
        raise DecodeError(
            f"{origin}: {Path(info.filename).name} expands to {info.file_size / 1e6:.0f} MB, "
            f"more than an image can be (limit {MAX_ARCHIVE_MEMBER_BYTES / 1e6:.0f} MB)"
        )
    return archive.read(info)


def decode_any(
    source: Path,
    out_dir: Path,
    *,
    quality: int,
    fps: float | None = None,
    progress: Progress | None = None,
) -> Decoded:
    if source.is_dir():
        return decode_frame_folder(source, out_dir, quality=quality, fps=fps, progress=progress)
    if source.suffix.lower() == ".zip":
        return decode_frame_zip(source, out_dir, quality=quality, fps=fps, progress=progress)
    decoded = decode_video_file(source, out_dir, quality=quality, progress=progress)
    if fps is not None:
        decoded.fps = fps
    return decoded
