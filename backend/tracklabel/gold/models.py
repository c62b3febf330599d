from __future__ import annotations

import datetime as dt
from typing import Any

from sqlalchemy import JSON, Float, ForeignKey, Integer, LargeBinary, String
from sqlalchemy.orm import Mapped, mapped_column

from tracklabel.db import Base, UTCDateTime, utcnow


class GoldVideo(Base):
    """A video whose tracks have exact ground truth. Imported gold videos are never shown to
    annotators themselves: each campaign and each refinement queue gets its own copy
    (``source_video_id`` and ``campaign_id`` or ``queue_id`` set), so that nothing a worker or
    refiner sees repeats across campaigns and queues."""

    __tablename__ = "gold_videos"

    video_id: Mapped[int] = mapped_column(
        ForeignKey("videos.id", ondelete="CASCADE"), primary_key=True
    )
    # kubric-npz / kubric-pickle / cotracker / synth
    source_format: Mapped[str] = mapped_column(String(16))
    source_name: Mapped[str] = mapped_column(String(255))
    source_video_id: Mapped[int | None] = mapped_column(
        ForeignKey("videos.id", ondelete="SET NULL"), index=True
    )
    campaign_id: Mapped[int | None] = mapped_column(
        ForeignKey("campaigns.id", ondelete="CASCADE"), index=True
    )
    queue_id: Mapped[int | None] = mapped_column(
        ForeignKey("refine_queues.id", ondelete="CASCADE"), index=True
    )
    meta: Mapped[dict[str, Any]] = mapped_column(JSON, default=dict)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)

    @property
    def is_copy(self) -> bool:
        return self.campaign_id is not None or self.queue_id is not None


class GoldTrack(Base):
    """The ground truth of one track of a gold video: float32 T×3 (x, y, visible), the form
    TrackRevision.points has. Never a revision: revisions are visible to every staff member."""

    __tablename__ = "gold_tracks"

    track_id: Mapped[int] = mapped_column(
        ForeignKey("tracks.id", ondelete="CASCADE"), primary_key=True
    )
    video_id: Mapped[int] = mapped_column(ForeignKey("videos.id", ondelete="CASCADE"), index=True)
    # Row of the track in the imported file.
    source_row: Mapped[int] = mapped_column(Integer)
    num_frames: Mapped[int] = mapped_column(Integer)
    points: Mapped[bytes] = mapped_column(LargeBinary)


class Screening(Base):
    """A candidate refiner's screening: a refinement queue of gold copies only that candidate
    is given (``queue_id``), the pass threshold (share of points within 2 px), and the admin's
    decision (promoted / rejected, final)."""

    __tablename__ = "screenings"

    id: Mapped[int] = mapped_column(primary_key=True)
    candidate_id: Mapped[int] = mapped_column(
        ForeignKey("users.id", ondelete="CASCADE"), index=True
    )
    queue_id: Mapped[int] = mapped_column(
        ForeignKey("refine_queues.id", ondelete="CASCADE"), unique=True
    )
    threshold: Mapped[float] = mapped_column(Float, default=0.8)
    decision: Mapped[str | None] = mapped_column(String(16))  # promoted / rejected
    decided_by: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"))
    decided_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime())
    created_by: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
