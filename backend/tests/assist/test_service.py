"""Assist on a stored video: frames read from the media directory (tracklabel.assist.service)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.factories import synth_video
from tracklabel.assist import frames, service
from tracklabel.assist.engine import Keyframe, Mode, Status
from tracklabel.db import Database
from tracklabel.errors import InvalidInput, NotFound
from tracklabel.media import service as media_service
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.synth import SynthVideo

FRAMES = 48


@pytest.fixture
def stored(db: Database, store: MediaStore, tmp_path: Path) -> tuple[Video, SynthVideo]:
    video_id, synth, _ = synth_video(db, store, tmp_path, frames=FRAMES, width=320, height=240)
    with db.session() as s:
        video = media_service.get_video(s, video_id)
        s.expunge(video)
    return video, synth


def steady_track(synth: SynthVideo) -> int:
    """An object point visible in every frame."""
    return steady_tracks(synth)[0]


def steady_tracks(synth: SynthVideo) -> list[int]:
    visible = ~synth.occluded
    ids = np.flatnonzero(visible.all(axis=1) & (synth.point_object_ids > 0))
    assert len(ids), "the synthetic video has no object point visible throughout"
    return [int(n) for n in ids]


def keyframes(synth: SynthVideo, n: int, frames: list[int]) -> list[Keyframe]:
    gt = synth.target_points[n]
    return [Keyframe(f, float(gt[f, 0]), float(gt[f, 1]), not synth.occluded[n, f]) for f in frames]


def test_flow_on_stored_frames_beats_linear(
    stored: tuple[Video, SynthVideo], store: MediaStore
) -> None:
    video, synth = stored
    inner = [t for t in range(17) if t not in (0, 8, 16)]
    flow_hits = line_hits = total = 0
    flow_errors: list[float] = []
    for n in steady_tracks(synth):
        keys = keyframes(synth, n, [0, 8, 16])
        flow = service.assist_span(store, video, keys, (0, 16), Mode.flow)
        line = service.assist_span(store, video, keys, (0, 16), Mode.linear)
        assert flow.status[[0, 8, 16]].tolist() == [Status.keyframe] * 3
        for k in keys:
            assert flow.xy[k.frame].tolist() == np.float32([k.x, k.y]).tolist()
        assert (line.status[inner] == Status.proposed).all()
        gt = synth.target_points[n, :17]
        proposed = [t for t in inner if flow.status[t] == Status.proposed]
        assert all(flow.status[t] == Status.uncertain for t in inner if t not in proposed)
        assert np.isnan(flow.xy[[t for t in inner if t not in proposed]]).all()
        errors = np.linalg.norm(flow.xy[proposed] - gt[proposed], axis=1)
        flow_errors += errors.tolist()
        flow_hits += int((errors < 2).sum())
        line_hits += int((np.linalg.norm(line.xy[inner] - gt[inner], axis=1) < 2).sum())
        total += len(inner)
        assert flow.window is not None  # on a frame this small, the whole frame
    # Uncertain frames count as misses: flow still gets more frames within 2 px.
    assert flow_hits > line_hits
    assert np.median(flow_errors) < 1.0


def test_a_crop_too_small_is_computed_again_on_whole_frames(
    stored: tuple[Video, SynthVideo], store: MediaStore, monkeypatch: pytest.MonkeyPatch
) -> None:
    video, synth = stored
    n = steady_track(synth)
    keys = keyframes(synth, n, [2, 14])
    whole = frames.Window.whole(video.width, video.height)
    monkeypatch.setattr(service, "search_window", lambda *_: whole)
    reference = service.assist_span(store, video, keys, (2, 14), Mode.flow)
    x, y = int(keys[0].x), int(keys[0].y)
    tiny = frames.Window(max(0, x - 4), max(0, y - 4), x + 5, y + 5)
    monkeypatch.setattr(service, "search_window", lambda *_: tiny)
    out = service.assist_span(store, video, keys, (2, 14), Mode.flow)
    np.testing.assert_array_equal(out.status, reference.status)
    np.testing.assert_allclose(out.xy, reference.xy, atol=1e-4)


def test_hidden_keyframes_leave_their_spans_unfilled(
    stored: tuple[Video, SynthVideo], store: MediaStore
) -> None:
    video, synth = stored
    n = steady_track(synth)
    keys = keyframes(synth, n, [0, 5, 10])
    keys[1] = Keyframe(5, keys[1].x, keys[1].y, False)
    for mode in Mode:
        out = service.assist_span(store, video, keys, (0, 10), mode)
        assert out.not_filled == [(0, 5, "occluded"), (5, 10, "occluded")]
        assert (out.status[[1, 2, 3, 4, 6, 7, 8, 9]] == Status.not_filled).all()


def test_search_window_grows_with_the_hop() -> None:
    near = [Keyframe(0, 1000, 600, True), Keyframe(5, 1010, 600, True)]
    far = [Keyframe(0, 100, 100, True), Keyframe(5, 400, 100, True)]
    m = service.MIN_MARGIN
    assert service.search_window(near, 1920, 1080) == frames.Window(
        1000 - m, 600 - m, 1010 + m + 1, 600 + m + 1
    )
    w = service.search_window(far, 1920, 1080)
    assert (w.x0, w.x1) == (0, 701) and (w.y0, w.y1) == (0, 401)
    hidden = [Keyframe(0, 100, 100, False), Keyframe(5, 400, 100, False)]
    assert service.search_window(hidden, 640, 480) == frames.Window.whole(640, 480)


@pytest.mark.parametrize(
    ("keys", "span", "message"),
    [
        ([Keyframe(0, 5, 5, True), Keyframe(FRAMES, 5, 5, True)], (0, FRAMES), "outside the video"),
        ([Keyframe(0, 5, 5, True), Keyframe(0, 6, 5, True)], (0, 3), "given twice"),
        ([Keyframe(0, 5, 5, True), Keyframe(3, 320, 5, True)], (0, 3), "outside the 320×240 frame"),
        ([Keyframe(0, 5, 5, True), Keyframe(3, float("inf"), 5, False)], (0, 3), "finite"),
        ([Keyframe(0, 5, 5, True), Keyframe(3, 5, 5, True)], (0, 4), "frame 4 is not a keyframe"),
        ([Keyframe(0, 5, 5, True), Keyframe(3, 5, 5, True)], (3, 0), "to a later one"),
    ],
)
def test_bad_requests_are_refused(
    tmp_path: Path, keys: list[Keyframe], span: tuple[int, int], message: str
) -> None:
    # Refused before a frame is read: no frame exists.
    video = Video(width=320, height=240, num_frames=FRAMES, storage_key="none")
    with pytest.raises(InvalidInput, match=message):
        service.assist_span(MediaStore(tmp_path), video, keys, span, Mode.flow)


def test_a_span_too_long_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    video = Video(width=320, height=240, num_frames=FRAMES, storage_key="none")
    store = MediaStore(tmp_path)
    monkeypatch.setattr(service, "MAX_SPAN_FRAMES", 10)
    keys = [Keyframe(0, 5, 5, True), Keyframe(10, 5, 5, True)]
    with pytest.raises(InvalidInput, match="11 frames is longer than the 10"):
        service.assist_span(store, video, keys, (0, 10), Mode.linear)


def test_a_flow_span_of_too_many_pixels_is_refused(tmp_path: Path) -> None:
    # What a request holds in memory is bounded, whatever the frame size.
    video = Video(width=3840, height=2160, num_frames=FRAMES, storage_key="none")
    keys = [Keyframe(0, 5, 5, True), Keyframe(40, 5, 5, True)]
    store = MediaStore(tmp_path)  # holds no frame: a refusal must come before any read
    with pytest.raises(InvalidInput, match=r"41 frames at 3840×2160 is more .*at most 37 frames"):
        service.assist_span(store, video, keys, (0, 40), Mode.flow)
    # Linear reads no frame, so no such limit.
    out = service.assist_span(store, video, keys, (0, 40), Mode.linear)
    assert (out.status[1:-1] == Status.proposed).all()


def test_a_missing_frame_is_a_clear_error(
    stored: tuple[Video, SynthVideo], store: MediaStore
) -> None:
    video, synth = stored
    n = steady_track(synth)
    store.frame_path(video.storage_key, 3, video.frame_format).unlink()
    with pytest.raises(NotFound, match="frame 3 is missing"):
        service.assist_span(store, video, keyframes(synth, n, [0, 6]), (0, 6), Mode.flow)


def test_decoded_frames_are_cached_within_a_byte_budget(
    stored: tuple[Video, SynthVideo], store: MediaStore
) -> None:
    video, _ = stored
    frames.cache.clear()
    whole = frames.Window.whole(video.width, video.height)
    first = frames.read_frames(store, video, 0, 3, whole)
    hits = frames.cache.hits
    again = frames.read_frames(store, video, 0, 3, whole)
    assert frames.cache.hits == hits + 4
    assert all(a is b or np.shares_memory(a, b) for a, b in zip(first, again, strict=True))
    assert not again[0].flags.writeable  # shared between requests: nobody may draw on it

    small = frames.GrayCache(max_bytes=3 * first[0].nbytes)
    for t, f in enumerate(first):
        small.put(("k", t), f)
    assert small.nbytes == 3 * first[0].nbytes
    assert small.get(("k", 0)) is None  # the oldest went out
    assert small.get(("k", 3)) is not None
