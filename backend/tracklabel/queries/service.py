"""Query points: algorithmic sampling (paper §3.2), box sampling, and editing by hand."""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from sqlalchemy.orm import Session

from tracklabel.db import utcnow
from tracklabel.errors import Conflict, InvalidInput, NotFound
from tracklabel.media.models import Video, VideoObject
from tracklabel.media.storage import MediaStore
from tracklabel.queries import repository
from tracklabel.queries.masks import load_mask_png
from tracklabel.queries.sampling import (
    FrameBoxes,
    SampledQuery,
    SamplingParams,
    SamplingResult,
    foreground_count,
    frames_missing_boxes,
    sample_queries,
    sample_random_without_masks,
)
from tracklabel.tracks.models import Query, SamplingRun, Track

log = logging.getLogger(__name__)

KINDS = ("gradient", "random", "background", "manual")


@dataclass
class SamplingOutcome:
    run: SamplingRun
    created: list[Query]
    removed: int
    kept_labelled: int
    skipped_duplicates: int
    result: SamplingResult | None


def read_frame_rgb(store: MediaStore, video: Video, t: int) -> np.ndarray:
    bgr = cv2.imread(
        str(store.frame_path(video.storage_key, t, video.frame_format)), cv2.IMREAD_COLOR
    )
    if bgr is None:
        raise NotFound(f"frame {t} of video {video.id} is missing from the media directory")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def read_mask(store: MediaStore, video: Video, t: int) -> np.ndarray:
    if video.masks_imported_at is None:
        raise NotFound(f"video {video.id} has no masks; import them first", code="no_masks")
    if not 0 <= t < video.num_frames:
        raise NotFound(f"frame {t} is out of range", code="frame_out_of_range")
    return load_mask_png(store.mask_path(video.storage_key, t), (video.width, video.height))


def _object_color(label: int) -> tuple[int, int, int]:
    """A distinct, stable colour per object id (golden-angle hues), as RGB."""
    hue = int((label * 137.508) % 360) // 2
    hsv = np.array([[[hue, 200, 255]]], np.uint8)
    r, g, b = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0]
    return int(r), int(g), int(b)


def object_color_hex(label: int) -> str:
    r, g, b = _object_color(label)
    return f"#{r:02x}{g:02x}{b:02x}"


def mask_overlay_png(store: MediaStore, video: Video, t: int) -> bytes:
    """The mask of frame t as an RGBA PNG: each object in its colour, background transparent."""
    mask = read_mask(store, video, t).astype(np.int64)
    labels = np.unique(mask)
    lut = np.zeros((int(labels.max(initial=0)) + 1, 4), np.uint8)
    for label in labels[labels > 0]:
        lut[label] = (*_object_color(int(label)), 255)
    rgba = lut[mask]
    ok, png = cv2.imencode(".png", cv2.cvtColor(rgba, cv2.COLOR_RGBA2BGRA))
    assert ok
    return png.tobytes()


def _existing_points(session: Session, video_id: int) -> set[tuple[int, int, int]]:
    return {
        (q.frame, math.floor(q.x), math.floor(q.y))
        for q, _tid, _lab in repository.list_queries_with_state(session, video_id)
    }


def _replace_algorithmic(
    session: Session,
    video: Video,
    method: str,
    params: dict[str, object],
    report: dict[str, object],
    sampled: Sequence[SampledQuery],
    author_id: int | None,
) -> tuple[SamplingRun, list[Query], int, int, int]:
    replaceable = repository.replaceable_queries(session, video.id)
    repository.delete_queries(session, [q.id for q in replaceable])
    kept = sum(
        1
        for q, _t, labelled in repository.list_queries_with_state(session, video.id)
        if labelled and q.origin == "algorithmic"
    )
    run = SamplingRun(
        video_id=video.id, method=method, params=params, report=report, author_id=author_id
    )
    session.add(run)
    session.flush()
    objects = repository.objects_by_label(session, video.id)
    taken = _existing_points(session, video.id)
    created, duplicates = [], 0
    for s in sampled:
        key = (s.frame, math.floor(s.x), math.floor(s.y))
        if key in taken:  # a kept (labelled) query already sits on this pixel
            duplicates += 1
            continue
        taken.add(key)
        obj = objects.get(s.object_id) if s.object_id is not None else None
        q = Query(
            video_id=video.id,
            object_id=obj.id if obj else None,
            kind=s.kind,
            frame=s.frame,
            x=s.x,
            y=s.y,
            bbox=list(s.bbox) if s.bbox is not None else None,
            origin="algorithmic",
            sampling_run_id=run.id,
        )
        session.add(q)
        created.append(q)
    session.flush()
    for q in created:
        session.add(Track(query_id=q.id, video_id=video.id))
    session.flush()
    return run, created, len(replaceable), kept, duplicates


