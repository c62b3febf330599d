"""Gold in refinement queues (phase 2), so that no refiner can tell it from real work.

- Each gold video chosen for a queue gets the queue's own copy (gold.copies), in a dataset of
  the queue's own under the original's name: the name a refiner is shown is a plain video name.
- A copy's tasks are made at the next enqueue of real tracks, one video's tracks after another
  and the videos spread evenly between the real videos queued (``place``): task ids carry no
  block of gold, and gold is only ever queued beside real work.
- Its tracks start from a phase-1 revision as real ones do (gold.start): a campaign crowd's
  consensus of the same gold track where one exists, else a simulated crowd with as many
  answers per frame as the real tracks queued with it have.
- A refiner is given a whole video at a time (the queue's rule for real work too). Each time
  they start a new video, gold is drawn at the queue's gold share, and only while real work is
  left for them (``candidates``): the end of a queue is never a run of gold, and a queue whose
  real work is done offers nothing, whatever gold is left (the home page's count says so too).
- Both candidate lists are looked up for every claim in a queue with gold, whichever is used:
  the work of a gold claim is the work of a real one.
"""

from __future__ import annotations

import datetime as dt
import logging
import re
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Any

from sqlalchemy.orm import Session

from tracklabel.auth.models import Role, User
from tracklabel.errors import Conflict, Forbidden
from tracklabel.gold import repository, start
from tracklabel.gold.assign import interleave, wants_gold
from tracklabel.gold.campaigns import check_choice, tell_warnings
from tracklabel.gold.copies import copy_gold_video
from tracklabel.gold.models import GoldVideo
from tracklabel.media import service as media_service
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.refine import repository as refine_repository
from tracklabel.refine.models import RefineQueue
from tracklabel.tasks.models import Task
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import decode_points, encode_points

log = logging.getLogger(__name__)


def choose(
    session: Session, queue: RefineQueue, gold_ids: Sequence[int], share: float
) -> list[tuple[Video, GoldVideo]]:
    """The imported gold videos to add to ``queue`` (those it has a copy of already left out);
    refuses what campaigns refuse (not gold, a copy, a share without gold or gold without one)."""
    chosen = check_choice(session, [], gold_ids, share)
    have = {g.source_video_id for g in repository.queue_copies(session, queue.id)}
    return [(v, g) for v, g in chosen if v.id not in have]


@dataclass
class QueueGold:
    screening: bool
    video_ids: list[int]  # the imported gold videos the queue has a copy of


def queue_gold(session: Session, queue_id: int) -> QueueGold:
    copies = repository.queue_copies(session, queue_id)
    return QueueGold(
        screening=repository.screening_of_queue(session, queue_id) is not None,
        video_ids=sorted({g.source_video_id for g in copies if g.source_video_id is not None}),
    )


def copies_dataset_name(queue: RefineQueue) -> str:
    return f"gold copies · queue {queue.id}"


def add_copies(
    session: Session,
    store: MediaStore,
    queue: RefineQueue,
    chosen: Sequence[tuple[Video, GoldVideo]],
) -> list[Video]:
    """The queue's own copies of the chosen gold videos, named as their originals."""
    if not chosen:
        return []
    dataset = media_service.get_or_create_dataset(session, copies_dataset_name(queue))
    out = []
    for video, gold in chosen:
        name, n = video.name, 1
        while repository.video_name_taken(session, dataset.id, name):
            n += 1
            name = f"{video.name} ({n})"
        out.append(
            copy_gold_video(
                session, store, video, gold, queue=queue, dataset_id=dataset.id, name=name
            )
        )
    return out


# Words in a video's name that would tell a refiner (who is shown the name) it is gold.
TELLING_NAME = re.compile(r"gold|kubric|movi|cotracker|synth|ground.?truth", re.IGNORECASE)


