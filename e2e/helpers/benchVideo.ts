import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { expect, type APIRequestContext } from "@playwright/test";
import { uniqueName } from "./api";
import { csrf, labelPhase1, queueForRefinement, type Answer } from "./refine";

const here = path.dirname(fileURLToPath(import.meta.url));
const python = path.join(here, "..", "..", ".venv", "bin", "python");

/**
 * Long, large synthetic videos for the browser benchmarks, made one frame at a time (a 1080p
 * clip of 1,000 frames never sits in memory): a textured scene the camera pans over, two moving
 * discs, every frame stamped with its index (backend/tracklabel/synth/stamp.py) and written as a
 * camera-like JPEG (quality 90) into a stored zip.
 */
export function makeStampedJpegZip(numFrames: number, width: number, height: number): Buffer {
  const dir = mkdtempSync(path.join(tmpdir(), "tracklabel-bench-video-"));
  const script = `
import sys, zipfile
import cv2
import numpy as np
from tracklabel.synth.stamp import stamp_frame_index
out, n, w, h = sys.argv[1], *map(int, sys.argv[2:5])
rng = np.random.default_rng(5)
# A scene twice the frame: blurred noise at two scales plus a grid of lines, in colour.
H, W = 2 * h, 2 * w
coarse = cv2.resize(rng.integers(0, 255, (H // 32, W // 32, 3), dtype=np.uint8), (W, H), interpolation=cv2.INTER_CUBIC)
fine = cv2.GaussianBlur(rng.integers(0, 255, (H, W, 3), dtype=np.uint8), (0, 0), 1.2)
scene = cv2.addWeighted(coarse, 0.7, fine, 0.3, 0)
scene[:: max(8, h // 24), :, :] //= 2
scene[:, :: max(8, w // 24), :] //= 2
with zipfile.ZipFile(out, "w", zipfile.ZIP_STORED) as z:
    for t in range(n):
        a = 2 * np.pi * t / 240.0
        x0 = int((W - w) * (0.5 + 0.45 * np.sin(a)))
        y0 = int((H - h) * (0.5 + 0.45 * np.sin(1.7 * a)))
        frame = scene[y0 : y0 + h, x0 : x0 + w].copy()
        for k, colour in ((1, (40, 200, 240)), (2, (230, 80, 60))):
            cx = int(w * (0.5 + 0.35 * np.cos(a * k)))
            cy = int(h * (0.5 + 0.3 * np.sin(a * (k + 1))))
            cv2.circle(frame, (cx, cy), max(12, h // 12), colour, -1, lineType=cv2.LINE_AA)
        rgb = stamp_frame_index(np.ascontiguousarray(frame[..., ::-1]), t)
        ok, buf = cv2.imencode(".jpg", np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, 90])
        z.writestr(f"{t}.jpg", buf.tobytes())
`;
  try {
    const zip = path.join(dir, "frames.zip");
    execFileSync(python, ["-c", script, zip, String(numFrames), String(width), String(height)], { stdio: ["ignore", "ignore", "pipe"] });
    return readFileSync(zip);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

export interface BenchTrack {
  videoId: number;
  trackId: number;
  numFrames: number;
  width: number;
  height: number;
  queueName: string;
  refiner: string;
}

/**
 * A refinement-ready track on a new stamped video: uploaded at `fps`, one manual query at frame
 * 0, phase 1 answered by a crowd worker through the worker API (a point circling the frame,
 * hidden on every 50th stretch of 8 frames), queued for one new refiner.
 */
export async function createBenchTrack(
  request: APIRequestContext,
  baseURL: string,
  prefix: string,
  video: { numFrames: number; width: number; height: number; fps: number },
): Promise<BenchTrack> {
  const headers = await csrf(request);
  const name = uniqueName(prefix);
  const ds = await request.post("/api/datasets", { headers, data: { name } });
  expect(ds.status(), await ds.text()).toBe(201);
  const datasetId = ((await ds.json()) as { id: number }).id;
  const zip = makeStampedJpegZip(video.numFrames, video.width, video.height);
  const up = await request.post(`/api/datasets/${String(datasetId)}/videos`, {
    headers,
    multipart: { file: { name: `${name}.zip`, mimeType: "application/zip", buffer: zip }, name, fps: String(video.fps) },
    timeout: 300_000,
  });
  expect(up.status(), await up.text()).toBe(201);
  const stored = ((await up.json()) as { video: { id: number; num_frames: number } }).video;
  expect(stored.num_frames).toBe(video.numFrames);
  const where = (t: number): [number, number] => [
    video.width * (0.5 + 0.3 * Math.cos((2 * Math.PI * t) / 300)),
    video.height * (0.5 + 0.3 * Math.sin((2 * Math.PI * t) / 300)),
  ];
  const [qx, qy] = where(0);
  const q = await request.post(`/api/videos/${String(stored.id)}/queries`, { headers, data: { frame: 0, x: qx, y: qy, kind: "manual" } });
  expect(q.status(), await q.text()).toBe(201);
  const trackId = ((await q.json()) as { track_id: number }).track_id;
  const c = await request.post("/api/campaigns", {
    headers,
    data: { name, video_ids: [stored.id], segment_length: 0, redundancy: 1, lease_seconds: 900, gold_share: 0 },
  });
  expect(c.status(), await c.text()).toBe(201);
  const campaign = (await c.json()) as { id: number; link: string };
  await labelPhase1(baseURL, campaign, (frame): Answer => {
    const hidden = frame % 50 >= 42;
    const [x, y] = where(frame);
    return { frame, visible: !hidden, x: hidden ? null : x, y: hidden ? null : y };
  });
  const { queueName, refiners } = await queueForRefinement(request, headers, stored.id, prefix, 1);
  return { videoId: stored.id, trackId, ...video, queueName, refiner: refiners[0] ?? "" };
}
