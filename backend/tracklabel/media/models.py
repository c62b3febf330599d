from __future__ import annotations

import datetime as dt

from sqlalchemy import Boolean, Float, ForeignKey, Integer, String, UniqueConstraint
from sqlalchemy.orm import Mapped, mapped_column

from tracklabel.db import Base, UTCDateTime, utcnow


class Dataset(Base):
    __tablename__ = "datasets"

    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(128), unique=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class Video(Base):
    __tablename__ = "videos"
    __table_args__ = (UniqueConstraint("dataset_id", "name"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    dataset_id: Mapped[int] = mapped_column(
        ForeignKey("datasets.id", ondelete="CASCADE"), index=True
    )
    name: Mapped[str] = mapped_column(String(255))
    source_kind: Mapped[str] = mapped_column(String(16))  # "file" or "frames"
    source_name: Mapped[str] = mapped_column(String(255))
    width: Mapped[int] = mapped_column(Integer)
    height: Mapped[int] = mapped_column(Integer)
    fps: Mapped[float] = mapped_column(Float)
    num_frames: Mapped[int] = mapped_column(Integer)
    # What the container claimed, kept to explain a truncated ingest later.
    header_frames: Mapped[int | None] = mapped_column(Integer)
    sha256: Mapped[str] = mapped_column(String(64), index=True)
    # Frames live under media/videos/<storage_key>/; a key (not the id) lets files be
    # written before the row exists and removed if the row is never committed.
    storage_key: Mapped[str] = mapped_column(String(32), unique=True)
    # "jpeg": JPEG sources byte for byte, or frames Tracklabel encoded as JPEG; "png": frames
    # Tracklabel encoded losslessly (TRACKLABEL_FRAME_FORMAT=png). See media/decode.py.
    frame_format: Mapped[str] = mapped_column(String(8), default="jpeg", server_default="jpeg")
    # Set when object masks were imported (they live next to the frames).
    masks_imported_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime())
    # Flagged by an admin: its phase-2 results get a second refinement (phase 3).
    challenging: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class VideoObject(Base):
    """An object of a video, identified by its mask label (pixel value)."""

    __tablename__ = "video_objects"
    __table_args__ = (UniqueConstraint("video_id", "label"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    video_id: Mapped[int] = mapped_column(ForeignKey("videos.id", ondelete="CASCADE"), index=True)
    label: Mapped[int] = mapped_column(Integer)
    name: Mapped[str] = mapped_column(String(128), default="")
    # Moving: the mask centroid travels > 0.1% of the diagonal; stationary objects are
    # background for query sampling.
    is_moving: Mapped[bool] = mapped_column(Boolean, default=False)
    max_centroid_shift: Mapped[float] = mapped_column(Float, default=0.0)
    first_frame: Mapped[int | None] = mapped_column(Integer)
    last_frame: Mapped[int | None] = mapped_column(Integer)
    frames_present: Mapped[int] = mapped_column(Integer, default=0)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class ObjectFrameStat(Base):
    """An object's mask in one frame: area, bounding box (x0, y0, x1, y1 end-exclusive) and
    centroid (pixel-centre convention). Frames where the object is absent have no row."""

    __tablename__ = "object_frame_stats"
    __table_args__ = (UniqueConstraint("object_id", "frame"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    object_id: Mapped[int] = mapped_column(
        ForeignKey("video_objects.id", ondelete="CASCADE"), index=True
    )
    frame: Mapped[int] = mapped_column(Integer)
    area: Mapped[int] = mapped_column(Integer)
    x0: Mapped[int] = mapped_column(Integer)
    y0: Mapped[int] = mapped_column(Integer)
    x1: Mapped[int] = mapped_column(Integer)
    y1: Mapped[int] = mapped_column(Integer)
    cx: Mapped[float] = mapped_column(Float)
    cy: Mapped[float] = mapped_column(Float)
