"""Track assist on the server: proposals for a span of a stored video (engine.py does the maths).

Only the frames of the span are read, decoded straight to grayscale (flow needs no colour) by a
small thread pool (OpenCV's JPEG decoder releases the GIL), and each is cropped at once to a
window around the track: the keyframes' bounding box grown by a margin that scales with the
distance the point travels. Lucas–Kanade then works on small images. If a chain is cut near the
edge of the window (the point went further than the margin allowed), that part of the span is
computed again on whole frames: the window saves time, it does not cut tracks short.
"""

from __future__ import annotations

import itertools
import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from sqlalchemy.orm import Session

from tracklabel.assist.engine import Gray, Keyframe, Mode, SpanProposal, Status, propose
from tracklabel.assist.frames import Window, read_frames
from tracklabel.auth.models import User
from tracklabel.db import utcnow
from tracklabel.errors import Conflict, Forbidden, InvalidInput, NotFound
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.refine import repository as refine_repository

log = logging.getLogger(__name__)

MAX_SPAN_FRAMES = 500
# A flow request holds its span's decoded frames (one byte a pixel) until it answers: 150
# frames at 1080p, 37 at 4K.
MAX_SPAN_PIXELS = 150 * 1920 * 1080
MIN_MARGIN = 256


@dataclass(frozen=True)
class AssistResult:
    start: int
    end: int
    mode: Mode
    xy: NDArray[np.float32]
    """[L, 2] for frames start..end; NaN where no position is proposed."""
    status: NDArray[np.uint8]
    """[L] engine.Status codes."""
    not_filled: list[tuple[int, int, str]]
    """(first, last keyframe, reason) of the sub-spans left unfilled."""
    window: Window | None
    seconds: float


def search_window(keys: Sequence[Keyframe], width: int, height: int) -> Window:
    """The keyframes' bounding box grown by max(MIN_MARGIN, the longest hop between them)."""
    xs = [k.x for k in keys if k.visible]
    ys = [k.y for k in keys if k.visible]
    if not xs:
        return Window.whole(width, height)
    pts = np.array([[k.x, k.y] for k in keys if k.visible])
    hop = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).max()) if len(pts) > 1 else 0.0
    margin = max(MIN_MARGIN, math.ceil(hop))
    return Window(
        max(0, math.floor(min(xs)) - margin),
        max(0, math.floor(min(ys)) - margin),
        min(width, math.ceil(max(xs)) + margin + 1),
        min(height, math.ceil(max(ys)) + margin + 1),
    )


def check_keyframes(keyframes: Sequence[Keyframe], video: Video) -> list[Keyframe]:
    """Keyframes in frame order; InvalidInput for a frame outside the video, a frame given twice
    or a visible point outside the image."""
    seen: set[int] = set()
    for k in keyframes:
        if not 0 <= k.frame < video.num_frames:
            raise InvalidInput(
                f"keyframe {k.frame} is outside the video (0..{video.num_frames - 1})"
            )
        if k.frame in seen:
            raise InvalidInput(f"frame {k.frame} is given twice as a keyframe")
        seen.add(k.frame)
        if not (math.isfinite(k.x) and math.isfinite(k.y)):
            raise InvalidInput(f"keyframe {k.frame}: x and y must be finite numbers")
        if k.visible and not (0 <= k.x < video.width and 0 <= k.y < video.height):
            raise InvalidInput(
                f"keyframe {k.frame}: ({k.x}, {k.y}) is outside the {video.width}×{video.height} "
                "frame"
            )
    return sorted(keyframes, key=lambda k: k.frame)


def span_keyframes(keyframes: Sequence[Keyframe], start: int, end: int) -> list[Keyframe]:
    """The keyframes of start..end, which must both be keyframes (InvalidInput otherwise)."""
    if not start < end:
        raise InvalidInput(f"a span runs from one keyframe to a later one, got {start}..{end}")
    if end - start + 1 > MAX_SPAN_FRAMES:
        raise InvalidInput(
            f"a span of {end - start + 1} frames is longer than the {MAX_SPAN_FRAMES} assist "
            "computes at once: add a keyframe in between"
        )
    inside = [k for k in keyframes if start <= k.frame <= end]
    frames = {k.frame for k in inside}
    for t in (start, end):
        if t not in frames:
            raise InvalidInput(f"frame {t} is not a keyframe: a span starts and ends at keyframes")
    return inside


