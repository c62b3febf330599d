"""Decoding video files and frame folders into JPEG frames on disk.

The frame count is what decoding yields, never what the container's header claims.
"""

from __future__ import annotations

import hashlib
import math
import os
import re
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from tracklabel.media import archives
from tracklabel.media.images import (
    DEFAULT_MAX_FRAME_PIXELS,
    DEFAULT_MAX_FRAMES,
    image_header,
    size_problem,
)
from tracklabel.media.storage import FRAME_SUFFIX

VIDEO_SUFFIXES = frozenset({".mp4", ".avi", ".webm", ".mov", ".mkv", ".m4v", ".mpg", ".mpeg"})
FRAME_NAME_RE = re.compile(r"^(\d+)\.(jpe?g|png)$", re.IGNORECASE)
DEFAULT_FOLDER_FPS = 30.0
THUMB_WIDTH = 320
# Lossless frames: level 1 is several times faster to write than the default and barely larger.
PNG_COMPRESSION = 1

# (frames done, frames expected or None)
Progress = Callable[[int, int | None], None]


class DecodeError(Exception):
    """The input cannot be ingested; the message says why, for the person who gave it."""


@dataclass(frozen=True)
class FrameOptions:
    """How frames are stored, and the limits that keep a small file from costing unbounded
    memory or disk."""

    jpeg_quality: int = 92
    max_frame_pixels: int = DEFAULT_MAX_FRAME_PIXELS
    max_frames: int = DEFAULT_MAX_FRAMES
    # How frames Tracklabel must encode itself are stored (decoded from a video, PNG frames,
    # JPEGs a browser could show otherwise): "jpeg" (jpeg_quality) or "png" (lossless).
    # Plain JPEG frames are always stored as they are when the video's frames are JPEG.
    frame_format: str = "jpeg"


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
    frame_format: str = "jpeg"  # how the frames are stored: "jpeg" or "png"


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _check_size(size: tuple[int, int], first: tuple[int, int] | None, origin: str) -> None:
    if first is not None and size != first:
        raise DecodeError(
            f"{origin} is {size[0]}×{size[1]} but the first frame is {first[0]}×{first[1]}; "
            "all frames of a video must have the same size"
        )


def encode_threads() -> int:
    """Threads that encode and write frames while the next ones decode (OpenCV lets go of the
    GIL in both): one per CPU, at most four."""
    return max(1, min(4, os.cpu_count() or 1))


# Frames decoded but not yet written, at most (and at most this many bytes of them): decoding
# runs ahead of the encoders only this far.
MAX_PENDING_BYTES = 256 * 1024 * 1024


