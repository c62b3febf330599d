"""Masks, sampling and hand edits through the HTTP API and the CLI, on a synthetic video."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import func, select
from typer.testing import CliRunner

from tests.queries.conftest import H, T, W
from tracklabel import cli
from tracklabel.db import Database, utcnow
from tracklabel.media import service as media_service
from tracklabel.media.models import ObjectFrameStat, VideoObject
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings
from tracklabel.tracks.models import TrackRevision


def zip_dir(folder: Path, rename: dict[str, str] | None = None) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for p in sorted(folder.iterdir()):
            z.write(p, (rename or {}).get(p.name, p.name))
    return buf.getvalue()


def post_masks(client: TestClient, video_id: int, data: bytes):  # type: ignore[no-untyped-def]
    return client.post(
        f"/api/videos/{video_id}/masks", files={"file": ("masks.zip", data, "application/zip")}
    )


def test_import_masks_and_sample(
    admin_client: TestClient, synth_video: tuple[int, Path], db: Database
) -> None:
    vid, masks = synth_video
    r = post_masks(admin_client, vid, zip_dir(masks))
    assert r.status_code == 200, r.text
    objects = r.json()["objects"]
    assert [o["label"] for o in objects] == [1, 2, 3]
    assert all(o["is_moving"] for o in objects)
    assert r.json()["frames_with_masks"] == T
    with db.session() as s:
        assert s.scalar(select(func.count(ObjectFrameStat.id))) == sum(
            o["frames_present"] for o in objects
        )
    overlay = admin_client.get(f"/api/videos/{vid}/masks/0")
    assert overlay.status_code == 200 and overlay.headers["content-type"] == "image/png"
    rgba = cv2.imdecode(np.frombuffer(overlay.content, np.uint8), cv2.IMREAD_UNCHANGED)
    mask0 = cv2.imread(str(masks / "0.png"), cv2.IMREAD_UNCHANGED)
    assert rgba.shape == (H, W, 4)
    assert ((rgba[:, :, 3] > 0) == (mask0 > 0)).all()
    etag = overlay.headers["etag"]
    again = admin_client.get(f"/api/videos/{vid}/masks/0", headers={"If-None-Match": etag})
    assert again.status_code == 304
    # a re-import is a new version of the masks
    assert post_masks(admin_client, vid, zip_dir(masks)).status_code == 200
    assert admin_client.get(f"/api/videos/{vid}/masks/0").headers["etag"] != etag

    r = admin_client.post(f"/api/videos/{vid}/sampling", json={"seed": 3})
    assert r.status_code == 200, r.text
    out = r.json()
    queries = admin_client.get(f"/api/videos/{vid}/queries").json()
    assert out["created"] == len(queries) > 0
    kinds = {q["kind"] for q in queries}
    assert {"gradient", "random"} <= kinds
    background = sum(q["kind"] == "background" for q in queries)
    assert background < 0.2 * len(queries)
    for q in queries:
        assert q["origin"] == "algorithmic" and q["frame"] == 0 and not q["labelled"]
        assert (q["x"] - 0.5) % 1 == 0 and (q["y"] - 0.5) % 1 == 0
        if q["kind"] != "background":
            label = int(mask0[int(q["y"]), int(q["x"])])
            assert label == q["object_label"]
            x0, y0, x1, y1 = q["bbox"]
            assert x0 <= q["x"] < x1 and y0 <= q["y"] < y1
    # the same seed gives the same queries
    again = admin_client.post(f"/api/videos/{vid}/sampling", json={"seed": 3}).json()
    assert again["removed"] == len(queries)
    q2 = admin_client.get(f"/api/videos/{vid}/queries").json()
    assert [(q["kind"], q["x"], q["y"]) for q in q2] == [
        (q["kind"], q["x"], q["y"]) for q in queries
    ]


def test_resampling_keeps_labelled_and_manual_queries(
    admin_client: TestClient, synth_video: tuple[int, Path], db: Database
) -> None:
    vid, masks = synth_video
    assert post_masks(admin_client, vid, zip_dir(masks)).status_code == 200
    admin_client.post(f"/api/videos/{vid}/sampling", json={"seed": 1})
    queries = admin_client.get(f"/api/videos/{vid}/queries").json()
    labelled = queries[0]
    with db.session() as s:
        s.add(
            TrackRevision(
                track_id=labelled["track_id"],
                phase=1,
                num_frames=T,
                points=np.zeros((T, 3), np.float32).tobytes(),
                created_at=utcnow(),
            )
        )
    manual = admin_client.post(
        f"/api/videos/{vid}/queries", json={"frame": 2, "x": 10.5, "y": 20.5}
    ).json()
    r = admin_client.post(f"/api/videos/{vid}/sampling", json={"seed": 2}).json()
    assert r["kept_labelled"] == 1
    assert r["removed"] == len(queries) - 1
    after = {q["id"]: q for q in admin_client.get(f"/api/videos/{vid}/queries").json()}
    assert labelled["id"] in after and after[labelled["id"]]["labelled"]
    assert manual["id"] in after
    # a request that changes nothing changes nothing, not even the origin
    same = admin_client.patch(
        f"/api/queries/{labelled['id']}", json={"x": labelled["x"], "kind": labelled["kind"]}
    )
    assert same.status_code == 200 and same.json()["origin"] == "algorithmic"
    # a labelled query can be neither moved nor deleted
    r2 = admin_client.patch(f"/api/queries/{labelled['id']}", json={"x": 5.5})
    assert r2.status_code == 409 and "already has labels" in r2.json()["detail"]
    assert admin_client.delete(f"/api/queries/{labelled['id']}").status_code == 409


def test_manual_query_add_move_retype_delete(
    admin_client: TestClient, synth_video: tuple[int, Path]
) -> None:
    vid, masks = synth_video
    assert post_masks(admin_client, vid, zip_dir(masks)).status_code == 200
    mask0 = cv2.imread(str(masks / "0.png"), cv2.IMREAD_UNCHANGED)
    ys, xs = np.nonzero(mask0 == 2)
    x, y = float(xs[len(xs) // 2]) + 0.5, float(ys[len(ys) // 2]) + 0.5
    r = admin_client.post(f"/api/videos/{vid}/queries", json={"frame": 0, "x": x, "y": y})
    assert r.status_code == 201, r.text
    q = r.json()
    assert (q["kind"], q["origin"], q["object_label"]) == ("manual", "manual", 2)
    assert q["bbox"] is not None
    r = admin_client.patch(f"/api/queries/{q['id']}", json={"x": 3.25, "y": 4.75})
    assert r.status_code == 200
    assert (r.json()["x"], r.json()["y"]) == (3.25, 4.75)
    assert r.json()["object_label"] == (int(mask0[4, 3]) or None)
    r = admin_client.patch(f"/api/queries/{q['id']}", json={"kind": "gradient"})
    assert r.json()["kind"] == "gradient"
    for bad in ({"x": -1.0}, {"x": float(W)}):
        r = admin_client.patch(f"/api/queries/{q['id']}", json=bad)
        assert r.status_code == 400, bad
    # an unknown kind is a malformed request (the schema lists the kinds)
    r = admin_client.patch(f"/api/queries/{q['id']}", json={"kind": "salient"})
    assert r.status_code == 422 and "kind" in r.json()["detail"]
    assert (
        admin_client.post(
            f"/api/videos/{vid}/queries", json={"frame": T, "x": 1.0, "y": 1.0}
        ).status_code
        == 400
    )
    assert admin_client.delete(f"/api/queries/{q['id']}").status_code == 204
    assert admin_client.get(f"/api/videos/{vid}/queries").json() == []


def _write_png(folder: Path, name: str, mask: np.ndarray) -> None:
    cv2.imwrite(str(folder / name), mask)


@pytest.mark.parametrize(
    ("case", "message"),
    [
        ("wrong size", "size"),
        ("extra frame", "frame"),
        ("unreadable", "00003.png"),
    ],
)
def test_bad_masks_store_nothing(
    admin_client: TestClient,
    synth_video: tuple[int, Path],
    db: Database,
    store: MediaStore,
    tmp_path: Path,
    case: str,
    message: str,
) -> None:
    vid, masks = synth_video
    bad = tmp_path / "bad"
    bad.mkdir()
    for p in masks.iterdir():
        (bad / f"{int(p.stem):05d}.png").write_bytes(p.read_bytes())
    if case == "wrong size":
        _write_png(bad, "00002.png", np.zeros((H, W + 1), np.uint8))
    elif case == "extra frame":
        _write_png(bad, f"{T + 5:05d}.png", np.zeros((H, W), np.uint8))
    else:
        (bad / "00003.png").write_bytes(b"not a png")
    r = post_masks(admin_client, vid, zip_dir(bad))
    assert r.status_code == 400, r.text
    assert r.json()["error"] == "invalid_masks"
    assert message in r.json()["detail"]
    with db.session() as s:
        assert s.scalar(select(func.count(VideoObject.id))) == 0
        video = media_service.get_video(s, vid)
        assert video.masks_imported_at is None
        assert not store.mask_dir(video.storage_key).exists()
        left = sorted(p.name for p in store.video_dir(video.storage_key).iterdir())
        assert left == ["frames", "thumb.jpg"]


def test_sampling_without_masks_is_refused_then_boxes_work(
    admin_client: TestClient, synth_video: tuple[int, Path]
) -> None:
    vid, _ = synth_video
    r = admin_client.post(f"/api/videos/{vid}/sampling", json={})
    assert r.status_code == 400 and r.json()["error"] == "no_masks"
    r = admin_client.post(
        f"/api/videos/{vid}/sampling/boxes",
        json={
            "n": 10,
            "frame_boxes": [
                {"frame": 0, "foreground": [[10, 10, 60, 60]]},
                {"frame": 5, "foreground": [[10, 10, 60, 60]]},
            ],
            "foreground_share": 0.7,
            "seed": 4,
            "query_frames": [0, 5],
        },
    )
    assert r.status_code == 200, r.text
    queries = admin_client.get(f"/api/videos/{vid}/queries").json()
    assert len(queries) == 20
    fg = [q for q in queries if q["kind"] == "random"]
    assert len(fg) == 14
    assert all(10 <= q["x"] < 60 and 10 <= q["y"] < 60 for q in fg)
    assert all(
        not (10 <= q["x"] < 60 and 10 <= q["y"] < 60) for q in queries if q["kind"] == "background"
    )


def test_cli_import_masks_and_sample_json(
    synth_video: tuple[int, Path], settings: Settings, monkeypatch: pytest.MonkeyPatch
) -> None:
    from tracklabel.settings import get_settings

    vid, masks = synth_video
    monkeypatch.setenv("TRACKLABEL_DATABASE_URL", settings.database_url)
    monkeypatch.setenv("TRACKLABEL_VAR_DIR", str(settings.var_dir))
    get_settings.cache_clear()
    try:
        runner = CliRunner()
        r = runner.invoke(cli.app, ["import-masks", str(vid), str(masks)])
        assert r.exit_code == 0, r.output
        assert "object 1: moving" in r.stdout
        r = runner.invoke(
            cli.app,
            [
                "sample-queries",
                str(vid),
                "--seed",
                "5",
                "--json",
                "--fraction",
                "0.5",
                "--cap",
                "3",
            ],
        )
        assert r.exit_code == 0, r.output
        rows = json.loads(r.stdout)
        assert rows and set(rows[0]) == {"kind", "object_id", "frame", "x", "y"}
        assert {row["frame"] for row in rows} == {0, T // 2}
        per = {}
        for row in rows:
            if row["kind"] in ("gradient", "random"):
                key = (row["frame"], row["object_id"], row["kind"])
                per[key] = per.get(key, 0) + 1
        assert max(per.values()) <= 3
        r = runner.invoke(cli.app, ["import-masks", str(vid), str(masks / "0.png")])
        assert r.exit_code == 1 and "not a folder" in r.stderr
    finally:
        get_settings.cache_clear()
