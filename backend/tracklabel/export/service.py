"""Exports of a dataset in the research formats: to a path (CLI) or as a streamed download (API).

Both start from an :class:`~tracklabel.export.plan.ExportPlan` built in the caller's session;
the points are then read one video at a time in short sessions of their own, so a download keeps
streaming after the request's transaction has ended.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy.orm import Session

from tracklabel.errors import Conflict, NotFound
from tracklabel.export.formats import ExportFormat as ExportFormat  # re-exported
from tracklabel.export.itto_layout import Advance, Entry, itto_entries, manifest_entry
from tracklabel.export.plan import ExportPlan, SessionFactory, build_plan, iter_arrays
from tracklabel.export.policy import RevisionPolicy, Unconfirmed
from tracklabel.export.sinks import replacing, stream_writer, stream_zip, write_directory
from tracklabel.export.table import csv_chunks
from tracklabel.export.tapvid import tapvid_items, write_tapvid_pickle
from tracklabel.media import repository as media_repository
from tracklabel.media import service as media_service
from tracklabel.media.models import Dataset
from tracklabel.media.storage import MediaStore

log = logging.getLogger(__name__)


def find_dataset(session: Session, name: str) -> Dataset:
    dataset = media_repository.get_dataset_by_name(session, name.strip())
    if dataset is None:
        raise NotFound(f"there is no dataset named {name!r}")
    return dataset


def plan_export(
    session: Session,
    dataset: Dataset,
    policy: RevisionPolicy,
    unconfirmed: Unconfirmed = Unconfirmed.keep,
) -> ExportPlan:
    plan = build_plan(session, dataset, policy, omit_unconfirmed=unconfirmed is Unconfirmed.omit)
    log.info(
        "export.planned dataset_id=%s policy=%s unconfirmed=%s videos=%s tracks=%s skipped=%s",
        dataset.id,
        policy.value,
        unconfirmed.value,
        len(plan.videos),
        plan.num_tracks,
        len(plan.skipped),
    )
    return plan


POLICY_WORDS = {
    RevisionPolicy.accepted: "an accepted revision (or, without one, its newest)",
    RevisionPolicy.newest: "a revision",
    RevisionPolicy.phase1: "a phase-1 revision",
    RevisionPolicy.phase2: "a phase-2 revision",
    RevisionPolicy.phase3: "a phase-3 revision",
}


def require_tracks(plan: ExportPlan) -> None:
    """An export of no track at all is refused before anything is written: it would copy every
    frame of every video (a TAP-Vid pickle of 0 tracks was a gigabyte) for nothing."""
    if plan.num_tracks > 0:
        return
    left = len(plan.skipped)
    why = (
        f"none of its {left} track(s) has {POLICY_WORDS.get(plan.policy, 'a revision')}"
        if left
        else "it has no tracks (no query points with a track yet)"
    )
    raise Conflict(
        f"dataset {plan.dataset_name!r} has nothing to export: {why}. Nothing was written; "
        "label or import tracks first, or choose another revision policy."
    )


def check_media(store: MediaStore, plan: ExportPlan) -> None:
    """Every frame (and mask) an export copies is on disk: better a clear error before the first
    byte than an archive that breaks off half-way."""
    for video in plan.videos:
        v = video.video
        paths = [store.frame_path(v.storage_key, t, v.frame_format) for t in range(v.num_frames)]
        if v.has_masks:
            paths += [store.mask_path(v.storage_key, t) for t in range(v.num_frames)]
        missing = [p for p in paths if not p.is_file()]
        if missing:
            raise NotFound(
                f"video {v.name!r}: {len(missing)} media file(s) missing from the media "
                f"directory (first: {missing[0].parent.name}/{missing[0].name})"
            )


def default_file_name(plan: ExportPlan, fmt: ExportFormat) -> str:
    return {
        ExportFormat.itto: plan.dataset_name,
        ExportFormat.tapvid: f"{plan.dataset_name}_tapvid.pkl",
        ExportFormat.csv: f"{plan.dataset_name}.csv",
    }[fmt]


def export_to_path(
    sessions: SessionFactory,
    store: MediaStore,
    plan: ExportPlan,
    fmt: ExportFormat,
    out: Path,
    advance: Advance | None = None,
) -> Path:
    """Write the export to ``out``: the ITTO root folder (absent or empty), or the .pkl / .csv
    file (inside ``out`` under a default name when ``out`` is a directory). Returns the path."""
    require_tracks(plan)
    check_media(store, plan)
    arrays = iter_arrays(sessions, plan)
    target = out
    if fmt is not ExportFormat.itto and out.is_dir():
        target = out / default_file_name(plan, fmt)
    try:
        with replacing(target, directory=fmt is ExportFormat.itto) as tmp:
            if fmt is ExportFormat.itto:
                write_directory(itto_entries(plan, arrays, store, advance), tmp)
            elif fmt is ExportFormat.tapvid:
                with tmp.open("wb") as f:
                    write_tapvid_pickle(f, tapvid_items(store, arrays, advance))
            else:
                with tmp.open("wb") as f:
                    for chunk in csv_chunks(arrays, advance):
                        f.write(chunk)
    except FileExistsError as exc:
        raise Conflict(str(exc)) from None
    log.info("export.written dataset_id=%s format=%s path=%s", plan.dataset_id, fmt.value, target)
    return target


@dataclass
class Download:
    filename: str
    media_type: str
    chunks: Iterator[bytes]
    tracks: int
    skipped: int


def download(
    session: Session,
    sessions: SessionFactory,
    store: MediaStore,
    dataset_id: int,
    fmt: ExportFormat,
    policy: RevisionPolicy,
    unconfirmed: Unconfirmed = Unconfirmed.keep,
) -> Download:
    """A streamed download: ITTO and CSV as a zip (ITTO under a ``<dataset>/`` folder, so that it
    unpacks to a root that ``import-itto`` names after the dataset), TAP-Vid as the bare .pkl,
    which is what the TAP-Vid code opens (the frames inside are raw pixels either way).

    The plan is made in ``session``; the points are read while streaming, in ``sessions()``."""
    plan = plan_export(session, media_service.get_dataset(session, dataset_id), policy, unconfirmed)
    require_tracks(plan)
    check_media(store, plan)
    arrays = iter_arrays(sessions, plan)
    name = plan.dataset_name
    if fmt is ExportFormat.itto:
        filename, media_type = f"{name}_itto.zip", "application/zip"
        chunks = stream_zip(itto_entries(plan, arrays, store), prefix=f"{name}/")
    elif fmt is ExportFormat.csv:
        filename, media_type = f"{name}_csv.zip", "application/zip"
        entries = [Entry(f"{name}.csv", csv_chunks(arrays)), manifest_entry(plan, "csv")]
        chunks = stream_zip(entries)
    else:
        filename, media_type = f"{name}_tapvid.pkl", "application/octet-stream"
        chunks = stream_writer(lambda f: write_tapvid_pickle(f, tapvid_items(store, arrays)))
    return Download(filename, media_type, chunks, plan.num_tracks, len(plan.skipped))
