"""Which frames a refiner has had on screen: a set of frame indices, sent as inclusive ranges
and stored as a bitmap. Pure: numpy only."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

Range = tuple[int, int]  # first and last frame, inclusive


def ranges_to_mask(ranges: Iterable[Sequence[int]], num_frames: int) -> NDArray[np.bool_]:
    """The frames covered by ``ranges``; raises ValueError for a range outside the video or
    one that ends before it starts."""
    mask = np.zeros(num_frames, np.bool_)
    for r in ranges:
        if len(r) != 2:
            raise ValueError("a viewed range is [first, last]")
        a, b = int(r[0]), int(r[1])
        if not 0 <= a <= b < num_frames:
            raise ValueError(f"viewed range [{a}, {b}] is outside frames 0..{num_frames - 1}")
        mask[a : b + 1] = True
    return mask


def mask_to_ranges(mask: NDArray[np.bool_]) -> list[Range]:
    """The runs of True in ``mask`` as inclusive (first, last) ranges, in order."""
    padded = np.concatenate(([False], np.asarray(mask, np.bool_), [False]))
    edges = np.flatnonzero(padded[1:] != padded[:-1])
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def pack(mask: NDArray[np.bool_]) -> bytes:
    return np.packbits(np.asarray(mask, np.bool_), bitorder="little").tobytes()


def unpack(blob: bytes | None, num_frames: int) -> NDArray[np.bool_]:
    """The stored bitmap as a mask of ``num_frames`` (an empty or short blob reads as unviewed)."""
    if not blob:
        return np.zeros(num_frames, np.bool_)
    bits = np.unpackbits(np.frombuffer(blob, np.uint8), bitorder="little").astype(np.bool_)
    out = np.zeros(num_frames, np.bool_)
    n = min(num_frames, len(bits))
    out[:n] = bits[:n]
    return out
