from __future__ import annotations

import datetime as dt

from sqlalchemy import (
    JSON,
    Boolean,
    Float,
    ForeignKey,
    Index,
    Integer,
    String,
    UniqueConstraint,
    false,
)
from sqlalchemy.orm import Mapped, mapped_column

# Tasks refer to refinement queues and reviews: their tables must be in the metadata too.
import tracklabel.refine.models  # noqa: F401
from tracklabel.db import Base, UTCDateTime, utcnow


class Task(Base):
    """A unit of annotation work on one track (a phase-1 segment, a phase-2 refinement...)."""

    __tablename__ = "tasks"

    id: Mapped[int] = mapped_column(primary_key=True)
    kind: Mapped[str] = mapped_column(String(16))  # phase1 / phase2 / phase3
    campaign_id: Mapped[int | None] = mapped_column(
        ForeignKey("campaigns.id", ondelete="CASCADE"), index=True
    )
    # How many different people do this task (phase 1: the campaign's redundancy k).
    slots: Mapped[int] = mapped_column(Integer, default=1)
    track_id: Mapped[int] = mapped_column(ForeignKey("tracks.id", ondelete="CASCADE"), index=True)
    segment_index: Mapped[int] = mapped_column(Integer, default=0)
    frames: Mapped[list[int]] = mapped_column(JSON, default=list)  # frame order to present
    status: Mapped[str] = mapped_column(String(16), default="open")
    # Refinement (phase 2/3) tasks belong to a queue instead of a campaign.
    queue_id: Mapped[int | None] = mapped_column(
        ForeignKey("refine_queues.id", ondelete="CASCADE"), index=True
    )
    # The revision a refinement starts from, and the one its refiner submitted.
    base_revision_id: Mapped[int | None] = mapped_column(
        ForeignKey("track_revisions.id", ondelete="SET NULL")
    )
    result_revision_id: Mapped[int | None] = mapped_column(
        ForeignKey("track_revisions.id", ondelete="SET NULL")
    )
    # Only this person may take the task (a track returned by review goes back to its refiner).
    assignee_id: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"))
    # This person may not take it (phase 3 goes to a different refiner than phase 2).
    excluded_user_id: Mapped[int | None] = mapped_column(
        ForeignKey("users.id", ondelete="SET NULL")
    )
    # The review that returned the track with a comment, for a task it created.
    review_event_id: Mapped[int | None] = mapped_column(
        ForeignKey("review_events.id", ondelete="SET NULL")
    )
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)

    @classmethod
    def refinement(
        cls,
        kind: str,
        queue_id: int | None,
        track_id: int,
        base_revision_id: int | None,
        *,
        assignee_id: int | None = None,
        excluded_user_id: int | None = None,
        review_event_id: int | None = None,
    ) -> Task:
        """A phase-2 or phase-3 task of a refinement queue: the one shape every such task has,
        real or gold, so that nothing in a task tells them apart."""
        return cls(
            kind=kind,
            queue_id=queue_id,
            track_id=track_id,
            frames=[],
            slots=1,
            base_revision_id=base_revision_id,
            assignee_id=assignee_id,
            excluded_user_id=excluded_user_id,
            review_event_id=review_event_id,
        )


class Lease(Base):
    """A time-limited claim of a task by one user; an expired lease returns the task."""

    __tablename__ = "leases"
    # One assignment per person and task: nobody gets the same segment twice.
    __table_args__ = (UniqueConstraint("task_id", "user_id"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    task_id: Mapped[int] = mapped_column(ForeignKey("tasks.id", ondelete="CASCADE"), index=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    acquired_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    expires_at: Mapped[dt.datetime] = mapped_column(UTCDateTime())
    heartbeat_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    released_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime())
    submitted_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime())
    # The first saved answer's time: until then the lease runs on the first-answer deadline.
    first_answer_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime())
    # The campaign entry (platform assignment) this lease was claimed under, for payment.
    entry_id: Mapped[int | None] = mapped_column(
        ForeignKey("campaign_entries.id", ondelete="SET NULL")
    )


