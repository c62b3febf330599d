"""Statistics of a stored dataset equal those of its ITTO export; the commands end to end."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

from typer.testing import CliRunner

from tests.export.builder import BuiltDataset, T
from tracklabel import cli
from tracklabel.db import Database
from tracklabel.evaluation.command import stats_from_itto_root
from tracklabel.export import service
from tracklabel.export.policy import RevisionPolicy
from tracklabel.export.stats import dataset_stats
from tracklabel.media.storage import MediaStore
from tracklabel.metrics.stats import render_stats_markdown


def test_stats_from_the_database_equal_stats_from_the_export(
    built: BuiltDataset, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    with db.session() as s:
        plan = service.plan_export(s, service.find_dataset(s, "synth"), RevisionPolicy.accepted)
    root = service.export_to_path(
        db.session, store, plan, service.ExportFormat.itto, tmp_path / "r"
    )
    from_db = dataset_stats(db.session, plan)
    from_root = stats_from_itto_root(root)
    assert from_db.to_json_dict() == from_root.to_json_dict()
    assert render_stats_markdown(from_db, "synth") == render_stats_markdown(from_root, "synth")
    assert from_db.num_videos == 2 and from_db.num_tracks == plan.num_tracks
    assert from_db.bor is not None and from_db.bor.videos == 1  # only alpha has masks
    assert from_db.objects_source == "masks+object_ids"
    assert from_db.tracks_per_kind["manual"] == 2


def run(*args: str | Path) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli.app, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def test_commands(cli_env: None, built: BuiltDataset, tmp_path: Path) -> None:
    out = tmp_path / "itto"
    code, _, err = run("export", "synth", out)
    assert code == 0, err
    assert "skipped 2 track(s)" in err and "no revision" in err
    assert (out / "annotations" / "alpha" / "alpha_gradient.npy").is_file()
    assert not list(tmp_path.glob(".itto.partial-*"))
    code, _, err = run("export", "synth", out)  # never mixed into an earlier export
    assert code == 1 and "not an empty directory" in err

    code, _, err = run("export", "synth", tmp_path, "--format", "tapvid", "--revision", "newest")
    assert code == 0, err
    with (tmp_path / "synth_tapvid.pkl").open("rb") as f:
        assert set(pickle.load(f)) == {"alpha", "beta"}
    code, _, err = run("export", "synth", tmp_path / "t.csv", "--format", "csv")
    assert code == 0, err
    lines = (tmp_path / "t.csv").read_text().splitlines()
    assert len(lines) == 1 + sum(len(v.kinds) for v in built.videos.values()) * T
    code, _, err = run("export", "synth", tmp_path / "x", "--format", "mp4")
    assert code == 2
    code, _, err = run("export", "nope", tmp_path / "y")
    assert code == 1 and "no dataset named 'nope'" in err

    code, stdout, err = run("import-itto", out, "--dataset", "copy")
    assert code == 0, err
    assert stdout.splitlines()[0].startswith("alpha (id ") and "dataset 'copy'" in err
    code, _, err = run("import-itto", out, "--dataset", "copy")
    assert code == 1 and "already exists" in err

    code, from_db, err = run("stats", "synth", "--format", "json")
    assert code == 0, err
    code, from_root, err = run("stats", out, "--format", "json")
    assert code == 0, err
    assert json.loads(from_db) == json.loads(from_root)
    code, from_copy, _ = run("stats", "copy", "--format", "json")
    assert json.loads(from_copy) == json.loads(from_root)
    code, md, _ = run("stats", "copy")
    assert code == 0 and md.startswith("## Dataset statistics") and "| copy |" in md
    code, _, err = run("stats", "no-such-thing")
    assert code == 2 and "neither an ITTO folder nor a dataset" in err
    # --revision picks the revisions as export does: no phase-3 revision → every track skipped
    code, phase3, err = run("stats", "synth", "--format", "json", "--revision", "phase3")
    assert code == 0, err
    assert json.loads(phase3)["num_tracks"] == 0
    assert json.loads(from_db)["num_tracks"] > 0
    code, _, err = run("stats", "synth", "--revision", "latest")
    assert code == 2 and "--revision must be one of" in err
