"""Benchmark: file-based tracker evaluation on an ITTO-sized set (target ≤ 1 s).

Generates, in a temporary directory, 72 videos with 1,373 tracks in total (~220 frames each,
object-bound random walks with Markov occlusion, object ids, sidecars and metadata) and three
trackers' predictions (ground truth + noise, with each of the three visibility encodings), then
times loading + TAP-Vid metrics + partitions + rendering for all three trackers. Data generation is
not timed. Usage: ``.venv/bin/python bench/bench_evaluate.py [--repeat 3] [--keep DIR]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))

from tracklabel.evaluation.evaluate import evaluate
from tracklabel.evaluation.itto import load_itto_ground_truth
from tracklabel.evaluation.report import render_json, render_markdown

NUM_VIDEOS = 72
NUM_TRACKS = 1373
SIZES = ((854, 480), (1280, 720), (1920, 1080))
KIND_SHARES = {"gradient": 0.4, "random": 0.4, "background": 0.2}


def _occlusion(rng: np.random.Generator, n: int, t: int) -> np.ndarray:
    """Two-state Markov chain per track: ~58 % occluded, several reappearances."""
    p_hide = rng.uniform(0.02, 0.08, size=n)[:, None]
    p_show = p_hide * rng.uniform(0.4, 1.1, size=n)[:, None]
    u = rng.random((n, t))
    visible = np.empty((n, t), dtype=bool)
    visible[:, 0] = True
    for k in range(1, t):  # generation only; the timed part has no per-frame loops
        prev = visible[:, k - 1]
        visible[:, k] = np.where(prev, u[:, k] >= p_hide[:, 0], u[:, k] < p_show[:, 0])
    return visible


def _tracks(rng: np.random.Generator, n: int, t: int, w: int, h: int, objects: np.ndarray):
    num_objects = int(objects.max()) + 1 if len(objects) else 0
    # Per-object speed spread over two orders of magnitude, so that all motion buckets fill.
    speed = rng.lognormal(mean=np.log(12.0), sigma=1.1, size=(num_objects + 1, 1, 1)) * (w / 854)
    heading = np.cumsum(rng.normal(0, 0.3, size=(num_objects + 1, t, 1)), axis=1)
    step = np.concatenate([np.cos(heading), np.sin(heading)], axis=-1) * speed
    centre = rng.uniform([0.2 * w, 0.2 * h], [0.8 * w, 0.8 * h], size=(num_objects + 1, 1, 2))
    base = centre + np.cumsum(step, axis=1)
    base[-1] = centre[-1]  # background: static
    owner = np.where(objects >= 0, objects, num_objects)
    offset = rng.normal(0, 0.05 * w, size=(n, 1, 2))
    wobble = np.cumsum(rng.normal(0, 0.3, size=(n, t, 2)), axis=1)
    pts = base[owner] + offset + wobble
    # Reflect at the frame border instead of clipping, which would pin points to the edge.
    size = np.array([w - 1.0, h - 1.0])
    folded = np.mod(pts, 2 * size)
    return np.where(folded > size, 2 * size - folded, folded)


def write_itto_set(root: Path, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    counts = rng.multinomial(NUM_TRACKS - 5 * NUM_VIDEOS, np.ones(NUM_VIDEOS) / NUM_VIDEOS) + 5
    for v, n in enumerate(counts):
        name = f"video{v:03d}"
        t = int(rng.integers(150, 291))
        w, h = SIZES[v % len(SIZES)]
        kinds = rng.choice(list(KIND_SHARES), size=n, p=list(KIND_SHARES.values()))
        kinds = np.array(sorted(kinds, key=list(KIND_SHARES).index))
        objects = np.where(kinds == "background", -1, rng.integers(0, 10, size=n))
        pts = _tracks(rng, n, t, w, h, objects)
        visible = _occlusion(rng, n, t)
        query = np.argmax(visible, axis=1)
        # Occluded frames carry the last known position (FORMATS.md), never NaN.
        last = np.maximum.accumulate(np.where(visible, np.arange(t), 0), axis=1)
        pts = pts[np.arange(n)[:, None], last]
        annotations = root / "annotations" / name
        annotations.mkdir(parents=True)
        data = np.zeros((n, t, 4), dtype=np.float32)
        data[..., :2] = pts
        data[..., 2] = visible
        data[np.arange(n), query, 3] = 1.0
        rows = []
        for kind in KIND_SHARES:
            sel = np.flatnonzero(kinds == kind)
            np.save(annotations / f"{name}_{kind}.npy", data[sel])
            rows += [(kind, r, int(i)) for r, i in enumerate(sel)]
        sidecar = {
            "video": name,
            "width": w,
            "height": h,
            "num_frames": t,
            "tracks": [
                {
                    "kind": kind,
                    "row": r,
                    "track_id": f"{name}-{i}",
                    "object_id": None if objects[i] < 0 else int(objects[i]),
                    "query_frame": int(query[i]),
                    "query_xy": [float(pts[i, query[i], 0]), float(pts[i, query[i], 1])],
                }
                for kind, r, i in rows
            ],
        }
        (annotations / f"{name}_tracks.json").write_text(json.dumps(sidecar))
        (root / "metadata").mkdir(exist_ok=True)
        meta = {"fps": 30, "width": w, "height": h, "num_frames": t, "source": "bench"}
        (root / "metadata" / f"{name}.json").write_text(json.dumps(meta))
        _write_predictions(root, rng, name, data)


def _write_predictions(root: Path, rng: np.random.Generator, name: str, data: np.ndarray) -> None:
    visible = data[..., 2] > 0.5
    trackers = (("tracker_a", 1.5, 0.05), ("tracker_b", 4.0, 0.15), ("tracker_c", 12.0, 0.3))
    for tracker, sigma, flip in trackers:
        out = root / "pred" / tracker
        out.mkdir(parents=True, exist_ok=True)
        drift = np.cumsum(rng.normal(0, sigma / 10, size=(*data.shape[:2], 2)), axis=1)
        tracks = (data[..., :2] + rng.normal(0, sigma, size=drift.shape) + drift).astype(np.float32)
        pred_visible = visible ^ (rng.random(visible.shape) < flip)
        if tracker == "tracker_a":
            np.savez(out / f"{name}.npz", tracks=tracks, visibility=pred_visible)
        elif tracker == "tracker_b":
            # Probabilities on the right side of 0.5, as a real tracker's visibility head gives.
            high, low = rng.uniform(0.5, 1, visible.shape), rng.uniform(0, 0.5, visible.shape)
            prob = np.where(pred_visible, np.maximum(high, 0.51), low)
            np.savez(out / f"{name}.npz", tracks=tracks, visibility=prob.astype(np.float32))
        else:
            np.savez(out / f"{name}.npz", tracks=tracks, occluded=~pred_visible)


def time_evaluation(root: Path) -> tuple[float, str]:
    start = time.perf_counter()
    gt = load_itto_ground_truth(root)
    dirs = sorted((root / "pred").iterdir())
    report = evaluate(gt, dirs, [d.name for d in dirs], "first", 0.5)
    text = render_json(report)
    render_markdown(report)
    elapsed = time.perf_counter() - start
    assert not report.has_errors, report.gt_errors + [e for t in report.trackers for e in t.errors]
    assert gt.num_tracks == NUM_TRACKS and len(gt.videos) == NUM_VIDEOS
    return elapsed, text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--keep", type=Path, help="write the set here and keep it")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp) / "itto"
        t0 = time.perf_counter()
        write_itto_set(root)
        generated = time.perf_counter() - t0
        runs = [time_evaluation(root) for _ in range(args.repeat)]
        best = min(r[0] for r in runs)
        summary = json.loads(runs[0][1])
        frames = sum(
            json.loads(p.read_text())["num_frames"] for p in (root / "metadata").glob("*.json")
        )
        print(f"generated {NUM_VIDEOS} videos, {NUM_TRACKS} tracks, {frames} frames", end="")
        print(f" in {generated:.1f} s (not timed)")
        for name, t in summary["trackers"].items():
            a = t["average"]
            print(f"  {name}: AJ {a['AJ']:.1f}  δ {a['delta_avg']:.1f}  OA {a['OA']:.1f}")
        all_runs = ", ".join(f"{r[0]:.3f}" for r in runs)
        verdict = "OK" if best <= 1.0 else "SLOWER THAN TARGET"
        print(
            f"evaluate (load + metrics + partitions + render, 3 trackers): best {best:.3f} s "
            f"of {args.repeat} ({all_runs}); target ≤ 1 s: {verdict}"
        )


if __name__ == "__main__":
    main()
