"""The built single-page app: files, client routes, caching and gzip."""

from __future__ import annotations

import gzip
import os
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from tracklabel.api.app import create_app
from tracklabel.api.frontend import GzipCache, accepts_gzip
from tracklabel.db import Database
from tracklabel.settings import Settings

BUNDLE = ("export function f(){return 'tracklabel';}\n" * 400).encode()


@pytest.fixture
def dist(tmp_path: Path) -> Path:
    d = tmp_path / "dist"
    (d / "assets").mkdir(parents=True)
    (d / "index.html").write_text("<!doctype html><title>Tracklabel</title>" + " " * 2000)
    (d / "assets" / "index-abc123.js").write_bytes(BUNDLE)
    (d / "assets" / "tiny-1.css").write_text("a{}")
    (d / "assets" / "logo-1.png").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(4000))
    (tmp_path / "secret.txt").write_text("not for the web")
    return d


@pytest.fixture
def web(settings: Settings, db: Database, dist: Path) -> TestClient:
    return TestClient(create_app(settings.model_copy(update={"frontend_dist": dist}), db=db))


def get(web: TestClient, path: str, encoding: str) -> tuple[int, dict[str, str], bytes]:
    # The raw bytes as sent: httpx would otherwise decode gzip itself.
    with web.stream("GET", path, headers={"Accept-Encoding": encoding}) as r:
        return r.status_code, dict(r.headers), b"".join(r.iter_raw())


def test_the_bundle_goes_out_gzipped_to_browsers_that_accept_it(web: TestClient) -> None:
    status, headers, body = get(web, "/assets/index-abc123.js", "gzip, deflate, br")
    assert status == 200
    assert headers["content-encoding"] == "gzip"
    assert headers["vary"] == "Accept-Encoding"
    assert headers["cache-control"] == "public, max-age=31536000, immutable"
    assert headers["content-type"].startswith("text/javascript")
    assert gzip.decompress(body) == BUNDLE
    assert len(body) < len(BUNDLE) / 3
    # The same bytes again, from the cache.
    assert get(web, "/assets/index-abc123.js", "gzip")[2] == body


@pytest.mark.parametrize("encoding", ["identity", "br", "gzip;q=0", ""])
def test_plain_when_gzip_is_not_accepted(web: TestClient, encoding: str) -> None:
    status, headers, body = get(web, "/assets/index-abc123.js", encoding)
    assert status == 200 and "content-encoding" not in headers
    assert headers["vary"] == "Accept-Encoding"
    assert body == BUNDLE


def test_images_and_tiny_files_are_sent_as_they_are(web: TestClient, dist: Path) -> None:
    status, headers, body = get(web, "/assets/logo-1.png", "gzip")
    assert status == 200 and "content-encoding" not in headers
    assert body == (dist / "assets" / "logo-1.png").read_bytes()
    status, headers, body = get(web, "/assets/tiny-1.css", "gzip")
    assert "content-encoding" not in headers and body == b"a{}"


def test_client_routes_get_index_html_and_api_paths_do_not(web: TestClient) -> None:
    for path in ("/", "/work/12", "/datasets/3/stats"):
        status, headers, body = get(web, path, "gzip")
        assert status == 200, path
        assert headers["cache-control"] == "no-cache"
        assert gzip.decompress(body).startswith(b"<!doctype html>")
    r = web.get("/api/nothing-here")
    assert r.status_code == 404 and r.json()["error"] == "not_found"


def test_paths_outside_the_build_are_never_served(web: TestClient) -> None:
    for path in ("/../secret.txt", "/assets/../../secret.txt", "/%2e%2e/secret.txt"):
        status, _headers, body = get(web, path, "identity")
        assert b"not for the web" not in body, path
        assert status in (200, 404), path


def test_a_missing_build_says_how_to_make_it(client: TestClient) -> None:
    r = client.get("/")
    assert r.status_code == 503 and r.json()["error"] == "frontend_not_built"


def test_accept_encoding_parsing() -> None:
    assert accepts_gzip("gzip")
    assert accepts_gzip("deflate, GZIP;q=0.5")
    assert accepts_gzip("*")
    assert not accepts_gzip("gzip;q=0")
    assert not accepts_gzip("gzip;q=0.0, br")
    assert not accepts_gzip("br, deflate")
    assert not accepts_gzip("")
    assert not accepts_gzip("gzip;q=nonsense")


def test_the_cache_notices_a_changed_file_and_keeps_to_its_limit(tmp_path: Path) -> None:
    cache = GzipCache(limit=3000)
    files = []
    for i in range(4):
        p = tmp_path / f"{i}.js"
        p.write_bytes(os.urandom(1200))  # incompressible: about 1.2 kB each compressed
        files.append(p)
        cache.get(p)
    assert cache._bytes <= 3000 and len(cache._items) == 2
    files[3].write_bytes(b"x" * 5000)
    assert gzip.decompress(cache.get(files[3])) == b"x" * 5000
