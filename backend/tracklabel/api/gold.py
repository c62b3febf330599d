"""Admin endpoints for Kubric gold: importing gold videos and listing them."""

from __future__ import annotations

import datetime as dt

from fastapi import APIRouter, Request, status
from pydantic import BaseModel
from starlette.concurrency import run_in_threadpool

from tracklabel.api.deps import AdminUser, SessionDep, SettingsDep, StoreDep
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.uploads import multipart_body, receive_upload
from tracklabel.gold import service
from tracklabel.gold.importer import GoldOptions
from tracklabel.media import service as media_service

router = APIRouter(prefix="/api/gold", tags=["gold"], route_class=TransactionalRoute)


class GoldVideoOut(BaseModel):
    video_id: int
    name: str
    dataset_id: int
    dataset_name: str
    source_format: str
    source_name: str
    width: int
    height: int
    num_frames: int
    fps: float
    tracks: int
    created_at: dt.datetime


class ImportedVideoOut(BaseModel):
    id: int
    name: str
    width: int
    height: int
    num_frames: int
    tracks: int


class GoldImportOut(BaseModel):
    dataset_id: int
    dataset_name: str
    videos: list[ImportedVideoOut]
    warnings: list[str]


@router.get("/videos")
def list_gold_videos(_admin: AdminUser, session: SessionDep) -> list[GoldVideoOut]:
    """Imported gold videos (not the per-campaign copies workers label)."""
    return [
        GoldVideoOut(
            video_id=i.video.id,
            name=i.video.name,
            dataset_id=i.dataset.id,
            dataset_name=i.dataset.name,
            source_format=i.gold.source_format,
            source_name=i.gold.source_name,
            width=i.video.width,
            height=i.video.height,
            num_frames=i.video.num_frames,
            fps=i.video.fps,
            tracks=i.tracks,
            created_at=i.gold.created_at,
        )
        for i in service.list_gold_videos(session)
    ]


@router.post(
    "/import",
    status_code=status.HTTP_201_CREATED,
    openapi_extra=multipart_body(dataset="string", name="string", size="string", fps="number"),
)
async def import_gold(
    request: Request,
    _admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
    store: StoreDep,
) -> GoldImportOut:
    """A Kubric .npz or pickle, or a .zip of a `tracklabel synth` folder or CoTracker
    sequences, into the gold dataset ``dataset`` (created if new); ``size`` (WxH) fits the
    videos to the real videos' frame size."""
    async with receive_upload(
        request, store, settings.max_upload_bytes, service.UPLOAD_SUFFIXES
    ) as up:
        options = GoldOptions(
            name=up.name, size=service.parse_size(up.fields.get("size")), fps=up.fps
        )
        result = await run_in_threadpool(
            service.import_upload,
            session,
            store,
            up.path,
            up.filename,
            media_service.IngestOptions.from_settings(settings),
            up.fields.get("dataset"),
            options,
        )
    return GoldImportOut(
        dataset_id=result.dataset.id,
        dataset_name=result.dataset.name,
        videos=[
            ImportedVideoOut(
                id=v.id,
                name=v.name,
                width=v.width,
                height=v.height,
                num_frames=v.num_frames,
                tracks=n,
            )
            for v, n in result.videos
        ],
        warnings=result.warnings,
    )
