"""Reading a span's frames for assist: grayscale, cropped, decoded in parallel, cached.

OpenCV's JPEG decoder releases the GIL, so a small thread pool decodes on every core. Decoding
is most of an assist's time (a 1080p frame takes 4–8 ms), and a refiner often asks again for
the same span (after moving a keyframe): decoded frames stay in a small LRU cache, bounded in
bytes. A video's frames never change once stored (a new ingest gets a new storage key), so the
cache needs no invalidation.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from tracklabel.assist.engine import Gray
from tracklabel.errors import NotFound
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore

DECODE_THREADS = 4
CACHE_BYTES = 256 * 1024 * 1024

_pool = ThreadPoolExecutor(max_workers=DECODE_THREADS, thread_name_prefix="assist-decode")


@dataclass(frozen=True)
class Window:
    """A crop of the frames: columns x0..x1, rows y0..y1 (end-exclusive), video pixels."""

    x0: int
    y0: int
    x1: int
    y1: int

    @classmethod
    def whole(cls, width: int, height: int) -> Window:
        return cls(0, 0, width, height)

    def crop(self, image: Gray) -> Gray:
        return image[self.y0 : self.y1, self.x0 : self.x1]


class GrayCache:
    """Whole grayscale frames by (storage key, frame), least recently used out first."""

    def __init__(self, max_bytes: int) -> None:
        self.max_bytes = max_bytes
        self._frames: OrderedDict[tuple[str, int], Gray] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()
        self.hits = self.misses = 0

    def get(self, key: tuple[str, int]) -> Gray | None:
        with self._lock:
            frame = self._frames.get(key)
            if frame is None:
                self.misses += 1
                return None
            self._frames.move_to_end(key)
            self.hits += 1
            return frame

    def put(self, key: tuple[str, int], frame: Gray) -> None:
        if frame.nbytes > self.max_bytes:
            return
        with self._lock:
            old = self._frames.pop(key, None)
            if old is not None:
                self._bytes -= old.nbytes
            self._frames[key] = frame
            self._bytes += frame.nbytes
            while self._bytes > self.max_bytes:
                _, dropped = self._frames.popitem(last=False)
                self._bytes -= dropped.nbytes

    def clear(self) -> None:
        with self._lock:
            self._frames.clear()
            self._bytes = 0

    @property
    def nbytes(self) -> int:
        return self._bytes


cache = GrayCache(CACHE_BYTES)


def _decode(path: Path, key: tuple[str, int], size: tuple[int, int]) -> Gray:
    found = cache.get(key)
    if found is not None:
        return found
    decoded = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if decoded is None or decoded.shape != (size[1], size[0]):
        raise NotFound(f"frame {key[1]} is missing or damaged in the media directory")
    gray: Gray = np.asarray(decoded, dtype=np.uint8)
    gray.flags.writeable = False  # shared by every request that reads it
    cache.put(key, gray)
    return gray


def read_frames(
    store: MediaStore, video: Video, start: int, end: int, window: Window
) -> list[Gray]:
    """Frames start..end as grayscale crops to ``window`` (views of the cached frames)."""
    size = (video.width, video.height)
    jobs = [
        _pool.submit(
            _decode,
            store.frame_path(video.storage_key, t, video.frame_format),
            (video.storage_key, t),
            size,
        )
        for t in range(start, end + 1)
    ]
    return [window.crop(job.result()) for job in jobs]
