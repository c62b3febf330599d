"""Campaign progress for admins, and the work-per-worker sheet for paying crowd workers."""

from __future__ import annotations

import csv
import io
import statistics
from collections import defaultdict
from dataclasses import dataclass, field

from sqlalchemy.orm import Session

from tracklabel.db import utcnow
from tracklabel.gold import quality as gold_quality
from tracklabel.gold import repository as gold_repository
from tracklabel.phase1 import repository
from tracklabel.spreadsheet import safe_row
from tracklabel.tasks.models import Campaign


@dataclass
class VideoProgress:
    video_id: int
    name: str
    tracks: int = 0
    tracks_done: int = 0
    segments: int = 0
    slots: int = 0
    slots_submitted: int = 0
    active_leases: int = 0
    gold: bool = False  # a campaign copy of a gold video


@dataclass
class WorkerProgress:
    user_id: int
    display_name: str
    platform: str | None
    external_id: str | None
    answers: int = 0
    segments_submitted: int = 0
    active_leases: int = 0
    seconds_working: float = 0.0
    median_seconds_per_answer: float | None = None
    # Accuracy on this campaign's gold segments (gold.quality), None before any.
    gold_frames: int = 0
    gold_within_2: float | None = None
    gold_mean_error: float | None = None
    gold_visibility_accuracy: float | None = None
    _durations: list[float] = field(default_factory=list, repr=False)


@dataclass
class CampaignProgress:
    campaign_id: int
    videos: list[VideoProgress]
    workers: list[WorkerProgress]


def campaign_progress(session: Session, campaign: Campaign) -> CampaignProgress:
    now = utcnow()
    listed = repository.campaign_videos(session, campaign.id)
    gold = gold_repository.gold_videos_by_id(session, [v.id for v in listed])
    videos = {v.id: VideoProgress(v.id, v.name, gold=v.id in gold) for v in listed}
    tasks = repository.campaign_tasks(session, campaign.id)
    task_video = {task.id: video_id for task, video_id in tasks}
    workers: dict[int, WorkerProgress] = {}
    submitted: dict[int, int] = defaultdict(int)
    for lease, user in repository.campaign_leases(session, campaign.id):
        wp = workers.setdefault(
            user.id, WorkerProgress(user.id, user.display_name, user.platform, user.external_id)
        )
        vp = videos[task_video[lease.task_id]]
        if lease.submitted_at is not None:
            wp.segments_submitted += 1
            vp.slots_submitted += 1
            submitted[lease.task_id] += 1
        elif lease.expires_at > now and lease.released_at is None:
            wp.active_leases += 1
            vp.active_leases += 1
    # A track is done when each of its segments has all its slots submitted.
    track_done: dict[int, tuple[int, bool]] = {}
    for task, video_id in tasks:
        vp = videos[video_id]
        vp.segments += 1
        vp.slots += task.slots
        _, done = track_done.get(task.track_id, (video_id, True))
        track_done[task.track_id] = (video_id, done and submitted[task.id] >= task.slots)
    for video_id, done in track_done.values():
        videos[video_id].tracks += 1
        videos[video_id].tracks_done += int(done)
    for answer, _track_id in repository.campaign_answers_with_tracks(session, campaign.id):
        worker = workers.get(answer.user_id)
        if worker is None:
            continue
        worker.answers += 1
        if answer.duration_ms is not None:
            worker._durations.append(answer.duration_ms / 1000)
    for user_id, acc in gold_quality.worker_scores(session, campaign.id).items():
        scored = workers.get(user_id)
        if scored is not None:
            scored.gold_frames = acc.frames
            scored.gold_within_2 = acc.within_share()[2]
            scored.gold_mean_error = acc.mean_error()
            scored.gold_visibility_accuracy = acc.visibility_accuracy()
    for wp in workers.values():
        wp.seconds_working = round(sum(wp._durations), 3)
        if wp._durations:
            wp.median_seconds_per_answer = round(statistics.median(wp._durations), 3)
    return CampaignProgress(
        campaign.id, list(videos.values()), sorted(workers.values(), key=lambda w: w.user_id)
    )


CSV_COLUMNS = [
    "worker_id",
    "display_name",
    "platform",
    "external_id",
    "segments_submitted",
    "answers",
    "seconds_working",
    "median_seconds_per_answer",
    "active_leases",
]


def workers_csv(progress: CampaignProgress) -> str:
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerow(CSV_COLUMNS)
    for w in progress.workers:
        writer.writerow(
            safe_row(
                [
                    w.user_id,
                    w.display_name,
                    w.platform or "",
                    w.external_id or "",
                    w.segments_submitted,
                    w.answers,
                    w.seconds_working,
                    "" if w.median_seconds_per_answer is None else w.median_seconds_per_answer,
                    w.active_leases,
                ]
            )
        )
    return out.getvalue()
