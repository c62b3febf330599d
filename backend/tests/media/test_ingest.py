"""Ingest through the API and the CLI: every failure leaves no row and no file behind."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import cv2
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import func, select
from typer.testing import CliRunner

from tests import dbutil
from tests.videos import (
    claim_frames_in_avi_header,
    frame_image,
    truncate,
    write_frame_folder,
    write_video,
)
from tracklabel import cli
from tracklabel.db import Database
from tracklabel.errors import Conflict
from tracklabel.media import service, staging
from tracklabel.media.models import Dataset, Video
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings


def files_under(root: Path) -> list[Path]:
    return [p for p in root.rglob("*") if p.is_file()] if root.exists() else []


def video_count(db: Database) -> int:
    with db.session() as s:
        return int(s.scalar(select(func.count(Video.id))) or 0)


def make_dataset(client: TestClient, name: str = "ds") -> int:
    r = client.post("/api/datasets", json={"name": name})
    assert r.status_code == 201, r.text
    return int(r.json()["id"])


def upload(
    client: TestClient, dataset_id: int, path: Path, filename: str | None = None, **fields: str
):  # type: ignore[no-untyped-def]
    with path.open("rb") as f:
        return client.post(
            f"/api/datasets/{dataset_id}/videos",
            files={"file": (filename or path.name, f, "application/octet-stream")},
            data=fields,
        )


# ---- API ---------------------------------------------------------------------------------


def test_upload_video_file(admin_client: TestClient, tmp_path: Path, settings: Settings) -> None:
    ds = make_dataset(admin_client)
    r = upload(admin_client, ds, write_video(tmp_path / "walk.avi", 9, 160, 120))
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["warnings"] == []
    v = body["video"]
    assert (v["name"], v["num_frames"], v["width"], v["height"]) == ("walk", 9, 160, 120)
    assert v["fps"] == pytest.approx(10)
    assert len(v["sha256"]) == 64
    listed = admin_client.get(f"/api/datasets/{ds}/videos").json()
    assert [x["id"] for x in listed] == [v["id"]]
    frames = [p for p in files_under(settings.media_root) if p.parent.name == "frames"]
    assert len(frames) == 9
    # the upload's temporary copy is gone
    assert files_under(settings.media_root / "uploads") == []


def test_upload_lying_header_reports_both_counts(admin_client: TestClient, tmp_path: Path) -> None:
    ds = make_dataset(admin_client)
    src = write_video(tmp_path / "liar.avi", 10, 160, 120)
    claim_frames_in_avi_header(src, 25)
    r = upload(admin_client, ds, src)
    assert r.status_code == 201, r.text
    assert r.json()["video"]["num_frames"] == 10
    assert "claims 25 frames but 10 decode" in r.json()["warnings"][0]


def test_upload_zip_of_frames(admin_client: TestClient, tmp_path: Path) -> None:
    ds = make_dataset(admin_client)
    folder = write_frame_folder(tmp_path / "f", 4)
    archive = tmp_path / "seq.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for p in folder.iterdir():
            z.write(p, p.name)
    r = upload(admin_client, ds, archive, name="sequence", fps="25")
    assert r.status_code == 201, r.text
    v = r.json()["video"]
    assert (v["name"], v["num_frames"], v["source_kind"], v["fps"]) == ("sequence", 4, "frames", 25)


def _bad_inputs(tmp_path: Path) -> list[tuple[str, Path, str, int, str]]:
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    fake = tmp_path / "fake.mp4"
    fake.write_text("not a video at all")
    empty = tmp_path / "empty.avi"
    empty.write_bytes(b"")
    folder = write_frame_folder(tmp_path / "mixed", 3, 96, 64)
    cv2.imwrite(str(folder / "00003.png"), frame_image(3, 64, 64))
    mixed = tmp_path / "mixed.zip"
    with zipfile.ZipFile(mixed, "w") as z:
        for p in sorted(folder.iterdir()):
            z.write(p, p.name)
    nothing = tmp_path / "nothing.zip"
    with zipfile.ZipFile(nothing, "w") as z:
        z.writestr("readme.md", "no frames here")
    big = write_video(tmp_path / "big.avi", 60, 320, 240)
    return [
        ("text file", text, "notes.txt", 415, "not a video or a frame archive"),
        ("not a video", fake, "fake.mp4", 400, "not a video OpenCV can decode"),
        ("empty file", empty, "empty.avi", 400, "empty"),
        ("mixed sizes", mixed, "mixed.zip", 400, "all frames of a video must have the same size"),
        ("no frames", nothing, "nothing.zip", 400, "has no frames"),
        ("over the limit", big, "big.avi", 413, "over the limit"),
    ]


def test_upload_failures_store_nothing(
    admin_client: TestClient, tmp_path: Path, db: Database, settings: Settings
) -> None:
    ds = make_dataset(admin_client)
    settings.max_upload_bytes = 100_000
    cases = _bad_inputs(tmp_path)
    assert cases[-1][1].stat().st_size > settings.max_upload_bytes
    for label, path, filename, status, message in cases:
        r = upload(admin_client, ds, path, filename)
        assert r.status_code == status, (label, r.text)
        body = r.json()
        assert set(body) == {"error", "detail"}, label
        assert message in body["detail"], (label, body)
        assert video_count(db) == 0, label
        assert files_under(settings.media_root) == [], (label, files_under(settings.media_root))


def test_upload_limit_refuses_a_declared_oversized_body_early(
    admin_client: TestClient, settings: Settings
) -> None:
    ds = make_dataset(admin_client)
    settings.max_upload_bytes = 1000
    r = admin_client.post(
        f"/api/datasets/{ds}/videos",
        content=b"x" * 200_000,
        headers={"Content-Type": "multipart/form-data; boundary=zzz"},
    )
    assert r.status_code == 413
    assert r.json()["error"] == "payload_too_large"


def test_upload_needs_admin(client: TestClient, refiner: int, tmp_path: Path, db: Database) -> None:
    from tests.conftest import REFINER_PASSWORD, login

    with db.session() as s:
        dataset = Dataset(name="ds")
        s.add(dataset)
        s.flush()
        ds = dataset.id
    login(client, "refiner", REFINER_PASSWORD)
    r = upload(client, ds, write_video(tmp_path / "a.avi", 3))
    assert r.status_code == 403
    assert video_count(db) == 0


def test_duplicate_name_is_a_conflict(
    admin_client: TestClient, tmp_path: Path, settings: Settings
) -> None:
    ds = make_dataset(admin_client)
    src = write_video(tmp_path / "a.avi", 3)
    assert upload(admin_client, ds, src).status_code == 201
    before = files_under(settings.media_root)
    r = upload(admin_client, ds, src)
    assert r.status_code == 409
    assert "already has a video named 'a'" in r.json()["detail"]
    assert files_under(settings.media_root) == before


def test_unknown_dataset(admin_client: TestClient, tmp_path: Path) -> None:
    r = upload(admin_client, 999, write_video(tmp_path / "a.avi", 3))
    assert r.status_code == 404
    assert r.json() == {"error": "not_found", "detail": "dataset 999 does not exist"}


def test_a_failed_commit_removes_published_frames(
    db: Database,
    settings: Settings,
    store,
    tmp_path: Path,  # type: ignore[no-untyped-def]
) -> None:
    from tracklabel.media import service

    src = write_video(tmp_path / "a.avi", 4)
    options = service.IngestOptions(90, 10**9)
    with pytest.raises(RuntimeError), db.session() as s:
        ds = service.create_dataset(s, "ds")
        service.ingest(s, store, ds, src, options)
        assert len(files_under(settings.media_root)) > 0
        raise RuntimeError("the request failed after the ingest")
    assert files_under(settings.media_root) == []
    assert video_count(db) == 0


# ---- CLI ---------------------------------------------------------------------------------


@pytest.fixture
def cli_env(settings: Settings, monkeypatch: pytest.MonkeyPatch, db: Database) -> Settings:
    from tracklabel.settings import get_settings

    monkeypatch.setenv("TRACKLABEL_DATABASE_URL", settings.database_url)
    monkeypatch.setenv("TRACKLABEL_VAR_DIR", str(settings.var_dir))
    monkeypatch.setenv("TRACKLABEL_MAX_UPLOAD_BYTES", "100000")
    get_settings.cache_clear()
    yield Settings()
    get_settings.cache_clear()


def test_cli_ingest_json_lines(cli_env: Settings, tmp_path: Path, db: Database) -> None:
    a = write_video(tmp_path / "a.avi", 5, 160, 120)
    liar = write_video(tmp_path / "liar.avi", 6, 160, 120)
    claim_frames_in_avi_header(liar, 20)
    folder = write_frame_folder(tmp_path / "seq", 3, 96, 64)
    result = CliRunner().invoke(
        cli.app, ["ingest", str(a), str(liar), str(folder), "--dataset", "cli", "--json"]
    )
    assert result.exit_code == 0, result.output
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert [(r["name"], r["num_frames"], r["width"], r["height"]) for r in rows] == [
        ("a", 5, 160, 120),
        ("liar", 6, 160, 120),
        ("seq", 3, 96, 64),
    ]
    assert set(rows[0]) == {"id", "name", "num_frames", "width", "height", "fps"}
    assert "claims 20 frames but 6 decode" in result.stderr
    assert video_count(db) == 3


def test_cli_truncated_file_warns(cli_env: Settings, tmp_path: Path) -> None:
    src = write_video(tmp_path / "cut.avi", 40, 160, 120)
    truncate(src, 0.6)
    result = CliRunner().invoke(cli.app, ["ingest", str(src), "--dataset", "cli", "--json"])
    assert result.exit_code == 0, result.output
    n = json.loads(result.stdout)["num_frames"]
    assert 0 < n < 40
    assert f"the header claims 40 frames but {n} decode" in result.stderr


def test_cli_warns_once_in_a_real_process(cli_env: Settings, tmp_path: Path) -> None:
    # In its own process, as a user runs it: no logging is set up there, so a library warning
    # would also be printed bare by Python's last-resort handler next to the CLI's own line,
    # and FFmpeg would add its own lines about the damaged file.
    src = write_video(tmp_path / "cut.avi", 40, 160, 120)
    truncate(src, 0.6)
    exe = Path(sys.executable).parent / "tracklabel"
    # As a user's shell has it (importing tracklabel here has set the FFmpeg level).
    env = {k: v for k, v in os.environ.items() if k != "OPENCV_FFMPEG_LOGLEVEL"}
    done = subprocess.run(
        [str(exe), "ingest", str(src), "--dataset", "real-process"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    output = done.stdout + done.stderr
    assert output.count("the header claims 40 frames but") == 1, output
    assert "[mjpeg @" not in output, output  # FFmpeg's own stderr lines
    assert "warning: cut.avi: the header claims 40 frames" in done.stderr


def test_cli_failures_exit_non_zero_and_store_nothing(
    cli_env: Settings, tmp_path: Path, db: Database
) -> None:
    cases = [(p, msg) for _, p, _, _, msg in _bad_inputs(tmp_path)]
    # the CLI has no upload step: the text file is simply not a video, and size is measured
    cases[0] = (cases[0][0], "not a video OpenCV can decode")
    cases[2] = (cases[2][0], "not a video OpenCV can decode")
    cases[-1] = (cases[-1][0], "over the upload limit")
    cases.append((tmp_path / "missing.mp4", "no such file or folder"))
    for path, message in cases:
        result = CliRunner().invoke(cli.app, ["ingest", str(path), "--dataset", "cli"])
        assert result.exit_code == 1, (path, result.output)
        lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("error:"), result.stderr
        assert message in " ".join(result.stderr.split()), (path, result.stderr)
        assert video_count(db) == 0
        assert files_under(cli_env.media_root) == [], path


def test_cli_refuses_an_unmigrated_database(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from tracklabel.settings import get_settings

    monkeypatch.setenv("TRACKLABEL_DATABASE_URL", f"sqlite:///{tmp_path / 'new.sqlite3'}")
    get_settings.cache_clear()
    try:
        src = write_video(tmp_path / "a.avi", 3)
        result = CliRunner().invoke(cli.app, ["ingest", str(src), "--dataset", "x"])
        assert result.exit_code == 1
        assert "tracklabel db upgrade" in result.stderr
    finally:
        get_settings.cache_clear()


def _ingest_staged(
    db: Database, store: MediaStore, dataset: str, jobs: list[staging.StageJob]
) -> list[service.IngestResult]:
    """What `tracklabel ingest` does: decode in the queue, check names, then write."""
    options = service.IngestOptions(90, 10**9)
    results = []
    with staging.StagingQueue(store, options, jobs) as queue:
        for index, job in enumerate(queue.jobs):
            with db.session() as s:
                name = job.name or service.default_video_name(job.source.name)
                service.check_ingest_target(s, dataset, name)
            frames = queue.take(index)
            with db.session() as s:
                results.append(service.add_into_named(s, store, dataset, frames))
    return results


def test_ingest_into_a_new_dataset_writes_only_after_decoding(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    # The CLI's path: the dataset is created, and the video row added, once the frames are
    # decoded, so on SQLite another writer never waits for the decoding.
    path = dbutil.sqlite_file_or_skip(db.url)
    src = write_video(tmp_path / "a.avi", 12, 160, 120)
    checked: list[int] = []

    def progress(done: int, total: int | None) -> None:
        dbutil.assert_writable_now(path)
        checked.append(done)

    [result] = _ingest_staged(db, store, "new-one", [staging.StageJob(src, progress=progress)])
    assert result.video.num_frames == 12
    assert checked and checked[-1] == 12
    with db.session() as s:
        assert s.scalar(select(func.count()).select_from(Dataset)) == 1
    # Into the existing dataset now; the same name again is a conflict, and its frames go.
    _ingest_staged(db, store, "new-one", [staging.StageJob(src, name="second")])
    with pytest.raises(Conflict):
        _ingest_staged(db, store, "new-one", [staging.StageJob(src, name="second")])
    assert video_count(db) == 2
    assert not any((store.root / "staging").iterdir())
    assert len(list((store.root / "videos").iterdir())) == 2


def test_a_failing_command_stops_the_decoding_and_leaves_no_staged_frames(
    db: Database, store: MediaStore, tmp_path: Path
) -> None:
    """Three paths, the second a name already taken: the first is ingested, the second's
    frames are removed, the third's decoding is stopped (or its frames removed)."""
    a = write_video(tmp_path / "a.avi", 6, 96, 64)
    long = write_video(tmp_path / "long.avi", 400, 96, 64)
    _ingest_staged(db, store, "ds", [staging.StageJob(a, name="taken")])
    seen: list[int] = []
    jobs = [
        staging.StageJob(a),
        staging.StageJob(a, name="taken"),
        staging.StageJob(long, progress=lambda done, total: seen.append(done)),
    ]
    with pytest.raises(Conflict, match="already has a video named 'taken'"):
        _ingest_staged(db, store, "ds", jobs)
    with db.session() as s:
        names = sorted(v.name for v in s.scalars(select(Video)))
    assert names == ["a", "taken"]
    assert not any((store.root / "staging").iterdir())
    assert len(list((store.root / "videos").iterdir())) == 2
    assert len(seen) < 400  # the third video was not decoded to its end


