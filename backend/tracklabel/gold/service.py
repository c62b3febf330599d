"""Gold videos for admins: importing an upload and listing what was imported."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy.orm import Session

from tracklabel.errors import InvalidInput
from tracklabel.export.import_store import ImportResult
from tracklabel.gold import repository
from tracklabel.gold.archive import SAFE_PART, unpack_gold_zip
from tracklabel.gold.importer import GoldOptions, import_kubric
from tracklabel.gold.kubric import CODE
from tracklabel.gold.models import GoldVideo
from tracklabel.media import service as media_service
from tracklabel.media.models import Dataset, Video
from tracklabel.media.storage import MediaStore

UPLOAD_SUFFIXES = frozenset({".npz", ".pkl", ".pickle", ".zip"})
# A zip's members may expand to this many times the upload limit (npz frames compress well).
ZIP_EXPANSION = 8


def parse_size(text: str | None) -> tuple[int, int] | None:
    if text is None:
        return None
    parts = text.lower().replace("×", "x").split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise InvalidInput(f"the size must look like 854x480, not {text!r}", code=CODE)
    return int(parts[0]), int(parts[1])


def import_upload(
    session: Session,
    store: MediaStore,
    upload_path: Path,
    filename: str,
    ingest: media_service.IngestOptions,
    dataset_name: str | None,
    options: GoldOptions,
) -> ImportResult:
    """An uploaded Kubric .npz / pickle, or a .zip of a synth folder or CoTracker sequences."""
    if not dataset_name:
        raise InvalidInput("name the gold dataset to import into", code="no_dataset")
    suffix = Path(filename).suffix.lower()
    if suffix not in UPLOAD_SUFFIXES:
        raise InvalidInput(
            f"{filename or 'the file'} is not a gold file (accepted: npz, pkl, pickle, zip)",
            code=CODE,
        )
    with tempfile.TemporaryDirectory(dir=store.root, prefix="gold-upload-") as tmp:
        if suffix == ".zip":
            root = unpack_gold_zip(upload_path, Path(tmp), ingest.max_bytes * ZIP_EXPANSION)
            return import_kubric(session, store, root, ingest, dataset_name, options)
        # Under its own (checked) name, which names the video and is kept as its source.
        stem = Path(filename).name
        target = Path(tmp) / (stem if SAFE_PART.match(stem) else f"upload{suffix}")
        upload_path.rename(target)
        return import_kubric(session, store, target, ingest, dataset_name, options)


@dataclass
class GoldVideoInfo:
    gold: GoldVideo
    video: Video
    dataset: Dataset
    tracks: int


def list_gold_videos(session: Session) -> list[GoldVideoInfo]:
    return [GoldVideoInfo(*row) for row in repository.imported_gold_videos(session)]


def resolve_scope(session: Session, ref: str) -> tuple[str, int, str]:
    """A campaign or a (gold) dataset by name; ``campaign:NAME`` / ``dataset:NAME`` when both
    have the name."""
    from tracklabel.errors import NotFound
    from tracklabel.media import repository as media_repository
    from tracklabel.phase1 import repository as phase1_repository

    kind, sep, name = ref.partition(":")
    if not sep or kind not in ("campaign", "dataset"):
        kind, name = "", ref
    name = name.strip()
    campaign = phase1_repository.get_campaign_by_name(session, name) if kind != "dataset" else None
    dataset = media_repository.get_dataset_by_name(session, name) if kind != "campaign" else None
    if campaign is not None and dataset is not None:
        raise InvalidInput(
            f"both a campaign and a dataset are named {name!r}: say campaign:{name} or "
            f"dataset:{name}"
        )
    if campaign is not None:
        return "campaign", campaign.id, campaign.name
    if dataset is not None:
        return "dataset", dataset.id, dataset.name
    raise NotFound(f"no campaign or dataset is named {name!r}")
