"""Where a video's extracted frames live under the media directory."""

from __future__ import annotations

import shutil
import uuid
from dataclasses import dataclass
from pathlib import Path

FRAME_SUFFIX = {"jpeg": ".jpg", "png": ".png"}
FRAME_MEDIA_TYPE = {"jpeg": "image/jpeg", "png": "image/png"}


@dataclass(frozen=True)
class MediaStore:
    root: Path

    def video_dir(self, storage_key: str) -> Path:
        return self.root / "videos" / storage_key

    def frame_path(self, storage_key: str, t: int, frame_format: str) -> Path:
        """Frame t of the video stored under ``storage_key`` in its ``frame_format``."""
        return self.video_dir(storage_key) / "frames" / f"{t}{FRAME_SUFFIX[frame_format]}"

    def mask_dir(self, storage_key: str) -> Path:
        return self.video_dir(storage_key) / "masks"

    def mask_path(self, storage_key: str, t: int) -> Path:
        return self.mask_dir(storage_key) / f"{t}.png"

    def thumbnail_path(self, storage_key: str) -> Path:
        return self.video_dir(storage_key) / "thumb.jpg"

    def staging_dir(self, key: str) -> Path:
        """Where frames are written until ``publish`` moves them to ``video_dir(key)``."""
        return self.root / "staging" / key

    def new_staging_dir(self) -> tuple[str, Path]:
        key = uuid.uuid4().hex
        path = self.staging_dir(key)
        path.mkdir(parents=True)
        return key, path

    def new_upload_path(self, suffix: str) -> Path:
        uploads = self.root / "uploads"
        uploads.mkdir(parents=True, exist_ok=True)
        return uploads / f"{uuid.uuid4().hex}{suffix}"

    def publish(self, key: str, staging: Path) -> Path:
        """Move a fully written staging dir to its final place (same filesystem: atomic)."""
        final = self.video_dir(key)
        final.parent.mkdir(parents=True, exist_ok=True)
        staging.rename(final)
        return final

    def remove_video(self, storage_key: str) -> None:
        shutil.rmtree(self.video_dir(storage_key), ignore_errors=True)
