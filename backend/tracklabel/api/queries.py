from __future__ import annotations

from typing import Literal

from fastapi import APIRouter, Request, Response, status
from pydantic import BaseModel, ConfigDict, Field
from starlette.concurrency import run_in_threadpool

from tracklabel.api.deps import AdminUser, SessionDep, SettingsDep, StoreDep
from tracklabel.api.params import INT4_MAX, Finite, FrameIndex, Id, Seed
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.uploads import multipart_body, receive_upload
from tracklabel.errors import InvalidInput, NotFound
from tracklabel.media import service as media_service
from tracklabel.media.models import VideoObject
from tracklabel.queries import mask_import, repository, service
from tracklabel.queries.coverage import MissingFrames
from tracklabel.queries.sampling import FrameBoxes, SamplingParams
from tracklabel.tracks.models import Query

QueryKind = Literal["gradient", "random", "background", "manual"]

router = APIRouter(tags=["queries"], route_class=TransactionalRoute)


class ObjectOut(BaseModel):
    id: int
    label: int
    name: str
    is_moving: bool
    max_centroid_shift: float
    first_frame: int | None
    last_frame: int | None
    frames_present: int
    color: str


class MaskImportOut(BaseModel):
    objects: list[ObjectOut]
    frames_with_masks: int
    frames_kept: int
    frames_cleared: int


class QueryOut(BaseModel):
    id: int
    video_id: int
    track_id: int
    kind: QueryKind
    origin: Literal["algorithmic", "manual", "imported"]
    object_id: int | None
    object_label: int | None
    frame: int
    x: float
    y: float
    bbox: tuple[float, float, float, float] | None  # [x0, y0, x1, y1) at the query frame
    labelled: bool


class SamplingIn(BaseModel):
    seed: Seed = 0
    every_k: int | None = Field(default=None, ge=1, le=INT4_MAX)
    fractions: list[Finite] = Field(default_factory=list, max_length=20)
    points_per_area: int = Field(default=50, ge=0, le=100_000)
    cap: int | None = Field(default=None, ge=1, le=1_000_000)
    sobel_threshold: Finite = Field(default=20.0, ge=0)
    interior_margin: Finite = Field(default=10.0, ge=0)
    background_max_share: Finite = Field(default=0.2, ge=0, lt=1)
    background_points: int | None = Field(default=None, ge=0, le=1_000_000)


BoxIn = tuple[Finite, Finite, Finite, Finite]  # [x0, y0, x1, y1) in video pixels


class FrameBoxesIn(BaseModel):
    """The boxes drawn on one query frame (objects move: each frame has its own)."""

    model_config = ConfigDict(extra="forbid")
    frame: FrameIndex
    foreground: list[BoxIn] = Field(default_factory=list, max_length=200)
    background: list[BoxIn] = Field(default_factory=list, max_length=200)


class BoxSamplingIn(BaseModel):
    # Forbidding unknown fields turns a request in the old shape (one list of boxes for every
    # frame) into a 422 rather than silently sampling without its boxes.
    model_config = ConfigDict(extra="forbid")
    n: int = Field(ge=1, le=10_000)
    foreground_share: Finite = Field(default=0.8, ge=0, le=1)
    seed: Seed = 0
    query_frames: list[FrameIndex] = Field(
        default_factory=lambda: [0], min_length=1, max_length=100
    )
    frame_boxes: list[FrameBoxesIn] = Field(default_factory=list, max_length=100)


class SamplingOut(BaseModel):
    run_id: int
    created: int
    removed: int
    kept_labelled: int
    skipped_duplicates: int
    report: dict[str, object]


class QueryIn(BaseModel):
    frame: FrameIndex
    x: Finite
    y: Finite
    kind: QueryKind = "manual"


class QueryPatch(BaseModel):
    x: Finite | None = None
    y: Finite | None = None
    kind: QueryKind | None = None


def object_out(o: VideoObject) -> ObjectOut:
    return ObjectOut(
        id=o.id,
        label=o.label,
        name=o.name,
        is_moving=o.is_moving,
        max_centroid_shift=o.max_centroid_shift,
        first_frame=o.first_frame,
        last_frame=o.last_frame,
        frames_present=o.frames_present,
        color=service.object_color_hex(o.label),
    )


def query_out(q: Query, track_id: int, labelled: bool, labels: dict[int, int]) -> QueryOut:
    return QueryOut.model_validate(
        {
            "id": q.id,
            "video_id": q.video_id,
            "track_id": track_id,
            "kind": q.kind,
            "origin": q.origin,
            "object_id": q.object_id,
            "object_label": labels.get(q.object_id) if q.object_id else None,
            "frame": q.frame,
            "x": q.x,
            "y": q.y,
            "bbox": q.bbox,
            "labelled": labelled,
        }
    )


def _labels(session: SessionDep, video_id: int) -> dict[int, int]:
    return {o.id: o.label for o in repository.list_objects(session, video_id)}


@router.post(
    "/api/videos/{video_id}/masks",
    openapi_extra=multipart_body(),
)
async def import_masks(
    video_id: Id,
    request: Request,
    _admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
    store: StoreDep,
    missing_frames: MissingFrames = MissingFrames.refuse,
) -> MaskImportOut:
    """Upload a .zip of ``<frame>.png`` masks (pixel value = object id, 0 = background).

    A re-import without a file for a frame that has objects now answers 409
    (``masks_not_covering``, naming the frames) unless ``missing_frames`` is ``keep`` (those
    frames keep their current masks) or ``clear`` (they become empty)."""
    video = await run_in_threadpool(media_service.get_video, session, video_id)
    async with receive_upload(request, store, settings.max_upload_bytes, {".zip"}) as upload:
        result = await run_in_threadpool(
            lambda: mask_import.import_mask_zip(
                session, store, video, upload.path, missing=missing_frames
            )
        )
    return MaskImportOut(
        objects=[object_out(o) for o in result.objects],
        frames_with_masks=result.frames_with_masks,
        frames_kept=result.frames_kept,
        frames_cleared=result.frames_cleared,
    )


