"""The paper's algorithmic query sampler (ITTO §3.2), seeded and deterministic.

Per query frame and moving object with area A at that frame (W x H frame):
``p = max(1, floor(points_per_area * A / (W * H)))``, then ``min(p, cap)``. The object gets
p *gradient* points (top-p interior pixels by Sobel magnitude, magnitude > τ) and p *random*
points (uniform over the other interior pixels). *Background* points are uniform over pixels
outside every moving object and are strictly fewer than ``background_max_share`` of all queries.

Definitions where the paper is silent:
- interior: object pixels whose Euclidean distance (pixel centre to pixel centre, exact:
  ``cv2.distanceTransform`` with DIST_L2 and DIST_MASK_PRECISE) to the nearest pixel that is
  not the object is >= ``interior_margin``. The frame edge counts as a boundary (the object
  may continue outside the view, and a point near the edge soon leaves it).
- gradient ties: equal magnitudes are taken in raster order (row, then column).
- background count: by default the largest B with ``B < share * (F + B)``, F = all gradient
  and random points of the video; ``background_points`` lowers it (never raises it). B is split
  over the query frames in proportion to their F (largest remainder, earlier frame first on
  equal remainders). A background point on a stationary object carries that object's id and
  bbox; elsewhere both are None.
- randomness: each (frame, object), and each frame's background, draws from its own
  generator seeded with ``(seed, frame, object or 0, stream tag)``, so adding a query frame
  or an object does not reshuffle the others' points.
- moving objects are an input (``masks.moving_objects(stats, W, H, params.moving_threshold)``);
  frames are read once per query frame only, never the whole video.
- output order: per query frame ascending, per object ascending: gradient (by magnitude), random;
  then that frame's background points.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Literal

import cv2
import numpy as np
import numpy.typing as npt

from tracklabel.queries.masks import BBox, FrameObjectStats, LabelMask, frame_object_stats

QueryKind = Literal["gradient", "random", "background"]
SkipReason = Literal["absent", "no_interior"]  # absent at the query frame / no pixel >= margin
RGBFrame = npt.NDArray[np.uint8]
FrameSource = Callable[[int], tuple[RGBFrame, LabelMask]] | Mapping[int, tuple[RGBFrame, LabelMask]]
# Last entry of a generator's seed: keeps the background stream apart from the object streams
# (numpy's SeedSequence pads entropy with zeros, so a tag must never be 0).
_OBJECT_STREAM = 1
_BACKGROUND_STREAM = 2
_NO_MASK_STREAM = 3


@dataclass(frozen=True)
class SamplingParams:
    seed: int = 0
    every_k: int | None = None  # also frames K, 2K, ... (the paper: 100 for LVOS)
    fractions: tuple[float, ...] = ()  # also floor(f * T) (the paper: 1/4, 1/2, 3/4 for Ego4D)
    points_per_area: int = 50
    cap: int | None = None  # the paper: 5 for LVOS, 10 for Ego4D pseudo-masks
    sobel_threshold: float = 20.0
    interior_margin: float = 10.0
    background_max_share: float = 0.2
    background_points: int | None = None  # None: the most the share rule allows
    # Not used by the sampler itself: the caller passes it to masks.moving_objects.
    moving_threshold: float = 0.001

    def __post_init__(self) -> None:
        if self.seed < 0:
            raise ValueError("seed must be >= 0")
        if self.every_k is not None and self.every_k < 1:
            raise ValueError("every_k must be >= 1")
        if any(not 0.0 <= f < 1.0 for f in self.fractions):
            raise ValueError("fractions must lie in [0, 1)")
        if self.points_per_area < 0 or (self.cap is not None and self.cap < 1):
            raise ValueError("points_per_area must be >= 0 and cap >= 1")
        if self.interior_margin < 0 or not 0.0 <= self.background_max_share < 1.0:
            raise ValueError("interior_margin must be >= 0 and background_max_share in [0, 1)")
        if self.background_points is not None and self.background_points < 0:
            raise ValueError("background_points must be >= 0")


@dataclass(frozen=True)
class SampledQuery:
    kind: QueryKind
    object_id: int | None
    frame: int
    x: float  # pixel centre: j + 0.5
    y: float  # pixel centre: i + 0.5
    bbox: BBox | None  # the object's (x0, y0, x1, y1) at the query frame, inclusive-exclusive


@dataclass(frozen=True)
class SkippedObject:
    object_id: int
    frame: int
    reason: SkipReason


@dataclass(frozen=True)
class Shortfall:
    """Fewer points than wanted: too few interior pixels above τ, or too few pixels at all."""

    object_id: int | None  # None for background
    frame: int
    kind: QueryKind
    wanted: int
    got: int


@dataclass(frozen=True)
class ObjectCount:
    object_id: int
    frame: int
    area: int
    p: int  # after the cap: the number of gradient and of random points wanted
    gradient: int
    random: int


@dataclass(frozen=True)
class SamplingResult:
    query_frames: tuple[int, ...]
    queries: list[SampledQuery]
    counts: list[ObjectCount]  # one per (query frame, moving object present there)
    skipped: list[SkippedObject]
    shortfalls: list[Shortfall]
    background_allowed: int  # the most background points the share rule allows
    background_target: int  # what was aimed for (<= allowed)
    params: SamplingParams = field(default_factory=SamplingParams)


def query_frames(params: SamplingParams, num_frames: int) -> tuple[int, ...]:
    """Frame 0, every K frames, and floor(f * T) for each fraction; ascending, distinct."""
    if num_frames < 1:
        raise ValueError("a video needs at least one frame")
    frames = {0}
    if params.every_k is not None:
        frames.update(range(0, num_frames, params.every_k))
    # Fraction(str(f)) makes floor(0.25 * 100) exactly 25 whatever the float rounding.
    frames.update(math.floor(Fraction(str(f)) * num_frames) for f in params.fractions)
    return tuple(sorted(frames))


def points_for_area(area: int, width: int, height: int, params: SamplingParams) -> int:
    p = max(1, params.points_per_area * area // (width * height))  # integer floor, exact
    return p if params.cap is None else min(p, params.cap)


def max_background(foreground: int, share: float) -> int:
    """Largest B with B < share * (foreground + B), i.e. B < share * F / (1 - share)."""
    s = Fraction(str(share))
    bound = s * foreground / (1 - s)
    return max(0, math.ceil(bound) - 1)


def sobel_magnitude(rgb: RGBFrame) -> npt.NDArray[np.float64]:
    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    gx = cv2.Sobel(gray, cv2.CV_64F, 1, 0, ksize=3)
    gy = cv2.Sobel(gray, cv2.CV_64F, 0, 1, ksize=3)
    return np.sqrt(gx * gx + gy * gy)


def interior_pixels(
    mask: LabelMask, object_id: int, bbox: BBox, margin: float
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """Rows and columns (raster order) of the object's interior pixels.

    Only the bbox is transformed: padding it by one zero pixel makes the result identical
    to the whole frame with the frame edge as boundary, since nothing outside is the object.
    """
    x0, y0, x1, y1 = bbox
    obj = mask[y0:y1, x0:x1] == object_id
    dist = cv2.distanceTransform(
        np.pad(obj.astype(np.uint8), 1), cv2.DIST_L2, cv2.DIST_MASK_PRECISE
    )[1:-1, 1:-1]
    # `obj &` matters for margin 0, where every pixel (distance 0 outside) would pass.
    rows, cols = np.nonzero(obj & (dist >= margin))
    return rows + y0, cols + x0


@dataclass(frozen=True)
class _FrameDraw:
    frame: int
    foreground: list[SampledQuery]
    # Background candidates in random order: the first b of them are a uniform sample.
    background: list[SampledQuery]
    available: int  # pixels outside the moving objects


def sample_queries(
    frames: FrameSource,
    moving_ids: Collection[int],
    num_frames: int,
    width: int,
    height: int,
    params: SamplingParams | None = None,
    progress: Callable[[int, int | None], None] | None = None,
) -> SamplingResult:
    """Sample the queries of one video. ``frames[t]`` or ``frames(t)`` gives (RGB uint8
    [H, W, 3], label mask [H, W]); it is read once per query frame. ``progress(done, total)``
    is told of each query frame sampled."""
    params = params or SamplingParams()
    get = frames.__getitem__ if isinstance(frames, Mapping) else frames
    moving = sorted(set(moving_ids))
    if moving and moving[0] <= 0:
        raise ValueError("moving object ids must be positive (0 is the background)")
    qframes = query_frames(params, num_frames)
    report = _Report()
    draws = []
    for t in qframes:
        draws.append(_sample_frame(get(t), t, moving, width, height, params, report))
        if progress is not None:
            progress(len(draws), len(qframes))
    weights = [len(d.foreground) for d in draws]
    allowed = max_background(sum(weights), params.background_max_share)
    target = allowed if params.background_points is None else min(allowed, params.background_points)
    queries: list[SampledQuery] = []
    for draw, b in zip(draws, _split(target, weights), strict=True):
        queries.extend(draw.foreground)
        got = min(b, draw.available)
        if got < b:
            report.shortfalls.append(Shortfall(None, draw.frame, "background", b, got))
        queries.extend(draw.background[:got])
    return SamplingResult(
        qframes, queries, report.counts, report.skipped, report.shortfalls, allowed, target, params
    )


@dataclass
class _Report:
    counts: list[ObjectCount] = field(default_factory=list)
    skipped: list[SkippedObject] = field(default_factory=list)
    shortfalls: list[Shortfall] = field(default_factory=list)


def _sample_frame(
    item: tuple[Any, Any],
    t: int,
    moving: list[int],
    width: int,
    height: int,
    params: SamplingParams,
    report: _Report,
) -> _FrameDraw:
    rgb, mask = _checked(item, t, width, height)
    magnitude = sobel_magnitude(rgb)
    stats = frame_object_stats(mask)
    out: list[SampledQuery] = []
    for oid in moving:
        s = stats.get(oid)
        if s is None:
            report.skipped.append(SkippedObject(oid, t, "absent"))
            continue
        p = points_for_area(s.area, width, height, params)
        rows, cols = interior_pixels(mask, oid, s.bbox, params.interior_margin)
        if rows.size == 0:
            report.skipped.append(SkippedObject(oid, t, "no_interior"))
            report.counts.append(ObjectCount(oid, t, s.area, p, 0, 0))
            continue
        rng = np.random.default_rng([params.seed, t, oid, _OBJECT_STREAM])
        grad, rand = _object_points(rows, cols, magnitude, p, params.sobel_threshold, rng)
        out.extend(
            SampledQuery("gradient", oid, t, c + 0.5, r + 0.5, s.bbox)
            for r, c in zip(rows[grad].tolist(), cols[grad].tolist(), strict=True)
        )
        out.extend(
            SampledQuery("random", oid, t, c + 0.5, r + 0.5, s.bbox)
            for r, c in zip(rows[rand].tolist(), cols[rand].tolist(), strict=True)
        )
        if grad.size < p:
            report.shortfalls.append(Shortfall(oid, t, "gradient", p, int(grad.size)))
        if rand.size < p:
            report.shortfalls.append(Shortfall(oid, t, "random", p, int(rand.size)))
        report.counts.append(ObjectCount(oid, t, s.area, p, int(grad.size), int(rand.size)))
    # Enough candidates for any allocation: b_t <= floor(share * F_t / (1 - share)) + 1.
    share = Fraction(str(params.background_max_share))
    need = math.floor(share * len(out) / (1 - share)) + 1 if out else 0
    background, available = _background_candidates(mask, moving, stats, t, need, params.seed)
    return _FrameDraw(t, out, background, available)


def _checked(item: tuple[Any, Any], t: int, width: int, height: int) -> tuple[RGBFrame, LabelMask]:
    rgb, mask = np.asarray(item[0]), np.asarray(item[1])
    if rgb.shape != (height, width, 3) or rgb.dtype != np.uint8:
        raise ValueError(f"frame {t}: RGB must be uint8 {(height, width, 3)}, got {rgb.shape}")
    if mask.shape != (height, width) or not np.issubdtype(mask.dtype, np.integer):
        raise ValueError(f"frame {t}: mask must be integer {(height, width)}, got {mask.shape}")
    return rgb, mask


def _object_points(
    rows: npt.NDArray[np.intp],
    cols: npt.NDArray[np.intp],
    magnitude: npt.NDArray[np.float64],
    p: int,
    tau: float,
    rng: np.random.Generator,
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """Indices into the interior list: gradient picks (by magnitude), then random picks."""
    values = magnitude[rows, cols]
    above = np.flatnonzero(values > tau)
    # A stable sort keeps raster order among equal magnitudes: ties break deterministically.
    grad = above[np.argsort(-values[above], kind="stable")[:p]]
    rest = np.ones(rows.size, np.bool_)
    rest[grad] = False
    pool = np.flatnonzero(rest)
    rand = pool[rng.choice(pool.size, size=min(p, pool.size), replace=False)]
    return grad, rand


def _background_candidates(
    mask: LabelMask,
    moving: list[int],
    stats: Mapping[int, FrameObjectStats],
    t: int,
    need: int,
    seed: int,
) -> tuple[list[SampledQuery], int]:
    pool = np.flatnonzero(~np.isin(mask, moving).ravel())
    rng = np.random.default_rng([seed, t, 0, _BACKGROUND_STREAM])
    picked = pool[rng.choice(pool.size, size=min(need, pool.size), replace=False)]
    rows, cols = np.divmod(picked, mask.shape[1])
    out = []
    for i, j in zip(rows.tolist(), cols.tolist(), strict=True):
        label = int(mask[i, j])
        s = stats.get(label) if label != 0 else None
        oid, bbox = (label, s.bbox) if s is not None else (None, None)
        out.append(SampledQuery("background", oid, t, j + 0.5, i + 0.5, bbox))
    return out, int(pool.size)


def _split(total: int, weights: list[int]) -> list[int]:
    """Largest-remainder split of ``total`` in proportion to ``weights`` (exact integers)."""
    wsum = sum(weights)
    if wsum == 0 or total == 0:
        return [0] * len(weights)
    base = [total * w // wsum for w in weights]
    remainders = [total * w % wsum for w in weights]
    order = sorted(range(len(weights)), key=lambda n: (-remainders[n], n))
    for n in order[: total - sum(base)]:
        base[n] += 1
    return base


Box = tuple[float, float, float, float]  # (x0, y0, x1, y1) in continuous pixel coordinates


@dataclass(frozen=True)
class FrameBoxes:
    """The boxes an admin drew on one frame: objects move, so each query frame has its own."""

    foreground: tuple[Box, ...] = ()
    background: tuple[Box, ...] = ()


def frames_missing_boxes(
    boxes: Mapping[int, FrameBoxes], query_frames: Collection[int], needs_foreground: bool
) -> list[int]:
    """Query frames that cannot be sampled: no box of their own (or, when foreground points are
    wanted, no foreground box), ascending."""
    missing = []
    for t in sorted(set(query_frames)):
        b = boxes.get(t)
        if b is None or not (b.foreground if needs_foreground else b.foreground or b.background):
            missing.append(t)
    return missing


def foreground_count(n: int, foreground_share: float) -> int:
    """round(share · n), half up, in exact arithmetic."""
    return math.floor(Fraction(str(foreground_share)) * n + Fraction(1, 2))


def sample_random_without_masks(
    frame_count: int,
    width: int,
    height: int,
    n: int,
    boxes: Mapping[int, FrameBoxes],
    foreground_share: float,
    seed: int,
) -> SamplingResult:
    """Random queries for a video without masks, split by boxes an admin drew on each query frame.

    The query frames are the keys of ``boxes``; each frame is sampled with its own boxes only.
    Semantics per frame: ``n`` points, ``round(foreground_share * n)`` of them (half up)
    *foreground*: uniform over pixels whose centre lies in the union of that frame's foreground
    boxes, kind "random", bbox = the first foreground box holding the point (as the pixel box of
    the pixels it covers). The rest are *background*: uniform over the union of the frame's
    background boxes minus its foreground boxes, or over everything outside the foreground boxes
    if it has no background box; kind "background", bbox None. A pixel is inside a box when
    ``x0 <= j + 0.5 < x1`` and ``y0 <= i + 0.5 < y1``. No object ids: masks are unknown.
    Too small a region yields fewer points and a Shortfall, never a duplicate.
    """
    if frame_count < 1 or n < 0 or seed < 0 or not 0.0 <= foreground_share <= 1.0:
        raise ValueError("need frame_count >= 1, n >= 0, seed >= 0, foreground_share in [0, 1]")
    frames = sorted(boxes)
    if not frames or frames[0] < 0 or frames[-1] >= frame_count:
        raise ValueError(f"query frames must lie in 0..{frame_count - 1}")
    n_fg = foreground_count(n, foreground_share)
    n_bg = n - n_fg
    missing = frames_missing_boxes(boxes, frames, n_fg > 0)
    if n_fg > 0 and missing:
        raise ValueError(
            f"foreground points need at least one foreground box on frame(s) "
            f"{', '.join(map(str, missing))}"
        )
    queries: list[SampledQuery] = []
    shortfalls: list[Shortfall] = []
    for t in frames:
        fg_boxes = [_pixel_box(b, width, height) for b in boxes[t].foreground]
        bg_boxes = [_pixel_box(b, width, height) for b in boxes[t].background]
        fg = _box_union(fg_boxes, width, height)
        bg = _box_union(bg_boxes, width, height) & ~fg if bg_boxes else ~fg
        plan: tuple[tuple[QueryKind, npt.NDArray[np.intp], int], ...] = (
            ("random", np.flatnonzero(fg), n_fg),
            ("background", np.flatnonzero(bg), n_bg),
        )
        rng = np.random.default_rng([seed, t, 0, _NO_MASK_STREAM])
        for kind, pool, want in plan:
            got = min(want, pool.size)
            if got < want:
                shortfalls.append(Shortfall(None, t, kind, want, got))
            picked = pool[rng.choice(pool.size, size=got, replace=False)]
            rows, cols = np.divmod(picked, width)
            for i, j in zip(rows.tolist(), cols.tolist(), strict=True):
                box = _first_box(fg_boxes, i, j) if kind == "random" else None
                queries.append(SampledQuery(kind, None, t, j + 0.5, i + 0.5, box))
    total_bg = n_bg * len(frames)
    return SamplingResult(
        tuple(frames), queries, [], [], shortfalls, total_bg, total_bg, SamplingParams(seed=seed)
    )


def _pixel_box(box: Box, width: int, height: int) -> BBox:
    """The pixels whose centres lie in the box, as an inclusive-exclusive index box."""
    x0, y0, x1, y1 = box
    if not all(math.isfinite(v) for v in box) or x0 >= x1 or y0 >= y1:
        raise ValueError(f"box {box} must be finite with x0 < x1 and y0 < y1")
    # j + 0.5 >= x0  <=>  j >= ceil(x0 - 0.5); j + 0.5 < x1  <=>  j < ceil(x1 - 0.5)
    j0, j1 = max(0, math.ceil(x0 - 0.5)), min(width, math.ceil(x1 - 0.5))
    i0, i1 = max(0, math.ceil(y0 - 0.5)), min(height, math.ceil(y1 - 0.5))
    if j0 >= j1 or i0 >= i1:
        raise ValueError(f"box {box} covers no pixel centre of the {width}x{height} frame")
    return (j0, i0, j1, i1)


def _box_union(boxes: list[BBox], width: int, height: int) -> npt.NDArray[np.bool_]:
    union = np.zeros((height, width), np.bool_)
    for j0, i0, j1, i1 in boxes:
        union[i0:i1, j0:j1] = True
    return union.ravel()


def _first_box(boxes: list[BBox], i: int, j: int) -> BBox | None:
    return next((b for b in boxes if b[0] <= j < b[2] and b[1] <= i < b[3]), None)