class _FrameWriter:
    """Writes frames 0, 1, ... of one video, all in one format: JPEG when the first frame is a
    plain JPEG (stored as it is) or when frames are encoded as JPEG, else PNG.

    Every check happens in ``write``, in frame order, as the frame arrives; only encoding and
    writing the file happen on worker threads, so decoding the next frame overlaps them. Use
    it as a context manager: leaving the block waits for every file (and raises the first
    write error); leaving it on an exception cancels what is queued and waits for what is
    being written, so that nothing writes into the staging directory once it is removed.
    """

    def __init__(self, out_dir: Path, options: FrameOptions) -> None:
        self.frames_dir = out_dir / "frames"
        self.frames_dir.mkdir(parents=True, exist_ok=True)
        self.out_dir = out_dir
        self.options = options
        self.format: str | None = None
        self.count = 0
        self.size: tuple[int, int] | None = None
        self._threads = encode_threads()
        self._pool = ThreadPoolExecutor(self._threads, thread_name_prefix="frame-writer")
        self._pending: deque[Future[None]] = deque()
        self._max_pending = 2 * self._threads

    def __enter__(self) -> _FrameWriter:
        return self

    def __exit__(self, kind: type[BaseException] | None, *_: object) -> None:
        if kind is not None:
            for future in self._pending:
                future.cancel()
            self._pool.shutdown(wait=True, cancel_futures=True)
            return
        try:
            self._drain()
        finally:
            self._pool.shutdown(wait=True)

    def check_declared(self, width: int, height: int, origin: str) -> None:
        """Refuse a frame from the size it declares, before it is decoded."""
        problem = size_problem(width, height, self.options.max_frame_pixels)
        if problem is not None:
            raise DecodeError(f"{origin} {problem}; nothing was stored")
        _check_size((width, height), self.size, origin)

    def write(self, bgr: np.ndarray, origin: str, jpeg: bytes | None = None) -> None:
        """Store the next frame: ``jpeg``, the source file when it is a plain JPEG, byte for
        byte if the video's frames are JPEG; else ``bgr`` (its decoded pixels) encoded.
        ``bgr`` must not be changed afterwards (a worker thread may still be encoding it)."""
        h, w = bgr.shape[:2]
        if self.count >= self.options.max_frames:
            raise DecodeError(
                f"{origin}: more than {self.options.max_frames} frames, the limit per video "
                "(TRACKLABEL_MAX_FRAMES); nothing was stored"
            )
        if self.size is None:
            self.check_declared(w, h, origin)
            self.size = (w, h)
            self._write_thumbnail(bgr)
            self.format = "jpeg" if jpeg is not None else self.options.frame_format
            self._max_pending = max(1, min(self._max_pending, MAX_PENDING_BYTES // bgr.nbytes))
        _check_size((w, h), self.size, origin)
        if self.format == "jpeg" and jpeg is None and self.options.frame_format == "png":
            self._to_png()  # a frame that must be encoded, in a video stored losslessly
        path = self.frames_dir / f"{self.count}{FRAME_SUFFIX[self.format or 'jpeg']}"
        if jpeg is not None and self.format == "jpeg":
            self._submit(self._store_bytes, path, jpeg)
        else:
            self._submit(self._encode, path, bgr, self._params(), self.count)
        self.count += 1

    def _submit(self, fn: Callable[..., None], *args: object) -> None:
        while len(self._pending) >= self._max_pending:
            self._pending.popleft().result()
        self._pending.append(self._pool.submit(fn, *args))

    def _drain(self) -> None:
        """Wait for every frame given so far to be on disk (the first error is raised)."""
        while self._pending:
            self._pending.popleft().result()

    @staticmethod
    def _store_bytes(path: Path, data: bytes) -> None:
        path.write_bytes(data)

    @staticmethod
    def _encode(path: Path, bgr: np.ndarray, params: list[int], t: int) -> None:
        if not cv2.imwrite(str(path), bgr, params):
            raise DecodeError(f"could not write frame {t} to the media directory")

    def _params(self) -> list[int]:
        if self.format == "png":
            return [cv2.IMWRITE_PNG_COMPRESSION, PNG_COMPRESSION]
        return [cv2.IMWRITE_JPEG_QUALITY, self.options.jpeg_quality]

    def _to_png(self) -> None:
        """The JPEGs stored so far become PNGs of their decoded pixels (nothing is lost)."""
        self._drain()
        self.format = "png"
        for t in range(self.count):
            old = self.frames_dir / f"{t}.jpg"
            bgr = cv2.imread(str(old), cv2.IMREAD_COLOR)
            if bgr is None or not cv2.imwrite(
                str(self.frames_dir / f"{t}.png"), bgr, self._params()
            ):
                raise DecodeError(f"could not write frame {t} to the media directory")
            old.unlink()

    def _write_thumbnail(self, bgr: np.ndarray) -> None:
        h, w = bgr.shape[:2]
        scale = min(1.0, THUMB_WIDTH / w)
        thumb = cv2.resize(
            bgr, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA
        )
        cv2.imwrite(str(self.out_dir / "thumb.jpg"), thumb, [cv2.IMWRITE_JPEG_QUALITY, 85])


def decode_video_file(
    path: Path,
    out_dir: Path,
    options: FrameOptions,
    *,
    progress: Progress | None = None,
    origin: str | None = None,
) -> Decoded:
    """``origin``: the file's name for messages (an upload's own name, not its temporary one)."""
    name = origin or path.name
    cap = cv2.VideoCapture(str(path))
    try:
        if not cap.isOpened():
            raise DecodeError(f"{name} is not a video OpenCV can decode")
        header = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        header_frames = header if header > 0 else None
        fps = float(cap.get(cv2.CAP_PROP_FPS))
        with _FrameWriter(out_dir, options) as writer:
            width = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH))
            height = int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
            if width > 0 and height > 0:  # what the stream declares; checked again on frame 0
                writer.check_declared(width, height, name)
            while True:
                ok, frame = cap.read()
                if not ok or frame is None:
                    break
                if frame.ndim == 2:
                    frame = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
                writer.write(frame, f"frame {writer.count} of {name}")
                if progress is not None:
                    progress(writer.count, header_frames)
    finally:
        cap.release()
    if writer.count == 0:
        if header_frames:
            raise DecodeError(f"{name}: the header claims {header_frames} frames but none decode")
        raise DecodeError(f"{name} is not a video OpenCV can decode (no frames)")
    assert writer.size is not None
    warnings = []
    if header_frames is not None and header_frames != writer.count:
        warnings.append(
            f"{name}: the header claims {header_frames} frames but {writer.count} decode; "
            f"ingested {writer.count} frames"
        )
    if not math.isfinite(fps) or fps <= 0 or fps > 1000:
        warnings.append(f"{name}: no usable frame rate in the file; assumed 30 fps")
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
        frame_format=writer.format or "jpeg",
    )


