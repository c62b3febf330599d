from __future__ import annotations

from pathlib import Path
from typing import Annotated

from fastapi import APIRouter, Query, Request, Response, status
from fastapi import Path as PathParam
from fastapi.responses import FileResponse
from sqlalchemy.orm import Session

from tracklabel.api.deps import (
    AdminUser,
    CurrentUser,
    SessionDep,
    StaffUser,
    StoreDep,
    in_one_thread,
)
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.schemas import RenameIn, VideoOut
from tracklabel.auth.models import User
from tracklabel.media import removal, service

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
def get_video(video_id: int, _user: StaffUser, session: SessionDep) -> VideoOut:
    """Staff only: a crowd worker's assignment carries what its page needs, and a video's
    name, dataset and source would tell a worker which videos are gold."""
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
    responses={200: {"content": {"image/jpeg": {}}}, 304: {"description": "not modified"}},
)
async def get_frame(video_id: int, t: int, request: Request, store: StoreDep) -> Response:
    """Frame t as JPEG. Frames are fetched many times a second while stepping: one thread hop."""

    def work(session: Session, user: User) -> tuple[Path, str]:
        video = service.get_video(session, video_id)
        service.ensure_can_view(session, user, video)
        return service.frame_path(store, video, t), f'"{video.storage_key}-{t}"'

    path, etag = await in_one_thread(request, work)
    headers = {"ETag": etag, "Cache-Control": IMMUTABLE}
    if _etag_matches(request, etag):
        return Response(status_code=304, headers=headers)
    return FileResponse(path, media_type="image/jpeg", headers=headers)


@router.get(
    "/{video_id}/thumbnail",
    response_class=Response,
    responses={200: {"content": {"image/jpeg": {}}}},
)
def get_thumbnail(
    video_id: int, user: CurrentUser, session: SessionDep, store: StoreDep
) -> Response:
    video = service.get_video(session, video_id)
    service.ensure_can_view(session, user, video)
    return FileResponse(
        service.thumbnail_path(store, video),
        media_type="image/jpeg",
        headers={"ETag": f'"{video.storage_key}-thumb"', "Cache-Control": IMMUTABLE},
    )
