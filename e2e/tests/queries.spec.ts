import { mkdirSync } from "node:fs";
import path from "node:path";
import { expect, test, type Locator, type Page, type PageScreenshotOptions } from "@playwright/test";
import { adminApi, uniqueName } from "../helpers/api";
import { makeAvi } from "../helpers/media";
import { SYNTH_ORBIT, synthZips, uploadFrames } from "../helpers/synth";
import { uxShot } from "../helpers/shots";
import { expectFrameShown, frameCanvas } from "../helpers/video";

/**
 * The admin's query tools on the video page, against the real server. Each test works on a
 * video of its own (a regenerated copy of the demo video synth-orbit, or a small AVI), so that
 * re-sampling and editing never disturb other tests that use the demo videos' queries.
 *
 * Shown at a display scale that is not 1:1 and at devicePixelRatio 2: the 640×360 frame lands
 * at about 1.36 CSS px (2.7 device px) per video pixel.
 */
test.use({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 2 });

// Keep in step with frontend/src/canvas/annotations.ts (MARKER_STYLES, MASK_FILL_ALPHA).
const KIND_COLOURS: Record<string, [number, number, number]> = {
  gradient: [0xff, 0x7a, 0x1a],
  random: [0x1f, 0xb8, 0xff],
  background: [0xf4, 0xf4, 0xf4],
  manual: [0xff, 0x3d, 0x9a],
};
const MASK_FILL_ALPHA = 100;

/** Screenshots along the way when SHOTS_DIR_QUERIES names a folder (e.g. /tmp/shots-queries). */
async function shot(target: Page | Locator, name: string, options: Omit<PageScreenshotOptions, "path"> = {}) {
  const dir = process.env.SHOTS_DIR_QUERIES;
  if (!dir) return;
  mkdirSync(dir, { recursive: true });
  await target.screenshot({ ...options, path: path.join(dir, name) });
}

interface Query {
  id: number;
  kind: string;
  origin: string;
  object_id: number | null;
  frame: number;
  x: number;
  y: number;
  bbox: number[] | null;
  labelled: boolean;
}

interface Transform {
  /** The canvas box in client CSS px. */
  left: number;
  top: number;
  /** data-css-*: client = left + video × scale + offset (CSS px). */
  cssScaleX: number;
  cssScaleY: number;
  cssOffsetX: number;
  cssOffsetY: number;
  /** data-scale / data-offset-*: backing-store px = video × scale + offset. */
  scale: number;
  offsetX: number;
  offsetY: number;
  dpr: number;
}

/**
 * The transform the canvas shows now, with the page scrolled to the top first: clicking a
 * control lower down scrolls the page, and the sticky header would cover the frame's top.
 */
async function displayed(canvas: Locator): Promise<Transform> {
  return canvas.evaluate((el) => {
    window.scrollTo(0, 0);
    const d = (el as HTMLCanvasElement).dataset;
    const r = el.getBoundingClientRect();
    return {
      left: r.left,
      top: r.top,
      cssScaleX: Number(d.cssScaleX),
      cssScaleY: Number(d.cssScaleY),
      cssOffsetX: Number(d.cssOffsetX),
      cssOffsetY: Number(d.cssOffsetY),
      scale: Number(d.scale),
      offsetX: Number(d.offsetX),
      offsetY: Number(d.offsetY),
      dpr: window.devicePixelRatio,
    };
  });
}

const toClient = (t: Transform, p: { x: number; y: number }) => ({
  x: t.left + t.cssOffsetX + p.x * t.cssScaleX,
  y: t.top + t.cssOffsetY + p.y * t.cssScaleY,
});
const toVideo = (t: Transform, c: { x: number; y: number }) => ({
  x: (c.x - t.left - t.cssOffsetX) / t.cssScaleX,
  y: (c.y - t.top - t.cssOffsetY) / t.cssScaleY,
});
/** A whole CSS pixel near video point p: what a real mouse would be given. */
const mouseAt = (t: Transform, p: { x: number; y: number }) => {
  const c = toClient(t, p);
  return { x: Math.round(c.x), y: Math.round(c.y) };
};

