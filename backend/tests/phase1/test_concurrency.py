"""Many workers asking for work at the same moment never overfill a segment."""

from __future__ import annotations

import threading
from collections import Counter
from pathlib import Path

import pytest
from sqlalchemy import select

from tests import factories
from tracklabel.auth import service as auth_service
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore
from tracklabel.phase1 import campaigns, entries, service
from tracklabel.tasks.models import Lease


@pytest.mark.parametrize(
    ("tracks", "slots", "workers"),
    [(3, 2, 12), (45, 1, 60)],  # the second has more open tasks than one candidate batch
)
def test_parallel_claims_respect_the_slots(
    db: Database, store: MediaStore, tmp_path: Path, tracks: int, slots: int, workers: int
) -> None:
    vid, _v, _p = factories.synth_video(db, store, tmp_path, frames=6)
    factories.manual_queries(db, store, vid, [(0, 10.5 + i, 20.5) for i in range(tracks)])
    with db.session() as s:
        created = campaigns.create_campaign(
            s, campaigns.CampaignSpec(name="race", video_ids=[vid], redundancy=slots), None
        )
        campaign_id = created.campaign.id
        workers_ = [
            auth_service.create_worker(s, display_name=f"w{i}", platform="t", external_id=str(i))
            for i in range(workers)
        ]
        for w in workers_:  # each came in through the campaign's link
            entries.grant(s, created.campaign, w, "192.0.2.1")
        users = [w.id for w in workers_]
    results: dict[int, int | None] = {}
    errors: list[BaseException] = []
    barrier = threading.Barrier(len(users))

    def claim(uid: int) -> None:
        try:
            barrier.wait()
            results[uid] = service.next_assignment(db, campaign_id, uid)
        except BaseException as exc:
            errors.append(exc)

    threads = [threading.Thread(target=claim, args=(u,)) for u in users]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    with db.session() as s:
        leases = list(s.scalars(select(Lease)))
    per_task = Counter(lease.task_id for lease in leases)
    # every slot is taken, none twice, and whoever got nothing found the campaign full
    assert len(per_task) == tracks and set(per_task.values()) == {slots}
    assert sum(v is not None for v in results.values()) == tracks * slots
