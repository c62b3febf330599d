"""Per-frame provenance stored in a revision's meta (tracklabel.tracks.provenance)."""

from __future__ import annotations

import numpy as np
import pytest

from tracklabel.tracks.provenance import (
    CONFIRMED_KEY,
    UNCONFIRMED_KEY,
    Provenance,
    counts,
    frame_provenance,
    provenance_array,
    provenance_meta,
)


def test_codes_round_trip_through_meta() -> None:
    codes = provenance_array(6, unconfirmed=[4, 1], confirmed=[2])
    assert codes.tolist() == [0, 2, 1, 0, 2, 0]
    meta = provenance_meta(codes)
    assert meta == {UNCONFIRMED_KEY: [1, 4], CONFIRMED_KEY: [2]}
    assert frame_provenance(meta, 6).tolist() == codes.tolist()
    assert counts(codes) == {"human": 3, "confirmed": 1, "unconfirmed": 2}


def test_an_all_human_revision_stores_nothing() -> None:
    assert provenance_meta(np.zeros(5, np.uint8)) == {}
    assert frame_provenance({}, 3).tolist() == [0, 0, 0]
    assert frame_provenance(None, 2).tolist() == [0, 0]


@pytest.mark.parametrize(
    ("unconfirmed", "confirmed", "message"),
    [
        ([5], [], r"machine_frames must be frame indices in \[0, 5\), got 5"),
        ([-1], [], "got -1"),
        ([True], [], "got True"),
        (["2"], [], "got '2'"),
        ([1, 1], [], "lists a frame twice"),
        ([], [0, 0], "confirmed_frames lists a frame twice"),
        ([3], [3], "frame 3 is in both"),
    ],
)
def test_bad_frame_lists_are_refused(
    unconfirmed: list[object], confirmed: list[object], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        provenance_array(5, unconfirmed, confirmed)


def test_bad_codes_are_refused() -> None:
    with pytest.raises(ValueError, match="one code per frame"):
        provenance_meta(np.array([0, 3]))
    with pytest.raises(ValueError, match="one code per frame"):
        provenance_meta(np.zeros((2, 2), np.uint8))


def test_reading_stored_meta_is_lenient_and_cautious() -> None:
    # What an old or foreign writer may have stored: stray entries are ignored, and a frame in
    # both lists is read as unconfirmed.
    meta = {UNCONFIRMED_KEY: [0, 9, "x", True, 2], CONFIRMED_KEY: [2, 3], "other": 1}
    assert frame_provenance(meta, 4).tolist() == [
        Provenance.unconfirmed,
        Provenance.human,
        Provenance.unconfirmed,
        Provenance.confirmed,
    ]
