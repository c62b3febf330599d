"""Queries about work in progress across phases: who holds a lease on what right now."""

from __future__ import annotations

import datetime as dt
from collections.abc import Collection
from dataclasses import dataclass

from sqlalchemy import ColumnElement, func, select
from sqlalchemy.orm import Session

from tracklabel.refine.models import RefineQueue
from tracklabel.tasks.models import Campaign, Lease, Task
from tracklabel.tracks.models import Track


@dataclass(frozen=True)
class ActiveWork:
    """People working now under one campaign (phase 1) or refinement queue (phase 2/3)."""

    owner: str  # "campaign 'x'" or "refinement queue 'y'"
    leases: int


def active_leases(
    session: Session,
    now: dt.datetime,
    *,
    video_ids: Collection[int] | None = None,
    campaign_id: int | None = None,
) -> list[ActiveWork]:
    """Leases not submitted, not released and not expired, on tasks of the given videos or
    campaign, counted per campaign / queue (by name)."""
    cond: list[ColumnElement[bool]] = [
        Lease.submitted_at.is_(None),
        Lease.released_at.is_(None),
        Lease.expires_at > now,
    ]
    if video_ids is not None:
        cond.append(Track.video_id.in_(list(video_ids)))
    if campaign_id is not None:
        cond.append(Task.campaign_id == campaign_id)
    rows = session.execute(
        select(Campaign.name, RefineQueue.name, func.count(Lease.id))
        .join(Task, Task.id == Lease.task_id)
        .join(Track, Track.id == Task.track_id)
        .outerjoin(Campaign, Campaign.id == Task.campaign_id)
        .outerjoin(RefineQueue, RefineQueue.id == Task.queue_id)
        .where(*cond)
        .group_by(Campaign.name, RefineQueue.name)
        .order_by(Campaign.name, RefineQueue.name)
    )
    out = []
    for campaign, queue, n in rows:
        owner = (
            f"campaign {campaign!r}"
            if campaign is not None
            else f"refinement queue {queue!r}"
            if queue is not None
            else "a task"
        )
        out.append(ActiveWork(owner, int(n)))
    return out
