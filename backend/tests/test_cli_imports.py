"""A fast CLI (issue 13 item 5): each command imports only what it uses.

Every run here is a new process, as a user's shell starts it; at its exit it writes the names
of every module it imported. `tracklabel --help` and `tracklabel <command> --help` need no
database, no OpenCV, NumPy or the web app; commands that do their work without them (synth,
evaluate, stats of a folder) do not load SQLAlchemy or Alembic either, and only the `db`
commands that migrate load Alembic.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import typer.main

from tests.videos import write_video
from tracklabel import cli, migrate

# Loaded by none of the --help runs (each costs a tenth of a second or more to import).
HEAVY = ("sqlalchemy", "alembic", "cv2", "numpy", "fastapi", "uvicorn", "matplotlib", "scipy")
DATABASE = ("sqlalchemy", "alembic")

PROBE = """
import atexit, json, sys
out = sys.argv.pop(1)
atexit.register(lambda: open(out, "w").write(json.dumps(sorted(sys.modules))))
sys.argv[0] = "tracklabel"
from tracklabel.cli import app
app(prog_name="tracklabel")
"""


def command_paths() -> list[list[str]]:
    """Every command of `tracklabel`, groups' subcommands included (["db", "upgrade"])."""
    group = typer.main.get_command(cli.app)
    assert isinstance(group, typer.core.TyperGroup)
    paths = []
    for name, command in sorted(group.commands.items()):
        if isinstance(command, typer.core.TyperGroup):
            paths.extend([name, sub] for sub in sorted(command.commands))
        else:
            paths.append([name])
    return paths


def imported(
    args: list[str], tmp_path: Path, env: dict[str, str] | None = None
) -> tuple[set[str], subprocess.CompletedProcess[str]]:
    """The top-level packages a new `tracklabel ARGS` process imported, and its result."""
    out = tmp_path / "modules.json"
    out.unlink(missing_ok=True)
    done = subprocess.run(
        [sys.executable, "-c", PROBE, str(out), *args],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
        check=False,
    )
    assert out.exists(), done.stderr
    return {name.split(".")[0] for name in json.loads(out.read_text())}, done


def test_every_command_is_probed() -> None:
    names = {" ".join(p) for p in command_paths()}
    expected = {"ingest", "export", "import-itto", "import-masks", "sample-queries", "db upgrade"}
    assert expected <= names, names
    assert len(names) >= 20


@pytest.mark.parametrize("args", [[], *command_paths()], ids=lambda a: " ".join(a) or "tracklabel")
def test_help_imports_nothing_heavy(args: list[str], tmp_path: Path) -> None:
    modules, done = imported([*args, "--help"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Usage" in done.stdout
    loaded = [m for m in HEAVY if m in modules]
    assert loaded == [], f"`tracklabel {' '.join(args)} --help` imported {loaded}"


def test_work_without_a_database_loads_no_database_code(tmp_path: Path) -> None:
    """synth writes a video and evaluate/stats read folders: no SQLAlchemy, no Alembic."""
    modules, done = imported(["synth", str(tmp_path / "s"), "--frames", "3"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "s" / "frames" / "2.png").exists()
    assert "cv2" in modules  # it did its work
    assert [m for m in DATABASE if m in modules] == []

    root = tmp_path / "empty"
    (root / "annotations").mkdir(parents=True)
    modules, done = imported(["stats", str(root)], tmp_path)
    assert [m for m in DATABASE if m in modules] == [], done.stderr

    modules, done = imported(["evaluate", "--gt", str(root), "--pred", str(root)], tmp_path)
    assert done.returncode == 2, done.stderr  # no ground truth in it: nothing to evaluate
    assert [m for m in DATABASE if m in modules] == []


def test_ingest_loads_no_alembic_nor_web_app(
    cli_env: None, tmp_path: Path, database_url: str
) -> None:
    """A command that opens the database checks its schema version without Alembic."""
    src = write_video(tmp_path / "clip.avi", 4, 96, 64)
    env = {k: v for k, v in os.environ.items()}
    modules, done = imported(["ingest", str(src), "--dataset", "imports", "--json"], tmp_path, env)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["num_frames"] == 4
    assert {"sqlalchemy", "cv2"} <= modules
    assert [m for m in ("alembic", "fastapi", "uvicorn", "matplotlib") if m in modules] == []


def test_db_current_needs_no_alembic_but_upgrade_does(tmp_path: Path) -> None:
    env = {
        **{k: v for k, v in os.environ.items() if not k.startswith("TRACKLABEL_")},
        "TRACKLABEL_VAR_DIR": str(tmp_path / "var"),
    }
    modules, done = imported(["db", "upgrade"], tmp_path, env)
    assert done.returncode == 0, done.stderr
    assert "alembic" in modules
    modules, done = imported(["db", "current"], tmp_path, env)
    assert done.returncode == 0, done.stderr
    assert set(done.stdout.split()) == migrate.head_revisions()
    assert "alembic" not in modules
