"""The import part of the bad-input catalogue, end to end through the commands an admin runs
(`tracklabel import-itto`, `import-tapvid`, `ingest`): one test per case. Each must exit 1 with
one line "error: ..." naming the problem (no traceback), store no row and leave no file (media
directory and temporary folders). The HTTP cases are in tests/media/test_bad_inputs.py."""

from __future__ import annotations

import io
import os
import pickle
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from sqlalchemy import func, select
from typer.testing import CliRunner

from tests.export.test_import import write_tree
from tests.export.test_tapvid_import import Call, entry, write_pickle
from tests.media.bombs import png_declaring
from tests.videos import write_frame_folder
from tracklabel import cli
from tracklabel.db import Database
from tracklabel.media.models import Dataset, Video
from tracklabel.settings import Settings
from tracklabel.tracks.models import Track


def npy_declaring(shape: tuple[int, ...], descr: str = "<f4", payload: bytes = bytes(96)) -> bytes:
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": descr, "fortran_order": False, "shape": shape}
    )
    return header.getvalue() + payload


def _annotation(root: Path, kind: str = "random") -> Path:
    return root / "annotations" / "b" / f"b_{kind}.npy"


def tree(change: Callable[[Path], None]) -> Callable[[Path], Path]:
    """An ITTO tree of two videos, "a" good and "b" changed (so the failure comes after a
    video was already decoded, whose frames must go again)."""

    def make(tmp: Path) -> Path:
        root = tmp / "tree"
        write_tree(root, "a")
        write_tree(root, "b")
        change(root)
        return root

    return make


def _nan(root: Path) -> None:
    data = np.load(_annotation(root))
    data[0, 1, 1] = np.inf
    np.save(_annotation(root), data)


def _gap(root: Path) -> None:
    folder = root / "frames" / "b"
    frames = sorted(folder.iterdir())
    frames[2].rename(folder / "00099.jpg")


def _frame_bomb(root: Path) -> None:
    (root / "frames" / "b" / "00003.jpg").write_bytes(png_declaring(30000, 30000))


ITTO: dict[str, tuple[Callable[[Path], Path], str]] = {
    "npy-forged-header": (
        tree(lambda r: _annotation(r).write_bytes(npy_declaring((10**9, 6, 4)))),
        "b_random.npy declares a float32 array of shape (1000000000, 6, 4): 96.0 GB, more than",
    ),
    "npy-truncated": (
        tree(lambda r: _annotation(r).write_bytes(_annotation(r).read_bytes()[:-20])),
        "b_random.npy declares shape (1, 6, 4) (96 bytes) but holds only 76 bytes",
    ),
    "npy-pickled-objects": (
        tree(lambda r: _annotation(r).write_bytes(npy_declaring((1,), "|O", pickle.dumps([1])))),
        "b_random.npy holds Python objects (object), not numbers",
    ),
    "npy-not-an-array": (
        tree(lambda r: _annotation(r).write_bytes(b"x,y,visible\n1,2,1\n")),
        "b_random.npy is not a .npy array",
    ),
    "npy-wrong-shape": (
        tree(lambda r: np.save(_annotation(r), np.zeros((1, 6, 3), np.float32))),
        "b_random.npy has shape (1, 6, 3), expected [N, T, 4]",
    ),
    "npy-infinite": (tree(_nan), "b_random.npy contains 1 NaN/inf values"),
    "frames-with-a-gap": (tree(_gap), "b: no frame numbered 2, 6–98 (94 missing of 0–99)"),
    "frames-bomb": (
        tree(_frame_bomb),
        "00003.jpg is 30000×30000 (900.0 megapixels), over the limit",
    ),
}


def pickle_case(data: object) -> Callable[[Path], Path]:
    return lambda tmp: write_pickle(tmp / "t.pkl", data)


def _raw(data: bytes) -> Callable[[Path], Path]:
    def make(tmp: Path) -> Path:
        (tmp / "t.pkl").write_bytes(data)
        return tmp / "t.pkl"

    return make


