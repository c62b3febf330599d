"""Hand-made cases of the query sampler: formulas, definitions, reports, determinism."""

import numpy as np
import pytest

from tracklabel.queries.sampling import (
    SamplingParams,
    interior_pixels,
    max_background,
    points_for_area,
    query_frames,
    sample_queries,
)

W = H = 100


@pytest.mark.parametrize(
    ("params", "num_frames", "expected"),
    [
        (SamplingParams(), 50, (0,)),
        (SamplingParams(), 1, (0,)),
        (SamplingParams(every_k=100), 1000, tuple(range(0, 1000, 100))),
        (SamplingParams(every_k=100), 250, (0, 100, 200)),
        (SamplingParams(every_k=500), 100, (0,)),
        (SamplingParams(fractions=(0.25, 0.5, 0.75)), 10, (0, 2, 5, 7)),
        (SamplingParams(fractions=(0.25, 0.5, 0.75)), 1, (0,)),
        (SamplingParams(fractions=(0.29,)), 100, (0, 29)),  # 0.29 * 100 = 28.999... in floats
        (SamplingParams(every_k=4, fractions=(0.5,)), 10, (0, 4, 5, 8)),
    ],
)
def test_query_frames(params, num_frames, expected):
    assert query_frames(params, num_frames) == expected


@pytest.mark.parametrize(
    ("area", "cap", "expected"),
    [
        (1, None, 1),  # max(1, ...) : every present object gets a point
        (199, None, 1),  # 50 * 199 / 10000 = 0.995
        (200, None, 1),  # exactly 1/50 of the frame
        (400, None, 2),
        (10000, None, 50),  # the whole frame
        (10000, 5, 5),  # LVOS cap
        (400, 5, 2),
    ],
)
def test_points_for_area(area, cap, expected):
    assert points_for_area(area, W, H, SamplingParams(cap=cap)) == expected


@pytest.mark.parametrize(
    ("foreground", "share", "expected"),
    [
        (0, 0.2, 0),
        (3, 0.2, 0),  # 1 of 4 = 25%
        (4, 0.2, 0),  # 1 of 5 = 20%: not strictly fewer
        (5, 0.2, 1),  # 1 of 6 = 16.7%
        (100, 0.2, 24),  # 24 of 124 = 19.4%; 25 of 125 = 20%
        (101, 0.2, 25),
        (100, 0.0, 0),
        (10, 0.5, 9),
    ],
)
def test_max_background(foreground, share, expected):
    assert max_background(foreground, share) == expected


def frame_with(objects, texture=None):
    """objects: {id: (x0, y0, x1, y1)} filled in order; texture: RGB or flat grey."""
    mask = np.zeros((H, W), np.uint8)
    for oid, (x0, y0, x1, y1) in objects.items():
        mask[y0:y1, x0:x1] = oid
    rgb = np.full((H, W, 3), 90, np.uint8) if texture is None else texture
    return rgb, mask


def test_interior_is_at_least_margin_from_the_boundary():
    _, mask = frame_with({1: (30, 20, 70, 60)})  # 40 x 40
    rows, cols = interior_pixels(mask, 1, (30, 20, 70, 60), 10)
    # Row r is r - 19 px from the row above the square: interior rows 29..50, cols 39..60.
    assert (rows.min(), rows.max(), cols.min(), cols.max()) == (29, 50, 39, 60)
    assert rows.size == 22 * 22


def test_frame_edge_counts_as_boundary():
    _, mask = frame_with({1: (0, 0, 40, 40)})
    rows, cols = interior_pixels(mask, 1, (0, 0, 40, 40), 10)
    assert (rows.min(), rows.max(), cols.min(), cols.max()) == (9, 30, 9, 30)


def test_corner_distance_is_euclidean():
    _, mask = frame_with({1: (30, 20, 70, 60)})
    rows, cols = interior_pixels(mask, 1, (30, 20, 70, 60), 10)
    inside = set(zip(rows.tolist(), cols.tolist(), strict=True))
    assert (29, 39) in inside  # 10 px from the top and left edges, the corner pixel is 14 px away


