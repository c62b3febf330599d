import { expect, request as playwrightRequest, type APIRequestContext, type Browser, type BrowserContext, type Page } from "@playwright/test";
import { uniqueName } from "./api";
import { createPhase1Fixture, type Phase1Fixture } from "./phase1";
import { decodeCanvasStamp } from "./stamp";

/**
 * Phase-2 test data through the real paths only: a synthetic clip (frame stamps on) with one
 * object track, a phase-1 campaign a crowd worker answers through the worker API (the answers
 * a little off the truth, Hidden where it is occluded), giving the track its phase-1 consensus
 * revision; refiner accounts made by the admin API; a refinement queue with the video queued.
 */

export const REFINER_PASSWORD = "refiner-e2e-password";

export interface RefineFixture extends Phase1Fixture {
  queueId: number;
  queueName: string;
  phase1RevisionId: number;
  /** What the worker clicked: [x, y, visible] per frame (the phase-1 revision). */
  phase1: [number, number, boolean][];
  refiners: string[];
}

export async function csrf(request: APIRequestContext): Promise<Record<string, string>> {
  const me = await request.get("/api/auth/me");
  expect(me.status()).toBe(200);
  return { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
}

export async function createRefineFixture(
  request: APIRequestContext,
  baseURL: string,
  prefix: string,
  options: { numFrames?: number; width?: number; height?: number; refiners?: number; format?: "png" | "jpg" } = {},
): Promise<RefineFixture> {
  const headers = await csrf(request);
  const fx = await createPhase1Fixture(request, headers, uniqueName(prefix), {
    numFrames: options.numFrames ?? 24,
    width: options.width ?? 320,
    height: options.height ?? 240,
    queryFrame: 0,
    segmentLength: 0,
    format: options.format,
  });
  const phase1 = await answerAsWorker(baseURL, fx);
  const tracks = (await (await request.get(`/api/videos/${fx.videoId}/tracks`)).json()) as { id: number; head_revision_id: number | null }[];
  const track = tracks.find((t) => t.id === fx.trackId);
  expect(track?.head_revision_id, "the phase-1 consensus revision").toBeTruthy();
  const { queueId, queueName, refiners } = await queueForRefinement(request, headers, fx.videoId, prefix, options.refiners ?? 1);
  return { ...fx, queueId, queueName, phase1RevisionId: track?.head_revision_id ?? -1, phase1, refiners };
}

/** New refiner accounts (admin API) and a refinement queue with the video's tracks queued. */
export async function queueForRefinement(
  request: APIRequestContext,
  headers: Record<string, string>,
  videoId: number,
  prefix: string,
  count: number,
): Promise<{ queueId: number; queueName: string; refiners: string[] }> {
  const refiners: string[] = [];
  for (let i = 0; i < count; i++) {
    const username = uniqueName(`${prefix}-refiner${String(i + 1)}`).slice(0, 60);
    const r = await request.post("/api/users", { headers, data: { username, password: REFINER_PASSWORD, role: "refiner" } });
    expect(r.status(), await r.text()).toBe(201);
    refiners.push(username);
  }
  const queueName = uniqueName(`${prefix}-queue`);
  const q = await request.post("/api/refine/queues", { headers, data: { name: queueName } });
  expect(q.status(), await q.text()).toBe(201);
  const queueId = ((await q.json()) as { id: number }).id;
  const e = await request.post(`/api/refine/queues/${String(queueId)}/tracks`, { headers, data: { video_ids: [videoId] } });
  expect(e.status(), await e.text()).toBe(200);
  expect(((await e.json()) as { queued: number }).queued).toBeGreaterThan(0);
  return { queueId, queueName, refiners };
}

export interface Answer {
  frame: number;
  visible: boolean;
  x: number | null;
  y: number | null;
}

/**
 * A crowd worker enters the campaign's link, takes its one segment, answers every frame with
 * `answer(frame)` (in requests of at most 500 answers, the API's limit) and submits: with
 * redundancy 1 the track's phase-1 consensus revision is those answers.
 */
export async function labelPhase1(baseURL: string, campaign: { id: number; link: string }, answer: (frame: number) => Answer): Promise<Answer[]> {
  const worker = await playwrightRequest.newContext({ baseURL });
  try {
    const token = new URL(campaign.link).pathname.split("/").pop() ?? "";
    const enter = await worker.post(`/api/phase1/enter/${token}`, { data: { params: { workerId: uniqueName("refine-worker") } } });
    expect(enter.status(), await enter.text()).toBe(200);
    const headers = { "X-CSRF-Token": ((await enter.json()) as { csrf_token: string }).csrf_token };
    const next = await worker.post(`/api/phase1/campaigns/${String(campaign.id)}/next`, { headers });
    expect(next.status(), await next.text()).toBe(200);
    const a = (await next.json()) as { id: number; frames: number[] };
    const answers = a.frames.map(answer);
    for (let i = 0; i < answers.length; i += 500) {
      const chunk = answers.slice(i, i + 500).map((x) => ({ ...x, idempotency_key: `refine-${String(a.id)}-${String(x.frame)}-${Math.random().toString(36).slice(2, 8)}` }));
      const saved = await worker.post(`/api/phase1/assignments/${String(a.id)}/answers`, { headers, data: { answers: chunk } });
      expect(saved.status(), await saved.text()).toBe(200);
    }
    const submit = await worker.post(`/api/phase1/assignments/${String(a.id)}/submit`, { headers });
    expect(submit.status(), await submit.text()).toBe(200);
    return answers;
  } finally {
    await worker.dispose();
  }
}

/** The worker answers every frame: the truth + (1.25, -0.75) px, Hidden where occluded. */
async function answerAsWorker(baseURL: string, fx: Phase1Fixture): Promise<[number, number, boolean][]> {
  const { points, occluded, queryFrame, query } = fx.clip.track;
  const answers = await labelPhase1(baseURL, fx.campaign, (frame) => ({
    frame,
    visible: !occluded[frame],
    x: occluded[frame] ? null : Math.min(fx.clip.width - 1, (points[frame]?.[0] ?? 0) + 1.25),
    y: occluded[frame] ? null : Math.max(0, (points[frame]?.[1] ?? 0) - 0.75),
  }));
  // What the consensus holds (k = 1): the answers; hidden frames carry the last visible click.
  const out: [number, number, boolean][] = [];
  let last: [number, number] = [query.x, query.y];
  for (let t = 0; t < fx.clip.numFrames; t++) {
    if (t === queryFrame) {
      last = [query.x, query.y];
      out.push([query.x, query.y, true]);
      continue;
    }
    const ans = answers.find((x) => x.frame === t);
    if (ans?.visible && ans.x !== null && ans.y !== null) {
      last = [ans.x, ans.y];
      out.push([ans.x, ans.y, true]);
    } else {
      out.push([last[0], last[1], false]);
    }
  }
  return out;
}

/** A browser context logged in as `username` (its own cookies and storage). */
export async function refinerContext(browser: Browser, baseURL: string, username: string, viewport = { width: 1280, height: 800 }): Promise<BrowserContext> {
  const context = await browser.newContext({ baseURL, viewport, storageState: { cookies: [], origins: [] } });
  const r = await context.request.post("/api/auth/login", { data: { username, password: REFINER_PASSWORD } });
  expect(r.status(), await r.text()).toBe(200);
  return context;
}

export interface StoredRevision {
  id: number;
  phase: number;
  author: string | null;
  parent_id: number | null;
  points: [number, number, boolean][];
  meta: Record<string, unknown>;
}

/** Every revision of a track, oldest first (admin API). */
export async function revisionsOf(request: APIRequestContext, trackId: number): Promise<StoredRevision[]> {
  const r = await request.get(`/api/tracks/${String(trackId)}/revisions`);
  expect(r.status()).toBe(200);
  return (await r.json()) as StoredRevision[];
}

// The refiner's player, driven the way a refiner does it (refine.spec.ts, assist.spec.ts).

export const PLAYER = "canvas.player-canvas";
/** Positions live on a 1/256-px grid (exact in float32): the same rule the player applies. */
export const q = (v: number) => Math.round(v * 256) / 256;

/** The refiner's home: start (or continue) the fixture's queue. */
export function queueButton(page: Page, fx: RefineFixture) {
  return page.getByRole("row").filter({ hasText: fx.queueName }).getByRole("button");
}

export async function openFirstTrack(page: Page, fx: RefineFixture): Promise<void> {
  await page.goto("/");
  await queueButton(page, fx).click();
  // The first frame of a track decodes before anything else; a loaded machine may take a while.
  await expect(page.locator(PLAYER)).toHaveAttribute("data-frame", "0", { timeout: 20_000 });
}

export async function expectFrame(page: Page, t: number): Promise<void> {
  await expect(page.locator(PLAYER)).toHaveAttribute("data-frame", String(t));
  expect(await decodeCanvasStamp(page.locator(PLAYER))).toBe(t);
}

export async function pointShown(page: Page): Promise<[number, number, boolean]> {
  const d = await page.locator(PLAYER).evaluate((el) => ({ ...(el as HTMLCanvasElement).dataset }));
  return [Number(d.pointX), Number(d.pointY), d.pointVisible === "true"];
}

export async function waitSaved(page: Page): Promise<void> {
  await expect(page.getByTestId("save-status")).toHaveText("Saved", { timeout: 10_000 });
}

/** Press `key` until the player shows frame `t`. */
export async function stepTo(page: Page, t: number): Promise<void> {
  const now = Number(await page.locator(PLAYER).getAttribute("data-frame"));
  const key = t > now ? "d" : "a";
  for (let i = 0; i < Math.abs(t - now); i++) await page.keyboard.press(key);
  await expectFrame(page, t);
}
