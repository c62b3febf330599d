"""Phase-1 campaigns: creating them with their tasks, links and crowd-platform entry."""

from __future__ import annotations

import logging
import secrets
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from sqlalchemy import delete
from sqlalchemy.orm import Session

from tracklabel.auth import tokens
from tracklabel.auth.models import User
from tracklabel.db import utcnow
from tracklabel.errors import Conflict, InvalidInput, NotFound
from tracklabel.gold import assign
from tracklabel.gold import campaigns as gold_campaigns
from tracklabel.gold import repository as gold_repository
from tracklabel.media import removal
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.phase1 import entries, repository
from tracklabel.phase1.order import phase1_frame_order, segments
from tracklabel.tasks import repository as tasks_repository
from tracklabel.tasks.models import Campaign, CampaignVideo, Task

log = logging.getLogger(__name__)

CAMPAIGN_LINK_PURPOSE = "campaign-link"


@dataclass(frozen=True)
class CampaignSpec:
    name: str
    video_ids: Sequence[int]
    segment_length: int = 0
    redundancy: int = 1
    lease_seconds: int = 1800
    gold_share: float = 0.0
    completion_code: str | None = None
    redirect_url: str | None = None
    # Imported gold videos to mix in (each gets a copy for this campaign; see gold.copies).
    gold_video_ids: Sequence[int] = ()
    # Crowd rules (phase1.entries, service): see tasks.models.Campaign.
    require_platform_ids: bool = False
    first_answer_seconds: int = 300
    min_seconds_per_frame: float = 0.0


@dataclass
class CampaignCreated:
    campaign: Campaign
    tasks: int
    tracks: int
    skipped_tracks: int
    gold_tasks: int = 0
    warnings: list[str] = field(default_factory=list)


def _phase1_tasks(
    session: Session, video: Video, campaign: Campaign, spec: CampaignSpec
) -> tuple[list[Task], int, int]:
    """(tasks, tracks, skipped tracks) of one video's tracks that need phase 1."""
    tasks: list[Task] = []
    n_tracks = skipped = 0
    for track, query in repository.tracks_needing_phase1(session, video.id):
        order = phase1_frame_order(query.frame, video.num_frames)
        if not order:
            skipped += 1
            continue
        n_tracks += 1
        for i, frames in enumerate(segments(order, spec.segment_length)):
            tasks.append(
                Task(
                    kind="phase1",
                    campaign_id=campaign.id,
                    track_id=track.id,
                    segment_index=i,
                    frames=frames,
                    slots=spec.redundancy,
                )
            )
    return tasks, n_tracks, skipped


def create_campaign(
    session: Session, spec: CampaignSpec, author_id: int | None, store: MediaStore | None = None
) -> CampaignCreated:
    """A campaign and its phase-1 tasks; with gold videos (``store`` needed to copy them),
    their copies' tasks are spread between the real ones (gold.assign.interleave)."""
    name = spec.name.strip()
    if not name or len(name) > 128:
        raise InvalidInput("a campaign needs a name of 1 to 128 characters")
    if repository.get_campaign_by_name(session, name) is not None:
        raise Conflict(f"a campaign named {name!r} already exists")
    if spec.segment_length < 0 or spec.redundancy < 1 or spec.lease_seconds < 30:
        raise InvalidInput("segment length must be >= 0, redundancy >= 1, lease >= 30 s")
    if spec.first_answer_seconds < 30:
        raise InvalidInput("the first-answer deadline must be at least 30 s")
    if not 0 <= spec.min_seconds_per_frame <= 3600:
        raise InvalidInput("the minimum seconds per frame must be between 0 and 3600")
    if not 0 <= spec.gold_share <= 1:
        raise InvalidInput("the gold share must be between 0 and 1")
    if spec.redirect_url and not spec.redirect_url.startswith(("https://", "http://")):
        raise InvalidInput("the redirect URL must start with https:// or http://")
    if not spec.video_ids:
        raise InvalidInput("choose at least one video")
    videos = []
    for vid in dict.fromkeys(spec.video_ids):
        video = session.get(Video, vid)
        if video is None:
            raise NotFound(f"video {vid} does not exist")
        videos.append(video)
    gold_chosen = gold_campaigns.check_choice(session, videos, spec.gold_video_ids, spec.gold_share)
    if gold_chosen and store is None:
        raise ValueError("create_campaign needs the media store to copy gold videos")
    campaign = Campaign(
        name=name,
        phase=1,
        segment_length=spec.segment_length,
        redundancy=spec.redundancy,
        lease_seconds=spec.lease_seconds,
        gold_share=spec.gold_share,
        completion_code=spec.completion_code or secrets.token_hex(4).upper(),
        redirect_url=spec.redirect_url,
        require_platform_ids=spec.require_platform_ids,
        first_answer_seconds=spec.first_answer_seconds,
        min_seconds_per_frame=spec.min_seconds_per_frame,
        created_by=author_id,
    )
    session.add(campaign)
    session.flush()
    real: list[Task] = []
    n_tracks = skipped = 0
    for video in videos:
        session.add(CampaignVideo(campaign_id=campaign.id, video_id=video.id))
        tasks, tracks, skips = _phase1_tasks(session, video, campaign, spec)
        real += tasks
        n_tracks += tracks
        skipped += skips
    if not real:
        raise InvalidInput(
            "these videos have no tracks that need phase 1 (sample query points first)"
        )
    gold: list[Task] = []
    if gold_chosen:
        assert store is not None
        for copy in gold_campaigns.make_copies(session, store, gold_chosen, campaign):
            session.add(CampaignVideo(campaign_id=campaign.id, video_id=copy.id))
            gold += _phase1_tasks(session, copy, campaign, spec)[0]
    session.flush()
    # Added in this order, the tasks get their ids in this order.
    session.add_all(assign.interleave(real, gold))
    session.flush()
    warnings = gold_campaigns.tell_warnings(videos, [v for v, _ in gold_chosen])
    log.info(
        "phase1.campaign.created campaign_id=%s tasks=%s gold_tasks=%s",
        campaign.id,
        len(real),
        len(gold),
    )
    return CampaignCreated(campaign, len(real), n_tracks, skipped, len(gold), warnings)


