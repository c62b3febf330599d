"""Entering a campaign through its link: who the crowd worker is, and where they may work.

A phase-1 claim needs an entry into that campaign: a worker works only in the campaigns whose
link they opened (issue 9 item 5). Staff too: an admin trying a campaign opens its link with a
made-up worker id, like anyone. Entries come from the campaign link with the
platform's ids (``enter``), from a personal link opening a campaign, or from an admin making a
worker for a campaign (``grant``).

A crowd platform's worker id is public enough to be guessed or copied (MTurk worker ids appear
in forums and in results files), so it alone never makes the same person (item 6). Entering
with a worker id gives the identity

1. of this browser, when its session already belongs to that worker id;
2. else of whoever entered before with the same platform assignment id (MTurk assignmentId,
   Prolific SESSION_ID: given by the platform to the worker who accepted the task, never
   shown to anyone else): the same person on another browser or device;
3. else the worker id's first identity, while nobody has entered with it and it holds no work;
4. else a new identity with the same worker id (numbered, ``mturk:ID #2``): it never sees the
   other's assignments, answers or pay; the payment sheet lists both under the worker id.

MTurk's preview id (ASSIGNMENT_ID_NOT_AVAILABLE) is no assignment id.
"""

from __future__ import annotations

import datetime as dt
import logging
from collections.abc import Mapping
from dataclasses import dataclass

from sqlalchemy.orm import Session

from tracklabel.auth import repository as auth_repository
from tracklabel.auth.models import Role, User
from tracklabel.auth.throttle import retry_after
from tracklabel.db import lock_row, utcnow
from tracklabel.errors import Forbidden, InvalidInput, TooManyRequests
from tracklabel.phase1 import repository
from tracklabel.tasks.models import Campaign, CampaignEntry

log = logging.getLogger(__name__)

# (platform, its worker id, its assignment or session id, its HIT or study id)
PLATFORMS = (
    ("mturk", "workerId", "assignmentId", "hitId"),
    ("prolific", "PROLIFIC_PID", "SESSION_ID", "STUDY_ID"),
)
MTURK_PREVIEW_ID = "ASSIGNMENT_ID_NOT_AVAILABLE"


@dataclass(frozen=True)
class PlatformIds:
    platform: str
    worker_id: str
    assignment_id: str | None
    study_id: str | None


@dataclass(frozen=True)
class EntryLimits:
    """New entries into one campaign from one client address within a sliding window."""

    per_address: int = 20
    window_seconds: int = 3600


def _value(params: Mapping[str, str], key: str) -> str | None:
    value = (params.get(key) or "").strip()
    if not value:
        return None
    if len(value) > 128 or not value.isprintable():
        raise InvalidInput(f"{key} is not a valid id")
    return value


def platform_ids(params: Mapping[str, str]) -> PlatformIds:
    for platform, worker_key, assignment_key, study_key in PLATFORMS:
        worker = _value(params, worker_key)
        if worker:
            assignment = _value(params, assignment_key)
            if assignment == MTURK_PREVIEW_ID:
                assignment = None
            return PlatformIds(platform, worker, assignment, _value(params, study_key))
    raise InvalidInput(
        "this link needs the crowd platform's worker id (workerId or PROLIFIC_PID)",
        code="no_worker_id",
    )


def _check_rate(
    session: Session, campaign: Campaign, address: str, limits: EntryLimits, now: dt.datetime
) -> None:
    window = dt.timedelta(seconds=limits.window_seconds)
    nth = repository.nth_newest_entry_from(
        session, campaign.id, address, now - window, limits.per_address
    )
    if nth is not None:
        wait = retry_after(nth, window, now)
        log.warning(
            "phase1.entry.throttled",
            extra={"fields": {"campaign_id": campaign.id, "address": address, "retry_after": wait}},
        )
        raise TooManyRequests(
            f"too many people entered this campaign from your network address; "
            f"try again in {wait} s",
            retry_after=wait,
            code="entries_throttled",
        )


