"""The payment sheet: one row per campaign entry (a platform assignment), with what each crowd
platform needs to approve and pay, and the campaign's checks (issue 10 item 4).

Columns, in this order:

- ``AssignmentId``, ``HITId``, ``WorkerId``: MTurk's ids, under the names of MTurk's batch
  results file, which MTurk's "upload reviewed results" takes back with ``Approve`` and
  ``Reject`` (an ``x`` in Approve approves; text in Reject rejects with that reason);
- ``PROLIFIC_PID``, ``SESSION_ID``, ``STUDY_ID``: Prolific's participant, session and study ids;
- who the worker is here, what they did (segments submitted, answer saves, frames answered,
  active time, seconds per frame), the completion code the page showed them;
- ``flags``: the checks the entry fails, in words; ``Approve`` / ``Reject``.

Checks:

- **too fast**: the median time per answered frame is under the campaign's
  ``min_seconds_per_frame``. Measured twice, and either one flags: the browser's time on each
  frame (the longest of its saves), and the server's clock (from the claim of each segment to
  its last saved answer, per answered frame), which a worker cannot fake by sending made-up
  durations. The server's figure is wall time, never less than the time spent, so it only
  flags what was certainly too fast.
- **gold**: in a campaign with gold segments, a worker scored on gold with fewer than
  ``GOLD_MIN_WITHIN_16`` % of the visible gold frames within 16 px (phase 1 of the paper's
  crowd had a mean error of about 10 px, so an honest worker passes and random or all-hidden
  clicking does not).

``Approve`` is ``x`` for an entry that submitted at least one segment and has no flag.
``Reject`` is always left empty, for the admin: a rejection costs the worker their pay and
their approval rating, so it is a person's decision (a flagged row says why in ``flags``). Rows
with neither are left pending by MTurk's upload.

``assess`` and ``sheet_rows`` are pure; ``payment_sheet`` reads the database.
"""

from __future__ import annotations

import csv
import datetime as dt
import io
import statistics
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from sqlalchemy.orm import Session

from tracklabel.gold import quality as gold_quality
from tracklabel.gold import repository as gold_repository
from tracklabel.metrics.accuracy import Accuracy
from tracklabel.phase1 import repository
from tracklabel.spreadsheet import safe_row
from tracklabel.tasks.models import Campaign

GOLD_MIN_WITHIN_16 = 50.0
PLATFORMS = ("mturk", "prolific", "link")

COLUMNS = [
    "AssignmentId",
    "HITId",
    "WorkerId",
    "PROLIFIC_PID",
    "SESSION_ID",
    "STUDY_ID",
    "platform",
    "tracklabel_worker_id",
    "display_name",
    "status",
    "completion_code",
    "segments_submitted",
    "answers",
    "frames",
    "active_seconds",
    "seconds_per_frame",
    "server_seconds_per_frame",
    "gold_frames",
    "gold_within_16",
    "flags",
    "Approve",
    "Reject",
]


@dataclass(frozen=True)
class Rules:
    min_seconds_per_frame: float = 0.0
    has_gold: bool = False
    gold_min_within_16: float = GOLD_MIN_WITHIN_16