def step_texture(column):
    """Grey 0 left of ``column``, 100 from it on: Sobel magnitude 400 in columns column-1 and
    column, 0 elsewhere (inside the frame)."""
    rgb = np.zeros((H, W, 3), np.uint8)
    rgb[:, column:] = 100
    return rgb


def run(objects, moving, texture=None, **kw):
    frames = {0: frame_with(objects, texture)}
    return sample_queries(frames, moving, 10, W, H, SamplingParams(**kw))


def test_gradient_points_take_the_top_magnitudes_in_raster_order():
    # 40 x 40 object: area 1600 -> p = 8; interior rows 29..50, cols 39..60.
    result = run({1: (30, 20, 70, 60)}, {1}, step_texture(50))
    grad = [(q.y, q.x) for q in result.queries if q.kind == "gradient"]
    expected = [(r + 0.5, c + 0.5) for r in range(29, 33) for c in (49, 50)]
    assert grad == expected
    (count,) = result.counts
    assert (count.object_id, count.area, count.p, count.gradient, count.random) == (
        1,
        1600,
        8,
        8,
        8,
    )
    assert all(q.bbox == (30, 20, 70, 60) for q in result.queries if q.object_id == 1)


def test_random_points_avoid_gradient_points_and_stay_inside():
    result = run({1: (30, 20, 70, 60)}, {1}, step_texture(50))
    grad = {(q.x, q.y) for q in result.queries if q.kind == "gradient"}
    rand = [(q.x, q.y) for q in result.queries if q.kind == "random"]
    assert len(rand) == len(set(rand)) == 8 and not grad & set(rand)
    assert all(39.5 <= x <= 60.5 and 29.5 <= y <= 50.5 for x, y in rand)


def test_cap():
    result = run({1: (30, 20, 70, 60)}, {1}, step_texture(50), cap=3)
    kinds = [q.kind for q in result.queries]
    assert (kinds.count("gradient"), kinds.count("random")) == (3, 3)


def test_flat_object_reports_a_gradient_shortfall():
    result = run({1: (30, 20, 70, 60)}, {1})
    assert [(s.object_id, s.kind, s.wanted, s.got) for s in result.shortfalls] == [
        (1, "gradient", 8, 0)
    ]
    assert [q.kind for q in result.queries].count("random") == 8


def test_random_shortfall_when_interior_is_small():
    # 19 x 19 square, margin 10: one interior pixel, the centre, exactly 10 px from outside.
    result = run({1: (10, 10, 29, 29)}, {1}, points_per_area=5000)
    assert [q.kind for q in result.queries if q.kind != "background"] == ["random"]
    assert (result.queries[0].x, result.queries[0].y) == (19.5, 19.5)
    assert {(s.kind, s.wanted, s.got) for s in result.shortfalls} == {
        ("gradient", 180, 0),  # 5000 * 361 // 10000
        ("random", 180, 1),
    }


def test_absent_and_thin_objects_are_reported():
    result = run({1: (10, 10, 15, 90), 2: (30, 20, 70, 60)}, {1, 2, 7}, step_texture(50))
    assert [(s.object_id, s.frame, s.reason) for s in result.skipped] == [
        (1, 0, "no_interior"),
        (7, 0, "absent"),
    ]
    assert [(c.object_id, c.gradient, c.random) for c in result.counts] == [(1, 0, 0), (2, 8, 8)]


def test_background_excludes_moving_objects_and_tags_stationary_ones():
    # Object 2 is stationary and covers the rest of the frame's upper half.
    result = run({2: (0, 0, 100, 50), 1: (30, 20, 70, 60)}, {1}, step_texture(50))
    background = [q for q in result.queries if q.kind == "background"]
    assert len(background) == result.background_allowed == 3  # 16 foreground: 3/19 < 20%
    for q in background:
        inside_1 = 30 <= q.x < 70 and 20 <= q.y < 60
        assert not inside_1
        if q.y < 50:
            assert (q.object_id, q.bbox) == (2, (0, 0, 100, 50))
        else:
            assert (q.object_id, q.bbox) == (None, None)


