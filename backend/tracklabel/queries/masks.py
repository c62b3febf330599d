"""Object masks: reading label PNGs, validating a mask folder, per-object statistics.

A mask is an [H, W] array of object ids (0 = background), one per frame, stored in the
DAVIS/MOSE/LVOS layout ``Annotations/<video>/<frame>.png`` (palette or grayscale PNG).

Statistics follow FORMATS.md: pixel (i, j) covers [j, j+1) x [i, i+1) and has its centre at
(j + 0.5, i + 0.5). A bounding box is ``(x0, y0, x1, y1)`` in pixel indices, inclusive-exclusive
(the object occupies columns x0..x1-1 and rows y0..y1-1); in continuous coordinates that is
exactly the rectangle [x0, x1) x [y0, y1) around the object's pixels.
"""

from __future__ import annotations

import math
import re
import struct
import zlib
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

LabelMask = npt.NDArray[np.integer[Any]]
BBox = tuple[int, int, int, int]

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_INT_STEM = re.compile(r"[0-9]+")
# Messages list this many problems; MaskError.problems keeps all of them.
_MAX_LISTED_PROBLEMS = 20


@dataclass(frozen=True)
class MaskProblem:
    file: str  # name relative to the mask folder: never leak server paths in 4xx errors
    problem: str


class MaskError(Exception):
    """A mask file or folder that cannot be used; the message names each file and problem."""

    def __init__(self, message: str, problems: tuple[MaskProblem, ...] = ()) -> None:
        super().__init__(message)
        self.message = message
        self.problems = problems


