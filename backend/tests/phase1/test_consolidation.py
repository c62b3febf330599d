"""Consensus of phase-1 answers: tables of hand-made cases."""

import math

import numpy as np
import pytest

from tracklabel.phase1.consolidation import Answer, consolidate


def vis(answer_id, x, y):
    return Answer(answer_id, True, x, y)


def hid(answer_id):
    return Answer(answer_id, False)


Q = (10.0, 20.0)  # query point at frame 0


def one(answers, num_frames=2, query_frame=0):
    """Consensus of frame 1 given its answers."""
    return consolidate({1: answers}, num_frames, query_frame, Q).frames[1]


@pytest.mark.parametrize(
    ("answers", "visible", "xy", "split", "spread"),
    [
        # k = 1
        ([vis("a", 3, 4)], True, (3, 4), (1, 0), 0.0),
        ([hid("a")], False, Q, (0, 1), None),
        # k = 3: median of the visible clicks, x and y independently
        ([vis("a", 0, 0), vis("b", 10, 1), vis("c", 4, 9)], True, (4, 1), (3, 0), 8.0),
        ([vis("a", 1, 1), vis("b", 3, 3), hid("c")], True, (2, 2), (2, 1), math.hypot(1, 1)),
        ([vis("a", 1, 1), hid("b"), hid("c")], False, Q, (1, 2), 0.0),
        ([hid("a"), hid("b"), hid("c")], False, Q, (0, 3), None),  # all hidden
        # ties count as hidden
        ([vis("a", 5, 5), hid("b")], False, Q, (1, 1), 0.0),
        ([vis("a", 0, 0), vis("b", 2, 0), hid("c"), hid("d")], False, Q, (2, 2), 1.0),
        # an outlier does not pull the median
        ([vis("a", 5, 5), vis("b", 5, 6), vis("c", 500, 5)], True, (5, 5), (3, 0), 495.0),
        # nobody answered: hidden, carried
        ([], False, Q, (0, 0), None),
    ],
)
def test_frame_consensus(answers, visible, xy, split, spread):
    f = one(answers)
    assert f.visible is visible
    assert (f.x, f.y) == pytest.approx(xy)
    assert (f.n_visible, f.n_hidden) == split
    assert f.carried is (not visible)
    assert f.spread_px == (None if spread is None else pytest.approx(spread))
    assert f.answer_ids == tuple(a.answer_id for a in answers)
    expected_used = tuple(a.answer_id for a in answers if a.visible) if visible else ()
    assert f.position_answer_ids == expected_used


def test_query_frame_is_the_query_point_and_ignores_answers():
    track = consolidate({0: [hid("x")], 1: [vis("a", 1, 2)]}, 2, 0, Q)
    q = track.frames[0]
    assert (q.visible, q.x, q.y, q.is_query_frame, q.carried) == (True, *Q, True, False)
    assert q.answer_ids == () and (q.n_visible, q.n_hidden) == (0, 0)
    assert not track.frames[1].is_query_frame


def test_hidden_positions_carry_the_last_known_chronologically():
    answers = {
        0: [hid("h0")],  # before any visible frame: the query point
        1: [vis("v1", 7, 8)],
        2: [hid("h2")],  # last known: frame 1
        4: [hid("h4")],  # last known: the query frame (3)
        5: [vis("v5", 1, 1), vis("w5", 3, 3)],
        6: [hid("h6")],
    }
    track = consolidate(answers, 7, 3, (30.0, 40.0))
    xy = [(f.x, f.y) for f in track.frames]
    assert xy == [(30, 40), (7, 8), (7, 8), (30, 40), (30, 40), (2, 2), (2, 2)]
    assert track.visibility().tolist() == [False, True, False, True, False, True, False]
    np.testing.assert_array_equal(track.positions(), np.array(xy, np.float64))
    assert [f.carried for f in track.frames] == [True, False, True, False, True, False, True]


def test_later_query_frame_with_segments_from_several_workers():
    # Query at frame 2 of 4; two workers per frame, one of them sloppy.
    answers = {
        3: [vis("a3", 11, 21), vis("b3", 13, 23)],
        1: [vis("a1", 9, 19), hid("b1")],
        0: [hid("a0"), hid("b0")],
    }
    track = consolidate(answers, 4, 2, Q)
    assert [f.visible for f in track.frames] == [False, False, True, True]
    assert (track.frames[3].x, track.frames[3].y) == (12, 22)
    assert (track.frames[1].x, track.frames[1].y) == Q  # tie -> hidden, before any visible
    assert track.frames[0].spread_px is None
    assert track.query_xy == Q and track.query_frame == 2


@pytest.mark.parametrize(
    ("answers", "match"),
    [
        ({1: [Answer("a", True)]}, "finite x and y"),
        ({1: [Answer("a", True, float("nan"), 1)]}, "finite x and y"),
        ({1: [vis("a", 1, 1)], 0: [vis("a", 1, 1)]}, "twice"),
        ({5: [hid("a")]}, "frame 5"),
    ],
)
def test_invalid_answers(answers, match):
    with pytest.raises(ValueError, match=match):
        consolidate(answers, 2, 0, Q)


def test_invalid_query_frame():
    with pytest.raises(ValueError):
        consolidate({}, 2, 2, Q)


def test_integer_answer_ids_and_hidden_answers_with_stale_positions():
    f = one([Answer(1, False, 99.0, 99.0), Answer(2, True, 4.0, 4.0), Answer(3, True, 6.0, 6.0)])
    assert (f.visible, f.x, f.y, f.answer_ids, f.position_answer_ids) == (
        True,
        5.0,
        5.0,
        (1, 2, 3),
        (2, 3),
    )
