"""Reading one tracker's predictions (FORMATS.md "Tracker predictions").

Per video ``<dir>/<video>.npz`` with ``tracks`` [N, T, 2] (x, y, native pixels) and either
``visibility`` (bool, or float in [0, 1] thresholded: visible iff value > threshold) or
``occluded`` (bool, or 0/1 numbers). When both are present ``visibility`` wins. N, T and the track
order must equal the ground truth export. Every problem becomes a :class:`PredictionError` whose
message names the video, the key and what was expected, so the report can list them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tracklabel.metrics.tapvid import BoolArray, FloatArray
from tracklabel.npyfiles import ArrayFileError, load_npz


class PredictionError(ValueError):
    """One video's prediction cannot be evaluated."""


@dataclass(frozen=True)
class Prediction:
    tracks: FloatArray  # [N, T, 2] native pixels
    occluded: BoolArray  # [N, T]


def prediction_path(directory: Path, video: str) -> Path:
    return directory / f"{video}.npz"


def _non_finite(array: np.ndarray) -> int:
    return int(np.count_nonzero(~np.isfinite(array)))


def load_prediction(
    directory: Path, video: str, num_tracks: int, num_frames: int, vis_threshold: float = 0.5
) -> Prediction:
    path = prediction_path(directory, video)
    if not path.is_file():
        raise PredictionError(f"{video}: missing prediction {path.name}")
    try:
        arrays = load_npz(path)
    except ArrayFileError as exc:
        raise PredictionError(f"{video}: {exc}") from exc
    if "tracks" not in arrays:
        raise PredictionError(f"{video}: {path.name} has no 'tracks' array")
    tracks = arrays["tracks"]
    expected = (num_tracks, num_frames, 2)
    if tracks.shape != expected:
        raise PredictionError(
            f"{video}: 'tracks' has shape {tracks.shape}, expected {expected} "
            "(N tracks × T frames × xy, in the ground-truth order)"
        )
    if not np.issubdtype(tracks.dtype, np.number) or np.iscomplexobj(tracks):
        raise PredictionError(f"{video}: 'tracks' has dtype {tracks.dtype}, expected float")
    if bad := _non_finite(tracks.astype(np.float64)):
        raise PredictionError(f"{video}: 'tracks' contains {bad} NaN/inf values")
    key = "visibility" if "visibility" in arrays else "occluded" if "occluded" in arrays else None
    if key is None:
        raise PredictionError(f"{video}: {path.name} has neither 'visibility' nor 'occluded'")
    flags = arrays[key]
    if flags.shape != expected[:2]:
        raise PredictionError(
            f"{video}: '{key}' has shape {flags.shape}, expected {expected[:2]} "
            "(N tracks × T frames)"
        )
    if flags.dtype == np.bool_:
        flag_bool = flags
    elif key == "occluded":
        # 0/1 numbers are unambiguous; anything else is not a flag.
        if not (np.issubdtype(flags.dtype, np.number) and np.isin(flags, (0, 1)).all()):
            raise PredictionError(f"{video}: 'occluded' has dtype {flags.dtype}, expected bool")
        flag_bool = flags.astype(bool)
    elif np.issubdtype(flags.dtype, np.number) and not np.iscomplexobj(flags):
        values = flags.astype(np.float64)
        if bad := _non_finite(values):
            raise PredictionError(f"{video}: 'visibility' contains {bad} NaN/inf values")
        if values.size and (values.min() < 0.0 or values.max() > 1.0):
            # Thresholding logits at 0.5 would silently give nonsense; ask for probabilities.
            raise PredictionError(
                f"{video}: 'visibility' values lie in [{values.min():g}, {values.max():g}], "
                "expected booleans or probabilities in [0, 1]"
            )
        flag_bool = values > vis_threshold
    else:
        raise PredictionError(f"{video}: 'visibility' has dtype {flags.dtype}, expected bool/float")
    occluded = ~flag_bool if key == "visibility" else flag_bool
    return Prediction(tracks=tracks.astype(np.float64), occluded=np.asarray(occluded, dtype=bool))


def unknown_predictions(directory: Path, videos: set[str]) -> list[str]:
    """Names of ``.npz`` files in ``directory`` that match no ground-truth video."""
    return sorted(p.stem for p in directory.glob("*.npz") if p.stem not in videos)
