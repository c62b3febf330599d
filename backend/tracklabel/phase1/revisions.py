"""Writing a track's phase-1 revision from its workers' answers (the consensus rules are in
consolidation.py)."""

from __future__ import annotations

import logging

from sqlalchemy.orm import Session

from tracklabel.media.models import Video
from tracklabel.phase1 import repository
from tracklabel.phase1.consolidation import Answer, consolidate
from tracklabel.tasks.models import Campaign
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import encode_points

log = logging.getLogger(__name__)


def consolidate_track(
    session: Session, track: Track, query: Query, video: Video, campaign: Campaign
) -> TrackRevision | None:
    """Write the phase-1 revision once every frame of the track has its k answers."""
    existing = repository.phase1_revision(session, track.id)
    if existing is not None and existing.meta.get("campaign_id") == campaign.id:
        return None
    per_frame: dict[int, list[Answer]] = {}
    workers: set[int] = set()
    for task in repository.track_tasks(session, track.id, campaign.id):
        done = repository.submitted_leases(session, task.id)[: task.slots]
        if len(done) < task.slots:
            return None
        for lease in done:
            workers.add(lease.user_id)
            for frame, a in repository.latest_answers(session, lease.id).items():
                per_frame.setdefault(frame, []).append(Answer(a.id, a.visible, a.x, a.y))
    result = consolidate(per_frame, video.num_frames, query.frame, (query.x, query.y))
    meta = {
        "source": "phase1-consensus",
        "campaign_id": campaign.id,
        "workers": sorted(workers),
        "answer_ids": {str(f.frame): list(f.answer_ids) for f in result.frames if f.answer_ids},
        "spread_px": [f.spread_px for f in result.frames],
        "n_visible": [f.n_visible for f in result.frames],
        "n_hidden": [f.n_hidden for f in result.frames],
    }
    revision = TrackRevision(
        track_id=track.id,
        phase=1,
        author_id=None,
        parent_id=track.head_revision_id,
        num_frames=video.num_frames,
        points=encode_points(result.positions(), result.visibility()),
        meta=meta,
    )
    session.add(revision)
    session.flush()
    track.head_revision_id = revision.id
    track.status = "phase1"
    session.flush()
    log.info("phase1.track.consolidated track_id=%s revision_id=%s", track.id, revision.id)
    return revision
