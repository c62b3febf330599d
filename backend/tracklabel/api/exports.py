"""Dataset export downloads and dataset statistics (admins only)."""

from __future__ import annotations

from typing import Annotated
from urllib.parse import quote

from fastapi import APIRouter, Depends, Query
from fastapi.responses import StreamingResponse

from tracklabel.api.deps import AdminUser, SessionDep, StoreDep, get_database
from tracklabel.api.params import Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.db import Database
from tracklabel.export import service
from tracklabel.export.policy import RevisionPolicy, Unconfirmed
from tracklabel.export.schemas import DatasetStatsOut
from tracklabel.export.stats import stats_report

router = APIRouter(prefix="/api/datasets", tags=["exports"], route_class=TransactionalRoute)

DatabaseDep = Annotated[Database, Depends(get_database)]
FormatParam = Annotated[service.ExportFormat, Query(alias="format")]
RevisionParam = Annotated[RevisionPolicy, Query()]
UnconfirmedParam = Annotated[Unconfirmed, Query()]


def _disposition(filename: str) -> str:
    ascii_name = filename.encode("ascii", "replace").decode().replace("?", "_").replace('"', "_")
    return f"attachment; filename=\"{ascii_name}\"; filename*=UTF-8''{quote(filename)}"


@router.get(
    "/{dataset_id}/export",
    response_class=StreamingResponse,
    responses={200: {"content": {"application/zip": {}, "application/octet-stream": {}}}},
)
def export_dataset(
    dataset_id: Id,
    _admin: AdminUser,
    session: SessionDep,
    store: StoreDep,
    db: DatabaseDep,
    fmt: FormatParam = service.ExportFormat.itto,
    revision: RevisionParam = RevisionPolicy.accepted,
    unconfirmed: UnconfirmedParam = Unconfirmed.keep,
) -> StreamingResponse:
    """ITTO layout or CSV as a zip, TAP-Vid as the .pkl, streamed as it is written.

    ``unconfirmed=omit`` leaves out the frames an assist proposed and nobody confirmed (not
    visible in the arrays and listed as ``unlabelled_frames`` in the ITTO sidecar, no CSV row).

    Which tracks were left out (no revision for the policy) is in the ``export.json`` of the zips
    and, for every format, in the ``X-Tracklabel-Skipped-Tracks`` header (a count).
    """
    download = service.download(session, db.session, store, dataset_id, fmt, revision, unconfirmed)
    headers = {
        "Content-Disposition": _disposition(download.filename),
        "X-Tracklabel-Tracks": str(download.tracks),
        "X-Tracklabel-Skipped-Tracks": str(download.skipped),
    }
    return StreamingResponse(download.chunks, media_type=download.media_type, headers=headers)


@router.get("/{dataset_id}/stats")
def dataset_stats(
    dataset_id: Id,
    _admin: AdminUser,
    session: SessionDep,
    revision: RevisionParam = RevisionPolicy.accepted,
    unconfirmed: UnconfirmedParam = Unconfirmed.keep,
) -> DatasetStatsOut:
    """The paper's dataset statistics for the whole dataset and per video (METRICS.md), with
    the frames per provenance; ``unconfirmed=omit`` leaves unconfirmed proposals out."""
    report = stats_report(session, dataset_id, revision, unconfirmed)
    return DatasetStatsOut.model_validate(report)