/** RGBA of the annotation overlay at the backing-store pixel under video point p. */
async function overlayPixel(overlay: Locator, t: Transform, p: { x: number; y: number }): Promise<number[]> {
  const at = { x: Math.floor(p.x * t.scale + t.offsetX), y: Math.floor(p.y * t.scale + t.offsetY) };
  return overlay.evaluate((el, { x, y }) => {
    const ctx = (el as HTMLCanvasElement).getContext("2d");
    if (!ctx) throw new Error("no 2d context");
    return Array.from(ctx.getImageData(x, y, 1, 1).data);
  }, at);
}

/** Wait until the overlay pixel under video point p has this colour (± tolerance per channel). */
async function expectPixel(
  overlay: Locator,
  t: Transform,
  p: { x: number; y: number },
  rgb: readonly number[] | undefined,
  alpha: number,
  tolerance: number,
  what: string,
) {
  const want = [...(rgb ?? []), alpha];
  await expect
    .poll(async () => {
      const got = await overlayPixel(overlay, t, p);
      return got.every((v, i) => Math.abs(v - (want[i] ?? -999)) <= tolerance) ? "ok" : JSON.stringify(got);
    }, { message: `${what} should be ${JSON.stringify(want)}` })
    .toBe("ok");
}

async function listQueries(page: Page, videoId: number): Promise<Query[]> {
  const res = await page.request.get(`/api/videos/${String(videoId)}/queries`);
  expect(res.status()).toBe(200);
  return (await res.json()) as Query[];
}

async function drag(page: Page, from: { x: number; y: number }, to: { x: number; y: number }) {
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  await page.mouse.move(from.x + (to.x - from.x) / 3, from.y + (to.y - from.y) / 3, { steps: 3 });
  await page.mouse.move(to.x, to.y, { steps: 5 });
  await page.mouse.up();
}

