"""Admin endpoints for gold quality reports (annotator accuracy, METRICS.md)."""

from __future__ import annotations

from typing import Any, Literal

from fastapi import APIRouter
from fastapi.responses import Response
from pydantic import BaseModel

from tracklabel.api.deps import AdminUser, SessionDep
from tracklabel.api.params import Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.gold import report
from tracklabel.gold.quality import quality_report
from tracklabel.media import service as media_service
from tracklabel.phase1 import campaigns

router = APIRouter(prefix="/api/quality", tags=["quality"], route_class=TransactionalRoute)


class VisCounts(BaseModel):
    visible: int
    hidden: int


class ConfusionOut(BaseModel):
    gt_visible: VisCounts
    gt_hidden: VisCounts


class AccuracyOut(BaseModel):
    frames: int
    gt_visible: int
    both_visible: int
    within: dict[str, float | None]
    within_of_visible: dict[str, float | None]
    mean_error: float | None
    median_error: float | None
    p90_error: float | None
    visibility_accuracy: float | None
    false_hidden_rate: float | None
    false_visible_rate: float | None
    confusion: ConfusionOut


class PaperFigures(BaseModel):
    within_2: float
    mean_error: float


class OffsetRow(BaseModel):
    offset: int
    frames: int
    mean_error: float
    within_2_of_visible: float


class PhaseOut(BaseModel):
    phase: int
    name: str
    tracks: int
    accuracy: AccuracyOut
    paper: PaperFigures | None
    histogram: list[int]
    error_by_offset: list[OffsetRow]


class PaperRow(BaseModel):
    phase: int
    name: str
    within_2: float | None
    mean_error: float | None
    paper_within_2: float
    paper_mean_error: float


class AnnotatorOut(BaseModel):
    user_id: int
    name: str
    phase: int
    units: int
    accuracy: AccuracyOut


class GoldVideoScoreOut(BaseModel):
    video_id: int
    name: str
    phase: int
    tracks: int
    accuracy: AccuracyOut


class ProvenanceAccuracyOut(BaseModel):
    phase: int
    provenance: Literal["human", "confirmed", "unconfirmed"]
    accuracy: AccuracyOut


class ScopeOut(BaseModel):
    kind: str
    id: int
    name: str


class QualityOut(BaseModel):
    scope: ScopeOut
    gold_tracks: int
    thresholds: list[int]
    histogram_edges: list[float | None]
    overall: AccuracyOut
    phases: list[PhaseOut]
    paper_table: list[PaperRow]
    tapvid_within_2: float
    annotators: list[AnnotatorOut]
    # Each phase's figures over the frames of each provenance (assist proposals or not).
    provenance: list[ProvenanceAccuracyOut]
    videos: list[GoldVideoScoreOut]


SVG: dict[int | str, dict[str, Any]] = {200: {"content": {"image/svg+xml": {}}}}


@router.get("/campaigns/{campaign_id}")
def campaign_quality(campaign_id: Id, _admin: AdminUser, session: SessionDep) -> QualityOut:
    """The campaign's gold report (the shape of `tracklabel quality --format json`)."""
    c = campaigns.get_campaign(session, campaign_id)
    r = quality_report(session, "campaign", c.id, c.name)
    return QualityOut.model_validate(report.report_to_json_dict(r))


@router.get("/datasets/{dataset_id}")
def dataset_quality(dataset_id: Id, _admin: AdminUser, session: SessionDep) -> QualityOut:
    """The report over every campaign that used this dataset's gold videos."""
    d = media_service.get_dataset(session, dataset_id)
    r = quality_report(session, "dataset", d.id, d.name)
    return QualityOut.model_validate(report.report_to_json_dict(r))


@router.get("/campaigns/{campaign_id}/plots/{plot}.svg", response_class=Response, responses=SVG)
def campaign_plot(campaign_id: Id, plot: str, _admin: AdminUser, session: SessionDep) -> Response:
    """``histogram`` or ``error_by_offset`` as SVG."""
    c = campaigns.get_campaign(session, campaign_id)
    return _plot(quality_report(session, "campaign", c.id, c.name), plot)


@router.get("/datasets/{dataset_id}/plots/{plot}.svg", response_class=Response, responses=SVG)
def dataset_plot(dataset_id: Id, plot: str, _admin: AdminUser, session: SessionDep) -> Response:
    d = media_service.get_dataset(session, dataset_id)
    return _plot(quality_report(session, "dataset", d.id, d.name), plot)


def _plot(r: Any, plot: str) -> Response:
    from tracklabel.errors import NotFound

    plots = report.plot_svgs(r)
    if plot not in plots:
        raise NotFound(f"no plot {plot!r}: histogram or error_by_offset")
    return Response(plots[plot], media_type="image/svg+xml", headers={"Cache-Control": "no-store"})
