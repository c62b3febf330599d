import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { expect, request as playwrightRequest, type APIRequestContext } from "@playwright/test";
import { adminApi, uniqueName } from "./api";
import { makeAvi } from "./media";

const here = path.dirname(fileURLToPath(import.meta.url));
export const PYTHON = path.join(here, "..", "..", ".venv", "bin", "python");

/**
 * A dataset of its own with one labelled video, made only through real paths (STYLE rule 16):
 * upload a small AVI, import two object masks, add three hand-placed queries (gradient, random,
 * background), run a phase-1 campaign and let a crowd worker answer every frame of every track
 * through the worker API. Each submitted track gets its k = 1 consensus (phase-1) revision.
 *
 * A dataset per spec file keeps the numbers exact while other tests (campaigns on the demo
 * videos, for one) run in parallel against the same server.
 */
export const FRAMES = 24;
export const WIDTH = 160;
export const HEIGHT = 120;

/** Per track: where the worker clicks at frame t (null = "hidden"). */
export interface PlannedTrack {
  kind: "gradient" | "random" | "background";
  query: { x: number; y: number };
  at: (t: number) => { x: number; y: number } | null;
}

/**
 * Motion per track, chosen to land in three different motion buckets (METRICS.md: mean
 * frame-to-frame displacement at 256×256 over the 256·√2 diagonal; here x scales by 1.6):
 * static → [0,0.5); 2 px/frame → 3.2 px ≈ 0.88% → [0.5,1.5); 5 px/frame → 8 px ≈ 2.2% → [1.5,5).
 * The background track is hidden on frames 10–13 (one reappearance, 4/24 occluded).
 */
export const PLANNED: PlannedTrack[] = [
  { kind: "gradient", query: { x: 40.5, y: 40.5 }, at: () => ({ x: 40.5, y: 40.5 }) },
  { kind: "random", query: { x: 100.5, y: 70.5 }, at: (t) => ({ x: 100.5 - 2 * t, y: 70.5 }) },
  {
    kind: "background",
    query: { x: 20.5, y: 105.5 },
    at: (t) => (t >= 10 && t <= 13 ? null : { x: 20.5 + 5 * t, y: 105.5 }),
  },
];

export interface LabelledDataset {
  dataset: { id: number; name: string };
  video: { id: number; name: string; num_frames: number };
  /** Tracks with a (phase-1) revision. */
  tracks: number;
}