def _same_identity(
    session: Session, first: User, ids: PlatformIds, browser_user: User | None
) -> User | None:
    """Rules 1 to 3 of the module's docstring; None: a new identity (rule 4)."""
    if (
        browser_user is not None
        and browser_user.role == Role.worker
        and browser_user.platform == ids.platform
        and browser_user.external_id == ids.worker_id
    ):
        return browser_user
    if ids.assignment_id is not None:
        known = repository.user_by_assignment(
            session, ids.platform, ids.worker_id, ids.assignment_id
        )
        if known is not None:
            return known
    if not repository.has_entries_or_leases(session, first.id):
        return first
    return None


def _new_identity(session: Session, ids: PlatformIds) -> User:
    index = auth_repository.last_identity_index(session, ids.platform, ids.worker_id) + 1
    user = User(
        display_name=f"{ids.platform}:{ids.worker_id} #{index}"[:128],
        role=Role.worker,
        platform=ids.platform,
        external_id=ids.worker_id,
        identity_index=index,
    )
    session.add(user)
    session.flush()
    log.info(
        "phase1.entry.new_identity",
        extra={"fields": {"user_id": user.id, "platform": ids.platform, "index": index}},
    )
    return user


def enter(
    session: Session,
    campaign: Campaign,
    params: Mapping[str, str],
    *,
    address: str,
    browser_user: User | None,
    limits: EntryLimits,
) -> tuple[User, CampaignEntry]:
    """The identity entering ``campaign`` with the platform's ``params`` from this browser
    (``browser_user``: its session's user, if any), and its entry."""
    ids = platform_ids(params)
    if campaign.require_platform_ids and (ids.assignment_id is None or ids.study_id is None):
        names = "assignmentId and hitId" if ids.platform == "mturk" else "SESSION_ID and STUDY_ID"
        raise InvalidInput(
            f"this campaign needs the platform's {names} in the link: open it from the platform",
            code="no_platform_ids",
        )
    now = utcnow()
    first = auth_repository.get_user_by_external_id(session, ids.platform, ids.worker_id)
    if first is None:
        _check_rate(session, campaign, address, limits, now)
        auth_repository.insert_platform_worker(
            session,
            display_name=f"{ids.platform}:{ids.worker_id}"[:128],
            platform=ids.platform,
            external_id=ids.worker_id,
        )
        first = auth_repository.get_user_by_external_id(session, ids.platform, ids.worker_id)
        assert first is not None  # inserted now, or by whoever got there first
    # Every entry with this worker id, one at a time (in every app process): who is who is
    # decided on what the ones before stored.
    lock_row(session, "users", first.id)
    session.refresh(first)
    user = _same_identity(session, first, ids, browser_user)
    entry = (
        None
        if user is None
        else repository.find_entry(session, campaign.id, user.id, ids.assignment_id)
    )
    if entry is None:
        _check_rate(session, campaign, address, limits, now)
        user = user or _new_identity(session, ids)
        entry = CampaignEntry(
            campaign_id=campaign.id,
            user_id=user.id,
            platform=ids.platform,
            worker_id=ids.worker_id,
            assignment_id=ids.assignment_id,
            study_id=ids.study_id,
            address=address[:64],
            created_at=now,
            last_entered_at=now,
        )
        session.add(entry)
    else:
        assert user is not None  # an entry was found for it
        entry.last_entered_at = now
    if not user.is_active:
        raise Forbidden("this worker account is disabled")
    session.flush()
    log.info(
        "phase1.entry",
        extra={"fields": {"campaign_id": campaign.id, "user_id": user.id, "entry_id": entry.id}},
    )
    return user, entry


def grant(session: Session, campaign: Campaign, user: User, address: str) -> CampaignEntry:
    """An entry without platform ids: a personal link that opens the campaign, or a worker an
    admin made for it. Once per person and campaign."""
    entry = repository.find_entry(session, campaign.id, user.id, None)
    now = utcnow()
    if entry is None:
        entry = CampaignEntry(
            campaign_id=campaign.id,
            user_id=user.id,
            address=address[:64],
            created_at=now,
            last_entered_at=now,
        )
        session.add(entry)
    else:
        entry.last_entered_at = now
    session.flush()
    return entry


def require_entry(session: Session, campaign_id: int, user: User) -> CampaignEntry:
    """The entry a claim in the campaign goes under: refused without one."""
    entry = repository.latest_entry(session, campaign_id, user.id)
    if entry is None:
        raise Forbidden(
            "you have not entered this campaign: open its link from your crowd platform",
            code="not_entered",
        )
    return entry
