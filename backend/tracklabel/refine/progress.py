"""What refiners and admins see at a glance: a refiner's home, a queue's progress."""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass, field

from sqlalchemy.orm import Session

from tracklabel.auth.models import User
from tracklabel.db import utcnow
from tracklabel.gold import refine as gold_refine
from tracklabel.gold import repository as gold_repository
from tracklabel.refine import repository
from tracklabel.refine.models import RefineQueue


@dataclass
class HomeItem:
    lease_id: int | None
    task_id: int
    queue_id: int
    queue_name: str
    track_id: int
    video_id: int
    video_name: str
    query_frame: int
    phase: int
    state: str  # active / expired / submitted / returned
    comment: str | None
    updated_at: dt.datetime


@dataclass
class QueueAvailability:
    queue_id: int
    name: str
    status: str
    available: int


@dataclass
class RefinerHome:
    items: list[HomeItem]
    queues: list[QueueAvailability]


def refiner_home(session: Session, user: User) -> RefinerHome:
    now = utcnow()
    items: list[HomeItem] = []
    for task, track, query, video, queue in repository.assigned_open_tasks(session, user.id):
        note = (
            repository.review_event(session, task.review_event_id) if task.review_event_id else None
        )
        items.append(
            HomeItem(
                None,
                task.id,
                queue.id,
                queue.name,
                track.id,
                video.id,
                video.name,
                query.frame,
                3 if task.kind == "phase3" else 2,
                "returned",
                note[0].comment if note else None,
                task.created_at,
            )
        )
    for lease, task, track, query, video, queue in repository.user_leases(session, user.id):
        if lease.submitted_at is not None:
            state = "submitted"
        elif lease.expires_at > now and lease.released_at is None:
            state = "active"
        elif task.status == "open":
            state = "expired"
        else:
            continue
        note = (
            repository.review_event(session, task.review_event_id) if task.review_event_id else None
        )
        items.append(
            HomeItem(
                lease.id,
                task.id,
                queue.id,
                queue.name,
                track.id,
                video.id,
                video.name,
                query.frame,
                3 if task.kind == "phase3" else 2,
                state,
                note[0].comment if note else None,
                lease.submitted_at or lease.heartbeat_at,
            )
        )
    queues = []
    screenings = gold_repository.screening_queue_ids(session)
    for queue in repository.list_queues(session):
        if not gold_refine.visible_queue(user, queue.id, screenings):
            continue
        available = gold_refine.available(session, queue, user.id, now, queue.id in screenings)
        queues.append(QueueAvailability(queue.id, queue.name, queue.status, available))
    return RefinerHome(items, queues)


@dataclass
class VideoProgress:
    video_id: int
    name: str
    challenging: bool
    tasks: int
    open: int
    active: int
    done: int
    phase3: int
    gold: bool = False  # a gold copy (the admin's view only)


@dataclass
class RefinerProgress:
    user_id: int
    name: str
    active: int
    submitted: int


@dataclass
class QueueProgress:
    queue: RefineQueue
    tasks: int
    open: int
    active: int
    done: int
    videos: list[VideoProgress] = field(default_factory=list)
    refiners: list[RefinerProgress] = field(default_factory=list)


def queue_progress(session: Session, queue: RefineQueue) -> QueueProgress:
    now = utcnow()
    tasks = repository.queue_tasks(session, queue.id)
    leases = repository.queue_leases(session, queue.id)
    live_tasks = {
        lease.task_id
        for lease, _u in leases
        if lease.submitted_at is None and lease.released_at is None and lease.expires_at > now
    }
    videos: dict[int, VideoProgress] = {}
    for task, _track, video in tasks:
        vp = videos.setdefault(
            video.id, VideoProgress(video.id, video.name, video.challenging, 0, 0, 0, 0, 0)
        )
        vp.tasks += 1
        if task.kind == "phase3":
            vp.phase3 += 1
        if task.status == "done":
            vp.done += 1
        elif task.id in live_tasks:
            vp.active += 1
        elif task.status == "open":
            vp.open += 1
    people: dict[int, RefinerProgress] = {}
    for lease, user in leases:
        rp = people.setdefault(
            user.id, RefinerProgress(user.id, user.username or user.display_name, 0, 0)
        )
        if lease.submitted_at is not None:
            rp.submitted += 1
        elif lease.task_id in live_tasks:
            rp.active += 1
    vs = list(videos.values())
    gold = gold_repository.gold_videos_by_id(session, list(videos))
    for v in vs:
        v.gold = v.video_id in gold
    return QueueProgress(
        queue,
        tasks=len(tasks),
        open=sum(v.open for v in vs),
        active=sum(v.active for v in vs),
        done=sum(v.done for v in vs),
        videos=vs,
        refiners=list(people.values()),
    )