class Campaign(Base):
    """A batch of crowd work over chosen videos, with its rules (segments, redundancy, leases)."""

    __tablename__ = "campaigns"

    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(128), unique=True)
    phase: Mapped[int] = mapped_column(Integer, default=1)
    segment_length: Mapped[int] = mapped_column(Integer, default=0)  # 0 = the whole track
    redundancy: Mapped[int] = mapped_column(Integer, default=1)  # answers per frame (k)
    lease_seconds: Mapped[int] = mapped_column(Integer, default=1800)
    gold_share: Mapped[float] = mapped_column(Float, default=0.0)
    completion_code: Mapped[str] = mapped_column(String(64))
    redirect_url: Mapped[str | None] = mapped_column(String(1024))
    status: Mapped[str] = mapped_column(String(16), default="active")  # active / paused
    # Entry needs the platform's assignment/session and HIT/study ids (phase1.entries).
    require_platform_ids: Mapped[bool] = mapped_column(
        Boolean, default=False, server_default=false()
    )
    # A new lease lasts this long (at most lease_seconds) until its first saved answer.
    first_answer_seconds: Mapped[int] = mapped_column(Integer, default=300, server_default="300")
    # Workers answering faster than this (median seconds per frame) are flagged for payment.
    min_seconds_per_frame: Mapped[float] = mapped_column(Float, default=0.0, server_default="0")
    created_by: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class CampaignVideo(Base):
    __tablename__ = "campaign_videos"

    campaign_id: Mapped[int] = mapped_column(
        ForeignKey("campaigns.id", ondelete="CASCADE"), primary_key=True
    )
    video_id: Mapped[int] = mapped_column(
        ForeignKey("videos.id", ondelete="CASCADE"), primary_key=True
    )


class CampaignEntry(Base):
    """A worker entered the campaign through its link (phase1.entries): with the crowd
    platform's ids and the client's address. A phase-1 claim needs one (admins excepted)."""

    __tablename__ = "campaign_entries"
    __table_args__ = (
        Index("ix_campaign_entries_campaign_user", "campaign_id", "user_id"),
        Index("ix_campaign_entries_campaign_address", "campaign_id", "address", "created_at"),
        Index("ix_campaign_entries_assignment", "platform", "worker_id", "assignment_id"),
    )

    id: Mapped[int] = mapped_column(primary_key=True)
    campaign_id: Mapped[int] = mapped_column(ForeignKey("campaigns.id", ondelete="CASCADE"))
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"))
    platform: Mapped[str | None] = mapped_column(String(32))  # mturk / prolific; None: a link
    worker_id: Mapped[str | None] = mapped_column(String(128))  # workerId / PROLIFIC_PID
    assignment_id: Mapped[str | None] = mapped_column(String(128))  # assignmentId / SESSION_ID
    study_id: Mapped[str | None] = mapped_column(String(128))  # hitId / STUDY_ID
    address: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    last_entered_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class Phase1Answer(Base):
    """One save of a worker's answer for one frame. Answers are appended, never changed: the
    newest per (lease, frame) counts. The idempotency key makes a retried save a no-op."""

    __tablename__ = "phase1_answers"

    id: Mapped[int] = mapped_column(primary_key=True)
    idempotency_key: Mapped[str] = mapped_column(String(64), unique=True)
    lease_id: Mapped[int] = mapped_column(ForeignKey("leases.id", ondelete="CASCADE"), index=True)
    task_id: Mapped[int] = mapped_column(ForeignKey("tasks.id", ondelete="CASCADE"), index=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    frame: Mapped[int] = mapped_column(Integer)
    visible: Mapped[bool] = mapped_column(Boolean)
    x: Mapped[float | None] = mapped_column(Float)
    y: Mapped[float | None] = mapped_column(Float)
    # Time the worker spent on this frame, measured in the browser (for pay and QC).
    duration_ms: Mapped[int | None] = mapped_column(Integer)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