test("masks, sampling, and adding, moving, re-typing and deleting a query by hand", async ({ page, request }) => {
  test.setTimeout(150_000);
  const api = await adminApi(request);
  const spec = SYNTH_ORBIT;
  const { frames, masks } = synthZips(spec);
  const dataset = await api.createDataset(uniqueName("queries"));
  const video = await uploadFrames(request, dataset.id, "synth-orbit-copy", frames);
  expect([video.num_frames, video.width, video.height]).toEqual([spec.frames, spec.width, spec.height]);

  await page.goto(`/videos/${String(video.id)}`);
  await expectFrameShown(page, 0, spec.frames);
  const canvas = frameCanvas(page);
  const overlay = page.getByRole("img", { name: "Query overlay" });
  let t = await displayed(canvas);
  expect(t.dpr).toBe(2);
  expect(Math.abs(t.cssScaleX - 1)).toBeGreaterThan(0.2); // not 1:1
  expect(t.scale).toBeCloseTo(t.cssScaleX * 2, 2);

  // ---- no masks yet: the box sampler, with boxes that belong to their frame --------------
  const boxes = page.getByRole("region", { name: "Box sampling (no masks)" });
  await expect(boxes).toBeVisible();
  await boxes.getByRole("button", { name: "Draw boxes" }).click();
  t = await displayed(canvas);
  await drag(page, mouseAt(t, { x: 200, y: 100 }), mouseAt(t, { x: 400, y: 260 }));
  await expect(boxes.getByRole("list", { name: "Boxes on frame 0" })).toContainText("[200, 100, 400, 260)");
  await expect(overlay).toHaveAttribute("data-boxes", "1");
  await shot(page, "boxes.png", { fullPage: true });
  // A second query frame: its boxes are its own, so sampling there without boxes is refused.
  await page.getByLabel("Go to frame").fill("20");
  await page.getByLabel("Go to frame").press("Enter");
  await expectFrameShown(page, 20, spec.frames);
  await expect(overlay).toHaveAttribute("data-boxes", "0");
  await boxes.getByLabel("Number of points").fill("12");
  await boxes.getByLabel("Query frames").fill("0, 20");
  await boxes.getByRole("button", { name: "Sample in boxes" }).click();
  await expect(boxes.getByRole("alert")).toHaveText(
    "Query frame 20 has no foreground boxes of its own. Objects move: draw boxes there, or copy another frame's boxes and adjust them.",
  );
  expect(await listQueries(page, video.id)).toEqual([]);
  // The explicit copy, then the box is dragged to where the object is at frame 20.
  await boxes.getByRole("button", { name: "Copy the 1 box of frame 0 here" }).click();
  await expect(overlay).toHaveAttribute("data-boxes", "1");
  t = await displayed(canvas);
  await drag(page, mouseAt(t, { x: 300, y: 180 }), mouseAt(t, { x: 260, y: 200 }));
  const frame20 = boxes.getByRole("list", { name: "Boxes on frame 20" });
  await expect(frame20).toContainText(/\[(15[7-9]|16[0-3]), (11[7-9]|12[0-3]), (35[7-9]|36[0-3]), (27[7-9]|28[0-3])\)/);
  const at20 = (await frame20.textContent())?.match(/\[(\d+), (\d+), (\d+), (\d+)\)/)?.slice(1).map(Number) ?? [];
  await expect(boxes.getByRole("group", { name: "Frames with boxes" })).toHaveText(/0 · 1 box.*20 · 1 box/);
  await shot(page, "boxes-frame-20.png", { fullPage: true });
  await boxes.getByLabel("Query frames").fill("");
  await boxes.getByRole("button", { name: "Sample in boxes" }).click();
  const boxReport = boxes.getByRole("region", { name: "Sampling report" });
  await expect(boxReport.getByRole("definition").first()).toHaveText("24");
  const boxed = await listQueries(page, video.id);
  // Per frame: round(0.8 · 12) = 10 random points inside that frame's box, 2 background outside.
  const inBox = (q: Query, [x0, y0, x1, y1]: readonly number[]) => q.x >= (x0 ?? 0) && q.x < (x1 ?? 0) && q.y >= (y0 ?? 0) && q.y < (y1 ?? 0);
  for (const [frame, box] of [[0, [200, 100, 400, 260]], [20, at20]] as const) {
    const here = boxed.filter((q) => q.frame === frame);
    expect(here.filter((q) => q.kind === "random" && inBox(q, box))).toHaveLength(10);
    expect(here.filter((q) => q.kind === "background" && !inBox(q, box))).toHaveLength(2);
  }
  await page.getByLabel("Go to frame").fill("0");
  await page.getByLabel("Go to frame").press("Enter");
  await expectFrameShown(page, 0, spec.frames);
  await boxes.getByRole("button", { name: "Draw boxes" }).click();

  // ---- import the masks through the UI -----------------------------------------------
  const maskForm = page.getByRole("form", { name: "Import masks" });
  await maskForm.getByLabel("Masks (.zip)").setInputFiles({ name: "masks.zip", mimeType: "application/zip", buffer: masks });
  await maskForm.getByRole("button", { name: "Import masks" }).click();
  await expect(page.getByRole("status").filter({ hasText: "Imported" })).toHaveText(
    `Imported 3 objects (3 moving) from ${String(spec.frames)} mask frames.`,
  );
  const objects = (await (await request.get(`/api/videos/${String(video.id)}/objects`)).json()) as {
    id: number;
    name: string;
    color: string;
    is_moving: boolean;
  }[];
  const legend = page.getByRole("group", { name: "Legend" }).getByRole("list", { name: "Objects" });
  for (const o of objects) await expect(legend).toContainText(o.name);
  await expect(overlay).toHaveAttribute("data-mask-frame", "0");

  // ---- sample with the paper's defaults ----------------------------------------------
  const sampling = page.getByRole("region", { name: "Sampling", exact: true });
  await expect(sampling.getByLabel("Points per frame area")).toHaveValue("50");
  await expect(sampling.getByLabel("Interior margin (px)")).toHaveValue("10");
  await sampling.getByRole("button", { name: "Sample queries" }).click();
  const report = sampling.getByRole("region", { name: "Sampling report" });
  await expect(report).toBeVisible();
  const sampled = await listQueries(page, video.id);
  const summary = report.getByRole("definition");
  await expect(summary.nth(0)).toHaveText(String(sampled.length)); // created
  await expect(summary.nth(1)).toHaveText("24"); // removed: the box queries of frames 0 and 20
  expect(sampled.every((q) => q.origin === "algorithmic" && q.frame === 0)).toBe(true);
  expect(new Set(sampled.map((q) => q.kind))).toEqual(new Set(["gradient", "random", "background"]));
  await shot(page, "sampled.png", { fullPage: true });

  // Selecting a sampled query from the list draws it highlighted, with its object's bbox.
  const pick = sampled.find((q) => q.kind === "gradient" && q.bbox !== null);
  if (!pick) throw new Error("no gradient query with a bbox");
  const onFrame = page.getByRole("region", { name: "Queries on this frame" });
  await onFrame.getByRole("button", { name: new RegExp(`Gradient #${String(pick.id)}\\b`) }).click();
  await expect(overlay).toHaveAttribute("data-selected", String(pick.id));
  const selectedRegion = page.getByRole("region", { name: "Selected query" });
  await expect(selectedRegion).toContainText(`(${pick.x.toFixed(2)}, ${pick.y.toFixed(2)}) px`);
  await displayed(canvas);
  await shot(page.locator(".stage"), "selected-bbox.png");
  await page.keyboard.press("Escape");
  await expect(overlay).toHaveAttribute("data-selected", "");

  // ---- the markers are on the canvas at the API positions, by pixels ---------------------
  await expect(overlay).toHaveAttribute("data-markers", String(sampled.length));
  await page.getByRole("checkbox", { name: /Masks/ }).uncheck();
  await expect(overlay).toHaveAttribute("data-mask-frame", "");
  let checked = 0;
  for (const q of sampled) {
    // Markers closer than 20 CSS px may overlap; the top one would answer for both.
    const near = sampled.some((o) => o !== q && Math.hypot((o.x - q.x) * t.cssScaleX, (o.y - q.y) * t.cssScaleY) < 20);
    if (near) continue;
    await expectPixel(overlay, t, q, KIND_COLOURS[q.kind], 255, 0, `${q.kind} marker of query ${String(q.id)}`);
    checked += 1;
  }
  expect(checked).toBeGreaterThanOrEqual(4);

  // The mask overlay: inside an object (a gradient point is ≥ 10 px from its mask's boundary)
  // the overlay is the object's colour at the fill alpha.
  await page.getByRole("checkbox", { name: /Masks/ }).check();
  await page.getByRole("checkbox", { name: "Queries", exact: true }).uncheck();
  await expect(overlay).toHaveAttribute("data-mask-frame", "0");
  await expect(overlay).toHaveAttribute("data-markers", "0");
  const g = sampled.find((q) => q.kind === "gradient" && q.object_id !== null);
  const obj = objects.find((o) => o.id === g?.object_id);
  if (!g || !obj) throw new Error("no gradient query on an object");
  const rgb = [1, 3, 5].map((i) => parseInt(obj.color.slice(i, i + 2), 16));
  await expectPixel(overlay, t, g, rgb, MASK_FILL_ALPHA, 4, `mask of ${obj.name}`);
  await page.getByRole("checkbox", { name: "Queries", exact: true }).check();
  await page.getByRole("checkbox", { name: /Masks/ }).uncheck();

  // ---- add a manual query by clicking in "Add query" mode ------------------------------
  // Somewhere with no sampled marker within 30 CSS px.
  const free = [
    { x: 80.3, y: 300.6 },
    { x: 560.2, y: 320.4 },
    { x: 320.7, y: 330.1 },
    { x: 40.4, y: 40.9 },
  ].find((p) => sampled.every((q) => Math.hypot((q.x - p.x) * t.cssScaleX, (q.y - p.y) * t.cssScaleY) > 30));
  if (!free) throw new Error("no free spot for a new query");
  const addButton = page.getByRole("button", { name: "Add query" });
  await addButton.click();
  await expect(addButton).toHaveAttribute("aria-pressed", "true");
  t = await displayed(canvas);
  const click = mouseAt(t, free);
  const added = page.waitForResponse((r) => r.url().endsWith(`/api/videos/${String(video.id)}/queries`) && r.request().method() === "POST");
  await page.mouse.click(click.x, click.y);
  const created = (await (await added).json()) as Query;
  await expect(addButton).toHaveAttribute("aria-pressed", "false");
  const atClick = toVideo(t, click);
  expect(created.kind).toBe("manual");
  expect(Math.abs(created.x - atClick.x)).toBeLessThan(1e-6);
  expect(Math.abs(created.y - atClick.y)).toBeLessThan(1e-6);
  await expect(selectedRegion).toContainText(`Query #${String(created.id)}`);
  await expectPixel(overlay, t, created, KIND_COLOURS.manual, 255, 0, "the new manual marker");

  // ---- drag it; the server gets exactly the video-pixel position of the drop ----------------
  t = await displayed(canvas);
  const drop = mouseAt(t, { x: free.x + 37.3, y: free.y - 51.8 });
  const moved = page.waitForResponse((r) => r.url().endsWith(`/api/queries/${String(created.id)}`) && r.request().method() === "PATCH");
  await drag(page, click, drop);
  expect((await moved).status()).toBe(200);
  // The marker follows the pointer by the same displacement: lands at created + (drop − click).
  const start = toVideo(t, click);
  const end = toVideo(t, drop);
  const expected = { x: created.x + (end.x - start.x), y: created.y + (end.y - start.y) };
  const afterMove = (await listQueries(page, video.id)).find((q) => q.id === created.id);
  if (!afterMove) throw new Error("the moved query is gone");
  const error = Math.max(Math.abs(afterMove.x - expected.x), Math.abs(afterMove.y - expected.y));
  const figures = `scale ${String(t.cssScaleX)} CSS px/px at dpr ${String(t.dpr)}; dropped at (${String(afterMove.x)}, ${String(afterMove.y)}), expected (${String(expected.x)}, ${String(expected.y)}), error ${String(error)} px`;
  test.info().annotations.push({ type: "position", description: figures });
  console.log(`position check: ${figures}`);
  expect(error).toBeLessThan(1e-6);
  expect(afterMove.origin).toBe("manual");
  await expectPixel(overlay, t, afterMove, KIND_COLOURS.manual, 255, 0, "the moved marker");
  await shot(page, "moved.png");

  // ---- re-type it, then delete it with the Delete key --------------------------------
  const retyped = page.waitForResponse((r) => r.url().endsWith(`/api/queries/${String(created.id)}`) && r.request().method() === "PATCH");
  await page.getByRole("combobox", { name: "Kind" }).selectOption("gradient");
  expect((await retyped).status()).toBe(200);
  expect((await listQueries(page, video.id)).find((q) => q.id === created.id)?.kind).toBe("gradient");
  await expectPixel(overlay, t, afterMove, KIND_COLOURS.gradient, 255, 0, "the re-typed marker");

  await expect(onFrame.getByRole("heading")).toHaveText(`On this frame (${String(sampled.length + 1)})`);
  const removed = page.waitForResponse((r) => r.url().endsWith(`/api/queries/${String(created.id)}`) && r.request().method() === "DELETE");
  t = await displayed(canvas);
  const onMarker = mouseAt(t, afterMove);
  await page.mouse.click(onMarker.x, onMarker.y); // back on the frame: the select gives up the focus
  await page.keyboard.press("Delete");
  expect((await removed).status()).toBe(204);
  expect((await listQueries(page, video.id)).some((q) => q.id === created.id)).toBe(false);
  await expect(onFrame.getByRole("heading")).toHaveText(`On this frame (${String(sampled.length)})`);
  await expect(overlay).toHaveAttribute("data-markers", String(sampled.length));
});

