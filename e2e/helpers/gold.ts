import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { PYTHON } from "./labelled";
import type { SynthTrack } from "./phase1";

export interface GoldClip {
  /** A Kubric .npz (video, target_points, occluded, query_points (t, y, x)) with one track. */
  npz: Buffer;
  track: SynthTrack;
}

/**
 * A gold video made with the project's generator, kept to one ground-truth track: an object
 * point visible at frame 0, occluded in a few frames (so the worker presses Hidden), well inside
 * the frame. The test's "worker" clicks the truth; the test also knows it, to look for it in
 * every response the worker's browser gets.
 */
export function makeGoldClip(numFrames: number, width: number, height: number, seed: number): GoldClip {
  const dir = mkdtempSync(path.join(tmpdir(), "tracklabel-e2e-gold-"));
  const script = `
import json, sys
from pathlib import Path
import numpy as np
from tracklabel.synth import generate
out, n, w, h, seed = Path(sys.argv[1]), *map(int, sys.argv[2:6])
v = generate(seed, n, w, h)
occ = v.occluded
best = None
for i in range(occ.shape[0]):
    if v.point_object_ids[i] == 0 or occ[i, 0]:
        continue
    x, y = v.target_points[i, 0]
    if not (24 < x < w - 24 and 24 < y < h - 24):
        continue
    k = int(occ[i].sum())
    score = (1 if 1 <= k <= n // 3 else 0, -abs(k - 2))
    if best is None or score > best[0]:
        best = (score, i)
i = best[1]
x, y = v.target_points[i, 0]
np.savez(out / "gold.npz", video=v.frames, segmentations=v.masks, target_points=v.target_points[i:i + 1],
         occluded=occ[i:i + 1], query_points=np.array([[0, y, x]], np.float32))
json.dump({"queryFrame": 0, "query": {"x": float(x), "y": float(y)},
           "points": v.target_points[i].astype(float).tolist(),
           "occluded": occ[i].astype(bool).tolist()}, open(out / "track.json", "w"))
`;
  try {
    const args = [dir, numFrames, width, height, seed].map(String);
    execFileSync(PYTHON, ["-c", script, ...args], { stdio: ["ignore", "ignore", "pipe"] });
    return {
      npz: readFileSync(path.join(dir, "gold.npz")),
      track: JSON.parse(readFileSync(path.join(dir, "track.json"), "utf8")) as SynthTrack,
    };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}
