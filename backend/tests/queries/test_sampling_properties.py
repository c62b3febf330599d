"""Property tests of the query sampler on generated videos, checked against brute force."""

from collections import defaultdict

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.queries.scenes import Scene, reference_interior, reference_magnitude
from tracklabel.queries.sampling import SamplingParams, SamplingResult, sample_queries

T = 40

scenes = st.builds(
    Scene,
    seed=st.integers(0, 2**31),
    # Frames large enough for a 10 px interior; small ones for the edge cases.
    width=st.sampled_from([17, 40, 64, 96, 128]),
    height=st.sampled_from([23, 48, 80, 120]),
    n_objects=st.integers(1, 4),
    noise=st.sampled_from([0, 4, 60]),
)
params = st.builds(
    SamplingParams,
    seed=st.integers(0, 2**31),
    every_k=st.sampled_from([None, 15, 40]),
    fractions=st.sampled_from([(), (0.25, 0.5, 0.75)]),
    # Larger allocations than the paper's make shortfalls and the top-p cut-off likely.
    points_per_area=st.sampled_from([50, 500, 5000]),
    cap=st.sampled_from([None, 1, 3, 40]),
    sobel_threshold=st.sampled_from([0.0, 20.0, 150.0]),
    interior_margin=st.sampled_from([10.0, 0.0, 1.0, 3.0, 10.0]),
    background_max_share=st.sampled_from([0.0, 0.2, 0.5]),
    background_points=st.sampled_from([None, 0, 3]),
)


@st.composite
def cases(draw):
    """A scene, params, and moving ids: at least one of the scene's objects, maybe an absent id."""
    scene = draw(scenes)
    moving = draw(st.sets(st.integers(1, scene.n_objects), min_size=1))
    if draw(st.booleans()):
        moving.add(scene.n_objects + 1)
    return scene, draw(params), moving


run_settings = settings(max_examples=80, deadline=None)


def run(scene: Scene, p: SamplingParams, moving: set[int]) -> SamplingResult:
    return sample_queries(scene.frame, moving, T, scene.width, scene.height, p)


def pixel(q) -> tuple[int, int]:
    i, j = q.y - 0.5, q.x - 0.5
    assert i == int(i) and j == int(j), "queries sit at pixel centres"
    return int(i), int(j)


@run_settings
@given(case=cases())
def test_object_points(case):
    check_object_points(*case)


@pytest.mark.parametrize("seed", range(6))
def test_object_points_with_the_papers_parameters(seed):
    # Big objects on a larger frame, so the 10 px interior and τ = 20 are surely exercised.
    scene = Scene(seed, width=160, height=120, n_objects=3, noise=10 + seed % 3 * 20)
    result = check_object_points(scene, SamplingParams(seed=seed, every_k=20), {1, 2, 3})
    assert sum(c.gradient for c in result.counts) > 0


def check_object_points(scene: Scene, p: SamplingParams, moving: set[int]) -> SamplingResult:
    result = run(scene, p, moving)
    by_object = defaultdict(lambda: defaultdict(list))
    for q in result.queries:
        if q.kind != "background":
            by_object[(q.frame, q.object_id)][q.kind].append(pixel(q))
    counted = {(c.frame, c.object_id): c for c in result.counts}
    skipped = {(s.frame, s.object_id): s.reason for s in result.skipped}
    short = {(s.frame, s.object_id, s.kind): s for s in result.shortfalls}
    for t in result.query_frames:
        rgb, mask = scene.frame(t)
        magnitude = reference_magnitude(rgb)
        for oid in moving:
            obj = mask == oid
            area = int(obj.sum())
            if area == 0:
                assert skipped[(t, oid)] == "absent"
                assert (t, oid) not in counted and (t, oid) not in by_object
                continue
            c = counted[(t, oid)]
            want = max(1, p.points_per_area * area // (scene.width * scene.height))
            want = want if p.cap is None else min(want, p.cap)
            assert (c.area, c.p) == (area, want)
            interior = reference_interior(obj, p.interior_margin)
            if not interior.any():
                assert skipped[(t, oid)] == "no_interior"
                assert (c.gradient, c.random) == (0, 0)
                continue
            assert (t, oid) not in skipped
            grad = by_object[(t, oid)]["gradient"]
            rand = by_object[(t, oid)]["random"]
            assert (len(grad), len(rand)) == (c.gradient, c.random)
            # Gradient points: the first p interior pixels above τ by (-magnitude, row, col).
            ii, jj = np.nonzero(interior & (magnitude > p.sobel_threshold))
            ranked = sorted(zip(-magnitude[ii, jj], ii, jj, strict=True))
            expected = [(int(i), int(j)) for _, i, j in ranked[:want]]
            assert grad == expected
            for i, j in grad:
                assert interior[i, j] and magnitude[i, j] > p.sobel_threshold
            # Random points: interior, distinct, never a gradient point, as many as possible.
            assert all(interior[i, j] for i, j in rand)
            assert len(set(rand)) == len(rand) and not set(rand) & set(grad)
            assert len(rand) == min(want, int(interior.sum()) - len(grad))
            for kind, got in (("gradient", grad), ("random", rand)):
                if len(got) < want:
                    s = short[(t, oid, kind)]
                    assert (s.wanted, s.got) == (want, len(got))
                else:
                    assert (t, oid, kind) not in short
    return result


@run_settings
@given(case=cases())
def test_background_points(case):
    scene, p, moving = case
    result = run(scene, p, moving)
    background = [q for q in result.queries if q.kind == "background"]
    foreground = len(result.queries) - len(background)
    for q in background:
        _, mask = scene.frame(q.frame)
        i, j = pixel(q)
        label = int(mask[i, j])
        assert label not in moving
        assert q.object_id == (label or None)
        if q.object_id is None:
            assert q.bbox is None
        else:  # a stationary object's box
            rows, cols = np.nonzero(mask == label)
            assert q.bbox == (cols.min(), rows.min(), cols.max() + 1, rows.max() + 1)
    share = p.background_max_share
    if background:
        assert len(background) < share * len(result.queries)
    # The default aims for the most the rule allows: one more would break it.
    assert result.background_allowed + 1 >= share * (foreground + result.background_allowed + 1)
    assert result.background_target == (
        result.background_allowed
        if p.background_points is None
        else min(p.background_points, result.background_allowed)
    )
    missing = sum(s.wanted - s.got for s in result.shortfalls if s.kind == "background")
    assert len(background) == result.background_target - missing


@run_settings
@given(case=cases())
def test_no_duplicates_and_boxes(case):
    scene, p, moving = case
    result = run(scene, p, moving)
    keys = [(q.frame, *pixel(q)) for q in result.queries]
    assert len(set(keys)) == len(keys)
    for q in result.queries:
        assert q.frame in result.query_frames
        if q.kind != "background":
            _, mask = scene.frame(q.frame)
            rows, cols = np.nonzero(mask == q.object_id)
            assert q.bbox == (cols.min(), rows.min(), cols.max() + 1, rows.max() + 1)


@settings(max_examples=25, deadline=None)
@given(case=cases())
def test_same_seed_same_queries(case):
    scene, p, moving = case
    first = run(scene, p, moving)
    frames = {t: scene.frame(t) for t in first.query_frames}
    again = sample_queries(frames, sorted(moving, reverse=True), T, scene.width, scene.height, p)
    assert again == first
