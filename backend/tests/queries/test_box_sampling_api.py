"""Box sampling on a video whose objects move: each query frame is sampled with its own boxes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient

from tests import factories
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore

T, W, H = 40, 256, 192
OBJECT = 2  # in this synthetic video it crosses the frame: left at frame 0, top right at 39
FRAMES = [0, 20, 39]


def _bbox(mask: np.ndarray) -> list[float]:
    ys, xs = np.nonzero(mask)
    return [float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1)]


def _coverage(mask: np.ndarray, box: list[float]) -> float:
    x0, y0, x1, y1 = map(int, box)
    return float(mask[y0:y1, x0:x1].mean())


def _setup(db: Database, store: MediaStore, tmp_path: Path) -> tuple[int, np.ndarray]:
    vid, video, _paths = factories.synth_video(
        db, store, tmp_path, frames=T, width=W, height=H, seed=7
    )
    return vid, video.masks == OBJECT


def test_each_query_frame_uses_its_own_boxes(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    vid, on_object = _setup(db, store, tmp_path)
    boxes = {t: _bbox(on_object[t]) for t in FRAMES}
    # The object really moves: frame 0's box holds none of it at frame 39 (the boxes of frame 0
    # used for every frame put the "foreground" points on empty background there).
    assert _coverage(on_object[39], boxes[0]) == 0
    r = admin_client.post(
        f"/api/videos/{vid}/sampling/boxes",
        json={
            "n": 40,
            "foreground_share": 0.75,
            "seed": 5,
            "query_frames": FRAMES,
            "frame_boxes": [{"frame": t, "foreground": [boxes[t]]} for t in FRAMES],
        },
    )
    assert r.status_code == 200, r.text
    assert r.json()["report"]["query_frames"] == FRAMES
    queries = admin_client.get(f"/api/videos/{vid}/queries").json()
    for t in FRAMES:
        fg = [q for q in queries if q["frame"] == t and q["kind"] == "random"]
        bg = [q for q in queries if q["frame"] == t and q["kind"] == "background"]
        assert (len(fg), len(bg)) == (30, 10)
        x0, y0, x1, y1 = boxes[t]
        assert all(x0 <= q["x"] < x1 and y0 <= q["y"] < y1 for q in fg)
        assert all(q["bbox"] == boxes[t] for q in fg)
        # On the object itself about as often as its visible part fills its box at frame t.
        hits = [bool(on_object[t][int(q["y"]), int(q["x"])]) for q in fg]
        coverage = _coverage(on_object[t], boxes[t])
        assert coverage > 0.4 and sum(hits) >= 0.5 * coverage * len(fg), (t, sum(hits), coverage)
        assert not any(x0 <= q["x"] < x1 and y0 <= q["y"] < y1 for q in bg)


def test_a_query_frame_without_its_own_boxes_is_refused(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    vid, on_object = _setup(db, store, tmp_path)
    box0 = _bbox(on_object[0])
    url = f"/api/videos/{vid}/sampling/boxes"
    base = {"n": 10, "foreground_share": 0.8, "seed": 1, "query_frames": FRAMES}
    r = admin_client.post(url, json={**base, "frame_boxes": [{"frame": 0, "foreground": [box0]}]})
    assert r.status_code == 400, r.text
    assert r.json()["error"] == "frames_need_boxes"
    assert "query frame(s) 20, 39 have no foreground boxes of their own" in r.json()["detail"]
    # Background boxes alone do not place foreground points either.
    only_bg = [
        {"frame": 0, "foreground": [box0]},
        {"frame": 20, "background": [[0, 0, 50, 50]]},
        {"frame": 39, "foreground": [box0]},
    ]
    r = admin_client.post(url, json={**base, "frame_boxes": only_bg})
    assert r.status_code == 400 and "query frame(s) 20 have" in r.json()["detail"]
    # Boxes on a frame that is not sampled are a mistake, not silently dropped.
    stray = [{"frame": t, "foreground": [box0]} for t in [*FRAMES, 7]]
    r = admin_client.post(url, json={**base, "frame_boxes": stray})
    assert r.status_code == 400 and r.json()["error"] == "boxes_off_query_frames"
    assert "frame(s) 7" in r.json()["detail"]
    twice = [{"frame": 0, "foreground": [box0]}, {"frame": 0, "foreground": [box0]}]
    r = admin_client.post(url, json={**base, "query_frames": [0], "frame_boxes": twice})
    assert r.status_code == 400 and "listed twice" in r.json()["detail"]
    # The old request shape (one list of boxes for all frames) is not silently accepted.
    r = admin_client.post(url, json={**base, "foreground_boxes": [box0]})
    assert r.status_code == 422
    assert admin_client.get(f"/api/videos/{vid}/queries").json() == []


def test_no_boxes_at_all_and_no_foreground_samples_anywhere(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    vid, _ = _setup(db, store, tmp_path)
    r = admin_client.post(
        f"/api/videos/{vid}/sampling/boxes",
        json={"n": 6, "foreground_share": 0, "query_frames": [0, 39]},
    )
    assert r.status_code == 200, r.text
    queries = admin_client.get(f"/api/videos/{vid}/queries").json()
    assert sorted(q["frame"] for q in queries) == [0] * 6 + [39] * 6
    assert {q["kind"] for q in queries} == {"background"}
