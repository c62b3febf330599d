"""Random queries for videos without masks, split by admin-drawn boxes."""

import pytest

from tracklabel.queries.sampling import (
    FrameBoxes,
    frames_missing_boxes,
    sample_random_without_masks,
)

W, H, T = 40, 30, 20


def sample(n, fg, bg, share, seed=0, frames=(0,)):
    """The same boxes drawn on every query frame."""
    boxes = {t: FrameBoxes(tuple(fg), tuple(bg)) for t in frames}
    return sample_random_without_masks(T, W, H, n, boxes, share, seed)


def kinds(result):
    return [q.kind for q in result.queries]


def test_split_by_share_and_regions():
    result = sample(10, [(10, 10, 20, 20)], [], 0.8)
    fg = [q for q in result.queries if q.kind == "random"]
    bg = [q for q in result.queries if q.kind == "background"]
    assert (len(fg), len(bg)) == (8, 2)
    assert all(10 <= q.x < 20 and 10 <= q.y < 20 for q in fg)
    assert all(not (10 <= q.x < 20 and 10 <= q.y < 20) for q in bg)
    assert all(q.bbox == (10, 10, 20, 20) and q.object_id is None for q in fg)
    assert all(q.bbox is None and q.object_id is None for q in bg)
    assert result.background_target == 2


def test_background_boxes_minus_foreground():
    result = sample(50, [(0, 0, 6, 6)], [(0, 0, 10, 10)], 0.5, seed=3)
    bg = [q for q in result.queries if q.kind == "background"]
    assert len(bg) == 25
    assert all(q.x < 10 and q.y < 10 and not (q.x < 6 and q.y < 6) for q in bg)


def test_pixel_centre_inclusion_and_shortfall():
    # Centres 0.5 and 1.5 lie in [0, 2.5); 2.5 does not. One row: y 0.5 in [0, 1).
    result = sample(5, [(0, 0, 2.5, 1)], [], 1.0)
    assert sorted((q.x, q.y) for q in result.queries) == [(0.5, 0.5), (1.5, 0.5)]
    assert [(s.kind, s.wanted, s.got) for s in result.shortfalls] == [("random", 5, 2)]
    assert result.queries[0].bbox == (0, 0, 2, 1)


def test_bbox_is_the_first_box_holding_the_point():
    result = sample(200, [(0, 0, 10, 10), (5, 5, 20, 20)], [], 1.0)
    for q in result.queries:
        expected = (0, 0, 10, 10) if q.x < 10 and q.y < 10 else (5, 5, 20, 20)
        assert q.bbox == expected


def test_share_rounds_half_up_and_zero_share_needs_no_boxes():
    assert kinds(sample(2, [(0, 0, 5, 5)], [], 0.25)).count("random") == 1
    everywhere = sample(7, [], [], 0.0)
    assert kinds(everywhere) == ["background"] * 7


def test_no_duplicates_across_kinds_and_frames_are_independent():
    result = sample(W * H, [(0, 0, 20, 30)], [], 0.5, frames=(0, 5))
    for t in (0, 5):
        pixels = [(q.x, q.y) for q in result.queries if q.frame == t]
        assert len(pixels) == len(set(pixels)) == W * H
    assert result.query_frames == (0, 5)


def test_deterministic():
    a = sample(30, [(0, 0, 20, 20)], [(20, 0, 40, 30)], 0.7, seed=11, frames=(3, 0))
    b = sample(30, [(0, 0, 20, 20)], [(20, 0, 40, 30)], 0.7, seed=11, frames=(0, 3))
    c = sample(30, [(0, 0, 20, 20)], [(20, 0, 40, 30)], 0.7, seed=12, frames=(0, 3))
    assert a == b
    assert a.queries != c.queries


@pytest.mark.parametrize(
    ("n", "fg", "share", "frames", "match"),
    [
        (5, [], 0.5, (0,), "foreground box"),
        (5, [(3, 3, 3, 9)], 0.5, (0,), "x0 < x1"),
        (5, [(float("nan"), 0, 3, 9)], 0.5, (0,), "finite"),
        (5, [(50, 50, 60, 60)], 0.5, (0,), "covers no pixel"),
        (5, [(0, 0, 1, 1)], 0.5, (T,), "query frames"),
        (5, [(0, 0, 1, 1)], 0.5, (), "query frames"),
        (5, [(0, 0, 1, 1)], 1.5, (0,), "foreground_share"),
        (-1, [(0, 0, 1, 1)], 0.5, (0,), "n >= 0"),
    ],
)
def test_invalid_inputs(n, fg, share, frames, match):
    with pytest.raises(ValueError, match=match):
        sample(n, fg, [], share, frames=frames)


def test_each_frame_is_sampled_with_its_own_boxes():
    # An object that moved: its box at frame 0 and at frame 10 do not overlap.
    boxes = {
        0: FrameBoxes(((0, 0, 10, 10),), ((30, 20, 40, 30),)),
        10: FrameBoxes(((25, 15, 35, 25),), ()),
    }
    result = sample_random_without_masks(T, W, H, 20, boxes, 0.5, 1)
    at = {t: [q for q in result.queries if q.frame == t] for t in (0, 10)}
    assert all(q.x < 10 and q.y < 10 for q in at[0] if q.kind == "random")
    assert all(q.x >= 30 and q.y >= 20 for q in at[0] if q.kind == "background")
    assert all(25 <= q.x < 35 and 15 <= q.y < 25 for q in at[10] if q.kind == "random")
    assert all(q.bbox == (25, 15, 35, 25) for q in at[10] if q.kind == "random")
    assert all(not (25 <= q.x < 35 and 15 <= q.y < 25) for q in at[10] if q.kind == "background")
    # The frame-0 points are those of a run over frame 0 alone (frames draw independently).
    alone = sample_random_without_masks(T, W, H, 20, {0: boxes[0]}, 0.5, 1)
    assert alone.queries == at[0]


def test_frames_missing_boxes():
    boxes = {0: FrameBoxes(((0, 0, 5, 5),)), 3: FrameBoxes((), ((0, 0, 5, 5),)), 4: FrameBoxes()}
    assert frames_missing_boxes(boxes, [0, 3, 4, 9], needs_foreground=True) == [3, 4, 9]
    assert frames_missing_boxes(boxes, [9, 4, 3, 0], needs_foreground=False) == [4, 9]
    with pytest.raises(ValueError, match=r"foreground box on frame\(s\) 3, 4"):
        sample_random_without_masks(T, W, H, 5, boxes, 0.5, 0)