FrameReader = Callable[[int, int, Window], list[Gray]]
"""(first frame, last frame, window) → those frames, grayscale, cropped to the window."""


def propose_span(
    read: FrameReader,
    width: int,
    height: int,
    keys: Sequence[Keyframe],
    start: int,
    end: int,
    mode: Mode,
) -> tuple[list[SpanProposal], Window | None]:
    """One proposal per pair of consecutive keyframes of ``keys`` (checked, in frame order,
    from ``start`` to ``end``); flow reads the frames through ``read``."""
    pairs = list(itertools.pairwise(keys))
    if mode is Mode.linear or not any(a.visible and b.visible for a, b in pairs):
        # Linear, or only spans with a hidden end: no frame is needed.
        return [propose([], a, b, mode) for a, b in pairs], None
    window = search_window(keys, width, height)
    frames = read(start, end, window)
    parts = [
        propose(
            frames[a.frame - start : b.frame - start + 1], a, b, mode, origin=(window.x0, window.y0)
        )
        for a, b in pairs
    ]
    whole = Window.whole(width, height)
    if window != whole:
        for i, part in enumerate(parts):
            if part.near_edge:
                a, b = pairs[i]
                parts[i] = propose(read(a.frame, b.frame, whole), a, b, mode)
    return parts, window


def assist_span(
    store: MediaStore,
    video: Video,
    keyframes: Sequence[Keyframe],
    span: tuple[int, int],
    mode: Mode,
) -> AssistResult:
    """Proposals for every frame of ``span`` (two keyframes of ``keyframes``), each sub-span
    between consecutive keyframes on its own, from the video's stored frames."""
    began = time.perf_counter()
    start, end = span
    keys = span_keyframes(check_keyframes(keyframes, video), start, end)
    frames = (end - start + 1) * video.width * video.height
    if mode is Mode.flow and frames > MAX_SPAN_PIXELS:
        most = max(2, MAX_SPAN_PIXELS // (video.width * video.height))
        raise InvalidInput(
            f"a flow span of {end - start + 1} frames at {video.width}×{video.height} is more "
            f"than assist reads at once (at most {most} frames at this size): add a keyframe "
            "in between"
        )

    def read(first: int, last: int, window: Window) -> list[Gray]:
        return read_frames(store, video, first, last, window)

    parts, window = propose_span(read, video.width, video.height, keys, start, end, mode)
    n = end - start + 1
    xy = np.full((n, 2), np.nan, dtype=np.float32)
    status = np.full(n, Status.not_filled, dtype=np.uint8)
    not_filled = []
    for part in parts:
        rows = slice(part.start - start, part.end - start + 1)
        xy[rows], status[rows] = part.xy, part.status
        if part.reason is not None:
            not_filled.append((part.start, part.end, part.reason))
    seconds = time.perf_counter() - began
    return AssistResult(start, end, mode, xy, status, not_filled, window, seconds)


def assist_assignment(
    session: Session,
    store: MediaStore,
    lease_id: int,
    user: User,
    keyframes: Sequence[Keyframe],
    span: tuple[int, int],
    mode: Mode,
) -> AssistResult:
    """Assist for a refiner's track: only for the refiner holding it (a live, unsubmitted
    lease of theirs), and only where an admin enabled assist for the track's queue."""
    found = refine_repository.lease_parts(session, lease_id)
    if found is None:
        raise NotFound(f"refinement task {lease_id} does not exist")
    lease, _task, track, _query, video, queue = found
    if lease.user_id != user.id:
        raise Forbidden("this track is being refined by someone else")
    if not queue.assist_enabled:
        raise Forbidden(
            f"assist is not enabled for the queue {queue.name!r}: an admin can enable it",
            code="assist_disabled",
        )
    if lease.submitted_at is not None:
        raise Conflict("this track is submitted and can no longer change", code="submitted")
    if lease.released_at is not None or lease.expires_at <= utcnow():
        raise Conflict("your time for this track ran out: reopen it", code="lease_expired")
    result = assist_span(store, video, keyframes, span, mode)
    log.info(
        "assist.proposed track_id=%s lease_id=%s mode=%s span=%s..%s proposed=%s uncertain=%s "
        "seconds=%.3f",
        track.id,
        lease.id,
        mode.value,
        span[0],
        span[1],
        int((result.status == Status.proposed).sum()),
        int((result.status == Status.uncertain).sum()),
        result.seconds,
    )
    return result
