"""TAP-Vid pickle export (FORMATS.md "TAP-Vid pickle").

``{video_name: {'video': uint8[T, H, W, 3] RGB, 'points': float32[N, T, 2] in [0, 1] (x / W,
y / H), 'occluded': bool[N, T], 'provenance': uint8[N, T]}}``, pickle protocol 4, tracks in the
ITTO concatenated order. ``provenance`` (0 human, 1 confirmed, 2 unconfirmed proposal,
tracks/provenance.py) is Tracklabel's addition inside each video's dict: the TAP-Vid and
CoTracker loaders iterate the outer dict's keys as video names and index each video by key, so
an extra key per video breaks neither (an extra key in the outer dict would). With unconfirmed
frames left out, those frames are ``occluded`` and keep provenance 2, which is how a reader
tells "not labelled" from "occluded".

The pickle is written as the videos come: the outer dict pickles as ``dict()`` plus its items
drawn from an iterator, and the pickler runs in fast mode (no memo). With a memo the pickler
would keep a reference to every array it wrote, i.e. the whole dataset's decoded video; nothing
here is shared between videos, so the memo buys nothing. Unpickling gives a plain dict.
"""

from __future__ import annotations

import pickle
from collections.abc import Callable, Iterable, Iterator
from typing import Any

import cv2
import numpy as np

from tracklabel.errors import NotFound
from tracklabel.export.arrays import tapvid_points
from tracklabel.export.plan import VideoArrays, VideoPlan
from tracklabel.export.sinks import Writable
from tracklabel.media.storage import MediaStore

PROTOCOL = 4
TapVidItem = tuple[str, dict[str, np.ndarray]]


def read_video_rgb(
    store: MediaStore, video: VideoPlan, advance: Callable[[int], None] | None
) -> np.ndarray:
    v = video.video
    frames = np.empty((v.num_frames, v.height, v.width, 3), dtype=np.uint8)
    for t in range(v.num_frames):
        bgr = cv2.imread(str(store.frame_path(v.storage_key, t, v.frame_format)), cv2.IMREAD_COLOR)
        if bgr is None or bgr.shape[:2] != (v.height, v.width):
            raise NotFound(f"frame {t} of {v.name} is missing or damaged in the media directory")
        frames[t] = bgr[..., ::-1]
        if advance is not None:
            advance(1)
    return frames


def tapvid_items(
    store: MediaStore,
    arrays: Iterable[tuple[VideoPlan, VideoArrays]],
    advance: Callable[[int], None] | None = None,
) -> Iterator[TapVidItem]:
    for video, data in arrays:
        v = video.video
        yield (
            v.name,
            {
                "video": read_video_rgb(store, video, advance),
                "points": tapvid_points(data.xy, v.width, v.height),
                "occluded": ~data.visible,
                "provenance": data.provenance,
            },
        )


class _StreamedDict:
    def __init__(self, items: Iterator[TapVidItem]) -> None:
        self._items = items

    def __reduce_ex__(self, protocol: Any) -> tuple[Any, ...]:
        return dict, (), None, None, self._items


def write_tapvid_pickle(file: Writable, items: Iterable[TapVidItem]) -> None:
    pickler = pickle.Pickler(file, protocol=PROTOCOL)
    pickler.fast = True  # see the module docstring: no memo, so no video stays referenced
    pickler.dump(_StreamedDict(iter(items)))
