"""The demo dataset that `make run` seeds: synthetic videos through the real ingest path."""

from __future__ import annotations

import json
import os
import secrets
import tempfile
from collections.abc import Callable
from functools import partial
from pathlib import Path

from rich.progress import Progress, TaskID

from tracklabel.auth import repository as auth_repository
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role
from tracklabel.db import Database
from tracklabel.media import repository as media_repository
from tracklabel.media import service as media_service
from tracklabel.media.storage import MediaStore
from tracklabel.phase1 import campaigns as phase1
from tracklabel.phase1 import repository as phase1_repository
from tracklabel.queries import mask_import
from tracklabel.queries import service as query_service
from tracklabel.queries.sampling import SamplingParams
from tracklabel.settings import Settings
from tracklabel.synth import generate, write_synthetic

DEMO_DATASET = "demo"
DEMO_ADMIN = "admin"
DEMO_CAMPAIGN = "demo phase 1"
DEMO_CAMPAIGN_VIDEO = "synth-orbit"
DEMO_COMPLETION_CODE = "DEMO-THANKS"
# (name, seed, frames, width, height)
DEMO_VIDEOS = [("synth-orbit", 1, 96, 640, 360), ("synth-crossing", 2, 72, 512, 384)]


def _credentials_file(settings: Settings) -> Path:
    return settings.var_dir / "demo-admin.json"


def _ensure_admin(settings: Settings, db: Database) -> list[str]:
    creds = _credentials_file(settings)
    with db.session() as session:
        existing = auth_repository.get_user_by_username(session, DEMO_ADMIN)
        if existing is not None:
            if creds.exists():
                saved = json.loads(creds.read_text())
                return [f"admin login: {saved['username']} / {saved['password']}"]
            return [f"admin login: {DEMO_ADMIN} (password set earlier, not by the demo seed)"]
        password = secrets.token_urlsafe(12)
        auth_service.create_user(
            session,
            username=DEMO_ADMIN,
            password=password,
            role=Role.admin,
            display_name="Demo admin",
        )
        creds.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(creds, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        with os.fdopen(fd, "w") as f:
            json.dump({"username": DEMO_ADMIN, "password": password}, f)
    return [f"admin login: {DEMO_ADMIN} / {password}"]


def _advance(bar: Progress, task: TaskID, done: int, _total: int | None) -> None:
    bar.update(task, completed=done)


def seed(
    settings: Settings, db: Database, store: MediaStore, progress: Callable[[], Progress]
) -> list[str]:
    """Idempotent: what already exists is kept; returns lines to show the user."""
    report = []
    options = media_service.IngestOptions.from_settings(settings)
    for name, seed_value, frames, width, height in DEMO_VIDEOS:
        with db.session() as session:
            dataset = media_service.get_or_create_dataset(session, DEMO_DATASET)
            if media_repository.get_video_by_name(session, dataset.id, name) is not None:
                report.append(f"demo video {name}: already there")
                continue
            with tempfile.TemporaryDirectory() as tmp, progress() as bar:
                task = bar.add_task(f"demo {name}", total=frames)
                video = generate(seed_value, frames, width, height, stamp=True)
                paths = write_synthetic(video, Path(tmp), name=name)
                result = media_service.ingest(
                    session,
                    store,
                    dataset,
                    paths.frames_dir,
                    options,
                    name=name,
                    fps=video.fps,
                    progress=partial(_advance, bar, task),
                )
                mask_import.import_mask_dir(session, store, result.video, paths.masks_dir)
                outcome = query_service.sample_with_masks(
                    session, store, result.video, SamplingParams(seed=seed_value)
                )
            report.append(
                f"demo video {name}: ingested (id {result.video.id}, {frames} frames), masks "
                f"imported, {len(outcome.created)} queries sampled"
            )
    report.extend(_ensure_admin(settings, db))
    report.append(_ensure_campaign(settings, db))
    return report


def _ensure_campaign(settings: Settings, db: Database) -> str:
    """A phase-1 campaign over one demo video, so a new user can label as a crowd worker at
    once; returns the line with its link (relative: `make run` puts the server's address in
    front)."""
    with db.session() as session:
        campaign = phase1_repository.get_campaign_by_name(session, DEMO_CAMPAIGN)
        if campaign is None:
            dataset = media_service.get_or_create_dataset(session, DEMO_DATASET)
            video = media_repository.get_video_by_name(session, dataset.id, DEMO_CAMPAIGN_VIDEO)
            if video is None:
                return f"demo campaign: not created ({DEMO_CAMPAIGN_VIDEO} is missing)"
            spec = phase1.CampaignSpec(
                name=DEMO_CAMPAIGN,
                video_ids=[video.id],
                segment_length=24,
                completion_code=DEMO_COMPLETION_CODE,
            )
            campaign = phase1.create_campaign(session, spec, None).campaign
        token = phase1.campaign_token(settings.secret_key, campaign)
    return f"worker link: /c/{token}?workerId=demo-worker"
