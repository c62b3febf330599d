"""ITTO motion-complexity partitions of ground-truth tracks (METRICS.md "ITTO partitions").

All inputs are ground truth already rescaled to 256×256 (:func:`tracklabel.metrics.tapvid.
rescale_points`), as the public ITTO evaluation partitions at that scale. Each partition maps a
track to the index of its bucket in the matching label tuple, or -1 when the track is left out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tracklabel.metrics.tapvid import EVAL_SIZE, BoolArray, FloatArray, IntArray

MOTION_BUCKETS: tuple[str, ...] = ("[0,0.5)", "[0.5,1.5)", "[1.5,5)", "[5,100]")
REAPPEARANCE_BINS: tuple[str, ...] = ("[0,1)", "[1,3)", "[3,inf)")
OCCLUSION_TIERS: tuple[str, ...] = ("[0,24]", "(24,72]", "(72,100]")
QUERY_TYPES: tuple[str, ...] = ("gradient", "random", "background", "manual")
PDV_TIERS: tuple[str, ...] = ("<0.05", ">=0.05")

PARTITIONS: dict[str, tuple[str, ...]] = {
    "motion": MOTION_BUCKETS,
    "reappearance": REAPPEARANCE_BINS,
    "occlusion_rate": OCCLUSION_TIERS,
    "query_type": QUERY_TYPES,
    "pdv": PDV_TIERS,
}

MOTION_EDGES = np.array([0.5, 1.5, 5.0])  # % of the diagonal; left-closed buckets
REAPPEARANCE_EDGES = np.array([1, 3])  # left-closed bins
OCCLUSION_EDGES = np.array([24.0, 72.0])  # % of frames; right-closed tiers
PDV_THRESHOLD = 0.05
NO_OBJECT = -1
# Pairs × frames handled at once by the PDV; bounds memory for videos with very large objects.
_PDV_CHUNK = 1 << 20


def mean_step_displacement(tracks: ArrayLike, visible: ArrayLike) -> FloatArray:
    """Mean ‖p(t+1) − p(t)‖ over consecutive frames both visible, per track (0 without a pair)."""
    pts = np.asarray(tracks, dtype=np.float64)
    vis = np.asarray(visible, dtype=bool)
    steps = np.linalg.norm(np.diff(pts, axis=-2), axis=-1)
    pair = vis[..., 1:] & vis[..., :-1]
    n = pair.sum(axis=-1)
    total = np.sum(steps, axis=-1, where=pair)
    out: FloatArray = np.divide(total, n, out=np.zeros_like(total), where=n > 0)
    return out


def snap_percent(values: FloatArray) -> FloatArray:
    """Round percentages to 1e-9 % before bucketing.

    A value that is exactly on an edge in decimal terms (0.5 %, 24 %) is often a few ulps below it
    after the float arithmetic; without this it would fall into the lower bucket.
    """
    out: FloatArray = np.round(values, 9)
    return out


def track_motion_percent(tracks256: ArrayLike, visible: ArrayLike) -> FloatArray:
    """Mean frame-to-frame displacement as % of the 256×256 diagonal (256·√2)."""
    out: FloatArray = 100.0 * mean_step_displacement(tracks256, visible) / (EVAL_SIZE * np.sqrt(2))
    return out


def reappearance_counts(visible: ArrayLike) -> IntArray:
    """Number of occluded → visible transitions per track."""
    vis = np.asarray(visible, dtype=bool)
    out: IntArray = np.sum(~vis[..., :-1] & vis[..., 1:], axis=-1, dtype=np.int64)
    return out


def occlusion_rate_percent(visible: ArrayLike) -> FloatArray:
    """Occluded frames / frames × 100 per track (computed as 100·k/T so whole values are exact)."""
    vis = np.asarray(visible, dtype=bool)
    frames = vis.shape[-1]
    if frames == 0:
        return np.zeros(vis.shape[:-1])
    occluded = np.sum(~vis, axis=-1)
    out: FloatArray = occluded * 100.0 / frames
    return out


def motion_bucket(motion_percent: ArrayLike) -> IntArray:
    """Index into MOTION_BUCKETS; values above 100 % (points off-frame) go to the last bucket."""
    snapped = snap_percent(np.asarray(motion_percent, dtype=np.float64))
    out: IntArray = np.searchsorted(MOTION_EDGES, snapped, side="right").astype(np.int64)
    return out


def reappearance_bin(counts: ArrayLike) -> IntArray:
    out: IntArray = np.searchsorted(REAPPEARANCE_EDGES, np.asarray(counts), side="right")
    return out.astype(np.int64)


def occlusion_tier(rate_percent: ArrayLike) -> IntArray:
    snapped = snap_percent(np.asarray(rate_percent, dtype=np.float64))
    out: IntArray = np.searchsorted(OCCLUSION_EDGES, snapped, side="left").astype(np.int64)
    return out


def query_type_index(kinds: Sequence[str]) -> IntArray:
    """Index into QUERY_TYPES; an unknown kind gets -1 and so no query-type bucket."""
    lookup = {k: i for i, k in enumerate(QUERY_TYPES)}
    return np.array([lookup.get(k, -1) for k in kinds], dtype=np.int64)


def pair_pdv(tracks256: ArrayLike, visible: ArrayLike, i: IntArray, j: IntArray) -> FloatArray:
    """PDV_ij = σ²_ij / d̄²_ij over frames where tracks i and j are both visible.

    σ² is the sample variance (T − 1). NaN for a pair with fewer than two common frames (no sample
    variance) or a zero mean distance (coincident points, no relative deformation to speak of).
    """
    pts = np.asarray(tracks256, dtype=np.float64)
    vis = np.asarray(visible, dtype=bool)
    out = np.full(len(i), np.nan)
    step = max(1, _PDV_CHUNK // max(1, pts.shape[1]))
    for start in range(0, len(i), step):
        a, b = i[start : start + step], j[start : start + step]
        both = vis[a] & vis[b]
        d = np.linalg.norm(pts[a] - pts[b], axis=-1)
        n = both.sum(axis=-1)
        mean = np.divide(np.sum(d, axis=-1, where=both), n, out=np.zeros(len(a)), where=n > 0)
        sq = np.sum(np.square(d - mean[:, None]), axis=-1, where=both)
        var = np.divide(sq, n - 1, out=np.zeros(len(a)), where=n > 1)
        ok = (n > 1) & (mean > 0)
        chunk = np.full(len(a), np.nan)
        chunk[ok] = var[ok] / np.square(mean[ok])
        out[start : start + len(a)] = chunk
    return out


def object_pdv(tracks256: ArrayLike, visible: ArrayLike, object_ids: ArrayLike) -> FloatArray:
    """Each track's object PDV (mean over the object's defined pairs); NaN when left out.

    Left out: tracks without an object (id < 0), objects with a single track, and objects none of
    whose pairs has a defined PDV.
    """
    oid = np.asarray(object_ids, dtype=np.int64)
    result = np.full(oid.shape, np.nan)
    i, j = np.triu_indices(len(oid), k=1)
    same = (oid[i] == oid[j]) & (oid[i] >= 0)
    i, j = i[same], j[same]
    if len(i) == 0:
        return result
    pdv = pair_pdv(tracks256, visible, i, j)
    objects, index = np.unique(oid[i], return_inverse=True)
    ok = ~np.isnan(pdv)
    total = np.bincount(index, weights=np.where(ok, pdv, 0.0), minlength=len(objects))
    count = np.bincount(index, weights=ok, minlength=len(objects))
    per_object = np.divide(total, count, out=np.full(len(objects), np.nan), where=count > 0)
    # Map every track to its object's PDV; tracks of objects not in `objects` keep NaN.
    pos = np.searchsorted(objects, oid).clip(0, max(len(objects) - 1, 0))
    has = (objects[pos] == oid) & (oid >= 0)
    result[has] = per_object[pos[has]]
    return result


def pdv_tier(pdv: ArrayLike) -> IntArray:
    values = np.asarray(pdv, dtype=np.float64)
    tier = (values >= PDV_THRESHOLD).astype(np.int64)
    tier[np.isnan(values)] = -1
    out: IntArray = tier
    return out


@dataclass(frozen=True)
class TrackPartitions:
    """Bucket indices (into PARTITIONS[name]; -1 = not in the partition) and the raw values."""

    motion_percent: FloatArray
    reappearances: IntArray
    occlusion_percent: FloatArray
    pdv: FloatArray
    buckets: dict[str, IntArray]

    @property
    def num_tracks(self) -> int:
        return int(self.motion_percent.shape[0])


def compute_partitions(
    tracks256: ArrayLike,
    visible: ArrayLike,
    kinds: Sequence[str],
    object_ids: ArrayLike | None,
) -> TrackPartitions:
    """All ITTO partitions of one video's ground truth: tracks [N, T, 2] at 256×256, visible [N, T].

    ``object_ids`` uses a negative value (NO_OBJECT) for tracks without an object; None = unknown.
    """
    vis = np.asarray(visible, dtype=bool)
    n = vis.shape[0]
    if len(kinds) != n:
        raise ValueError(f"{len(kinds)} kinds for {n} tracks")
    oid = np.full(n, NO_OBJECT) if object_ids is None else np.asarray(object_ids, dtype=np.int64)
    motion = track_motion_percent(tracks256, vis)
    reapp = reappearance_counts(vis)
    occ = occlusion_rate_percent(vis)
    pdv = object_pdv(tracks256, vis, oid)
    buckets: dict[str, NDArray[np.int64]] = {
        "motion": motion_bucket(motion),
        "reappearance": reappearance_bin(reapp),
        "occlusion_rate": occlusion_tier(occ),
        "query_type": query_type_index(kinds),
        "pdv": pdv_tier(pdv),
    }
    return TrackPartitions(motion, reapp, occ, pdv, buckets)


def bucket_masks(partitions: TrackPartitions, name: str) -> list[BoolArray]:
    """One boolean mask over tracks per bucket of partition ``name``."""
    index = partitions.buckets[name]
    return [index == k for k in range(len(PARTITIONS[name]))]