def queue_warnings(session: Session, queue: RefineQueue) -> list[str]:
    """What could let a refiner tell the queue's gold videos apart from its real ones: frame
    size, rate and length (gold.campaigns.tell_warnings), and a telling name."""
    queued = {v.id: v for _t, _tr, v in refine_repository.queue_tasks(session, queue.id)}
    copies = sorted(g.video_id for g in repository.queue_copies(session, queue.id))
    gold = [v for v in (session.get(Video, vid) for vid in copies) if v is not None]
    out = tell_warnings([v for vid, v in queued.items() if vid not in copies], gold)
    for v in gold:
        if TELLING_NAME.search(v.name):
            out.append(
                f"gold video {v.name!r}: refiners are shown its name — rename this queue's copy "
                f"(video {v.id}) to something like the real videos' names"
            )
    return out


# ---- placing gold between the real work ----------------------------------------------------


def _start_revision(
    session: Session,
    gold_track_points: bytes,
    num_frames: int,
    track: Track,
    query: Query,
    video: Video,
    seed: Sequence[int],
    crowd: TrackRevision | None,
    answers: int | None,
) -> TrackRevision:
    meta: dict[str, Any]
    if crowd is not None and crowd.num_frames == num_frames:
        figures = ("spread_px", "n_visible", "n_hidden")
        points = crowd.points
        meta = {
            "source": "gold-start",
            "start": "campaign-consensus",
            "from_revision_id": crowd.id,
            **{k: crowd.meta[k] for k in figures if k in crowd.meta},
        }
    else:
        truth = decode_points(gold_track_points, num_frames)
        consensus = start.simulated_consensus(
            truth, query.frame, (query.x, query.y), video.width, video.height, seed, answers or 1
        )
        points = encode_points(consensus.positions(), consensus.visibility())
        meta = {"source": "gold-start", "start": "simulated-crowd"}
        if answers is not None:
            # Real tracks with a consensus show its spread and answers: so does this one.
            meta.update(start.consensus_meta(consensus))
    revision = TrackRevision(
        track_id=track.id,
        phase=1,
        author_id=None,
        parent_id=None,
        num_frames=num_frames,
        points=points,
        meta=meta,
    )
    session.add(revision)
    session.flush()
    track.head_revision_id = revision.id
    track.status = "phase1"
    return revision


def _gold_tasks(
    session: Session, queue: RefineQueue, gold: GoldVideo, video: Video, answers: int | None
) -> list[Task]:
    crowd = repository.campaign_consensus(session, gold.source_video_id or -1)
    tasks = []
    for g, track, query in repository.gold_tracks_of_video(session, video.id):
        seed = (queue.id, gold.source_video_id or 0, g.source_row)
        revision = _start_revision(
            session,
            g.points,
            g.num_frames,
            track,
            query,
            video,
            seed,
            crowd.get(g.source_row),
            answers,
        )
        tasks.append(Task.refinement("phase2", queue.id, track.id, revision.id))
    # The order real tasks of a video have: by query frame, then track (refine.repository).
    frame = {t.id: q.frame for _g, t, q in repository.gold_tracks_of_video(session, video.id)}
    return sorted(tasks, key=lambda t: (frame[t.track_id], t.track_id))


def place(session: Session, queue: RefineQueue, real: Sequence[tuple[int, Task]]) -> list[Task]:
    """The real tasks being queued (with their video ids, in queue order) with the tasks of
    the queue's unplaced gold copies spread between their videos; in the order to add them."""
    blocks: dict[int, list[Task]] = {}
    for video_id, task in real:
        blocks.setdefault(video_id, []).append(task)
    unplaced = repository.unplaced_queue_copies(session, queue.id)
    if not blocks or not unplaced:
        return [t for _v, t in real]
    heads = refine_repository.phase1_consensus_of_tracks(session, [t.track_id for _v, t in real])
    answers = start.typical_answers([a for _s, a in heads.values()])
    gold_blocks = [_gold_tasks(session, queue, g, v, answers) for g, v in unplaced]
    out = [t for block in interleave(list(blocks.values()), gold_blocks) for t in block]
    log.info("gold.refine.placed queue_id=%s gold_videos=%s", queue.id, len(gold_blocks))
    return out


def screening_tasks(session: Session, queue: RefineQueue) -> list[Task]:
    """A screening queue's tasks: every track of its gold copies, video after video."""
    return [
        t
        for g, v in repository.unplaced_queue_copies(session, queue.id)
        for t in _gold_tasks(session, queue, g, v, 1)
    ]


# ---- handing gold out ----------------------------------------------------------------------


