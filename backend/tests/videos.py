"""Test inputs made on the spot: real video files, frame folders and damaged files."""

from __future__ import annotations

import struct
from pathlib import Path

import cv2
import numpy as np


def frame_image(i: int, width: int, height: int) -> np.ndarray:
    """A BGR frame whose content identifies ``i`` (a bright bar at a position set by i)."""
    img = np.zeros((height, width, 3), np.uint8)
    img[:, :, 0] = (np.arange(width) * 255 // max(1, width - 1))[None, :]
    img[:, :, 1] = (i * 37) % 256
    x = (i * 7) % max(1, width - 8)
    img[:, x : x + 8, 2] = 255
    return img


def write_video(
    path: Path,
    frames: int,
    width: int = 160,
    height: int = 120,
    fourcc: str = "MJPG",
    fps: float = 10.0,
) -> Path:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, (width, height))
    assert writer.isOpened(), f"OpenCV cannot write {fourcc} to {path}"
    for i in range(frames):
        writer.write(frame_image(i, width, height))
    writer.release()
    return path


def claim_frames_in_avi_header(path: Path, claimed: int) -> None:
    """Make an AVI lie: set avih.dwTotalFrames and the video strh.dwLength to ``claimed``."""
    data = bytearray(path.read_bytes())
    avih = data.find(b"avih")
    strh = data.find(b"strh")
    assert avih > 0 and strh > 0
    struct.pack_into("<I", data, avih + 8 + 16, claimed)
    struct.pack_into("<I", data, strh + 8 + 32, claimed)
    path.write_bytes(bytes(data))


def truncate(path: Path, fraction: float) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])


def write_frame_folder(
    folder: Path, frames: int, width: int = 96, height: int = 64, ext: str = "png", pad: int = 5
) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for i in range(frames):
        cv2.imwrite(str(folder / f"{i:0{pad}d}.{ext}"), frame_image(i, width, height))
    return folder
