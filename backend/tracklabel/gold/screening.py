"""Screening a candidate refiner on gold before they get real work (PRODUCT.md item 8).

How a candidate is made: the admin creates a refiner account as usual (it is promoted, as
every account made the usual way is), then a screening for it — which makes it a candidate,
refused real work (gold.refine.may_claim: 403 ``not_screened``) until the admin decides. Only
an account that never refined real work can become a candidate: a screening never takes work
away from someone who has it.

A screening is a refinement queue of its own with copies of the chosen gold videos, which only
the candidate is given and sees on their refinement home, in the normal player. Its result is
the candidate's phase-2 accuracy on those copies (gold.quality, METRICS.md): share within 2 px,
mean error, visibility accuracy; once every track is submitted it passes when the share within
2 px reaches the threshold. The admin then promotes (real work from then on) or rejects (none,
ever); the decision is final.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass

from sqlalchemy.orm import Session

from tracklabel.auth.models import Role, User
from tracklabel.db import utcnow
from tracklabel.errors import Conflict, InvalidInput, NotFound
from tracklabel.gold import refine as gold_refine
from tracklabel.gold import repository
from tracklabel.gold.campaigns import check_choice
from tracklabel.gold.models import Screening
from tracklabel.gold.quality import quality_report
from tracklabel.media.storage import MediaStore
from tracklabel.refine import repository as refine_repository
from tracklabel.refine import service as refine_service
from tracklabel.refine.models import RefineQueue

log = logging.getLogger(__name__)

DEFAULT_THRESHOLD = 0.8  # share of visible points within 2 px (TAP-Vid's pipeline: 80 %)


@dataclass(frozen=True)
class ScreeningSpec:
    candidate_id: int
    gold_video_ids: Sequence[int]
    threshold: float | None = None  # None: the configured default


def _candidate(session: Session, user_id: int) -> User:
    user = session.get(User, user_id)
    if user is None or user.role != Role.refiner:
        raise InvalidInput(f"user {user_id} is not a refiner account", code="not_a_refiner")
    if not user.is_active:
        raise InvalidInput(f"the account {user.username!r} is disabled", code="disabled")
    if user.screening_status == "rejected":
        raise Conflict(
            f"{user.username!r} was rejected after a screening: that is final", code="rejected"
        )
    if any(s.decision is None for s in repository.screenings_of(session, user.id)):
        raise Conflict(
            f"{user.username!r} already has a screening waiting for a decision",
            code="screening_open",
        )
    if user.screening_status == "promoted" and repository.has_refined_outside_screening(
        session, user.id
    ):
        raise Conflict(
            f"{user.username!r} already refines real work: a screening is for new refiners",
            code="already_refining",
        )
    return user


def _queue_name(session: Session, candidate: User) -> str:
    n = len(repository.screenings_of(session, candidate.id)) + 1
    base = f"Screening · {candidate.username}"[:110]
    name = base if n == 1 else f"{base} ({n})"
    while refine_repository.get_queue_by_name(session, name) is not None:
        n += 1
        name = f"{base} ({n})"
    return name


def create_screening(
    session: Session,
    store: MediaStore,
    spec: ScreeningSpec,
    admin_id: int | None,
    default_threshold: float = DEFAULT_THRESHOLD,
) -> Screening:
    threshold = default_threshold if spec.threshold is None else spec.threshold
    if not 0 < threshold <= 1:
        raise InvalidInput("the threshold is a share of points within 2 px, above 0 and at most 1")
    candidate = _candidate(session, spec.candidate_id)
    if not spec.gold_video_ids:
        raise InvalidInput("choose the gold videos of the screening (gold_video_ids)")
    check_choice(session, [], spec.gold_video_ids, 1.0)  # refused before anything is made
    queue = refine_service.create_queue(
        session,
        refine_service.QueueSpec(
            name=_queue_name(session, candidate),
            gold_share=1.0,
            gold_video_ids=spec.gold_video_ids,
        ),
        admin_id,
        store,
    )
    screening = Screening(
        candidate_id=candidate.id, queue_id=queue.id, threshold=threshold, created_by=admin_id
    )
    session.add(screening)
    session.flush()
    # Added in this order, the tasks get their ids in this order: video after video.
    session.add_all(gold_refine.screening_tasks(session, queue))
    candidate.screening_status = "candidate"
    session.flush()
    log.info(
        "gold.screening.created screening_id=%s candidate_id=%s queue_id=%s",
        screening.id,
        candidate.id,
        queue.id,
    )
    return screening


def get_screening(session: Session, screening_id: int) -> Screening:
    found = repository.get_screening(session, screening_id)
    if found is None:
        raise NotFound(f"screening {screening_id} does not exist")
    return found


@dataclass
class ScreeningResult:
    screening: Screening
    candidate: User
    queue: RefineQueue
    tracks: int
    submitted: int
    frames: int  # frames scored (every frame of each submitted track but its query frame)
    within_2: float | None  # % of visible ground-truth points
    mean_error: float | None  # px
    visibility_accuracy: float | None  # %

    @property
    def complete(self) -> bool:
        return self.tracks > 0 and self.submitted == self.tracks

    @property
    def passed(self) -> bool | None:
        """Pass / fail once every track is submitted; None before."""
        if not self.complete:
            return None
        return self.within_2 is not None and self.within_2 >= 100 * self.screening.threshold


def result(session: Session, screening: Screening) -> ScreeningResult:
    queue = refine_service.get_queue(session, screening.queue_id)
    candidate = session.get(User, screening.candidate_id)
    assert candidate is not None  # the screening goes with its candidate (cascade)
    tasks = refine_repository.queue_tasks(session, queue.id)
    report = quality_report(session, "queue", queue.id, queue.name)
    mine = [a for a in report.annotators if a.user_id == candidate.id and a.phase == 2]
    acc = mine[0].accuracy if mine else None
    return ScreeningResult(
        screening,
        candidate,
        queue,
        tracks=len(tasks),
        submitted=sum(1 for t, _tr, _v in tasks if t.status == "done"),
        frames=acc.frames if acc else 0,
        within_2=acc.within_share()[2] if acc else None,
        mean_error=acc.mean_error() if acc else None,
        visibility_accuracy=acc.visibility_accuracy() if acc else None,
    )


def results(session: Session) -> list[ScreeningResult]:
    return [result(session, s) for s, _u, _q in repository.screenings(session)]


DECISIONS = {"promote": "promoted", "reject": "rejected"}


def decide(session: Session, screening: Screening, action: str, admin: User) -> ScreeningResult:
    """Promote (real work from now on) or reject (none, ever) the candidate; final."""
    if action not in DECISIONS:
        raise InvalidInput("the decision is promote or reject")
    if screening.decision is not None:
        raise Conflict(f"this screening was decided already ({screening.decision})", code="decided")
    outcome = result(session, screening)
    if action == "promote" and not outcome.complete:
        raise Conflict(
            f"the candidate has submitted {outcome.submitted} of {outcome.tracks} tracks: "
            "promote once the screening is complete (or reject now)",
            code="not_complete",
        )
    screening.decision = DECISIONS[action]
    screening.decided_by = admin.id
    screening.decided_at = utcnow()
    outcome.candidate.screening_status = DECISIONS[action]
    queue = outcome.queue
    queue.status = "paused"  # nothing more to hand out
    session.flush()
    log.info("gold.screening.decided screening_id=%s decision=%s", screening.id, screening.decision)
    return outcome