def get_campaign(session: Session, campaign_id: int) -> Campaign:
    campaign = repository.get_campaign(session, campaign_id)
    if campaign is None:
        raise NotFound(f"campaign {campaign_id} does not exist")
    return campaign


STATUSES = ("active", "paused", "closed")


def set_status(session: Session, campaign: Campaign, status: str) -> Campaign:
    """Active hands out work; paused and closed hand out none (closed: for good, says the link).
    Workers holding a segment may finish it in either case: nothing they typed is lost."""
    if status not in STATUSES:
        raise InvalidInput("status must be active, paused or closed")
    campaign.status = status
    session.flush()
    log.info("phase1.campaign.status campaign_id=%s status=%s", campaign.id, status)
    return campaign


def delete_campaign(
    session: Session, store: MediaStore, campaign: Campaign, *, force: bool
) -> None:
    """Delete the campaign with its segments, assignments and answers, and its own copies of
    gold videos (frames too, once committed). The tracks' revisions stay: they are the tracks'
    history, not the campaign's. Refused while workers hold a live lease, unless ``force``."""
    if not force:
        work = tasks_repository.active_leases(session, utcnow(), campaign_id=campaign.id)
        removal.refuse_while_active(work, f"campaign {campaign.name!r}")
    copies = [g.video_id for g in gold_repository.campaign_copies(session, campaign.id)]
    videos = [v for v in (session.get(Video, vid) for vid in copies) if v is not None]
    removal.delete_videos(session, store, videos, force=True, what="gold copies")
    session.execute(delete(Campaign).where(Campaign.id == campaign.id))
    session.flush()
    log.info("phase1.campaign.deleted campaign_id=%s force=%s", campaign.id, force)


def campaign_token(secret: str, campaign: Campaign) -> str:
    return tokens.sign(secret, CAMPAIGN_LINK_PURPOSE, str(campaign.id))


def campaign_from_token(session: Session, secret: str, token: str) -> Campaign:
    value = tokens.unsign(secret, CAMPAIGN_LINK_PURPOSE, token)
    if value is None or not value.isdigit():
        raise NotFound("this campaign link is not valid", code="invalid_link")
    return get_campaign(session, int(value))


def enter_campaign(
    session: Session,
    secret: str,
    token: str,
    params: Mapping[str, str],
    *,
    address: str,
    browser_user: User | None,
    limits: entries.EntryLimits,
) -> tuple[User, Campaign]:
    """A worker arrives from a crowd platform with its ids in the query string (see
    phase1.entries for who they turn out to be)."""
    campaign = campaign_from_token(session, secret, token)
    user, _entry = entries.enter(
        session, campaign, params, address=address, browser_user=browser_user, limits=limits
    )
    return user, campaign
