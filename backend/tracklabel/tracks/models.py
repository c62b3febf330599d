from __future__ import annotations

import datetime as dt
from typing import Any

from sqlalchemy import JSON, Float, ForeignKey, Integer, LargeBinary, String
from sqlalchemy.orm import Mapped, mapped_column

from tracklabel.db import Base, UTCDateTime, utcnow


class Query(Base):
    """A query point: where and when a track starts, and how it was chosen."""

    __tablename__ = "queries"

    id: Mapped[int] = mapped_column(primary_key=True)
    video_id: Mapped[int] = mapped_column(ForeignKey("videos.id", ondelete="CASCADE"), index=True)
    object_id: Mapped[int | None] = mapped_column(
        ForeignKey("video_objects.id", ondelete="SET NULL"), index=True
    )
    kind: Mapped[str] = mapped_column(String(16))  # gradient / random / background / manual
    frame: Mapped[int] = mapped_column(Integer)
    x: Mapped[float] = mapped_column(Float)
    y: Mapped[float] = mapped_column(Float)
    # The object's bounding box at the query frame, shown to annotators (x0, y0, x1, y1).
    bbox: Mapped[list[float] | None] = mapped_column(JSON)
    # "algorithmic" queries may be replaced by a new sampling run while nobody has labelled
    # them; "manual" ones (added by an admin) are only removed by hand.
    origin: Mapped[str] = mapped_column(String(16), default="manual")
    sampling_run_id: Mapped[int | None] = mapped_column(
        ForeignKey("sampling_runs.id", ondelete="SET NULL"), index=True
    )
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class SamplingRun(Base):
    """One run of the query sampler: its parameters and what it reported, for reproducibility."""

    __tablename__ = "sampling_runs"

    id: Mapped[int] = mapped_column(primary_key=True)
    video_id: Mapped[int] = mapped_column(ForeignKey("videos.id", ondelete="CASCADE"), index=True)
    method: Mapped[str] = mapped_column(String(16))  # "masks" or "boxes"
    params: Mapped[dict[str, Any]] = mapped_column(JSON)
    report: Mapped[dict[str, Any]] = mapped_column(JSON)
    author_id: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class Track(Base):
    __tablename__ = "tracks"

    id: Mapped[int] = mapped_column(primary_key=True)
    query_id: Mapped[int] = mapped_column(ForeignKey("queries.id", ondelete="CASCADE"), unique=True)
    video_id: Mapped[int] = mapped_column(ForeignKey("videos.id", ondelete="CASCADE"), index=True)
    # The newest revision; revisions themselves are never changed.
    head_revision_id: Mapped[int | None] = mapped_column(
        ForeignKey("track_revisions.id", use_alter=True, ondelete="SET NULL")
    )
    # Set by review: the revision exports use by default.
    accepted_revision_id: Mapped[int | None] = mapped_column(
        ForeignKey("track_revisions.id", use_alter=True, ondelete="SET NULL")
    )
    status: Mapped[str] = mapped_column(String(16), default="new")
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class TrackRevision(Base):
    """An immutable state of a track. Points are float32 T×3 (x, y, visible), little endian."""

    __tablename__ = "track_revisions"

    id: Mapped[int] = mapped_column(primary_key=True)
    track_id: Mapped[int] = mapped_column(ForeignKey("tracks.id", ondelete="CASCADE"), index=True)
    phase: Mapped[int] = mapped_column(Integer)
    author_id: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"))
    parent_id: Mapped[int | None] = mapped_column(
        ForeignKey("track_revisions.id", ondelete="SET NULL")
    )
    num_frames: Mapped[int] = mapped_column(Integer)
    points: Mapped[bytes] = mapped_column(LargeBinary)
    meta: Mapped[dict[str, Any]] = mapped_column(JSON, default=dict)
    # A refiner's autosave carries a key, so a retried save never stores a second revision.
    idempotency_key: Mapped[str | None] = mapped_column(String(64), unique=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
