"""The admin's gold import through HTTP: uploads of every form, refusals, and who may call it."""

from __future__ import annotations

import io
import os
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from tests.conftest import REFINER_PASSWORD, login
from tracklabel.synth import SynthVideo, generate, write_synthetic


@pytest.fixture(scope="module")
def clip() -> SynthVideo:
    return generate(8, 8, 96, 64, num_objects=1, points_per_object=5, background_points=3)


def _npz(v: SynthVideo) -> bytes:
    buf = io.BytesIO()
    np.savez(
        buf,
        video=v.frames,
        target_points=v.target_points,
        occluded=v.occluded,
        query_points=v.query_points,
    )
    return buf.getvalue()


def _zip_folder(root: Path) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for p in sorted(root.rglob("*")):
            if p.is_file():
                z.write(p, f"{root.name}/{p.relative_to(root)}")
    return buf.getvalue()


def _upload(c: TestClient, name: str, data: bytes, **fields: str) -> Any:
    return c.post("/api/gold/import", files={"file": (name, data)}, data=fields)


def test_admin_uploads_an_npz_and_a_zipped_synth_folder(
    admin_client: TestClient, clip: SynthVideo, tmp_path: Path
) -> None:
    r = _upload(admin_client, "movi-3.npz", _npz(clip), dataset="kubric", size="120x80")
    assert r.status_code == 201, r.text
    body = r.json()
    [video] = body["videos"]
    assert (video["name"], video["width"], video["height"]) == ("movi-3", 120, 80)
    assert video["tracks"] >= 1 and body["dataset_name"] == "kubric"

    paths = write_synthetic(clip, tmp_path / "synth-a", name="synth-a")
    r = _upload(admin_client, "synth-a.zip", _zip_folder(paths.root), dataset="kubric")
    assert r.status_code == 201, r.text
    listed = admin_client.get("/api/gold/videos").json()
    assert [(v["name"], v["source_format"]) for v in listed] == [
        ("movi-3", "kubric-npz"),
        ("synth-a", "synth"),
    ]
    assert listed[1]["tracks"] == clip.target_points.shape[0]


class _Exploit:
    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[Any, tuple[str]]:
        return (os.system, (f"touch {self.marker}",))


def test_bad_uploads_are_refused_and_store_nothing(
    admin_client: TestClient, clip: SynthVideo, tmp_path: Path
) -> None:
    marker = tmp_path / "pwned"
    evil = pickle.dumps({"video": clip.frames, "x": _Exploit(marker)})
    r = _upload(admin_client, "evil.pkl", evil, dataset="g")
    assert r.status_code == 400 and "only numpy arrays" in r.json()["detail"]
    assert not marker.exists()
    r = _upload(admin_client, "x.mp4", b"....", dataset="g")
    assert r.status_code == 415
    r = _upload(admin_client, "a.npz", _npz(clip))
    assert r.status_code == 400 and r.json()["error"] == "no_dataset"
    r = _upload(admin_client, "a.npz", _npz(clip), dataset="g", size="huge")
    assert r.status_code == 400 and "854x480" in r.json()["detail"]
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("../escape/meta.json", "{}")
    r = _upload(admin_client, "t.zip", buf.getvalue(), dataset="g")
    assert r.status_code == 400 and "not allowed" in r.json()["detail"]
    assert not (tmp_path.parent / "escape").exists()
    assert admin_client.get("/api/gold/videos").json() == []
    assert [d["name"] for d in admin_client.get("/api/datasets").json()] == []


def test_only_admins_see_or_import_gold(
    client: TestClient, admin: int, refiner: int, clip: SynthVideo
) -> None:
    assert client.get("/api/gold/videos").status_code == 401
    login(client, "refiner", REFINER_PASSWORD)
    assert client.get("/api/gold/videos").status_code == 403
    assert _upload(client, "a.npz", _npz(clip), dataset="g").status_code == 403