/** A .zip of <t>.png masks: object 1 a fixed box, object 2 a box that overlaps it a little. */
function makeMaskZip(frames: number, width: number, height: number): Buffer {
  const dir = mkdtempSync(path.join(tmpdir(), "tracklabel-e2e-masks-"));
  const out = path.join(dir, "masks.zip");
  const script = `
import sys, io, zipfile, cv2, numpy as np
out, n, w, h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
with zipfile.ZipFile(out, "w") as z:
    for t in range(n):
        m = np.zeros((h, w), np.uint8)
        m[10:80, 10:70] = 1
        m[50:100, 60 - t:130 - t] = 2
        ok, png = cv2.imencode(".png", m)
        z.writestr(f"{t}.png", png.tobytes())
`;
  execFileSync(PYTHON, ["-c", script, out, String(frames), String(width), String(height)], {
    stdio: ["ignore", "ignore", "pipe"],
  });
  try {
    return readFileSync(out);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

export async function createLabelledDataset(
  request: APIRequestContext,
  baseURL: string,
  prefix: string,
  options: { label?: boolean } = {},
): Promise<LabelledDataset> {
  const api = await adminApi(request);
  const headers = await csrfHeaders(request);
  const dataset = await api.createDataset(uniqueName(prefix));

  const up = await request.post(`/api/datasets/${dataset.id}/videos`, {
    headers,
    multipart: {
      file: { name: "clip.avi", mimeType: "video/x-msvideo", buffer: makeAvi(FRAMES, WIDTH, HEIGHT) },
      name: "clip",
    },
  });
  expect(up.status(), await up.text()).toBe(201);
  const { video } = (await up.json()) as { video: LabelledDataset["video"] };
  expect(video.num_frames).toBe(FRAMES);

  const masks = await request.post(`/api/videos/${video.id}/masks`, {
    headers,
    multipart: { file: { name: "masks.zip", mimeType: "application/zip", buffer: makeMaskZip(FRAMES, WIDTH, HEIGHT) } },
  });
  expect(masks.status(), await masks.text()).toBe(200);

  for (const p of PLANNED) {
    const res = await request.post(`/api/videos/${video.id}/queries`, {
      headers,
      data: { frame: 0, x: p.query.x, y: p.query.y, kind: p.kind },
    });
    expect(res.status(), await res.text()).toBe(201);
  }

  // Without labelling: tracks exist (one per query) but have no revision yet.
  if (options.label === false) return { dataset, video, tracks: 0 };

  const campaign = await request.post("/api/campaigns", {
    headers,
    data: { name: uniqueName(`${prefix}-campaign`), video_ids: [video.id] },
  });
  expect(campaign.status(), await campaign.text()).toBe(201);
  const { id: campaignId, link } = (await campaign.json()) as { id: number; link: string };
  const token = new URL(link).pathname.split("/").pop() ?? "";

  await labelAsWorker(baseURL, token, campaignId);
  return { dataset, video, tracks: PLANNED.length };
}

async function csrfHeaders(request: APIRequestContext): Promise<Record<string, string>> {
  const me = await request.get("/api/auth/me");
  const { csrf_token: csrf } = (await me.json()) as { csrf_token: string };
  return { "X-CSRF-Token": csrf };
}

interface Assignment {
  id: number;
  query: { frame: number; x: number; y: number };
  frames: number[];
}

/** A crowd worker (own cookie jar) takes every segment of the campaign, answers, submits. */
async function labelAsWorker(baseURL: string, token: string, campaignId: number): Promise<void> {
  const worker = await playwrightRequest.newContext({ baseURL });
  try {
    const enter = await worker.post(`/api/phase1/enter/${token}`, {
      data: { params: { workerId: uniqueName("e2e-worker") } },
    });
    expect(enter.status(), await enter.text()).toBe(200);
    const { csrf_token: csrf } = (await enter.json()) as { csrf_token: string };
    const headers = { "X-CSRF-Token": csrf };
    for (let done = 0; ; done++) {
      expect(done, "more segments than planned tracks").toBeLessThanOrEqual(PLANNED.length);
      const next = await worker.post(`/api/phase1/campaigns/${campaignId}/next`, { headers });
      if (next.status() === 204) break;
      expect(next.status(), await next.text()).toBe(200);
      const a = (await next.json()) as Assignment;
      const plan = PLANNED.find((p) => p.query.x === a.query.x && p.query.y === a.query.y);
      if (!plan) throw new Error(`assignment for an unplanned query ${JSON.stringify(a.query)}`);
      const answers = a.frames.map((frame) => {
        const at = plan.at(frame);
        return {
          idempotency_key: `e2e-${a.id}-${frame}-${Math.random().toString(36).slice(2, 8)}`,
          frame,
          visible: at !== null,
          x: at?.x ?? null,
          y: at?.y ?? null,
        };
      });
      const saved = await worker.post(`/api/phase1/assignments/${a.id}/answers`, { headers, data: { answers } });
      expect(saved.status(), await saved.text()).toBe(200);
      const submit = await worker.post(`/api/phase1/assignments/${a.id}/submit`, { headers });
      expect(submit.status(), await submit.text()).toBe(200);
      expect(((await submit.json()) as { consolidated: boolean }).consolidated).toBe(true);
    }
  } finally {
    await worker.dispose();
  }
}

/** Names and contents of a zip, read with Python's zipfile (Node has no zip reader). */
export function zipNames(file: string): string[] {
  const out = execFileSync(PYTHON, ["-c", "import sys, zipfile; print('\\n'.join(zipfile.ZipFile(sys.argv[1]).namelist()))", file]);
  return out.toString("utf8").split("\n").filter(Boolean);
}

export function zipText(file: string, member: string): string {
  return execFileSync(PYTHON, [
    "-c",
    "import sys, zipfile; sys.stdout.buffer.write(zipfile.ZipFile(sys.argv[1]).read(sys.argv[2]))",
    file,
    member,
  ]).toString("utf8");
}

/** Shape of an .npy array inside a zip (numpy reads the header). */
export function zipNpyShape(file: string, member: string): number[] {
  const out = execFileSync(PYTHON, [
    "-c",
    "import io, json, sys, zipfile, numpy as np; a = np.load(io.BytesIO(zipfile.ZipFile(sys.argv[1]).read(sys.argv[2]))); print(json.dumps([list(a.shape), str(a.dtype)]))",
    file,
    member,
  ]);
  const [shape] = JSON.parse(out.toString("utf8")) as [number[], string];
  return shape;
}
