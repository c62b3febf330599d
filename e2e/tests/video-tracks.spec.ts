import { expect, request as playwrightRequest, test, type Locator, type Page } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { createPhase1Fixture, type Phase1Fixture } from "../helpers/phase1";
import { csrf } from "../helpers/refine";
import { uxShot } from "../helpers/shots";

/**
 * Issue 10 item 2: the admin's video page draws every track that has a revision, with the same
 * drawing code as the refiner's player and the review page: the point at the current frame
 * (filled when visible, a dashed ring when hidden), a trail, one colour per track, a toggle, and
 * where two workers disagreed, a disc as wide as the spread of their clicks. The page also zooms
 * (wheel), pans (drag) and shows the loupe while a query is being placed.
 */

const FRAME = "canvas.frame-canvas";
const OVERLAY = "canvas.annotation-canvas";
const COLOUR_0 = [0x00, 0xe0, 0xff]; // trackColour(0)

/** Frame both workers answer Hidden (besides the clip's own occlusions). */
const HIDDEN_AT = 9;

/** Two crowd workers answer every frame: the truth ± `dx` px in x, Hidden where occluded. */
async function twoWorkersAnswer(baseURL: string, fx: Phase1Fixture, dx: number): Promise<void> {
  for (const sign of [1, -1]) {
    const worker = await playwrightRequest.newContext({ baseURL });
    try {
      const token = new URL(fx.campaign.link).pathname.split("/").pop() ?? "";
      const enter = await worker.post(`/api/phase1/enter/${token}`, { data: { params: { workerId: uniqueName("tracks-worker") } } });
      expect(enter.status(), await enter.text()).toBe(200);
      const headers = { "X-CSRF-Token": ((await enter.json()) as { csrf_token: string }).csrf_token };
      const next = await worker.post(`/api/phase1/campaigns/${String(fx.campaign.id)}/next`, { headers });
      expect(next.status(), await next.text()).toBe(200);
      const a = (await next.json()) as { id: number; frames: number[] };
      const { points, occluded } = fx.clip.track;
      const answers = a.frames.map((frame) => {
        const hidden = occluded[frame] === true || frame === HIDDEN_AT;
        return {
          idempotency_key: `tracks-${String(a.id)}-${String(frame)}-${String(sign)}`,
          frame,
          visible: !hidden,
          x: hidden ? null : (points[frame]?.[0] ?? 0) + sign * dx,
          y: hidden ? null : (points[frame]?.[1] ?? 0),
        };
      });
      const saved = await worker.post(`/api/phase1/assignments/${String(a.id)}/answers`, { headers, data: { answers } });
      expect(saved.status(), await saved.text()).toBe(200);
      const submit = await worker.post(`/api/phase1/assignments/${String(a.id)}/submit`, { headers });
      expect(submit.status(), await submit.text()).toBe(200);
    } finally {
      await worker.dispose();
    }
  }
}

interface Shown {
  scale: number;
  offsetX: number;
  offsetY: number;
  rect: { left: number; top: number; width: number; height: number };
  store: { width: number; height: number };
}

async function shownTransform(canvas: Locator): Promise<Shown> {
  return canvas.evaluate((el) => {
    const c = el as HTMLCanvasElement;
    const r = c.getBoundingClientRect();
    return {
      scale: Number(c.dataset.scale),
      offsetX: Number(c.dataset.offsetX),
      offsetY: Number(c.dataset.offsetY),
      rect: { left: r.left, top: r.top, width: r.width, height: r.height },
      store: { width: c.width, height: c.height },
    };
  });
}

/** Overlay pixels (RGBA) at video point p plus offsets in backing-store px. */
async function overlayPixels(page: Page, t: Shown, p: { x: number; y: number }, offsets: [number, number][]): Promise<number[][]> {
  const at = { x: p.x * t.scale + t.offsetX, y: p.y * t.scale + t.offsetY };
  return page.locator(OVERLAY).evaluate(
    (el, { at, offsets }) => {
      const ctx = (el as HTMLCanvasElement).getContext("2d");
      if (!ctx) throw new Error("no 2d context");
      return offsets.map(([dx, dy]) => Array.from(ctx.getImageData(Math.floor(at.x + dx), Math.floor(at.y + dy), 1, 1).data));
    },
    { at, offsets },
  );
}

const ring = (r: number, n = 48): [number, number][] =>
  Array.from({ length: n }, (_, k) => [r * Math.cos((2 * Math.PI * k) / n), r * Math.sin((2 * Math.PI * k) / n)]);

const near = (got: number[] | undefined, rgb: number[], tol: number) => !!got && rgb.every((v, i) => Math.abs((got[i] ?? -999) - v) <= tol) && (got[3] ?? 0) > 240;

