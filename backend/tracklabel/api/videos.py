from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter, Request, Response
from fastapi.responses import FileResponse
from sqlalchemy.orm import Session

from tracklabel.api.deps import CurrentUser, SessionDep, StaffUser, StoreDep, in_one_thread
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.schemas import VideoOut
from tracklabel.auth.models import User
from tracklabel.media import service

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
