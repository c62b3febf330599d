"""Issue 9 item 2: request bodies are limited per route, as they stream in, before parsing."""

from __future__ import annotations

import io
import zipfile
from collections.abc import Iterator

from fastapi.testclient import TestClient

from tracklabel.settings import Settings

JSON_LIMIT = 1024 * 1024  # the default Settings.max_json_bytes


def _chunks(total: int, size: int = 64 * 1024) -> Iterator[bytes]:
    yield b'{"name": "'
    sent = 0
    while sent < total:
        yield b"a" * size
        sent += size
    yield b'"}'


def test_a_declared_json_body_over_the_limit_is_refused_unread(client: TestClient) -> None:
    assert Settings().max_json_bytes == JSON_LIMIT
    body = b'{"username": "' + b"a" * (JSON_LIMIT + 10) + b'", "password": "x"}'
    r = client.post("/api/auth/login", content=body, headers={"content-type": "application/json"})
    assert r.status_code == 413
    assert r.json()["error"] == "payload_too_large"
    assert f"{JSON_LIMIT:,} bytes" in r.json()["detail"]


def test_a_streamed_json_body_is_cut_off_at_the_limit(admin_client: TestClient) -> None:
    r = admin_client.post(
        "/api/datasets",
        content=_chunks(8 * JSON_LIMIT),
        headers={"content-type": "application/json"},
    )
    assert r.status_code == 413 and r.json()["error"] == "payload_too_large"
    assert admin_client.get("/api/datasets").json() == []


def test_a_body_just_under_the_limit_is_parsed(admin_client: TestClient) -> None:
    r = admin_client.post(
        "/api/datasets", json={"name": "n" * 200, "pad": "x" * (JSON_LIMIT - 400)}
    )
    assert r.status_code == 422  # parsed and validated (the name is too long), not refused


def _zip_of(size: int) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as z:
        z.writestr("notes.bin", b"\0" * size)
    return buf.getvalue()


def test_uploads_get_the_upload_limit_not_the_json_one(
    admin_client: TestClient, settings: Settings
) -> None:
    ds = admin_client.post("/api/datasets", json={"name": "d"}).json()
    big = _zip_of(3 * JSON_LIMIT)  # over the JSON limit, under the test upload limit (8 MB)
    assert len(big) < settings.max_upload_bytes
    r = admin_client.post(f"/api/datasets/{ds['id']}/videos", files={"file": ("f.zip", big)})
    assert r.status_code != 413 and 400 <= r.status_code < 500, r.text  # read, then refused
    too_big = _zip_of(settings.max_upload_bytes + 1024)
    r = admin_client.post(f"/api/datasets/{ds['id']}/videos", files={"file": ("f.zip", too_big)})
    assert r.status_code == 413 and r.json()["error"] == "payload_too_large"
    assert admin_client.get(f"/api/datasets/{ds['id']}/videos").json() == []
