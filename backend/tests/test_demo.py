"""The demo that `make run` seeds: two videos with masks and queries, the admin, and a phase-1
campaign whose worker link works."""

from __future__ import annotations

from fastapi.testclient import TestClient
from rich.progress import Progress

from tracklabel.db import Database
from tracklabel.demo import DEMO_CAMPAIGN, DEMO_COMPLETION_CODE, DEMO_VIDEOS, seed
from tracklabel.media.storage import MediaStore
from tracklabel.phase1 import repository as phase1_repository
from tracklabel.settings import Settings


def quiet() -> Progress:
    return Progress(disable=True)


def test_seed_is_idempotent_and_its_worker_link_works(
    settings: Settings, db: Database, store: MediaStore, client: TestClient
) -> None:
    settings = settings.model_copy(update={"max_upload_bytes": 10**9})  # the test default is small
    first = seed(settings, db, store, quiet)
    assert [line for line in first if line.startswith("demo video")] == [
        line for line in first if "ingested" in line and "queries sampled" in line
    ]
    assert len([line for line in first if line.startswith("demo video")]) == len(DEMO_VIDEOS)
    link = [line for line in first if line.startswith("worker link: ")]
    assert len(link) == 1
    path = link[0].removeprefix("worker link: ")
    assert path.startswith("/c/") and path.endswith("?workerId=demo-worker")

    again = seed(settings, db, store, quiet)
    assert sum("already there" in line for line in again) == len(DEMO_VIDEOS)
    assert [line for line in again if line.startswith("worker link: ")] == link
    with db.session() as s:
        campaign = phase1_repository.get_campaign_by_name(s, DEMO_CAMPAIGN)
        assert campaign is not None and campaign.completion_code == DEMO_COMPLETION_CODE
        assert len(phase1_repository.campaign_tasks(s, campaign.id)) > 0

    # The link, as the browser's campaign page uses it: enter, take a segment of 24 frames.
    token = path.removeprefix("/c/").split("?")[0]
    r = client.post(f"/api/phase1/enter/{token}", json={"params": {"workerId": "demo-worker"}})
    assert r.status_code == 200, r.text
    csrf = r.json()["csrf_token"]
    r = client.post(
        f"/api/phase1/campaigns/{r.json()['campaign']['id']}/next",
        headers={"X-CSRF-Token": csrf},
    )
    assert r.status_code == 200, r.text
    assert 0 < len(r.json()["frames"]) <= 24