WHOLE = pickle.dumps({"a": entry()}, protocol=4)
TAPVID: dict[str, tuple[Callable[[Path], Path], str]] = {
    "pickle-that-runs-code": (
        pickle_case({"a": entry(), "b": Call(os.system, "touch /tmp/tracklabel-ran")}),
        "only numpy arrays are allowed",
    ),
    "pickle-truncated": (_raw(WHOLE[: len(WHOLE) // 2]), "t.pkl is not a TAP-Vid pickle"),
    "pickle-not-a-pickle": (_raw(b"\x89PNG not a pickle"), "t.pkl is not a TAP-Vid pickle"),
    "pickle-float-video": (
        pickle_case({"a": {**entry(), "video": entry()["video"].astype(np.float32)}}),
        "only uint8 RGB frames are accepted",
    ),
    "pickle-video-over-the-pixel-limit": (
        pickle_case({"a": entry()}),
        "a: 'video' is 32×24 (0.0 megapixels), over the limit of 0.0 megapixels",
    ),
    "pickle-unsafe-video-name": (
        pickle_case({"../../etc": entry()}),
        "video name '../../etc' cannot be used",
    ),
}


def run(*args: str | Path) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli.app, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def nothing_stored(db: Database, settings: Settings, tmp: Path) -> None:
    with db.session() as s:
        for model in (Dataset, Video, Track):
            assert s.scalar(select(func.count()).select_from(model)) == 0, model
    media = settings.media_root
    left = [p for p in media.rglob("*") if p.is_file()] if media.exists() else []
    assert left == []
    assert list(tmp.iterdir()) == []  # the importers' temporary folders


def refused(code: int, out: str, err: str, message: str) -> None:
    assert code == 1, err
    assert out == ""
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    assert message in " ".join(err.split()), err


@pytest.fixture
def private_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "private-tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


@pytest.mark.parametrize("label", list(ITTO))
def test_a_bad_itto_tree_is_refused_and_stores_nothing(
    label: str,
    cli_env: None,
    db: Database,
    settings: Settings,
    tmp_path: Path,
    private_tmp: Path,
) -> None:
    make, message = ITTO[label]
    root = make(tmp_path / "in")
    refused(*run("import-itto", root, "--dataset", "x"), message)
    nothing_stored(db, settings, private_tmp)


@pytest.mark.parametrize("label", list(TAPVID))
def test_a_bad_tapvid_pickle_is_refused_and_stores_nothing(
    label: str,
    cli_env: None,
    db: Database,
    settings: Settings,
    tmp_path: Path,
    private_tmp: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from tracklabel.settings import get_settings

    if label == "pickle-video-over-the-pixel-limit":
        monkeypatch.setenv("TRACKLABEL_MAX_FRAME_PIXELS", str(32 * 24 - 1))
        get_settings.cache_clear()
    make, message = TAPVID[label]
    (tmp_path / "in").mkdir()
    path = make(tmp_path / "in")
    refused(*run("import-tapvid", path, "--dataset", "x"), message)
    nothing_stored(db, settings, private_tmp)
    assert not Path("/tmp/tracklabel-ran").exists()


FOLDERS: dict[str, tuple[Callable[[Path], Path], str]] = {
    "folder-with-a-gap": (
        lambda t: _without(write_frame_folder(t / "seq", 6), "00003.png"),
        "seq: no frame numbered 3 (1 missing of 0–5)",
    ),
    "folder-bomb": (
        lambda t: _with(write_frame_folder(t / "seq", 2), "00002.png", png_declaring(30000, 30000)),
        "seq: 00002.png is 30000×30000 (900.0 megapixels), over the limit",
    ),
    "folder-numbered-from-1": (
        lambda t: _without(write_frame_folder(t / "seq", 4), "00000.png"),
        "the files are numbered from 1: number them from 0",
    ),
    "folder-of-text": (
        lambda t: _with(write_frame_folder(t / "seq", 2), "00002.jpg", b"text"),
        "seq: 00002.jpg is not a readable image (not a PNG or JPEG)",
    ),
}


def _without(folder: Path, name: str) -> Path:
    (folder / name).unlink()
    return folder


def _with(folder: Path, name: str, data: bytes) -> Path:
    (folder / name).write_bytes(data)
    return folder


@pytest.mark.parametrize("label", list(FOLDERS))
def test_a_bad_frame_folder_is_refused_and_stores_nothing(
    label: str, cli_env: None, db: Database, settings: Settings, tmp_path: Path, private_tmp: Path
) -> None:
    make, message = FOLDERS[label]
    folder = make(tmp_path)
    refused(*run("ingest", folder, "--dataset", "x"), message)
    nothing_stored(db, settings, private_tmp)
