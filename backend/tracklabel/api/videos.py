from __future__ import annotations

import datetime as dt
from typing import Annotated

from fastapi import APIRouter, Query, Request, Response, status
from fastapi import Path as PathParam
from fastapi.responses import FileResponse
from sqlalchemy.orm import Session

from tracklabel.api.deps import (
    AdminUser,
    CurrentUser,
    SessionDep,
    StoreDep,
    in_one_thread_with,
)
from tracklabel.api.params import FrameIndex, Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.schemas import RenameIn, VideoOut
from tracklabel.auth.models import User
from tracklabel.errors import Forbidden, NotFound
from tracklabel.media import removal, repository, service
from tracklabel.media.models import Video
from tracklabel.media.storage import FRAME_MEDIA_TYPE

router = APIRouter(prefix="/api/videos", tags=["videos"], route_class=TransactionalRoute)

# Frames never change once ingested (a re-ingest gets a new storage key), so they
# are cached forever by the browser, privately because access depends on the user.
IMMUTABLE = "private, max-age=31536000, immutable"


def _etag_matches(request: Request, etag: str) -> bool:
    header = request.headers.get("if-none-match")
    if not header:
        return False
    return header.strip() == "*" or etag in {tag.strip() for tag in header.split(",")}


@router.get("/{video_id}")
def get_video(video_id: Id, _admin: AdminUser, session: SessionDep) -> VideoOut:
    """Admins only: a worker's or refiner's assignment carries what their page needs, and a
    video's dataset, checksum and source would tell them which videos are gold."""
    return VideoOut.model_validate(service.get_video(session, video_id))


VideoId = Annotated[int, PathParam(ge=1, le=2**31 - 1)]


@router.patch("/{video_id}")
def rename_video(
    video_id: VideoId, body: RenameIn, _admin: AdminUser, session: SessionDep
) -> VideoOut:
    video = removal.rename_video(session, service.get_video(session, video_id), body.name)
    return VideoOut.model_validate(video)


@router.delete("/{video_id}", status_code=status.HTTP_204_NO_CONTENT)
def delete_video(
    video_id: VideoId,
    _admin: AdminUser,
    session: SessionDep,
    store: StoreDep,
    force: Annotated[
        bool, Query(description="delete even while people hold leases on its tracks")
    ] = False,
) -> None:
    """Delete the video and everything labelled on it, frames included. Refused (409
    ``active_leases``) while anyone is working on one of its tracks, unless forced."""
    removal.delete_video(session, store, service.get_video(session, video_id), force=force)


@router.get(
    "/{video_id}/frames/{t}",
    response_class=Response,
    responses={
        200: {"content": {"image/jpeg": {}, "image/png": {}}},
        304: {"description": "not modified"},
    },
)
async def get_frame(video_id: Id, t: FrameIndex, request: Request, store: StoreDep) -> Response:
    """Frame t as stored: JPEG, or PNG for a video stored losslessly. Frames are fetched many
    times a second while stepping: one thread hop, one query (the session, the video and the
    worker's access), the file read in that thread."""

    def lookup(
        session: Session, session_id: str, now: dt.datetime
    ) -> tuple[User, str, tuple[Video, bool] | None] | None:
        return repository.frame_context(session, session_id, now, video_id)

    def work(
        session: Session, user: User, found: tuple[Video, bool] | None
    ) -> tuple[bytes | None, str, str]:
        if found is None:
            raise NotFound(f"video {video_id} does not exist")
        video, leased = found
        service.ensure_can_view(session, user, video, leased=leased)
        path = service.frame_path(store, video, t)
        etag = f'"{video.storage_key}-{t}"'
        data = None if _etag_matches(request, etag) else path.read_bytes()
        return data, etag, FRAME_MEDIA_TYPE[video.frame_format]

    data, etag, media_type = await in_one_thread_with(request, lookup, work)
    headers = {"ETag": etag, "Cache-Control": IMMUTABLE}
    if data is None:
        return Response(status_code=304, headers=headers)
    return Response(data, media_type=media_type, headers=headers)


@router.get("/{video_id}/frame-access", include_in_schema=False, status_code=204)
async def frame_access(video_id: Id, request: Request, store: StoreDep) -> Response:
    """For the reverse proxy (deploy/nginx.conf), which serves frames itself: may this session
    see this video's frames, and where are they? 204 with the folder (relative to the media
    directory) and the files' extension. Refusals are 401 or 403 (nginx's auth_request passes
    no other status); the proxy then asks the frame route, which says precisely why."""

    def lookup(
        session: Session, session_id: str, now: dt.datetime
    ) -> tuple[User, str, tuple[Video, bool] | None] | None:
        return repository.frame_context(session, session_id, now, video_id)

    def work(session: Session, user: User, found: tuple[Video, bool] | None) -> tuple[str, str]:
        if found is None:
            raise Forbidden(f"video {video_id} does not exist")
        video, leased = found
        service.ensure_can_view(session, user, video, leased=leased)
        first = service.frame_path(store, video, 0)
        return str(first.parent.relative_to(store.root)), first.suffix

    folder, ext = await in_one_thread_with(request, lookup, work)
    return Response(status_code=204, headers={"X-Frame-Dir": folder, "X-Frame-Ext": ext})


@router.get(
    "/{video_id}/thumbnail",
    response_class=Response,
    responses={200: {"content": {"image/jpeg": {}}}},
)
def get_thumbnail(
    video_id: Id, user: CurrentUser, session: SessionDep, store: StoreDep
) -> Response:
    video = service.get_video(session, video_id)
    service.ensure_can_view(session, user, video)
    return FileResponse(
        service.thumbnail_path(store, video),
        media_type="image/jpeg",
        headers={"ETag": f'"{video.storage_key}-thumb"', "Cache-Control": IMMUTABLE},
    )
