"""Mixing gold tasks into a queue so that nobody can tell them apart.

- At creation, gold tasks are spread evenly between the real ones (``interleave``), so that task
  ids carry no block of gold.
- At each new assignment a worker is given a gold task with probability ``gold_share``
  (``wants_gold``: an unpredictable draw, not a schedule one could count), and only while real
  work is left for them: the end of a campaign is never a run of gold.
- A gold task is the free one whose id is nearest the real task the worker would otherwise
  have got (``pick_gold``): gold consumed more slowly than real work would otherwise show up as
  task ids that lag behind.
- Both candidate lists are looked up for every assignment in a campaign with gold, whichever
  is used: the work (and the Server-Timing) of a gold assignment is the work of a real one.
"""

from __future__ import annotations

import datetime as dt
import random
from collections.abc import Collection, Sequence
from typing import TypeVar

from sqlalchemy.orm import Session

from tracklabel.gold import repository as gold_repository
from tracklabel.phase1 import repository
from tracklabel.tasks.models import Campaign, Task

T = TypeVar("T")

_rng = random.SystemRandom()


def wants_gold(share: float, rng: random.Random | None = None) -> bool:
    return share > 0 and (rng or _rng).random() < share


def interleave(real: Sequence[T], gold: Sequence[T]) -> list[T]:
    """``real`` in order with ``gold`` (in order) spread evenly between them: each item takes
    the next place whose share of its own list is smallest (gold j sits at (j + ½) / len(gold),
    real i at (i + ½) / len(real); ties go to gold)."""
    n, g = len(real), len(gold)
    out: list[T] = []
    i = j = 0
    while i < n or j < g:
        if j < g and (i >= n or (2 * j + 1) * n <= (2 * i + 1) * g):
            out.append(gold[j])
            j += 1
        else:
            out.append(real[i])
            i += 1
    return out


def pick_gold(real: Sequence[Task], gold: Sequence[Task]) -> list[Task]:
    """Gold candidates ordered by closeness of their id to the first real candidate's."""
    if not real:
        return []
    frontier = real[0].id
    return sorted(gold, key=lambda t: (abs(t.id - frontier), t.id))


def candidates(
    session: Session,
    campaign: Campaign,
    user_id: int,
    now: dt.datetime,
    tried: Collection[int],
    gold: bool,
) -> list[Task]:
    """The next tasks to try for a new assignment of ``user_id`` (phase1.service._claim)."""
    if not gold_repository.campaign_has_gold(session, campaign.id):
        return repository.candidate_tasks(session, campaign.id, user_id, now, tried)
    real = repository.candidate_tasks(session, campaign.id, user_id, now, tried, gold=False)
    frontier = real[0].id if real else 0
    near = repository.candidate_tasks(
        session, campaign.id, user_id, now, tried, gold=True, from_id=frontier
    )
    if not near:
        near = repository.candidate_tasks(
            session,
            campaign.id,
            user_id,
            now,
            tried,
            gold=True,
            from_id=frontier,
            newest_first=True,
        )
    if gold and real and near:
        return pick_gold(real, near)
    return real