@dataclass
class Candidates:
    real: list[tuple[Task, int]]
    gold: list[tuple[Task, int]]


def _lists(
    session: Session,
    queue: RefineQueue,
    user_id: int,
    now: dt.datetime,
    prefer: int | None,
    tried: Collection[int],
    limit: int,
) -> Candidates:
    real = refine_repository.candidate_rows(
        session, queue.id, user_id, now, prefer, tried, gold=False, limit=limit
    )
    gold = refine_repository.candidate_rows(
        session, queue.id, user_id, now, prefer, tried, gold=True, limit=10_000
    )
    return Candidates(real, gold)


def candidates(
    session: Session,
    queue: RefineQueue,
    user_id: int,
    now: dt.datetime,
    prefer: int | None,
    tried: Collection[int],
    gold: bool,
    *,
    screening: bool = False,
) -> list[Task]:
    """The next tasks to try for a new lease of ``user_id`` (refine.service._claim); ``gold``
    is this claim's draw at the gold share. A screening queue is all gold, in queue order."""
    if screening or not repository.queue_has_gold(session, queue.id):
        return [
            t
            for t, _v in refine_repository.candidate_rows(
                session, queue.id, user_id, now, prefer, tried
            )
        ]
    c = _lists(session, queue, user_id, now, prefer, tried, 20)
    if not c.real:
        return []  # gold only while real work is left
    if prefer is not None and c.real[0][1] == prefer:
        return [t for t, _v in c.real]  # the rest of the real video they are on
    if prefer is not None and c.gold and c.gold[0][1] == prefer:
        return [t for t, v in c.gold if v == prefer]  # the rest of the gold video they are on
    if gold and c.gold:
        # A new video: the gold video that comes next after the real work's frontier (else
        # the last one before it), as the next real video would (gold.assign.pick_gold).
        frontier = c.real[0][0].id
        first: dict[int, int] = {}
        for t, v in c.gold:
            first[v] = min(first.get(v, t.id), t.id)
        after = [v for v in first if first[v] > frontier]
        video = min(after, key=first.__getitem__) if after else max(first, key=first.__getitem__)
        return [t for t, v in c.gold if v == video]
    return [t for t, _v in c.real]


def draw(queue: RefineQueue) -> bool:
    return wants_gold(queue.gold_share)


def available(
    session: Session, queue: RefineQueue, user_id: int, now: dt.datetime, screening: bool
) -> int:
    """How many tracks this person could still be given in the queue (the home page's count)."""
    if screening or not repository.queue_has_gold(session, queue.id):
        return len(
            refine_repository.candidate_rows(session, queue.id, user_id, now, None, limit=10_000)
        )
    c = _lists(session, queue, user_id, now, None, (), 10_000)
    return len(c.real) + len(c.gold) if c.real else 0


# ---- who may take work from a queue (gold.screening) ---------------------------------------


def is_screening_queue(session: Session, queue_id: int) -> bool:
    return repository.screening_of_queue(session, queue_id) is not None


def may_claim(session: Session, queue_id: int, user: User) -> bool:
    """Check that ``user`` may be given tracks of this queue; True for a screening queue.

    A screening queue is its candidate's alone, and only until the admin decides. Any other
    queue is real work, which a refiner gets only once promoted (accounts made the usual way
    are): a candidate being screened, or rejected, is refused."""
    screening = repository.screening_of_queue(session, queue_id)
    if screening is not None:
        if screening.candidate_id != user.id:
            raise Forbidden("this screening is someone else's", code="not_your_screening")
        if screening.decision is not None:
            raise Conflict("this screening is over: it has been decided", code="screening_over")
        return True
    if user.role == Role.refiner and user.screening_status != "promoted":
        raise Forbidden(
            "you get real refinement work once an admin has promoted you after your screening",
            code="not_screened",
        )
    return False


def visible_queue(user: User, queue_id: int, screening_queues: dict[int, int]) -> bool:
    """Whether the queue belongs on this person's refinement home: their own screenings, and
    real queues once they may have real work."""
    if queue_id in screening_queues:
        return screening_queues[queue_id] == user.id
    return user.role != Role.refiner or user.screening_status == "promoted"
