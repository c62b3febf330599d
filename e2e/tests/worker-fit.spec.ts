import { expect, test, type APIRequestContext, type Page, type Response } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { createPhase1Fixture } from "../helpers/phase1";
import { uxShot } from "../helpers/shots";

/**
 * Issue 10 item 3, in real Chromium: the crowd worker's whole task (both frames, the answer
 * buttons, Submit, the progress strip and count, the instructions' steps) fits laptop and
 * desktop screens without scrolling, with the instructions open; a second task on another point
 * is announced as a new point; the instructions mention the dashed box only when the reference
 * has one. Each size gets its own campaign (a worker takes each segment once), and a screenshot
 * of each task to look at.
 */

const SIZES = [
  { width: 1024, height: 640 },
  { width: 1280, height: 800 },
  { width: 1920, height: 1080 },
];
const NUM_FRAMES = 8; // query frame 0: 7 frames per task

async function csrf(request: APIRequestContext): Promise<Record<string, string>> {
  const me = await request.get("/api/auth/me");
  return { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
}

/**
 * A campaign of two tasks on two different points: the fixture's object point (its query has
 * the object's box, from the masks) and a point on a second video without masks (no box).
 */
async function twoPointCampaign(request: APIRequestContext, name: string): Promise<{ id: number; link: string }> {
  const headers = await csrf(request);
  const fx = await createPhase1Fixture(request, headers, name, { numFrames: NUM_FRAMES, width: 640, height: 360, queryFrame: 0, segmentLength: -1 });
  const datasets = (await (await request.get("/api/datasets")).json()) as { id: number; name: string }[];
  const dataset = datasets.find((d) => d.name === name);
  expect(dataset).toBeDefined();
  const up = await request.post(`/api/datasets/${dataset?.id}/videos`, {
    headers,
    multipart: { file: { name: "plain.zip", mimeType: "application/zip", buffer: fx.clip.frames }, name: "plain" },
  });
  expect(up.status(), await up.text()).toBe(201);
  const plain = ((await up.json()) as { video: { id: number } }).video;
  const q = await request.post(`/api/videos/${plain.id}/queries`, { headers, data: { frame: 0, x: 100.5, y: 80.5, kind: "manual" } });
  expect(q.status(), await q.text()).toBe(201);
  expect(((await q.json()) as { bbox: unknown }).bbox, "no masks: no box").toBeNull();
  const c = await request.post("/api/campaigns", {
    headers,
    data: { name, video_ids: [fx.videoId, plain.id], segment_length: 0, redundancy: 1, lease_seconds: 900, gold_share: 0 },
  });
  expect(c.status(), await c.text()).toBe(201);
  const campaign = (await c.json()) as { id: number; link: string; tasks: number };
  expect(campaign.tasks).toBe(2);
  return campaign;
}

interface Box {
  x: number;
  y: number;
  width: number;
  height: number;
}

/** Every part of the task: its bounding box must lie inside the viewport. */
function parts(page: Page) {
  const bar = page.locator(".label-bar");
  return {
    "reference frame": page.locator("canvas.pair-reference-canvas"),
    "current frame": page.locator("canvas.pair-current-canvas"),
    Back: bar.getByRole("button", { name: /Back/ }),
    Hidden: bar.getByRole("button", { name: /^Hidden/ }),
    Next: bar.getByRole("button", { name: /^Next/ }),
    Submit: page.getByRole("button", { name: "Submit", exact: true }),
    "progress strip": page.getByRole("group", { name: "Frames of this task" }),
    "answered count": page.getByTestId("answered-count"),
    "instruction steps": page.locator("ol.instructions-steps"),
  };
}

async function expectFits(page: Page, size: { width: number; height: number }, label: string) {
  const out: string[] = [];
  for (const [name, locator] of Object.entries(parts(page))) {
    await expect(locator, `${label}: ${name}`).toBeVisible();
    const box = (await locator.boundingBox()) as Box | null;
    expect(box, `${label}: ${name} has a box`).not.toBeNull();
    if (!box) continue;
    const inside = box.x >= 0 && box.y >= 0 && box.x + box.width <= size.width + 0.5 && box.y + box.height <= size.height + 0.5;
    if (!inside) out.push(`${name} at ${JSON.stringify(box)}`);
  }
  expect(out, `${label}: parts outside the ${size.width}×${size.height} viewport`).toEqual([]);
  const scroll = await page.evaluate(() => {
    const d = document.documentElement;
    return { w: d.scrollWidth, cw: d.clientWidth, h: d.scrollHeight, ch: d.clientHeight };
  });
  expect(scroll.w, `${label}: no sideways scrolling`).toBeLessThanOrEqual(scroll.cw);
  expect(scroll.h, `${label}: no vertical scrolling`).toBeLessThanOrEqual(scroll.ch);
  return scroll;
}

/** The next task's assignment as the page received it (to know whether its query has a box). */
function nextAssignment(page: Page, campaignId: number): Promise<Response> {
  return page.waitForResponse((r) => r.url().endsWith(`/api/phase1/campaigns/${campaignId}/next`) && r.status() === 200);
}

async function expectBoxWording(page: Page, hasBox: boolean, label: string) {
  const steps = page.locator("ol.instructions-steps");
  await expect(steps).toContainText("yellow arrow");
  if (hasBox) await expect(steps, `${label}: the query has a box`).toContainText("dashed box");
  else await expect(steps, `${label}: the query has no box`).not.toContainText("dashed box");
}

for (const size of SIZES) {
  test(`at ${size.width}×${size.height} the whole task fits with the instructions open, a second point is a new point`, async ({
    browser,
    baseURL,
    request,
  }) => {
    test.setTimeout(90_000);
    const name = uniqueName(`e2e-fit-${size.width}`);
    const campaign = await twoPointCampaign(request, name);
    const context = await browser.newContext({ baseURL, viewport: size });
    const page = await context.newPage();
    const first = nextAssignment(page, campaign.id);
    await page.goto(`${new URL(campaign.link).pathname}?PROLIFIC_PID=${uniqueName("fit")}&SESSION_ID=${uniqueName("s")}&STUDY_ID=fit`);
    const a1 = (await (await first).json()) as { query: { bbox: unknown } };
    const current = page.locator("canvas.pair-current-canvas");
    await expect(current).toHaveAttribute("data-frame", "1");
    await expect(page.getByRole("heading", { name: "How to do this task" })).toBeVisible();
    await expect(page.getByRole("button", { name: "Hide instructions" })).toBeVisible();
    await expect(page.getByText(`${NUM_FRAMES - 1} frames of this point`, { exact: false })).toBeVisible();
    await expect(page.getByTestId("new-point")).toHaveCount(0);
    const s1 = await expectFits(page, size, "first task");
    await expectBoxWording(page, a1.query.bbox !== null, "first task");
    await uxShot(page, `worker-fit-${size.width}x${size.height}-task1.png`);

    // Answer every frame (Hidden), submit, and take another task: a different point.
    for (let f = 1; f < NUM_FRAMES; f++) {
      await expect(current).toHaveAttribute("data-frame", String(f));
      await page.keyboard.press("h");
    }
    await expect(page.getByTestId("answered-count")).toHaveText(`${NUM_FRAMES - 1} of ${NUM_FRAMES - 1} frames answered`);
    await page.getByRole("button", { name: "Submit", exact: true }).click();
    await expect(page.getByRole("heading", { name: "Thank you — this part is done" })).toBeVisible();
    const second = nextAssignment(page, campaign.id);
    await page.getByRole("button", { name: "Label another task" }).click();
    const a2 = (await (await second).json()) as { query: { bbox: unknown } };
    await expect(current).toHaveAttribute("data-frame", "1");
    await expect(page.getByTestId("new-point")).toHaveText("New point · task 2");
    await expect(page.getByRole("status").filter({ hasText: "A different point from your last task" })).toBeVisible();
    await expect(page.getByTestId("answered-count")).toHaveText(`0 of ${NUM_FRAMES - 1} frames answered`);
    const s2 = await expectFits(page, size, "second task");
    await expectBoxWording(page, a2.query.bbox !== null, "second task");
    expect([a1.query.bbox !== null, a2.query.bbox !== null].sort(), "one task with a box, one without").toEqual([false, true]);
    await uxShot(page, `worker-fit-${size.width}x${size.height}-task2-new-point.png`);
    console.log(
      `worker-fit ${size.width}×${size.height}: page ${s1.w}×${s1.h} / ${s1.cw}×${s1.ch} (task 1), ${s2.w}×${s2.h} (task 2, new point)`,
    );
    await context.close();
  });
}