test("a labelled query is locked in the UI: no drag, no delete, no re-type; a late refusal does not linger", async ({ page, request }) => {
  const api = await adminApi(request);
  const me = (await (await request.get("/api/auth/me")).json()) as { csrf_token: string };
  const headers = { "X-CSRF-Token": me.csrf_token };
  const dataset = await api.createDataset(uniqueName("labelled-queries"));
  const up = await request.post(`/api/datasets/${String(dataset.id)}/videos`, {
    headers,
    multipart: { file: { name: "clip.avi", mimeType: "video/x-msvideo", buffer: makeAvi(6, 320, 180) } },
  });
  expect(up.status(), await up.text()).toBe(201);
  const video = ((await up.json()) as { video: { id: number; num_frames: number } }).video;
  const add = await request.post(`/api/videos/${String(video.id)}/queries`, { headers, data: { frame: 0, x: 150.5, y: 90.5 } });
  expect(add.status()).toBe(201);
  const query = (await add.json()) as Query;
  const writes: string[] = [];
  page.on("request", (r) => {
    if (r.url().includes(`/api/queries/${String(query.id)}`) && r.method() !== "GET") writes.push(r.method());
  });

  // ---- labelled after the page loaded: the server's refusal shows, and the page learns the lock
  await page.goto(`/videos/${String(video.id)}`);
  await expect(frameCanvas(page)).toHaveAttribute("data-frame", "0");
  const overlay = page.getByRole("img", { name: "Query overlay" });
  await expect(overlay).toHaveAttribute("data-markers", "1");
  // A campaign gives the query's track a task: from then on it counts as labelled.
  const campaign = await request.post("/api/campaigns", { headers, data: { name: uniqueName("labelled"), video_ids: [video.id] } });
  expect(campaign.status(), await campaign.text()).toBe(201);
  await page.getByRole("region", { name: "Queries on this frame" }).getByRole("button", { name: /Manual #/ }).click();
  const selected = page.getByRole("region", { name: "Selected query" });
  let t = await displayed(frameCanvas(page));
  let from = mouseAt(t, query);
  const refused = page.waitForResponse((r) => r.url().endsWith(`/api/queries/${String(query.id)}`) && r.request().method() === "PATCH");
  await drag(page, from, { x: from.x + 60, y: from.y + 40 });
  expect((await refused).status()).toBe(409);
  await expect(selected.getByRole("alert")).toHaveText(
    `Not moved: query ${String(query.id)} already has labels; moving it would change what was labelled`,
  );
  await expect(selected).toContainText("labelled · locked");
  // Another frame and back: the refusal does not follow the admin around.
  await page.keyboard.press("d");
  await expect(frameCanvas(page)).toHaveAttribute("data-frame", "1");
  await page.keyboard.press("a");
  await expect(frameCanvas(page)).toHaveAttribute("data-frame", "0");
  await expect(page.getByRole("alert")).toHaveCount(0);
  writes.length = 0;

  // ---- loaded as labelled: nothing to drag, delete or re-type, and the page says why -------
  await page.reload();
  await expect(overlay).toHaveAttribute("data-markers", "1");
  await page.getByRole("region", { name: "Queries on this frame" }).getByRole("button", { name: /Manual #/ }).click();
  await expect(selected).toContainText("labelled · locked");
  await expect(selected.getByRole("note")).toHaveText(/Locked: this query already has a task or labels/);
  await expect(page.getByRole("button", { name: "Delete", exact: true })).toBeDisabled();
  await expect(selected.getByLabel("Kind")).toBeDisabled();
  t = await displayed(frameCanvas(page));
  from = mouseAt(t, query);
  await drag(page, from, { x: from.x + 60, y: from.y + 40 });
  // The marker never left its place, not even while dragged.
  await expectPixel(overlay, t, query, KIND_COLOURS.manual, 255, 0, "the locked marker");
  await page.mouse.click(from.x, from.y);
  await page.keyboard.press("Delete");
  await page.waitForTimeout(300);
  expect(writes).toEqual([]);
  await expect(page.getByRole("alert")).toHaveCount(0);
  await uxShot(page, "query-locked.png");
  const after = await listQueries(page, video.id);
  expect(after.map((q) => [q.x, q.y])).toEqual([[query.x, query.y]]);
});