@dataclass
class EntryWork:
    """What was done under one entry: its segments and, per answered (segment, frame), the
    longest time the browser measured for it (None: not sent)."""

    segments: int = 0
    segments_submitted: int = 0
    answers: int = 0
    frame_seconds: dict[tuple[int, int], float | None] = field(default_factory=dict)
    # Per segment: the server's seconds from its claim to its last saved answer.
    wall_seconds: dict[int, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Assessment:
    status: str  # submitted / not submitted (segments taken, none submitted) / not started
    frames: int
    active_seconds: float
    seconds_per_frame: float | None
    server_seconds_per_frame: float | None
    gold_frames: int
    gold_within_16: float | None
    flags: tuple[str, ...]
    approve: bool


def _fmt(x: float) -> str:
    return f"{x:.2f}".rstrip("0").rstrip(".")


def assess(work: EntryWork, rules: Rules, gold: Accuracy | None) -> Assessment:
    frames = len(work.frame_seconds)
    timed = [s for s in work.frame_seconds.values() if s is not None]
    active = round(sum(timed), 3)
    per_frame = round(statistics.median(timed), 3) if timed else None
    wall = sum(work.wall_seconds.values())
    server = round(wall / frames, 3) if frames else None
    flags: list[str] = []
    minimum = rules.min_seconds_per_frame
    if minimum > 0:
        slow = [
            (name, v)
            for name, v in (("browser", per_frame), ("server clock", server))
            if v is not None and v < minimum
        ]
        if slow:
            said = ", ".join(f"{_fmt(v)} s per frame by the {name}" for name, v in slow)
            flags.append(f"too fast: {said} (minimum {_fmt(minimum)} s)")
    gold_frames = gold.frames if gold is not None else 0
    within = gold.within_share()[16] if gold is not None else None
    if rules.has_gold and within is not None and within < rules.gold_min_within_16:
        flags.append(
            f"gold: {_fmt(within)}% of visible gold frames within 16 px "
            f"(minimum {_fmt(rules.gold_min_within_16)}%)"
        )
    if work.segments_submitted:
        status = "submitted"
    elif work.segments:
        status = "not submitted"
    else:
        status = "not started"
    return Assessment(
        status=status,
        frames=frames,
        active_seconds=active,
        seconds_per_frame=per_frame,
        server_seconds_per_frame=server,
        gold_frames=gold_frames,
        gold_within_16=None if within is None else round(within, 2),
        flags=tuple(flags),
        approve=status == "submitted" and not flags,
    )


@dataclass(frozen=True)
class Ids:
    """Who the row is: the platform's ids of the entry, and the person here."""

    platform: str  # mturk / prolific / link
    worker_id: str | None
    assignment_id: str | None
    study_id: str | None
    user_id: int
    display_name: str


def row(ids: Ids, work: EntryWork, a: Assessment, completion_code: str) -> list[object]:
    mturk = ids.platform == "mturk"
    prolific = ids.platform == "prolific"

    def opt(v: object) -> object:
        return "" if v is None else v

    return safe_row(
        [
            opt(ids.assignment_id) if mturk else "",
            opt(ids.study_id) if mturk else "",
            opt(ids.worker_id) if mturk else "",
            opt(ids.worker_id) if prolific else "",
            opt(ids.assignment_id) if prolific else "",
            opt(ids.study_id) if prolific else "",
            ids.platform,
            ids.user_id,
            ids.display_name,
            a.status,
            completion_code if a.status == "submitted" else "",
            work.segments_submitted,
            work.answers,
            a.frames,
            a.active_seconds,
            opt(a.seconds_per_frame),
            opt(a.server_seconds_per_frame),
            a.gold_frames,
            opt(a.gold_within_16),
            "; ".join(a.flags),
            "x" if a.approve else "",
            "",
        ]
    )


def sheet_rows(
    items: Iterable[tuple[Ids, EntryWork]],
    rules: Rules,
    gold: dict[int, Accuracy],
    completion_code: str,
    platform: str | None = None,
) -> list[list[object]]:
    out = []
    for ids, work in items:
        if platform is not None and ids.platform != platform:
            continue
        out.append(row(ids, work, assess(work, rules, gold.get(ids.user_id)), completion_code))
    return out


def to_csv(rows: Sequence[Sequence[object]]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(COLUMNS)
    writer.writerows(rows)
    return buf.getvalue()


def _seconds(a: dt.datetime, b: dt.datetime) -> float:
    return max(0.0, (b - a).total_seconds())


def payment_sheet(session: Session, campaign: Campaign, platform: str | None = None) -> str:
    """The campaign's payment sheet as CSV (``platform``: only that platform's rows)."""
    ids: dict[tuple[str, int], Ids] = {}
    work: dict[tuple[str, int], EntryWork] = defaultdict(EntryWork)
    for entry, user in repository.campaign_entries(session, campaign.id):
        key = ("entry", entry.id)
        ids[key] = Ids(
            entry.platform or "link",
            entry.worker_id,
            entry.assignment_id,
            entry.study_id,
            user.id,
            user.display_name,
        )
        work[key] = EntryWork()
    lease_key: dict[int, tuple[str, int]] = {}
    acquired: dict[int, dt.datetime] = {}
    for lease, user in repository.campaign_leases(session, campaign.id):
        key = ("entry", lease.entry_id) if lease.entry_id is not None else ("user", user.id)
        if key not in ids:
            # Claimed under no entry that still exists (or before entries were kept): the
            # person's own platform ids, without an assignment.
            ids[key] = Ids(
                user.platform or "link", user.external_id, None, None, user.id, user.display_name
            )
        w = work[key]
        w.segments += 1
        w.segments_submitted += int(lease.submitted_at is not None)
        lease_key[lease.id] = key
        acquired[lease.id] = lease.acquired_at
    for answer, _track in repository.campaign_answers_with_tracks(session, campaign.id):
        if answer.lease_id not in lease_key:
            continue
        w = work[lease_key[answer.lease_id]]
        w.answers += 1
        seconds = None if answer.duration_ms is None else answer.duration_ms / 1000
        slot = (answer.lease_id, answer.frame)
        before = w.frame_seconds.get(slot)
        w.frame_seconds[slot] = seconds if before is None else max(before, seconds or 0.0)
        wall = _seconds(acquired[answer.lease_id], answer.created_at)
        w.wall_seconds[answer.lease_id] = max(w.wall_seconds.get(answer.lease_id, 0.0), wall)
    has_gold = gold_repository.campaign_has_gold(session, campaign.id)
    rules = Rules(campaign.min_seconds_per_frame, has_gold)
    gold = gold_quality.worker_scores(session, campaign.id) if has_gold else {}
    items = [(ids[k], work[k]) for k in ids]
    return to_csv(sheet_rows(items, rules, gold, campaign.completion_code, platform))