def test_cli_ingest_starts_decoding_before_it_imports_the_database_layer(
    cli_env: Settings, tmp_path: Path
) -> None:
    """The import of SQLAlchemy and the models (a third of a second or more) overlaps the
    decoding: when SQLAlchemy is first imported, the decoding thread is already running."""
    src = write_video(tmp_path / "a.avi", 30, 160, 120)
    probe = f"""
import json, sys, threading
seen = {{}}
class Watch:
    def find_spec(self, name, path=None, target=None):
        if name == "sqlalchemy" and "threads" not in seen:
            seen["threads"] = [t.name for t in threading.enumerate()]
        return None
sys.meta_path.insert(0, Watch())
from tracklabel.cli import app
try:
    app(["ingest", {str(src)!r}, "--dataset", "overlap", "--json"], prog_name="tracklabel")
except SystemExit as exc:
    seen["exit"] = exc.code
print(json.dumps(seen))
"""
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=False
    )
    lines = done.stdout.splitlines()
    assert json.loads(lines[0])["num_frames"] == 30, done.stderr
    seen = json.loads(lines[-1])
    assert seen["exit"] in (0, None), done.stderr
    assert any(n.startswith(staging.StagingQueue.THREAD_NAME) for n in seen["threads"]), seen


def test_cli_failures_leave_nothing_staged(cli_env: Settings, tmp_path: Path, db: Database) -> None:
    src = write_video(tmp_path / "a.avi", 8, 96, 64)
    bad = tmp_path / "bad.avi"
    bad.write_bytes(b"not a video at all")
    runner = CliRunner()
    assert runner.invoke(cli.app, ["ingest", str(src), "--dataset", "ds"]).exit_code == 0
    again = runner.invoke(cli.app, ["ingest", str(src), str(src), "--dataset", "ds"])
    assert again.exit_code == 1
    assert "already has a video named 'a'" in again.stderr
    broken = runner.invoke(cli.app, ["ingest", str(bad), str(src), "--dataset", "other"])
    assert broken.exit_code == 1
    assert "bad.avi is not a video OpenCV can decode" in " ".join(broken.stderr.split())
    staged = cli_env.media_root / "staging"
    assert list(staged.iterdir()) == []
    assert video_count(db) == 1
