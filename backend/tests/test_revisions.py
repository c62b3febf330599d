"""Track revisions are append-only, enforced by the database itself."""

from __future__ import annotations

import numpy as np
import pytest
from sqlalchemy import text, update
from sqlalchemy.exc import DatabaseError

from tracklabel.db import Database
from tracklabel.media.models import Dataset, Video
from tracklabel.tracks.models import Query, Track, TrackRevision


def test_revision_content_cannot_be_updated(db: Database) -> None:
    with db.session() as s:
        ds = Dataset(name="d")
        s.add(ds)
        s.flush()
        v = Video(
            dataset_id=ds.id,
            name="v",
            source_kind="file",
            source_name="v.mp4",
            width=10,
            height=10,
            fps=10,
            num_frames=2,
            sha256="0" * 64,
            storage_key="k",
        )
        s.add(v)
        s.flush()
        q = Query(video_id=v.id, kind="manual", frame=0, x=1.5, y=2.5)
        s.add(q)
        s.flush()
        tr = Track(query_id=q.id, video_id=v.id)
        s.add(tr)
        s.flush()
        points = np.zeros((2, 3), np.float32).tobytes()
        rev = TrackRevision(track_id=tr.id, phase=1, num_frames=2, points=points)
        s.add(rev)
        s.flush()
        tr.head_revision_id = rev.id
        rev_id = rev.id
    with pytest.raises(DatabaseError, match="append-only"), db.session() as s:
        s.execute(update(TrackRevision).where(TrackRevision.id == rev_id).values(phase=2))
    with pytest.raises(DatabaseError, match="append-only"), db.session() as s:
        s.execute(text("UPDATE track_revisions SET points = :p"), {"p": b"\x00" * 24})
    with db.session() as s:
        stored = s.get(TrackRevision, rev_id)
        assert stored is not None and stored.phase == 1
