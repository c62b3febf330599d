from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Query, Request, status
from starlette.concurrency import run_in_threadpool

from tracklabel.api.deps import AdminUser, SessionDep, SettingsDep, StoreDep
from tracklabel.api.params import Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.schemas import DatasetIn, DatasetOut, IngestOut, RenameIn, VideoOut
from tracklabel.api.uploads import multipart_body, receive_upload
from tracklabel.media import removal, repository, service

router = APIRouter(prefix="/api/datasets", tags=["datasets"], route_class=TransactionalRoute)


@router.get("")
def list_datasets(_admin: AdminUser, session: SessionDep) -> list[DatasetOut]:
    return [
        DatasetOut(id=d.id, name=d.name, created_at=d.created_at, video_count=n)
        for d, n in repository.list_datasets_with_counts(session)
    ]


@router.post("", status_code=status.HTTP_201_CREATED)
def create_dataset(body: DatasetIn, _admin: AdminUser, session: SessionDep) -> DatasetOut:
    d = service.create_dataset(session, body.name)
    return DatasetOut(id=d.id, name=d.name, created_at=d.created_at, video_count=0)


@router.get("/{dataset_id}")
def get_dataset(dataset_id: Id, _admin: AdminUser, session: SessionDep) -> DatasetOut:
    d = service.get_dataset(session, dataset_id)
    n = repository.count_videos(session, d.id)
    return DatasetOut(id=d.id, name=d.name, created_at=d.created_at, video_count=n)


DatasetId = Annotated[int, Path(ge=1, le=2**31 - 1)]
Force = Annotated[
    bool, Query(description="delete even while people hold leases on its tracks (ends their work)")
]


@router.patch("/{dataset_id}")
def rename_dataset(
    dataset_id: DatasetId, body: RenameIn, _admin: AdminUser, session: SessionDep
) -> DatasetOut:
    d = removal.rename_dataset(session, service.get_dataset(session, dataset_id), body.name)
    n = repository.count_videos(session, d.id)
    return DatasetOut(id=d.id, name=d.name, created_at=d.created_at, video_count=n)


@router.delete("/{dataset_id}", status_code=status.HTTP_204_NO_CONTENT)
def delete_dataset(
    dataset_id: DatasetId,
    _admin: AdminUser,
    session: SessionDep,
    store: StoreDep,
    force: Force = False,
) -> None:
    """Delete the dataset, its videos and everything labelled on them, frames included.
    Refused (409 ``active_leases``) while anyone is working on one of its tracks, unless forced."""
    removal.delete_dataset(session, store, service.get_dataset(session, dataset_id), force=force)


@router.get("/{dataset_id}/videos")
def list_videos(dataset_id: Id, _admin: AdminUser, session: SessionDep) -> list[VideoOut]:
    service.get_dataset(session, dataset_id)
    return [VideoOut.model_validate(v) for v in repository.list_videos(session, dataset_id)]


@router.post(
    "/{dataset_id}/videos",
    status_code=status.HTTP_201_CREATED,
    openapi_extra=multipart_body(name="string", fps="number"),
)
async def upload_video(
    dataset_id: Id,
    request: Request,
    _admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
    store: StoreDep,
) -> IngestOut:
    """Upload a video file or a .zip of ``<int>.jpg|png`` frames; it is decoded at once."""
    dataset = await run_in_threadpool(service.get_dataset, session, dataset_id)
    async with receive_upload(request, store, settings.max_upload_bytes) as upload:
        result = await run_in_threadpool(
            service.ingest,
            session,
            store,
            dataset,
            upload.path,
            service.IngestOptions.from_settings(settings),
            name=upload.name,
            source_name=upload.filename,
            fps=upload.fps,
        )
    return IngestOut(video=VideoOut.model_validate(result.video), warnings=result.warnings)
