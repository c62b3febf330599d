"""Phase 2 and 3: refinement queues, what a refiner has viewed, and reviews."""

from __future__ import annotations

import datetime as dt

from sqlalchemy import Boolean, Float, ForeignKey, Integer, LargeBinary, String, Text
from sqlalchemy.orm import Mapped, mapped_column

from tracklabel.db import Base, UTCDateTime, utcnow


class RefineQueue(Base):
    """Expert refinement work (phase 2 and the phase-3 second pass) under one set of rules.

    Its tasks are ``Task`` rows of kind phase2 / phase3 with ``queue_id`` set, one per track,
    one refiner at a time (a lease, as in phase 1)."""

    __tablename__ = "refine_queues"

    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(128), unique=True)
    lease_seconds: Mapped[int] = mapped_column(Integer, default=1800)
    gold_share: Mapped[float] = mapped_column(Float, default=0.0)
    # Optical-flow proposals between a refiner's keyframes (off by default: ITTO is human).
    assist_enabled: Mapped[bool] = mapped_column(Boolean, default=False)
    status: Mapped[str] = mapped_column(String(16), default="active")  # active / paused
    created_by: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class RefineView(Base):
    """The frames a refiner has had on screen under one lease (a bitmap, bit t = frame t):
    a track is submitted only once every frame was viewed."""

    __tablename__ = "refine_views"

    lease_id: Mapped[int] = mapped_column(
        ForeignKey("leases.id", ondelete="CASCADE"), primary_key=True
    )
    num_frames: Mapped[int] = mapped_column(Integer)
    viewed: Mapped[bytes] = mapped_column(LargeBinary)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class ReviewEvent(Base):
    """An admin's verdict on a track: ``accept`` a revision, or ``return`` it to its refiner
    with a comment (the refiner gets a new task and sees the comment)."""

    __tablename__ = "review_events"

    id: Mapped[int] = mapped_column(primary_key=True)
    track_id: Mapped[int] = mapped_column(ForeignKey("tracks.id", ondelete="CASCADE"), index=True)
    revision_id: Mapped[int | None] = mapped_column(
        ForeignKey("track_revisions.id", ondelete="SET NULL")
    )
    reviewer_id: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"))
    action: Mapped[str] = mapped_column(String(16))  # accept / return
    comment: Mapped[str] = mapped_column(Text, default="")
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