@router.get("/api/videos/{video_id}/objects")
def list_objects(video_id: Id, _admin: AdminUser, session: SessionDep) -> list[ObjectOut]:
    media_service.get_video(session, video_id)
    return [object_out(o) for o in repository.list_objects(session, video_id)]


@router.get(
    "/api/videos/{video_id}/masks/{t}",
    response_class=Response,
    responses={200: {"content": {"image/png": {}}}},
)
def mask_overlay(
    video_id: Id,
    t: FrameIndex,
    request: Request,
    _admin: AdminUser,
    session: SessionDep,
    store: StoreDep,
) -> Response:
    """Frame t's masks as a transparent PNG, each object in its colour."""
    video = media_service.get_video(session, video_id)
    if video.masks_imported_at is None:
        raise NotFound(f"video {video.id} has no masks; import them first", code="no_masks")
    # A re-import changes the masks: the import time (to the microsecond) is their version.
    version = int(video.masks_imported_at.timestamp() * 1_000_000)
    etag = f'"{video.storage_key}-mask-{t}-{version}"'
    headers = {"ETag": etag, "Cache-Control": "private, no-cache"}
    if request.headers.get("if-none-match") == etag:
        return Response(status_code=304, headers=headers)
    return Response(
        service.mask_overlay_png(store, video, t), media_type="image/png", headers=headers
    )


@router.get("/api/videos/{video_id}/queries")
def list_queries(video_id: Id, _admin: AdminUser, session: SessionDep) -> list[QueryOut]:
    media_service.get_video(session, video_id)
    labels = _labels(session, video_id)
    return [
        query_out(q, tid, lab, labels)
        for q, tid, lab in repository.list_queries_with_state(session, video_id)
    ]


def _params(body: SamplingIn) -> SamplingParams:
    try:
        return SamplingParams(**{**body.model_dump(), "fractions": tuple(body.fractions)})
    except ValueError as exc:
        raise InvalidInput(str(exc)) from exc


def _sampling_out(outcome: service.SamplingOutcome) -> SamplingOut:
    return SamplingOut(
        run_id=outcome.run.id,
        created=len(outcome.created),
        removed=outcome.removed,
        kept_labelled=outcome.kept_labelled,
        skipped_duplicates=outcome.skipped_duplicates,
        report=outcome.run.report,
    )


@router.post("/api/videos/{video_id}/sampling")
def sample(
    video_id: Id, body: SamplingIn, admin: AdminUser, session: SessionDep, store: StoreDep
) -> SamplingOut:
    """Replace the unlabelled algorithmic queries with a new run of the paper's sampler."""
    video = media_service.get_video(session, video_id)
    return _sampling_out(service.sample_with_masks(session, store, video, _params(body), admin.id))


def _frame_boxes(items: list[FrameBoxesIn]) -> dict[int, FrameBoxes]:
    boxes: dict[int, FrameBoxes] = {}
    for item in items:
        if item.frame in boxes:
            raise InvalidInput(f"frame {item.frame} is listed twice in frame_boxes")
        boxes[item.frame] = FrameBoxes(tuple(item.foreground), tuple(item.background))
    return boxes


@router.post("/api/videos/{video_id}/sampling/boxes")
def sample_boxes(
    video_id: Id, body: BoxSamplingIn, admin: AdminUser, session: SessionDep
) -> SamplingOut:
    """Videos without masks: random points inside the foreground / background boxes drawn on
    each query frame; a query frame without boxes of its own is refused."""
    video = media_service.get_video(session, video_id)
    outcome = service.sample_with_boxes(
        session,
        video,
        n=body.n,
        boxes=_frame_boxes(body.frame_boxes),
        foreground_share=body.foreground_share,
        seed=body.seed,
        query_frames=body.query_frames,
        author_id=admin.id,
    )
    return _sampling_out(outcome)


@router.post("/api/videos/{video_id}/queries", status_code=status.HTTP_201_CREATED)
def add_query(
    video_id: Id, body: QueryIn, _admin: AdminUser, session: SessionDep, store: StoreDep
) -> QueryOut:
    video = media_service.get_video(session, video_id)
    q = service.add_manual(
        session, store, video, frame=body.frame, x=body.x, y=body.y, kind=body.kind
    )
    tid, labelled = repository.query_state(session, q.id)
    return query_out(q, tid, labelled, _labels(session, video_id))


@router.patch("/api/queries/{query_id}")
def edit_query(
    query_id: Id, body: QueryPatch, _admin: AdminUser, session: SessionDep, store: StoreDep
) -> QueryOut:
    q = service.get_query(session, query_id)
    video = media_service.get_video(session, q.video_id)
    service.edit(session, store, video, q, x=body.x, y=body.y, kind=body.kind)
    tid, labelled = repository.query_state(session, q.id)
    return query_out(q, tid, labelled, _labels(session, q.video_id))


@router.delete("/api/queries/{query_id}", status_code=status.HTTP_204_NO_CONTENT)
def delete_query(query_id: Id, _admin: AdminUser, session: SessionDep) -> None:
    service.delete(session, service.get_query(session, query_id))
