"""`make test` finds its browser first (e2e/find-chromium.mjs), and on a machine without one
says in one line what to install instead of failing minutes later inside Playwright."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from tracklabel.settings import REPO_ROOT

LOOKUP = REPO_ROOT / "e2e" / "find-chromium.mjs"
BROWSER_NAMES = {"chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome"}
MESSAGE = "make test needs Chromium for the browser tests and found none: install it"

pytestmark = pytest.mark.skipif(shutil.which("node") is None, reason="needs Node (as make does)")


def path_without_chromium(tmp_path: Path) -> str:
    """A PATH with everything this machine's PATH has (node, npx, make, sh...) but browsers."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for directory in os.environ["PATH"].split(os.pathsep):
        if not directory or not Path(directory).is_dir():
            continue
        for entry in Path(directory).iterdir():
            target = bin_dir / entry.name
            if entry.name in BROWSER_NAMES or target.exists() or target.is_symlink():
                continue
            target.symlink_to(entry)
    return str(bin_dir)


def env_without_chromium(tmp_path: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "CHROMIUM_PATH"}
    env["PATH"] = path_without_chromium(tmp_path)
    # No browser Playwright downloaded earlier, and a download that fails fast, as it does
    # without internet access: the lookup really runs `npx playwright install chromium`.
    env["PLAYWRIGHT_BROWSERS_PATH"] = str(tmp_path / "no-browsers")
    env["PLAYWRIGHT_DOWNLOAD_HOST"] = "http://127.0.0.1:9"
    env.pop("MAKEFLAGS", None)
    env.pop("MFLAGS", None)
    return env


def test_without_chromium_the_lookup_says_what_to_install(tmp_path: Path) -> None:
    env = env_without_chromium(tmp_path)
    done = subprocess.run(
        ["node", str(LOOKUP)], env=env, capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 1
    assert done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert "npx playwright install chromium" in lines[0]  # it tried the download first
    assert lines[-1].startswith(MESSAGE), done.stderr
    assert "CHROMIUM_PATH" in lines[-1]
    assert "Error" not in done.stderr and "    at " not in done.stderr  # no stack trace


def test_make_test_checks_the_browser_before_anything_else(tmp_path: Path) -> None:
    env = env_without_chromium(tmp_path)
    done = subprocess.run(
        ["make", "-s", "-C", str(REPO_ROOT), "browser"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode != 0
    assert MESSAGE in done.stderr
    # `test` depends on `browser` first: the check runs before installing, linting or testing.
    plan = subprocess.run(
        ["make", "-n", "-C", str(REPO_ROOT), "test"],
        env={**os.environ, "MAKEFLAGS": ""},
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    ).stdout
    lines = plan.splitlines()
    check = next(i for i, line in enumerate(lines) if "find-chromium.mjs" in line)
    later = ("pip install", "npm run build", "ruff check", "pytest")
    assert not any(word in line for line in lines[:check] for word in later), plan


def test_chromium_path_wins_and_must_be_an_executable(tmp_path: Path) -> None:
    env = env_without_chromium(tmp_path)
    fake = tmp_path / "my-chrome"
    fake.write_text("#!/bin/sh\n")
    fake.chmod(0o755)
    found = subprocess.run(
        ["node", str(LOOKUP), "--no-install"],
        env={**env, "CHROMIUM_PATH": str(fake)},
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    assert found.stdout.strip() == str(fake)
    missing = subprocess.run(
        ["node", str(LOOKUP)],
        env={**env, "CHROMIUM_PATH": str(tmp_path / "nothing")},
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert missing.returncode == 1
    assert missing.stderr.strip() == f"CHROMIUM_PATH={tmp_path / 'nothing'} is not an executable"


def test_a_system_chromium_on_path_is_found(tmp_path: Path) -> None:
    env = env_without_chromium(tmp_path)
    system = Path(env["PATH"]) / "chromium"
    system.write_text("#!/bin/sh\n")
    system.chmod(0o755)
    found = subprocess.run(
        ["node", str(LOOKUP)], env=env, capture_output=True, text=True, timeout=60, check=True
    )
    assert found.stdout.strip() == str(system)