test("admin video page: consensus track drawn (point, hidden ring, trail, spread), colours and a toggle; zoom, pan and loupe", async ({ page, request, baseURL }) => {
  test.setTimeout(90_000);
  const headers = await csrf(request);
  const fx = await createPhase1Fixture(request, headers, uniqueName("video-tracks"), {
    numFrames: 12,
    width: 320,
    height: 240,
    queryFrame: 0,
    segmentLength: -1,
  });
  const c = await request.post("/api/campaigns", {
    headers,
    data: { name: uniqueName("video-tracks"), video_ids: [fx.videoId], segment_length: 0, redundancy: 2, lease_seconds: 900, gold_share: 0 },
  });
  expect(c.status(), await c.text()).toBe(201);
  fx.campaign = (await c.json()) as Phase1Fixture["campaign"];
  const dx = 8;
  await twoWorkersAnswer(baseURL ?? "", fx, dx);

  // What the server holds: the consensus (the midpoint of the two clicks) and its spread (dx).
  const review = (await (await request.get(`/api/videos/${String(fx.videoId)}/review`)).json()) as {
    tracks: { track_id: number; points: [number, number, boolean][] | null; phase1_spread: (number | null)[] | null; phase1_answers: number[] | null }[];
  };
  const track = review.tracks.find((t) => t.track_id === fx.trackId);
  expect(track?.points, "the track has its phase-1 consensus").toBeTruthy();
  const points = track?.points ?? [];
  const visibleAt = points.findIndex((p, t) => t > 0 && p[2]);
  const hiddenAt = points.findIndex((p) => !p[2]);
  expect(visibleAt).toBeGreaterThan(0);
  expect(hiddenAt, "a frame both workers answered Hidden").toBeGreaterThan(0);
  expect(track?.phase1_spread?.[visibleAt]).toBeCloseTo(dx, 3);

  await page.setViewportSize({ width: 1280, height: 800 });
  await page.goto(`/videos/${String(fx.videoId)}?t=${String(visibleAt)}`);
  const overlay = page.locator(OVERLAY);
  await expect(overlay).toHaveAttribute("data-frame", String(visibleAt), { timeout: 20_000 });
  await expect(overlay).toHaveAttribute("data-tracks", "1", { timeout: 20_000 });
  await uxShot(page, "video-tracks-with-masks-1280x800.png");
  // The masks share the overlay: off, so that every painted pixel below is the track's.
  await page.getByRole("checkbox", { name: "Masks" }).uncheck();
  await expect(overlay).toHaveAttribute("data-mask-frame", "");
  await expect(page.getByRole("group", { name: "Tracks drawn on the frame" })).toContainText(`Track ${String(fx.trackId)}`);
  await expect(page.getByRole("group", { name: "Tracks drawn on the frame" })).toContainText("phase-1 consensus");

  // Visible frame: a dot of the track's colour on the consensus point, the spread disc around it
  // (translucent, as wide as the spread) and nothing beyond it.
  let t = await shownTransform(page.locator(FRAME));
  const dpr = t.store.width / t.rect.width;
  const p = { x: points[visibleAt]?.[0] ?? 0, y: points[visibleAt]?.[1] ?? 0 };
  const rSpread = dx * t.scale;
  await expect.poll(async () => near((await overlayPixels(page, t, p, [[0, 0]]))[0], COLOUR_0, 8)).toBe(true);
  const disc = await overlayPixels(page, t, p, ring(rSpread * 0.75));
  const inDisc = disc.filter((px) => (px[3] ?? 0) >= 25).length;
  const outside = await overlayPixels(page, t, p, ring(rSpread * 1.6));
  const beyond = outside.filter((px) => (px[3] ?? 0) > 0).length;
  console.log(`spread ${String(dx)} px = ${rSpread.toFixed(1)} store px: ${String(inDisc)}/48 disc samples painted, ${String(beyond)}/48 beyond it`);
  expect(inDisc).toBeGreaterThanOrEqual(36); // the trail may cross a few samples, the disc covers the rest
  expect(beyond).toBeLessThanOrEqual(12); // only where the trail passes
  await uxShot(page, "video-tracks-visible-1280x800.png");

  // Hidden frame: a dashed ring of the colour around the (carried) position (its centre holds
  // the previous frame's trail dot: the position is carried from there).
  await page.goto(`/videos/${String(fx.videoId)}?t=${String(hiddenAt)}`);
  await expect(overlay).toHaveAttribute("data-frame", String(hiddenAt), { timeout: 20_000 });
  await page.getByRole("checkbox", { name: "Masks" }).uncheck();
  t = await shownTransform(page.locator(FRAME));
  const h = { x: points[hiddenAt]?.[0] ?? 0, y: points[hiddenAt]?.[1] ?? 0 };
  await expect
    .poll(async () => (await overlayPixels(page, t, h, ring(6 * dpr))).filter((px) => near(px, COLOUR_0, 40)).length)
    .toBeGreaterThanOrEqual(8);

  // The toggle (and T) hides every track; the pixels go with it.
  await page.goto(`/videos/${String(fx.videoId)}?t=${String(visibleAt)}`);
  await expect(overlay).toHaveAttribute("data-tracks", "1", { timeout: 20_000 });
  await page.getByRole("checkbox", { name: "Masks" }).uncheck();
  await page.getByRole("checkbox", { name: /^Tracks/ }).uncheck();
  await expect(overlay).toHaveAttribute("data-tracks", "0");
  t = await shownTransform(page.locator(FRAME));
  expect((await overlayPixels(page, t, p, [[0, 0]]))[0]?.[3]).toBe(0);
  await page.keyboard.press("t");
  await expect(overlay).toHaveAttribute("data-tracks", "1", { timeout: 20_000 });

  // Zoom at the pointer with the wheel, over the dot: the dot stays under the pointer, bigger.
  const before = await shownTransform(page.locator(FRAME));
  const toClient = (s: Shown, v: { x: number; y: number }) => ({
    x: s.rect.left + ((v.x * s.scale + s.offsetX) * s.rect.width) / s.store.width,
    y: s.rect.top + ((v.y * s.scale + s.offsetY) * s.rect.height) / s.store.height,
  });
  const dot = toClient(before, p);
  await page.mouse.move(dot.x, dot.y);
  await page.mouse.wheel(0, -400);
  await expect.poll(async () => Number(await page.locator(FRAME).getAttribute("data-zoom"))).toBeGreaterThan(1.5);
  t = await shownTransform(page.locator(FRAME));
  expect(t.scale).toBeGreaterThan(before.scale * 1.5);
  const still = toClient(t, p);
  // (It stays under the pointer unless the zoomed frame's edge is clamped to the canvas.)
  const onCanvas = (s: Shown, c: { x: number; y: number }) =>
    c.x > s.rect.left + 4 && c.x < s.rect.left + s.rect.width - 4 && c.y > s.rect.top + 4 && c.y < s.rect.top + s.rect.height - 4;
  expect(onCanvas(t, still)).toBe(true);
  await expect.poll(async () => near((await overlayPixels(page, t, p, [[0, 0]]))[0], COLOUR_0, 8)).toBe(true);
  // A drag on the frame pans: the offset moves with the drag, the dot follows the image.
  const centre = { x: t.rect.left + t.rect.width / 2, y: t.rect.top + t.rect.height / 2 };
  await page.mouse.move(centre.x, centre.y);
  await page.mouse.down();
  await page.mouse.move(centre.x - 15, centre.y - 10, { steps: 4 });
  await page.mouse.move(centre.x - 30, centre.y - 20, { steps: 4 });
  await page.mouse.up();
  const panned = await shownTransform(page.locator(FRAME));
  const moved = { x: panned.offsetX - t.offsetX, y: panned.offsetY - t.offsetY };
  console.log(`zoom ${(t.scale / before.scale).toFixed(2)}× at the pointer (point moved ${Math.hypot(still.x - dot.x, still.y - dot.y).toFixed(2)} px); a drag of (-30, -20) CSS px moved the frame by (${moved.x.toFixed(1)}, ${moved.y.toFixed(1)}) store px at dpr ${String(dpr)}`);
  expect(moved.x).toBeLessThan(-5);
  expect(moved.y).toBeLessThan(-5);
  const after = toClient(panned, p);
  if (onCanvas(panned, after)) {
    await expect.poll(async () => near((await overlayPixels(page, panned, p, [[0, 0]]))[0], COLOUR_0, 8)).toBe(true);
  }
  await uxShot(page, "video-tracks-zoomed-1280x800.png");

  // The loupe: shown while placing a query (Q), under the pointer.
  await page.keyboard.press("q");
  await expect(overlay).toHaveAttribute("data-mode", "add-query");
  await page.mouse.move(centre.x + 10, centre.y + 10);
  await page.mouse.move(centre.x + 12, centre.y + 12);
  await expect(overlay).toHaveAttribute("data-loupe", "shown");
  await uxShot(page, "video-tracks-loupe-1280x800.png");
  await page.keyboard.press("Escape");

  // Other laptop and desktop sizes, for a person to look at.
  for (const size of [
    { width: 1024, height: 640 },
    { width: 1920, height: 1080 },
  ]) {
    await page.setViewportSize(size);
    await page.goto(`/videos/${String(fx.videoId)}?t=${String(visibleAt)}`);
    await expect(overlay).toHaveAttribute("data-tracks", "1", { timeout: 20_000 });
    await uxShot(page, `video-tracks-visible-${String(size.width)}x${String(size.height)}.png`);
  }
});