@pytest.mark.parametrize(("requested", "expected"), [(0, 0), (2, 2), (50, 3)])
def test_background_points_parameter_never_exceeds_the_share(requested, expected):
    result = run({1: (30, 20, 70, 60)}, {1}, step_texture(50), background_points=requested)
    assert result.background_target == expected
    assert [q.kind for q in result.queries].count("background") == expected


def test_background_is_split_over_query_frames_by_foreground():
    rgb, mask = frame_with({1: (30, 20, 70, 60)}, step_texture(50))
    params = SamplingParams(every_k=5)  # frames 0 and 5, 16 foreground points each
    result = sample_queries(lambda t: (rgb, mask), {1}, 10, W, H, params)
    per_frame = [
        sum(q.kind == "background" and q.frame == t for q in result.queries) for t in (0, 5)
    ]
    assert result.background_allowed == 7  # 7 / 39 < 20% <= 8 / 40
    assert per_frame == [4, 3]  # equal remainders: the earlier frame gets the extra point


def test_nothing_moving_gives_no_queries():
    result = run({1: (30, 20, 70, 60)}, set(), step_texture(50))
    assert result.queries == [] and result.background_allowed == 0 and result.counts == []


def test_mapping_and_callable_give_the_same_result():
    rgb, mask = frame_with({1: (30, 20, 70, 60)}, step_texture(50))
    a = sample_queries({0: (rgb, mask)}, {1}, 10, W, H, SamplingParams(seed=4))
    b = sample_queries(lambda t: (rgb, mask), [1], 10, W, H, SamplingParams(seed=4))
    assert a == b


def test_seed_changes_random_points_only():
    rgb, mask = frame_with({1: (30, 20, 70, 60)}, step_texture(50))

    def sample(seed, **kw):
        return sample_queries({0: (rgb, mask)}, {1}, 10, W, H, SamplingParams(seed=seed, **kw))

    a, b = sample(1), sample(2)
    assert [q for q in a.queries if q.kind == "gradient"] == [
        q for q in b.queries if q.kind == "gradient"
    ]
    assert [q for q in a.queries if q.kind == "random"] != [
        q for q in b.queries if q.kind == "random"
    ]


def test_adding_a_query_frame_keeps_the_other_frames_points():
    rgb, mask = frame_with({1: (30, 20, 70, 60)}, step_texture(50))
    source = lambda t: (rgb, mask)  # noqa: E731
    one = sample_queries(source, {1}, 10, W, H, SamplingParams(seed=9))
    two = sample_queries(source, {1}, 10, W, H, SamplingParams(seed=9, every_k=5))
    frame0 = [q for q in two.queries if q.frame == 0 and q.kind != "background"]
    assert frame0 == [q for q in one.queries if q.kind != "background"]


def test_invalid_inputs():
    rgb, mask = frame_with({1: (30, 20, 70, 60)})
    with pytest.raises(ValueError, match="positive"):
        sample_queries({0: (rgb, mask)}, {0}, 10, W, H)
    with pytest.raises(ValueError, match="frame 0: RGB"):
        sample_queries({0: (rgb[:, :, 0], mask)}, {1}, 10, W, H)
    with pytest.raises(ValueError, match="frame 0: RGB"):
        sample_queries({0: (rgb.astype(np.float32), mask)}, {1}, 10, W, H)
    with pytest.raises(ValueError, match="frame 0: mask"):
        sample_queries({0: (rgb, mask[:50])}, {1}, 10, W, H)
    with pytest.raises(ValueError, match="frame"):
        sample_queries({0: (rgb, mask)}, {1}, 0, W, H)


@pytest.mark.parametrize(
    "kw",
    [
        {"seed": -1},
        {"every_k": 0},
        {"fractions": (1.0,)},
        {"cap": 0},
        {"interior_margin": -1},
        {"background_max_share": 1.0},
        {"background_points": -1},
    ],
)
def test_invalid_params(kw):
    with pytest.raises(ValueError):
        SamplingParams(**kw)
