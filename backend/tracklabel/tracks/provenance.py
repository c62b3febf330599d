"""Per-frame provenance of a revision's positions: human, confirmed proposal, unconfirmed proposal.

Stored in ``TrackRevision.meta`` (no column of its own, so the points blob keeps its FORMATS.md
layout and old revisions need no migration):

- ``meta["machine_frames"]``: frames whose position an assist proposed and nobody confirmed;
- ``meta["confirmed_frames"]``: frames an assist proposed and a person confirmed unchanged;
- every other frame is human (a proposal the refiner moved or re-flagged becomes human).

Both are sorted, disjoint lists of frame indices in [0, T); a key is absent when its list is
empty, so a purely human revision's meta carries nothing. Build them with
:func:`provenance_meta`, read them with :func:`frame_provenance`; never by hand.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

UNCONFIRMED_KEY = "machine_frames"
CONFIRMED_KEY = "confirmed_frames"

ProvenanceArray = NDArray[np.uint8]


class Provenance(enum.IntEnum):
    human = 0
    confirmed = 1
    unconfirmed = 2


NAMES = tuple(p.name for p in Provenance)


def _frame(value: object, num_frames: int) -> int | None:
    """``value`` as a frame index in [0, num_frames), else None (bools are not indices)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        return None
    return int(value) if 0 <= value < num_frames else None


def check_frames(frames: Iterable[object], num_frames: int, what: str) -> list[int]:
    """``frames`` as a sorted list of distinct frame indices; ValueError naming ``what``."""
    items = list(frames)
    found = [_frame(f, num_frames) for f in items]
    bad = [f for f, ok in zip(items, found, strict=True) if ok is None]
    if bad:
        raise ValueError(f"{what} must be frame indices in [0, {num_frames}), got {bad[0]!r}")
    out = sorted({f for f in found if f is not None})
    if len(out) != len(items):
        raise ValueError(f"{what} lists a frame twice")
    return out


def provenance_array(
    num_frames: int,
    unconfirmed: Iterable[object] = (),
    confirmed: Iterable[object] = (),
) -> ProvenanceArray:
    """uint8 [T] of :class:`Provenance` codes; ValueError on bad or overlapping frame lists."""
    un = check_frames(unconfirmed, num_frames, UNCONFIRMED_KEY)
    co = check_frames(confirmed, num_frames, CONFIRMED_KEY)
    both = set(un) & set(co)
    if both:
        raise ValueError(
            f"frame {min(both)} is in both {UNCONFIRMED_KEY} and {CONFIRMED_KEY}: a frame is "
            "either confirmed or not"
        )
    out = np.zeros(num_frames, dtype=np.uint8)
    out[co] = Provenance.confirmed
    out[un] = Provenance.unconfirmed
    return out


def provenance_meta(codes: NDArray[np.integer]) -> dict[str, list[int]]:
    """The meta entries of per-frame codes (uint8 [T]); empty lists are left out."""
    codes = np.asarray(codes)
    if codes.ndim != 1 or (codes.size and not np.isin(codes, list(Provenance)).all()):
        raise ValueError(
            "provenance must be one code per frame: 0 human, 1 confirmed, 2 unconfirmed"
        )
    out: dict[str, list[int]] = {}
    for key, code in (
        (UNCONFIRMED_KEY, Provenance.unconfirmed),
        (CONFIRMED_KEY, Provenance.confirmed),
    ):
        frames = np.flatnonzero(codes == code)
        if frames.size:
            out[key] = [int(f) for f in frames]
    return out


def frame_provenance(meta: Mapping[str, Any] | None, num_frames: int) -> ProvenanceArray:
    """Per-frame codes of a stored revision's meta. Lenient, for reading what is stored: entries
    that are not frame indices in range are ignored (as the export's reader always did), and a
    frame in both lists counts as unconfirmed (the cautious reading)."""
    out = np.zeros(num_frames, dtype=np.uint8)
    if not isinstance(meta, Mapping):
        return out
    for key, code in (
        (CONFIRMED_KEY, Provenance.confirmed),
        (UNCONFIRMED_KEY, Provenance.unconfirmed),
    ):
        value = meta.get(key)
        if isinstance(value, list):
            frames = [f for f in (_frame(v, num_frames) for v in value) if f is not None]
            out[frames] = code
    return out


def counts(codes: NDArray[np.integer]) -> dict[str, int]:
    """Frames per provenance, by name."""
    found = np.bincount(np.asarray(codes, dtype=np.int64).ravel(), minlength=len(Provenance))
    return {p.name: int(found[p]) for p in Provenance}
