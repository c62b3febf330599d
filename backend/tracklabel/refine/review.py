"""Review (admins): a video's tracks overlaid, a track's history, comparing two revisions,
accepting a revision or returning the track to its refiner with a comment."""

from __future__ import annotations

import datetime as dt
import logging
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from sqlalchemy.orm import Session

from tracklabel.auth.models import User
from tracklabel.errors import Conflict, InvalidInput, NotFound
from tracklabel.media.models import Video
from tracklabel.refine import repository
from tracklabel.refine.compare import Comparison, compare
from tracklabel.refine.models import ReviewEvent
from tracklabel.tasks.models import Task
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import decode_points

log = logging.getLogger(__name__)

MAX_COMMENT = 4000


def _name(user: User | None) -> str | None:
    return (user.username or user.display_name) if user else None


@dataclass
class ReviewTrack:
    track: Track
    query: Query
    head: TrackRevision | None
    points: NDArray[np.float32] | None
    task: Task | None  # its newest refinement task
    refiner: str | None
    head_author: str | None
    # From the newest phase-1 consensus: the spread of the workers' clicks (px) and the number
    # of answers, per frame (None without a consensus).
    phase1_spread: list[float | None] | None = None
    phase1_answers: list[int] | None = None


def video_review(session: Session, video: Video) -> list[ReviewTrack]:
    """Every track of the video with its head revision's points and refinement state."""
    rows = repository.video_tracks_with_heads(session, video.id)
    tasks = repository.refine_tasks_of_tracks(session, [t.id for t, _q, _r in rows])
    newest: dict[int, Task] = {}
    for t in tasks:
        newest[t.track_id] = t
    leases = repository.leases_of_tasks(session, [t.id for t in newest.values()])
    holder: dict[int, str | None] = {}
    for lease, user in leases:
        holder[lease.task_id] = _name(user)
    consensus = repository.phase1_consensus_of_tracks(session, [t.id for t, _q, _r in rows])
    authors = repository.user_names(
        session, {h.author_id for _t, _q, h in rows if h and h.author_id}
    )
    out = []
    for track, query, head in rows:
        task = newest.get(track.id)
        points = decode_points(head.points, head.num_frames) if head is not None else None
        author = authors.get(head.author_id) if head is not None and head.author_id else None
        spread, answers = consensus.get(track.id, (None, None))
        out.append(
            ReviewTrack(
                track,
                query,
                head,
                points,
                task,
                holder.get(task.id) if task else None,
                author,
                spread,
                answers,
            )
        )
    return out


@dataclass
class HistoryEntry:
    revision: TrackRevision
    author: str | None


def history(
    session: Session, track_id: int
) -> tuple[list[HistoryEntry], list[tuple[ReviewEvent, str | None]]]:
    if repository.tracks_of(session, track_ids=[track_id]) == []:
        raise NotFound(f"track {track_id} does not exist")
    revisions = [
        HistoryEntry(r, _name(u)) for r, u in repository.revision_summaries(session, track_id)
    ]
    reviews = [(e, _name(u)) for e, u in repository.track_reviews(session, track_id)]
    return revisions, reviews


def _revision_of(session: Session, track_id: int, revision_id: int) -> TrackRevision:
    revision = repository.get_revision(session, revision_id)
    if revision is None or revision.track_id != track_id:
        raise NotFound(f"revision {revision_id} is not a revision of track {track_id}")
    return revision


def revision_points(
    session: Session, track_id: int, revision_id: int
) -> tuple[TrackRevision, NDArray[np.float32]]:
    revision = _revision_of(session, track_id, revision_id)
    return revision, decode_points(revision.points, revision.num_frames)


def compare_revisions(session: Session, track_id: int, a_id: int, b_id: int) -> Comparison:
    a = _revision_of(session, track_id, a_id)
    b = _revision_of(session, track_id, b_id)
    return compare(decode_points(a.points, a.num_frames), decode_points(b.points, b.num_frames))


@dataclass
class Verdict:
    event: ReviewEvent
    returned_task: Task | None


def review(
    session: Session,
    track_id: int,
    reviewer: User,
    action: str,
    revision_id: int,
    comment: str = "",
) -> Verdict:
    """``accept`` makes ``revision_id`` the track's accepted revision (exports use it);
    ``return`` sends the track back to the refiner of its newest refinement, with the comment
    they will see, as a new task starting from that revision."""
    if action not in ("accept", "return"):
        raise InvalidInput("action must be accept or return")
    comment = comment.strip()
    if len(comment) > MAX_COMMENT:
        raise InvalidInput(f"the comment is longer than {MAX_COMMENT} characters")
    repository.lock_track(session, track_id)
    track = session.get(Track, track_id)
    if track is None:
        raise NotFound(f"track {track_id} does not exist")
    session.refresh(track)
    revision = _revision_of(session, track_id, revision_id)
    event = ReviewEvent(
        track_id=track.id,
        revision_id=revision.id,
        reviewer_id=reviewer.id,
        action=action,
        comment=comment,
        created_at=dt.datetime.now(dt.UTC),
    )
    returned = None
    if action == "accept":
        track.accepted_revision_id = revision.id
        track.status = "accepted"
        session.add(event)
    else:
        if not comment:
            raise InvalidInput("say what to change: returning a track needs a comment")
        returned = _return_to_refiner(session, track, revision, event)
    session.flush()
    log.info("refine.review.%s track_id=%s revision_id=%s", action, track.id, revision.id)
    return Verdict(event, returned)


def _return_to_refiner(
    session: Session, track: Track, revision: TrackRevision, event: ReviewEvent
) -> Task:
    tasks = repository.refine_tasks_of_tracks(session, [track.id])
    if any(t.status == "open" for t in tasks):
        raise Conflict("this track is already waiting for (or being) refined", code="busy")
    done = [t for t in tasks if t.status == "done"]
    if not done:
        raise Conflict("this track has not been refined yet: nobody to return it to")
    last = done[-1]
    refiner = next(
        (
            lease.user_id
            for lease, _u in repository.leases_of_tasks(session, [last.id])
            if lease.submitted_at
        ),
        None,
    )
    if refiner is None:
        raise Conflict("the refiner of this track is unknown: nobody to return it to")
    session.add(event)
    session.flush()
    task = Task.refinement(
        last.kind,
        last.queue_id,
        track.id,
        revision.id,
        assignee_id=refiner,
        review_event_id=event.id,
    )
    session.add(task)
    if track.accepted_revision_id is not None:
        track.accepted_revision_id = None
    track.status = "returned"
    session.flush()
    return task
