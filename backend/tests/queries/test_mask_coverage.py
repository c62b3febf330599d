"""A mask re-import that does not cover the current masks says so and needs an explicit choice
(keep or clear those frames), in the API and the CLI; mask archives with unsafe names or two
folders are refused."""

from __future__ import annotations

import hashlib
import io
import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest
from fastapi.testclient import TestClient
from typer.testing import CliRunner

from tests.queries.conftest import H, T, W
from tests.queries.test_api import post_masks, zip_dir
from tracklabel import cli
from tracklabel.db import Database
from tracklabel.media import service as media_service
from tracklabel.media.storage import MediaStore
from tracklabel.queries import repository
from tracklabel.queries.masks import load_mask_png
from tracklabel.settings import Settings


def mask_state(db: Database, store: MediaStore, vid: int) -> tuple[object, ...]:
    """Everything a mask import changes: files, object statistics, the import time."""
    with db.session() as s:
        video = media_service.get_video(s, vid)
        files = sorted(store.mask_dir(video.storage_key).glob("*.png"), key=lambda p: int(p.stem))
        digest = hashlib.sha256(b"".join(p.read_bytes() for p in files)).hexdigest()
        objects = [
            (o.label, o.frames_present, o.first_frame, o.last_frame)
            for o in repository.list_objects(s, vid)
        ]
        leftovers = sorted(
            p.name for p in store.video_dir(video.storage_key).iterdir() if p.name != "frames"
        )
        return digest, objects, video.masks_imported_at, leftovers


def stray_zip(value: int = 0) -> bytes:
    """One mask file, for frame 0: object 9 in a corner (or nothing)."""
    mask = np.zeros((H, W), np.uint8)
    if value:
        mask[:20, :20] = value
    ok, png = cv2.imencode(".png", mask)
    assert ok
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("0.png", png.tobytes())
    return buf.getvalue()


def stored_mask(db: Database, store: MediaStore, vid: int, t: int) -> np.ndarray:
    with db.session() as s:
        video = media_service.get_video(s, vid)
        return load_mask_png(store.mask_path(video.storage_key, t))


def test_a_stray_member_does_not_replace_every_mask(
    admin_client: TestClient, synth_video: tuple[int, Path], db: Database, store: MediaStore
) -> None:
    vid, masks = synth_video
    assert post_masks(admin_client, vid, zip_dir(masks)).status_code == 200
    with db.session() as s:
        with_objects = repository.frames_with_objects(s, vid)
    assert with_objects == list(range(T))
    before = mask_state(db, store, vid)

    r = post_masks(admin_client, vid, stray_zip(9))
    assert r.status_code == 409, r.text
    assert r.json()["error"] == "masks_not_covering"
    detail = r.json()["detail"]
    assert f"masks for 1 frame, but {T - 1} other frames with objects" in detail
    assert f"would lose them: 1–{T - 1}." in detail
    assert "(missing_frames: keep or clear)" in detail
    assert mask_state(db, store, vid) == before  # nothing changed, nothing left over


def test_keep_updates_only_the_frames_the_import_has(
    admin_client: TestClient, synth_video: tuple[int, Path], db: Database, store: MediaStore
) -> None:
    vid, masks = synth_video
    assert post_masks(admin_client, vid, zip_dir(masks)).status_code == 200
    frame5 = stored_mask(db, store, vid, 5)
    r = admin_client.post(
        f"/api/videos/{vid}/masks?missing_frames=keep",
        files={"file": ("m.zip", stray_zip(9), "application/zip")},
    )
    assert r.status_code == 200, r.text
    body = r.json()
    assert (body["frames_with_masks"], body["frames_kept"], body["frames_cleared"]) == (1, T - 1, 0)
    assert [o["label"] for o in body["objects"]] == [1, 2, 3, 9]
    assert (stored_mask(db, store, vid, 5) == frame5).all()
    new0 = stored_mask(db, store, vid, 0)
    assert set(np.unique(new0)) == {0, 9}
    nine = next(o for o in body["objects"] if o["label"] == 9)
    assert (nine["first_frame"], nine["last_frame"], nine["frames_present"]) == (0, 0, 1)
    one = next(o for o in body["objects"] if o["label"] == 1)
    assert one["first_frame"] == 1  # frame 0's new mask has no object 1