def missing_runs(numbers: list[int]) -> list[tuple[int, int]]:
    """The runs (first, last) of 0..max(numbers) that ``numbers`` lacks, without expanding
    them (a name can hold a number of any size)."""
    runs = []
    expected = 0
    for n in sorted(set(numbers)):
        if n > expected:
            runs.append((expected, n - 1))
        expected = n + 1
    return runs


def runs_of(numbers: list[int]) -> list[tuple[int, int]]:
    """``[3, 7, 8, 9]`` → ``[(3, 3), (7, 9)]``."""
    runs: list[tuple[int, int]] = []
    for n in sorted(set(numbers)):
        if runs and n == runs[-1][1] + 1:
            runs[-1] = (runs[-1][0], n)
        else:
            runs.append((n, n))
    return runs


def describe_runs(runs: list[tuple[int, int]], shown: int = 10) -> str:
    """``[(3, 3), (7, 9)]`` → ``"3, 7–9"`` (the first ``shown`` runs)."""
    text = ", ".join(str(a) if a == b else f"{a}–{b}" for a, b in runs[:shown])
    return text + (f" and {len(runs) - shown} more runs" if len(runs) > shown else "")


def list_frame_files(names: list[str], origin: str) -> list[tuple[int, str]]:
    """(frame index, name) of frame images: the number in the name is the frame index, so the
    numbers must be 0..T-1 without a gap (a gap is refused, never closed up: closing it would
    shift every later frame, and the tracks and masks given for them). Other names are ignored.
    """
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
    missing = missing_runs(list(found))
    if missing:
        count = sum(b - a + 1 for a, b in missing)
        hint = "; the files are numbered from 1: number them from 0" if missing == [(0, 0)] else ""
        raise DecodeError(
            f"{origin}: no frame numbered {describe_runs(missing)} ({count} missing of "
            f"0–{max(found)}); the number in a frame's name is its index, so the numbers must "
            f"run from 0 without gaps{hint}"
        )
    return sorted(found.items())


def _decode_frame_sources(
    items: list[tuple[str, Callable[[], bytes]]],
    origin: str,
    out_dir: Path,
    options: FrameOptions,
    fps: float | None,
    progress: Progress | None,
) -> Decoded:
    h = hashlib.sha256()
    with _FrameWriter(out_dir, options) as writer:
        for name, read in items:
            data = read()
            h.update(name.encode() + b"\0" + data)
            header = image_header(data)
            if header is None:
                raise DecodeError(f"{origin}: {name} is not a readable image (not a PNG or JPEG)")
            writer.check_declared(header.width, header.height, f"{origin}: {name}")
            image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
            if image is None:
                raise DecodeError(f"{origin}: {name} is not a readable image")
            writer.write(image, f"{origin}: {name}", data if header.plain_jpeg else None)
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
        frame_format=writer.format or "jpeg",
    )


def decode_frame_folder(
    folder: Path,
    out_dir: Path,
    options: FrameOptions,
    *,
    fps: float | None = None,
    progress: Progress | None = None,
    origin: str | None = None,
) -> Decoded:
    origin = origin or folder.name
    names = [p.name for p in folder.iterdir() if p.is_file()]
    frames = list_frame_files(names, origin)
    items = [(name, (folder / name).read_bytes) for _, name in frames]
    return _decode_frame_sources(items, origin, out_dir, options, fps, progress)


def decode_frame_zip(
    path: Path,
    out_dir: Path,
    options: FrameOptions,
    *,
    fps: float | None = None,
    progress: Progress | None = None,
    origin: str | None = None,
) -> Decoded:
    """A zip of one folder of frames (see ``archives`` for which names are refused)."""
    origin = origin or path.name
    try:
        with archives.open_zip(path, origin) as archive:
            members = archives.list_members(
                archive, origin, lambda name: FRAME_NAME_RE.match(name) is not None
            )
            frames = list_frame_files(list(members), origin)

            def reader(member: archives.Member) -> Callable[[], bytes]:
                return lambda: archives.read_member(archive, member, origin)

            items = [(name, reader(members[name])) for _, name in frames]
            return _decode_frame_sources(items, origin, out_dir, options, fps, progress)
    except archives.ArchiveError as exc:
        raise DecodeError(str(exc)) from exc


def decode_any(
    source: Path,
    out_dir: Path,
    options: FrameOptions,
    *,
    fps: float | None = None,
    progress: Progress | None = None,
    origin: str | None = None,
) -> Decoded:
    """``origin``: the source's name in messages (default: its file name)."""
    if source.is_dir():
        return decode_frame_folder(
            source, out_dir, options, fps=fps, progress=progress, origin=origin
        )
    if source.suffix.lower() == ".zip":
        return decode_frame_zip(source, out_dir, options, fps=fps, progress=progress, origin=origin)
    decoded = decode_video_file(source, out_dir, options, progress=progress, origin=origin)
    if fps is not None:
        decoded.fps = fps
    return decoded