def _report(result: SamplingResult) -> dict[str, object]:
    return {
        "query_frames": list(result.query_frames),
        "counts": [dataclasses.asdict(c) for c in result.counts],
        "skipped": [dataclasses.asdict(s) for s in result.skipped],
        "shortfalls": [dataclasses.asdict(s) for s in result.shortfalls],
        "background_allowed": result.background_allowed,
        "background_target": result.background_target,
    }


def sample_with_masks(
    session: Session,
    store: MediaStore,
    video: Video,
    params: SamplingParams,
    author_id: int | None = None,
    progress: Callable[[int, int | None], None] | None = None,
) -> SamplingOutcome:
    if video.masks_imported_at is None:
        raise InvalidInput(
            f"video {video.id} has no masks: import masks first, or sample with boxes",
            code="no_masks",
        )
    objects = repository.list_objects(session, video.id)
    if params.moving_threshold != 0.001:
        raise InvalidInput("the moving threshold is fixed when masks are imported")
    moving = {o.label for o in objects if o.is_moving}

    def frame(t: int) -> tuple[np.ndarray, np.ndarray]:
        return read_frame_rgb(store, video, t), read_mask(store, video, t)

    result = sample_queries(
        frame, moving, video.num_frames, video.width, video.height, params, progress
    )
    run, created, removed, kept, dup = _replace_algorithmic(
        session,
        video,
        "masks",
        dataclasses.asdict(params),
        _report(result),
        result.queries,
        author_id,
    )
    log.info(
        "queries.sampling.done video_id=%s created=%s removed=%s kept=%s skipped_objects=%s",
        video.id,
        len(created),
        removed,
        kept,
        len(result.skipped),
    )
    return SamplingOutcome(run, created, removed, kept, dup, result)


def _frame_list(frames: Sequence[int]) -> str:
    return ", ".join(map(str, frames))


def sample_with_boxes(
    session: Session,
    video: Video,
    *,
    n: int,
    boxes: Mapping[int, FrameBoxes],
    foreground_share: float,
    seed: int,
    query_frames: Sequence[int] = (0,),
    author_id: int | None = None,
) -> SamplingOutcome:
    """Videos without masks: random points split between boxes the admin drew *on each query
    frame*. Objects move, so a box drawn on one frame says nothing about another: a query frame
    without boxes of its own is refused, naming the frames that need them."""
    frames = sorted(set(query_frames))
    for t in [*frames, *boxes]:
        if not 0 <= t < video.num_frames:
            raise InvalidInput(f"frame {t} is outside 0..{video.num_frames - 1}")
    if stray := sorted(set(boxes) - set(frames)):
        raise InvalidInput(
            f"boxes were drawn on frame(s) {_frame_list(stray)}, which are not query frames: "
            "add those frames to the query frames or remove their boxes",
            code="boxes_off_query_frames",
        )
    needs_foreground = foreground_count(n, foreground_share) > 0
    # No box anywhere and no foreground point wanted: background points anywhere, on purpose.
    missing = frames_missing_boxes(boxes, frames, needs_foreground)
    if missing and (needs_foreground or boxes):
        what = "foreground boxes" if needs_foreground else "boxes"
        raise InvalidInput(
            f"query frame(s) {_frame_list(missing)} have no {what} of their own. Objects move "
            "between frames, so draw boxes on each query frame (or copy another frame's "
            "boxes there and adjust them to where the objects are)",
            code="frames_need_boxes",
        )
    per_frame = {t: boxes.get(t, FrameBoxes()) for t in frames}
    try:
        result = sample_random_without_masks(
            video.num_frames, video.width, video.height, n, per_frame, foreground_share, seed
        )
    except ValueError as exc:
        raise InvalidInput(str(exc)) from exc
    params = {
        "n": n,
        "foreground_share": foreground_share,
        "seed": seed,
        "query_frames": frames,
        "frame_boxes": [
            {"frame": t, "foreground": list(b.foreground), "background": list(b.background)}
            for t, b in sorted(per_frame.items())
        ],
    }
    run, created, removed, kept, dup = _replace_algorithmic(
        session, video, "boxes", params, _report(result), result.queries, author_id
    )
    return SamplingOutcome(run, created, removed, kept, dup, result)