def test_clear_makes_the_import_the_whole_new_set(
    admin_client: TestClient, synth_video: tuple[int, Path], db: Database, store: MediaStore
) -> None:
    vid, masks = synth_video
    assert post_masks(admin_client, vid, zip_dir(masks)).status_code == 200
    r = admin_client.post(
        f"/api/videos/{vid}/masks?missing_frames=clear",
        files={"file": ("m.zip", stray_zip(9), "application/zip")},
    )
    assert r.status_code == 200, r.text
    body = r.json()
    assert (body["frames_with_masks"], body["frames_kept"], body["frames_cleared"]) == (1, 0, T - 1)
    assert not stored_mask(db, store, vid, 5).any()
    # Objects gone from the masks stay (queries may refer to them), present in no frame.
    gone = [o for o in body["objects"] if o["label"] in (1, 2, 3)]
    assert gone and all(o["frames_present"] == 0 for o in gone)
    with db.session() as s:
        assert repository.frames_with_objects(s, vid) == [0]


def test_a_first_import_or_one_that_covers_needs_no_choice(
    admin_client: TestClient, synth_video: tuple[int, Path]
) -> None:
    vid, masks = synth_video
    first = admin_client.post(
        f"/api/videos/{vid}/masks", files={"file": ("m.zip", stray_zip(9), "application/zip")}
    )
    assert first.status_code == 200, first.text  # nothing to lose yet
    assert post_masks(admin_client, vid, zip_dir(masks)).status_code == 200  # covers frame 0
    r = admin_client.post(f"/api/videos/{vid}/masks?missing_frames=sometimes", files={})
    assert r.status_code == 422


def test_cli_refuses_then_keeps(
    synth_video: tuple[int, Path],
    settings: Settings,
    monkeypatch: pytest.MonkeyPatch,
    db: Database,
    store: MediaStore,
    tmp_path: Path,
) -> None:
    from tracklabel.settings import get_settings

    vid, masks = synth_video
    stray = tmp_path / "stray"
    stray.mkdir()
    with zipfile.ZipFile(io.BytesIO(stray_zip(9))) as z:
        z.extractall(stray)
    monkeypatch.setenv("TRACKLABEL_DATABASE_URL", settings.database_url)
    monkeypatch.setenv("TRACKLABEL_VAR_DIR", str(settings.var_dir))
    get_settings.cache_clear()
    try:
        runner = CliRunner()
        assert runner.invoke(cli.app, ["import-masks", str(vid), str(masks)]).exit_code == 0
        before = mask_state(db, store, vid)
        r = runner.invoke(cli.app, ["import-masks", str(vid), str(stray)])
        assert r.exit_code == 1
        assert f"{T - 1} other frames with objects" in " ".join(r.stderr.split())
        assert mask_state(db, store, vid) == before
        r = runner.invoke(
            cli.app, ["import-masks", str(vid), str(stray), "--missing-frames", "keep"]
        )
        assert r.exit_code == 0, r.output
        assert f"kept the current masks of {T - 1}" in r.stderr
    finally:
        get_settings.cache_clear()


@pytest.mark.parametrize(
    ("names", "message"),
    [
        (["0.png", "../1.png"], "points outside the archive or is absolute"),
        (["/tmp/0.png"], "points outside the archive or is absolute"),
        (["a/0.png", "b/1.png"], "more than one folder"),
    ],
)
def test_mask_archives_with_unsafe_names_or_two_folders_are_refused(
    admin_client: TestClient,
    synth_video: tuple[int, Path],
    db: Database,
    store: MediaStore,
    names: list[str],
    message: str,
) -> None:
    vid, masks = synth_video
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for i, name in enumerate(names):
            z.writestr(name, (masks / f"{i}.png").read_bytes())  # write() would strip a "/"
    before = mask_state(db, store, vid)
    r = post_masks(admin_client, vid, buf.getvalue())
    assert r.status_code == 400, r.text
    assert r.json()["error"] == "invalid_masks"
    assert message in r.json()["detail"]
    assert mask_state(db, store, vid) == before