def _chunk(kind: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(kind + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def decode_mask_png(
    data: bytes, name: str = "<bytes>", size: tuple[int, int] | None = None
) -> LabelMask:
    """Decode PNG bytes into object ids: palette index for palette PNGs, value for grayscale.

    OpenCV expands palette PNGs to colour, which loses the index. So the chunks are parsed
    here and the palette is swapped for an identity grey ramp (entry i = (i, i, i)) before
    OpenCV decodes: libpng then does all the unfiltering/interlacing and channel 0 is the
    index. Ancillary chunks (tRNS, gAMA, eXIf, ...) are dropped so nothing alters values.
    Returns uint8, or uint16 for 16-bit grayscale. With ``size=(width, height)`` a PNG of
    another size is refused from its header, before decompressing (no decompression bombs).
    """
    if not data.startswith(_PNG_SIGNATURE):
        raise MaskError(f"{name}: not a PNG file", (MaskProblem(name, "not a PNG file"),))
    pos = len(_PNG_SIGNATURE)
    ihdr: bytes | None = None
    kept: list[bytes] = []
    while pos < len(data):
        if pos + 8 > len(data):
            raise _bad(name, "truncated PNG chunk header")
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        end = pos + 12 + length
        if end > len(data):
            raise _bad(name, f"truncated PNG chunk {kind!r}")
        if (kind == b"IHDR") != (pos == len(_PNG_SIGNATURE)):
            raise _bad(name, "PNG whose first chunk is not IHDR")
        if kind == b"IHDR":
            ihdr = data[pos + 8 : pos + 8 + length]
        if kind in (b"IHDR", b"IDAT", b"IEND"):
            kept.append(data[pos:end])
        pos = end
        if kind == b"IEND":
            break
    else:
        raise _bad(name, "truncated PNG (no IEND chunk)")
    if ihdr is None or len(ihdr) != 13:
        raise _bad(name, "PNG without a valid IHDR header")
    width, height, bit_depth, color_type = struct.unpack(">IIBB", ihdr[:10])
    if size is not None and (width, height) != size:
        raise _bad(name, f"size {width}x{height}, the video is {size[0]}x{size[1]}")
    if color_type in (2, 6):
        raise _bad(
            name,
            "RGB PNG without a palette; object ids must be palette indices or grey values",
        )
    if color_type == 4:
        raise _bad(name, "grayscale PNG with alpha; save the mask without an alpha channel")
    if color_type not in (0, 3):
        raise _bad(name, f"unsupported PNG colour type {color_type}")
    if color_type == 3:
        ramp = bytes(np.repeat(np.arange(2**bit_depth, dtype=np.uint8), 3))
        # PLTE must come before the first IDAT: right after IHDR is always valid.
        kept.insert(1, _chunk(b"PLTE", ramp))
    image = cv2.imdecode(np.frombuffer(_PNG_SIGNATURE + b"".join(kept), np.uint8), -1)
    if image is None:
        raise _bad(name, "corrupt PNG image data")
    if image.ndim == 3:
        image = image[:, :, 0]
    if image.shape != (height, width):
        raise _bad(name, f"decoded size {image.shape} does not match the PNG header")
    if color_type == 0 and bit_depth < 8:
        # libpng scales 1/2/4-bit grey to 0..255 (v * 255 / (2^d - 1)); undo it exactly.
        image = image // (255 // (2**bit_depth - 1))
    return np.ascontiguousarray(image)


def _bad(name: str, problem: str) -> MaskError:
    return MaskError(f"{name}: {problem}", (MaskProblem(name, problem),))


def load_mask_png(path: str | Path, size: tuple[int, int] | None = None) -> LabelMask:
    """Read one mask PNG (palette or grayscale, 16-bit allowed) as an [H, W] id array;
    ``size=(width, height)`` refuses any other size."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise _bad(path.name, f"cannot read file ({exc.strerror or exc})") from exc
    return decode_mask_png(data, path.name, size)


@dataclass(frozen=True)
class MaskSet:
    """A validated mask folder. Masks are read on demand: a long video does not fit in memory."""

    directory: Path
    num_frames: int
    width: int
    height: int
    files: Mapping[int, Path]  # frame index -> PNG; frames not listed have an empty mask
    object_ids: tuple[int, ...]  # every non-zero id seen in any frame, ascending

    def mask(self, frame: int) -> LabelMask:
        if not 0 <= frame < self.num_frames:
            raise IndexError(f"frame {frame} outside 0..{self.num_frames - 1}")
        path = self.files.get(frame)
        if path is None:
            return np.zeros((self.height, self.width), np.uint8)
        # The size is checked again: the file may have changed since validation.
        return load_mask_png(path, (self.width, self.height))

    def iter_masks(self) -> Iterator[LabelMask]:
        for frame in range(self.num_frames):
            yield self.mask(frame)


def validate_mask_dir(
    directory: str | Path, num_frames: int, width: int, height: int, origin: str | None = None
) -> MaskSet:
    """Check every ``<int>.png`` in the folder against the video; raise one MaskError listing
    all problems, or return the MaskSet. Nothing is returned unless every file is usable.
    ``origin`` names the masks in messages (default: "mask folder '<name>'").

    Files are matched to frames by integer stem (``00012.png`` is frame 12). Other files
    are ignored, except JPEGs, which are refused because lossy compression corrupts ids.
    """
    directory = Path(directory)
    origin = origin or f"mask folder {directory.name!r}"
    if not directory.is_dir():
        raise MaskError(f"{origin} does not exist")
    problems: list[MaskProblem] = []
    files: dict[int, Path] = {}
    seen = np.zeros(0, np.int64)  # pixel count per id over all frames
    for path in sorted(directory.iterdir(), key=lambda p: p.name):
        suffix = path.suffix.lower()
        if path.name.startswith(".") or not path.is_file():
            continue
        if suffix in (".jpg", ".jpeg"):
            problems.append(MaskProblem(path.name, "JPEG masks are lossy; use PNG"))
            continue
        if suffix != ".png":
            continue
        if not _INT_STEM.fullmatch(path.stem):
            problems.append(MaskProblem(path.name, "file name is not <frame number>.png"))
            continue
        frame = int(path.stem)
        if frame >= num_frames:
            problems.append(
                MaskProblem(path.name, f"frame {frame} but the video has {num_frames} frames")
            )
            continue
        if frame in files:
            problems.append(MaskProblem(path.name, f"second file for frame {frame}"))
            continue
        try:
            mask = load_mask_png(path, (width, height))
        except MaskError as exc:
            problems.extend(exc.problems)
            continue
        files[frame] = path
        counts = np.bincount(mask.ravel())
        if counts.size > seen.size:
            counts[: seen.size] += seen
            seen = counts
        else:
            seen[: counts.size] += counts
    if problems:
        raise _folder_error(origin, problems)
    if not files:
        raise MaskError(f"{origin} holds no <frame>.png files")
    ids = tuple(int(i) for i in np.flatnonzero(seen[1:]) + 1)
    return MaskSet(directory, num_frames, width, height, files, ids)


def _folder_error(origin: str, problems: list[MaskProblem]) -> MaskError:
    listed = "; ".join(f"{p.file}: {p.problem}" for p in problems[:_MAX_LISTED_PROBLEMS])
    more = len(problems) - _MAX_LISTED_PROBLEMS
    tail = f"; and {more} more" if more > 0 else ""
    count = f"{len(problems)} problem" + ("s" if len(problems) > 1 else "")
    return MaskError(f"{count} in {origin}: {listed}{tail}", tuple(problems))


@dataclass(frozen=True)
class FrameObjectStats:
    area: int
    bbox: BBox  # (x0, y0, x1, y1), inclusive-exclusive pixel indices
    centroid: tuple[float, float]  # (x, y), pixel-centre convention


def frame_object_stats(mask: LabelMask) -> dict[int, FrameObjectStats]:
    """Area, bbox and centroid of every non-zero id in one mask, in a few vectorised passes.

    Only the foreground pixels are touched after one ``flatnonzero``; per-row and per-column
    histograms of (object, row) and (object, column) codes give boxes and centroid sums for
    all objects at once, so the cost does not grow with the number of objects.
    """
    if mask.ndim != 2 or not np.issubdtype(mask.dtype, np.integer):
        raise ValueError(f"a mask must be a 2-D integer array, got {mask.dtype} {mask.shape}")
    height, width = mask.shape
    flat = mask.ravel()
    fg = np.flatnonzero(flat)
    if fg.size == 0:
        return {}
    labels = flat[fg].astype(np.int64)
    if int(labels.min()) < 0:
        raise ValueError("object ids must be non-negative")
    if int(labels.max()) > 65535:
        ids, compact = np.unique(labels, return_inverse=True)
    else:
        ids, compact = _dense(labels)
    k = ids.size
    rows = fg // width
    cols = fg - rows * width
    row_hist = np.bincount(compact * height + rows, minlength=k * height).reshape(k, height)
    col_hist = np.bincount(compact * width + cols, minlength=k * width).reshape(k, width)
    area = row_hist.sum(axis=1)
    cy = (row_hist @ (np.arange(height) + 0.5)) / area
    cx = (col_hist @ (np.arange(width) + 0.5)) / area
    in_rows = row_hist > 0
    in_cols = col_hist > 0
    y0 = in_rows.argmax(axis=1)
    y1 = height - in_rows[:, ::-1].argmax(axis=1)
    x0 = in_cols.argmax(axis=1)
    x1 = width - in_cols[:, ::-1].argmax(axis=1)
    return {
        int(ids[n]): FrameObjectStats(
            int(area[n]),
            (int(x0[n]), int(y0[n]), int(x1[n]), int(y1[n])),
            (float(cx[n]), float(cy[n])),
        )
        for n in range(k)
    }


def _dense(labels: npt.NDArray[np.int64]) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    # bincount + lookup table beats np.unique's sort for ids up to 16 bits.
    ids = np.flatnonzero(np.bincount(labels))
    lut = np.zeros(int(ids[-1]) + 1, np.int64)
    lut[ids] = np.arange(ids.size)
    return ids, lut[labels]


@dataclass(frozen=True, eq=False)
class ObjectTrackStats:
    """One object over the whole video. Absent frames: present False, area 0, bbox all -1,
    centroid NaN."""

    object_id: int
    present: npt.NDArray[np.bool_]  # [T]
    area: npt.NDArray[np.int64]  # [T]
    bbox: npt.NDArray[np.int64]  # [T, 4] (x0, y0, x1, y1)
    centroid: npt.NDArray[np.float64]  # [T, 2] (x, y)

    @property
    def num_frames(self) -> int:
        return int(self.present.size)

    @property
    def first_frame(self) -> int | None:
        frames = np.flatnonzero(self.present)
        return int(frames[0]) if frames.size else None

    def at(self, frame: int) -> FrameObjectStats | None:
        if not self.present[frame]:
            return None
        x0, y0, x1, y1 = (int(v) for v in self.bbox[frame])
        cx, cy = (float(v) for v in self.centroid[frame])
        return FrameObjectStats(int(self.area[frame]), (x0, y0, x1, y1), (cx, cy))


def object_stats(masks: Iterable[LabelMask]) -> dict[int, ObjectTrackStats]:
    """Per-object statistics over a sequence of masks (frame index = position, 0-based)."""
    per_frame: list[dict[int, FrameObjectStats]] = []
    shape: tuple[int, ...] | None = None
    for frame, mask in enumerate(masks):
        mask = np.asarray(mask)
        if shape is not None and mask.shape != shape:
            raise ValueError(f"mask of frame {frame} is {mask.shape}, earlier masks {shape}")
        shape = mask.shape
        per_frame.append(frame_object_stats(mask))
    num_frames = len(per_frame)
    all_ids = sorted({oid for stats in per_frame for oid in stats})
    result: dict[int, ObjectTrackStats] = {}
    for oid in all_ids:
        present = np.zeros(num_frames, np.bool_)
        area = np.zeros(num_frames, np.int64)
        bbox = np.full((num_frames, 4), -1, np.int64)
        centroid = np.full((num_frames, 2), np.nan)
        for frame, stats in enumerate(per_frame):
            s = stats.get(oid)
            if s is not None:
                present[frame] = True
                area[frame] = s.area
                bbox[frame] = s.bbox
                centroid[frame] = s.centroid
        result[oid] = ObjectTrackStats(oid, present, area, bbox, centroid)
    return result


def is_moving(stats: ObjectTrackStats, width: int, height: int, threshold: float = 0.001) -> bool:
    """True when, at some later frame where the object is present, its centroid lies more than
    ``threshold`` x frame diagonal from its centroid at the first frame where it appears.
    Exactly at the threshold is not moving; an object present in fewer than two frames is not.
    """
    points = stats.centroid[stats.present]
    if points.shape[0] < 2:
        return False
    travel = np.hypot(points[1:, 0] - points[0, 0], points[1:, 1] - points[0, 1])
    return bool((travel > threshold * math.hypot(width, height)).any())


def moving_objects(
    stats: Mapping[int, ObjectTrackStats], width: int, height: int, threshold: float = 0.001
) -> frozenset[int]:
    """Ids of the moving objects; every other object counts as background for sampling."""
    return frozenset(oid for oid, s in stats.items() if is_moving(s, width, height, threshold))
