"""Long commands show a progress bar (issue 13 item 5).

Each command runs as a new process with its stderr on a pseudo-terminal, as in a user's shell:
rich's bar must be drawn there (a bar glyph, the step's name, done/total at the end). Where
stderr is not a terminal (a log, CI) a bar cannot be redrawn, and a line per task is printed
instead every TRACKLABEL_PROGRESS_EVERY seconds.
"""

from __future__ import annotations

import json
import os
import pickle
import pty
import re
import select
import subprocess
import sys
from pathlib import Path

import numpy as np

from tests.evaluation.itto_tree import write_prediction
from tests.evaluation.itto_tree import write_video as write_itto_video
from tests.videos import write_video

EXE = str(Path(sys.executable).parent / "tracklabel")
COLOUR = re.compile(r"\x1b\[[0-9;]*m")  # inside a line
CONTROL = re.compile(r"\x1b\[[0-9;?]*[a-zA-Z]|\x1b[()][A-Z0-9]|\r")  # cursor moves, erasing
BAR = "━"


def run_on_a_terminal(args: list[str], env: dict[str, str]) -> tuple[int, str, str]:
    """(exit code, stdout, what was drawn on the terminal, control codes removed)."""
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        [EXE, *args],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=slave,
        env={**env, "TERM": "xterm-256color", "COLUMNS": "160"},
    )
    os.close(slave)
    drawn = bytearray()
    assert proc.stdout is not None
    out = bytearray()
    streams = {master: drawn, proc.stdout.fileno(): out}
    while streams:
        ready, _, _ = select.select(list(streams), [], [], 300)
        assert ready, "the command hung"
        for fd in ready:
            try:
                chunk = os.read(fd, 65536)
            except OSError:  # the terminal's other end closed (Linux: EIO)
                chunk = b""
            if chunk:
                streams[fd].extend(chunk)
            else:
                del streams[fd]
    code = proc.wait(timeout=60)
    os.close(master)
    return code, out.decode(), CONTROL.sub("\n", COLOUR.sub("", drawn.decode(errors="replace")))


def assert_bar(drawn: str, description: str) -> None:
    """A bar line naming ``description`` was drawn, and its last state had all steps done."""
    lines = [ln for ln in drawn.splitlines() if description in ln and BAR in ln]
    assert lines, f"no progress bar for {description!r} in:\n{drawn}"
    counts = re.findall(r"(\d+)/(\d+)", lines[-1])
    assert counts, lines[-1]
    done, total = counts[-1]
    assert done == total and int(total) > 0, lines[-1]


def tapvid_pickle(path: Path, frames: int, width: int, height: int) -> Path:
    rng = np.random.default_rng(1)
    video = rng.integers(0, 255, (frames, height, width, 3), dtype=np.uint8)
    points = rng.uniform(0.1, 0.9, (4, frames, 2)).astype(np.float32)
    occluded = np.zeros((4, frames), bool)
    path.write_bytes(
        pickle.dumps({"clip": {"video": video, "points": points, "occluded": occluded}})
    )
    return path


def test_every_long_command_draws_a_bar(cli_env: None, tmp_path: Path) -> None:
    env = dict(os.environ)
    env.pop("TRACKLABEL_PROGRESS_EVERY", None)

    def run(args: list[str], description: str) -> str:
        code, out, drawn = run_on_a_terminal(args, env)
        assert code == 0, drawn
        assert_bar(drawn, description)
        return out

    synth = tmp_path / "synth"
    done = subprocess.run(
        [EXE, "synth", str(synth), "--frames", "6", "--size", "96x64"], env=env, check=False
    )
    assert done.returncode == 0
    clip = write_video(tmp_path / "clip.avi", 12, 96, 64)

    run(["ingest", str(clip), "--dataset", "bars"], "ingest clip.avi")
    out = run(["ingest", str(synth / "frames"), "--dataset", "bars", "--json"], "ingest frames")
    video = json.loads(out)["id"]
    run(["import-masks", str(video), str(synth / "masks")], "import masks")
    run(["sample-queries", str(video)], "sample query frames")

    pkl = tapvid_pickle(tmp_path / "tracks.pkl", 5, 64, 48)
    run(["import-tapvid", str(pkl), "--dataset", "tapvid"], "clip")
    run(["export", "tapvid", str(tmp_path / "itto")], "export tapvid")
    run(["export", "tapvid", str(tmp_path / "again.pkl"), "--format", "tapvid"], "export tapvid")
    run(["import-itto", str(tmp_path / "itto"), "--dataset", "from-itto"], "clip")
    run(["import-kubric", str(synth), "--dataset", "gold"], "synth")
    run(["backup", str(tmp_path / "backup")], "copy the media")

    gt = tmp_path / "gt"
    tracks = np.stack([np.stack([10.0 + np.arange(6), np.full(6, 20.0)], axis=1)] * 2)
    write_itto_video(
        gt, "v", tracks, np.ones((2, 6), bool), ["gradient", "random"], width=64, height=48
    )
    write_prediction(tmp_path / "pred", "v", tracks, visibility=np.full((2, 6), 0.9, np.float32))
    run(["evaluate", "--gt", str(gt), "--pred", str(tmp_path / "pred")], "evaluating")


def test_without_a_terminal_progress_is_lines(cli_env: None, tmp_path: Path) -> None:
    clip = write_video(tmp_path / "clip.avi", 8, 96, 64)

    def ingest(dataset: str, every: str) -> subprocess.CompletedProcess[str]:
        env = {**os.environ, "TRACKLABEL_PROGRESS_EVERY": every}
        done = subprocess.run(
            [EXE, "ingest", str(clip), "--dataset", dataset],
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
            check=False,
        )
        assert done.returncode == 0, done.stderr
        return done

    done = ingest("lines", "0")
    lines = [ln for ln in done.stderr.splitlines() if ln.startswith("ingest clip.avi: ")]
    assert [ln.split(": ")[1].split(" ")[0] for ln in lines] == [f"{n}/8" for n in range(1, 9)]
    assert "\x1b[" not in done.stderr  # no control codes in a log
    # By default a line comes at most every 10 s: a short command prints only its result.
    done = ingest("quiet", "10")
    printed = [ln for ln in done.stderr.splitlines() if ln.strip()]
    assert len(printed) == 1 and printed[0].startswith("ingested clip (id "), done.stderr