# ---- editing by hand -----------------------------------------------------------------------


def _check_point(video: Video, frame: int, x: float, y: float) -> None:
    if not 0 <= frame < video.num_frames:
        raise InvalidInput(f"frame {frame} is outside 0..{video.num_frames - 1}")
    if not (
        math.isfinite(x) and math.isfinite(y) and 0 <= x < video.width and 0 <= y < video.height
    ):
        raise InvalidInput(f"({x}, {y}) is outside the {video.width}×{video.height} frame")


def _object_at(
    session: Session, store: MediaStore, video: Video, frame: int, x: float, y: float
) -> tuple[VideoObject | None, list[float] | None]:
    """The object whose mask covers the point, with its bbox at that frame."""
    if video.masks_imported_at is None:
        return None, None
    label = int(read_mask(store, video, frame)[math.floor(y), math.floor(x)])
    if label == 0:
        return None, None
    obj = repository.objects_by_label(session, video.id).get(label)
    if obj is None:
        return None, None
    st = repository.frame_stat(session, obj.id, frame)
    bbox = [float(st.x0), float(st.y0), float(st.x1), float(st.y1)] if st else None
    return obj, bbox


def _ensure_unlabelled(session: Session, query: Query, action: str) -> None:
    _tid, labelled = repository.query_state(session, query.id)
    if labelled:
        raise Conflict(
            f"query {query.id} already has labels; {action} it would change what was labelled"
        )


def get_query(session: Session, query_id: int) -> Query:
    query = repository.get_query(session, query_id)
    if query is None:
        raise NotFound(f"query {query_id} does not exist")
    return query


def add_manual(
    session: Session,
    store: MediaStore,
    video: Video,
    *,
    frame: int,
    x: float,
    y: float,
    kind: str = "manual",
) -> Query:
    if kind not in KINDS:
        raise InvalidInput(f"kind must be one of {', '.join(KINDS)}")
    _check_point(video, frame, x, y)
    obj, bbox = _object_at(session, store, video, frame, x, y)
    q = Query(
        video_id=video.id,
        object_id=obj.id if obj else None,
        kind=kind,
        frame=frame,
        x=x,
        y=y,
        bbox=bbox,
        origin="manual",
    )
    session.add(q)
    session.flush()
    session.add(Track(query_id=q.id, video_id=video.id))
    session.flush()
    log.info("queries.query.added query_id=%s video_id=%s", q.id, video.id)
    return q


def edit(
    session: Session,
    store: MediaStore,
    video: Video,
    query: Query,
    *,
    x: float | None = None,
    y: float | None = None,
    kind: str | None = None,
) -> Query:
    """Move or re-type a query. A query edited by hand is no longer replaced by sampling;
    a request that changes nothing changes nothing (not even the query's origin)."""
    if kind is not None and kind not in KINDS:
        raise InvalidInput(f"kind must be one of {', '.join(KINDS)}")
    nx = x if x is not None else query.x
    ny = y if y is not None else query.y
    moved = (nx, ny) != (query.x, query.y)
    retyped = kind is not None and kind != query.kind
    if not (moved or retyped):
        return query
    if moved:
        _ensure_unlabelled(session, query, "moving")
        _check_point(video, query.frame, nx, ny)
        query.x, query.y = nx, ny
        if video.masks_imported_at is not None:
            obj, bbox = _object_at(session, store, video, query.frame, nx, ny)
            query.object_id, query.bbox = (obj.id if obj else None), bbox
    if retyped:
        _ensure_unlabelled(session, query, "re-typing")
        query.kind = kind  # type: ignore[assignment]
    query.origin = "manual"
    query.updated_at = utcnow()
    session.flush()
    return query


def delete(session: Session, query: Query) -> None:
    _ensure_unlabelled(session, query, "deleting")
    repository.delete_queries(session, [query.id])
    log.info("queries.query.deleted query_id=%s", query.id)
