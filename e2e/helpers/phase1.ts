import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { expect, type APIRequestContext, type Page } from "@playwright/test";

const here = path.dirname(fileURLToPath(import.meta.url));
const python = path.join(here, "..", "..", ".venv", "bin", "python");

/** One ground-truth track of a synthetic video: where the point is in each frame. */
export interface SynthTrack {
  queryFrame: number;
  query: { x: number; y: number };
  /** [x, y] per frame (also where it is while occluded). */
  points: [number, number][];
  occluded: boolean[];
}

export interface SynthClip {
  frames: Buffer;
  masks: Buffer;
  width: number;
  height: number;
  numFrames: number;
  track: SynthTrack;
}

/**
 * A small synthetic video (the project's generator, frame stamps on) as a .zip of PNG frames and
 * a .zip of masks, plus one ground-truth object track that is visible at `queryFrame` and, if the
 * clip has one, occluded somewhere: the e2e "worker" clicks the true positions and presses Hidden
 * where the truth says occluded.
 */
export function makeSynthClip(
  numFrames: number,
  width: number,
  height: number,
  queryFrame: number,
  options: { seed?: number; format?: "png" | "jpg" } = {},
): SynthClip {
  const dir = mkdtempSync(path.join(tmpdir(), "tracklabel-e2e-synth-"));
  const script = `
import json, sys, zipfile
from pathlib import Path
import cv2
import numpy as np
from tracklabel.synth import generate
out, n, w, h, q, seed, fmt = Path(sys.argv[1]), *map(int, sys.argv[2:7]), sys.argv[7]
v = generate(seed, n, w, h, stamp=True)
# Frames lossless (PNG) or as camera-like JPEG; masks always PNG (object id per pixel).
with zipfile.ZipFile(out / "frames.zip", "w") as z:
    for t in range(n):
        bgr = np.ascontiguousarray(v.frames[t, ..., ::-1])
        ok, buf = cv2.imencode("." + fmt, bgr, [cv2.IMWRITE_JPEG_QUALITY, 92] if fmt == "jpg" else [cv2.IMWRITE_PNG_COMPRESSION, 1])
        z.writestr(f"{t}.{fmt}", buf.tobytes())
with zipfile.ZipFile(out / "masks.zip", "w") as z:
    for t in range(n):
        ok, buf = cv2.imencode(".png", v.masks[t])
        z.writestr(f"{t}.png", buf.tobytes())
occ = v.occluded
# An object point (not background) visible at q, well inside the frame and on its object there,
# preferably occluded in a few other frames (so the worker has to press Hidden).
best = None
for i in range(occ.shape[0]):
    if v.point_object_ids[i] == 0 or occ[i, q]:
        continue
    x, y = v.target_points[i, q]
    if not (20 < x < w - 20 and 40 < y < h - 20):
        continue
    if v.masks[q, int(y), int(x)] != v.point_object_ids[i]:
        continue
    k = int(occ[i].sum())
    score = (1 if 1 <= k <= n // 3 else 0, -abs(k - 2))
    if best is None or score > best[0]:
        best = (score, i)
i = best[1]
json.dump({
    "queryFrame": q,
    "query": {"x": float(v.target_points[i, q, 0]), "y": float(v.target_points[i, q, 1])},
    "points": v.target_points[i].astype(float).tolist(),
    "occluded": occ[i].astype(bool).tolist(),
}, open(out / "track.json", "w"))
`;
  try {
    const args = [dir, numFrames, width, height, queryFrame, options.seed ?? 7].map(String);
    execFileSync(python, ["-c", script, ...args, options.format ?? "png"], { stdio: ["ignore", "ignore", "pipe"] });
    return {
      frames: readFileSync(path.join(dir, "frames.zip")),
      masks: readFileSync(path.join(dir, "masks.zip")),
      width,
      height,
      numFrames,
      track: JSON.parse(readFileSync(path.join(dir, "track.json"), "utf8")) as SynthTrack,
    };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

export interface Phase1Fixture {
  datasetName: string;
  videoId: number;
  trackId: number;
  campaign: { id: number; link: string; completion_code: string; tasks: number };
  clip: SynthClip;
}

/**
 * Test data through the API: a dataset with the synthetic clip and its masks, one manual query
 * on the chosen object point (the server adds the object's box), and a campaign over it
 * (none with segmentLength < 0).
 */
export async function createPhase1Fixture(
  request: APIRequestContext,
  headers: Record<string, string>,
  name: string,
  options: {
    numFrames: number;
    width: number;
    height: number;
    queryFrame: number;
    segmentLength: number;
    leaseSeconds?: number;
    format?: "png" | "jpg";
  },
): Promise<Phase1Fixture> {
  const clip = makeSynthClip(options.numFrames, options.width, options.height, options.queryFrame, { format: options.format });
  const ds = await request.post("/api/datasets", { data: { name }, headers });
  expect(ds.status(), await ds.text()).toBe(201);
  const dataset = (await ds.json()) as { id: number };
  const up = await request.post(`/api/datasets/${dataset.id}/videos`, {
    headers,
    multipart: { file: { name: "clip.zip", mimeType: "application/zip", buffer: clip.frames } },
  });
  expect(up.status(), await up.text()).toBe(201);
  const video = ((await up.json()) as { video: { id: number; num_frames: number } }).video;
  expect(video.num_frames).toBe(options.numFrames);
  const masks = await request.post(`/api/videos/${video.id}/masks`, {
    headers,
    multipart: { file: { name: "masks.zip", mimeType: "application/zip", buffer: clip.masks } },
  });
  expect(masks.status(), await masks.text()).toBe(200);
  const q = await request.post(`/api/videos/${video.id}/queries`, {
    headers,
    data: { frame: clip.track.queryFrame, x: clip.track.query.x, y: clip.track.query.y, kind: "manual" },
  });
  expect(q.status(), await q.text()).toBe(201);
  const query = (await q.json()) as { track_id: number; bbox: number[] | null };
  expect(query.bbox, "the query lies on an object, so it has the object's box").not.toBeNull();
  if (options.segmentLength < 0) {
    // No campaign: the test creates it through the UI.
    return { datasetName: name, videoId: video.id, trackId: query.track_id, campaign: { id: -1, link: "", completion_code: "", tasks: 0 }, clip };
  }
  const c = await request.post("/api/campaigns", {
    headers,
    data: {
      name,
      video_ids: [video.id],
      segment_length: options.segmentLength,
      redundancy: 1,
      lease_seconds: options.leaseSeconds ?? 900,
      gold_share: 0,
    },
  });
  expect(c.status(), await c.text()).toBe(201);
  const campaign = (await c.json()) as Phase1Fixture["campaign"];
  return { datasetName: name, videoId: video.id, trackId: query.track_id, campaign, clip };
}

/** The transform a phase-1 canvas exposes, read the way the page itself computes clicks. */
export interface ShownTransform {
  rect: { left: number; top: number; width: number; height: number };
  store: { width: number; height: number };
  scale: number;
  offsetX: number;
  offsetY: number;
  zoom: number;
  frame: number | null;
}

/** Client (CSS) px → video px through the displayed transform (FORMATS.md raster convention). */
export function clientToVideo(t: ShownTransform, client: { x: number; y: number }): { x: number; y: number } {
  const cx = (client.x - t.rect.left) * (t.store.width / t.rect.width);
  const cy = (client.y - t.rect.top) * (t.store.height / t.rect.height);
  return { x: (cx - t.offsetX) / t.scale, y: (cy - t.offsetY) / t.scale };
}

export function videoToClient(t: ShownTransform, p: { x: number; y: number }): { x: number; y: number } {
  const cx = p.x * t.scale + t.offsetX;
  const cy = p.y * t.scale + t.offsetY;
  return { x: t.rect.left + cx * (t.rect.width / t.store.width), y: t.rect.top + cy * (t.rect.height / t.store.height) };
}

export async function shown(page: Page, which: "current" | "reference"): Promise<ShownTransform> {
  return canvasTransform(page, `canvas.pair-${which}-canvas`);
}

/** The transform a frame canvas (phase 1's pair, the refiner's player) shows right now. */
export async function canvasTransform(page: Page, selector: string): Promise<ShownTransform> {
  return page.locator(selector).evaluate((el) => {
    const c = el as HTMLCanvasElement;
    const r = c.getBoundingClientRect();
    const d = c.dataset;
    return {
      rect: { left: r.left, top: r.top, width: r.width, height: r.height },
      store: { width: c.width, height: c.height },
      scale: Number(d.scale),
      offsetX: Number(d.offsetX),
      offsetY: Number(d.offsetY),
      zoom: Number(d.zoom),
      frame: d.frame === undefined ? null : Number(d.frame),
    };
  });
}

export interface Click {
  frame: number;
  /** Continuous video point under the mouse, from the displayed transform. */
  under: { x: number; y: number };
  zoom: number;
  scale: number;
}

const inside = (t: ShownTransform, c: { x: number; y: number }, margin: number) =>
  c.x > t.rect.left + margin && c.x < t.rect.left + t.rect.width - margin && c.y > t.rect.top + margin && c.y < t.rect.top + t.rect.height - margin;

/** When zoomed in and the point has moved out of view, drag the image so it is in view again. */
export async function bringIntoView(page: Page, target: { x: number; y: number }) {
  const t = await shown(page, "current");
  const c = videoToClient(t, target);
  if (inside(t, c, 30)) return;
  const mid = { x: t.rect.left + t.rect.width / 2, y: t.rect.top + t.rect.height / 2 };
  await page.mouse.move(mid.x, mid.y);
  await page.mouse.down();
  await page.mouse.move(mid.x + (mid.x - c.x) / 2, mid.y + (mid.y - c.y) / 2, { steps: 4 });
  await page.mouse.move(mid.x + (mid.x - c.x), mid.y + (mid.y - c.y), { steps: 4 });
  await page.mouse.up();
  expect(inside(await shown(page, "current"), videoToClient(await shown(page, "current"), target), 10)).toBe(true);
}

/** Click the video point `target` on the current frame, at a whole CSS pixel. */
export async function clickVideoPoint(page: Page, target: { x: number; y: number }): Promise<Click> {
  await bringIntoView(page, target);
  const t = await shown(page, "current");
  const c = videoToClient(t, target);
  const client = {
    x: Math.min(Math.max(Math.round(c.x), Math.ceil(t.rect.left) + 1), Math.floor(t.rect.left + t.rect.width) - 1),
    y: Math.min(Math.max(Math.round(c.y), Math.ceil(t.rect.top) + 1), Math.floor(t.rect.top + t.rect.height) - 1),
  };
  await page.mouse.click(client.x, client.y);
  const after = await shown(page, "current");
  expect(after.frame).toBe(t.frame);
  expect(after.scale).toBe(t.scale);
  return { frame: t.frame ?? -1, under: clientToVideo(after, client), zoom: after.zoom, scale: after.scale };
}
