import { readFileSync } from "node:fs";
import { expect, test, type Page } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { bringIntoView, clickVideoPoint, createPhase1Fixture, shown, videoToClient, type Click } from "../helpers/phase1";

/**
 * Phase-1 acceptance: a crowd worker arrives from an MTurk link, labels a whole segment by
 * clicking (at several zoom levels, on a display that is not 1:1) and pressing Hidden, loses the
 * network halfway, reloads while offline, comes back and submits. The server must hold exactly
 * the clicks made, once each, and the consensus revision must equal them.
 */

const MTURK = "https://workersandbox.mturk.com";
const NUM_FRAMES = 13;
const QUERY_FRAME = 4;

async function wheelZoom(page: Page, at: { x: number; y: number }, notches: number) {
  await bringIntoView(page, at);
  const t = await shown(page, "current");
  const c = videoToClient(t, at);
  await page.mouse.move(c.x, c.y);
  for (let i = 0; i < notches; i++) await page.mouse.wheel(0, -200);
  await expect.poll(async () => (await shown(page, "current")).zoom).toBeGreaterThan(t.zoom);
}

test("a crowd worker labels a segment from an MTurk link, survives going offline and a reload, and the server holds exactly the clicks", async ({
  browser,
  request,
  baseURL,
}) => {
  test.setTimeout(120_000);
  const me = await request.get("/api/auth/me");
  const headers = { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
  const name = uniqueName("e2e-phase1");
  const fx = await createPhase1Fixture(request, headers, name, {
    numFrames: NUM_FRAMES,
    width: 640,
    height: 360,
    queryFrame: QUERY_FRAME,
    segmentLength: 12,
  });
  expect(fx.campaign.tasks, "one segment covers the whole track").toBe(1);
  const truth = fx.clip.track;

  // The worker: a display at 1.5 device px per CSS px, so nothing is drawn 1:1.
  const context = await browser.newContext({ baseURL, viewport: { width: 1280, height: 900 }, deviceScaleFactor: 1.5 });
  const page = await context.newPage();
  const turkPosts: string[] = [];
  await page.route(`${MTURK}/mturk/externalSubmit`, async (route) => {
    turkPosts.push(route.request().postData() ?? "");
    await route.fulfill({ status: 200, contentType: "text/html", body: "<!doctype html><h1>HIT submitted</h1>" });
  });

  const link = new URL(fx.campaign.link);
  const mturk = new URLSearchParams({ workerId: "E2EWORKER1", assignmentId: "E2EASSIGN1", hitId: "E2EHIT1", turkSubmitTo: MTURK });
  await page.goto(`${link.pathname}?${mturk.toString()}`);
  await expect(page).toHaveURL(new RegExp(`/work/${fx.campaign.id}\\?`));
  await expect(page.getByRole("heading", { name: "How to do this task" })).toBeVisible();

  // Frames come from the query frame forward, then backward; the query frame is the reference.
  const order = [...Array.from({ length: NUM_FRAMES - QUERY_FRAME - 1 }, (_, i) => QUERY_FRAME + 1 + i), 3, 2, 1, 0];
  const current = page.locator("canvas.pair-current-canvas");
  const reference = page.locator("canvas.pair-reference-canvas");
  await expect(reference).toHaveAttribute("data-frame", String(QUERY_FRAME));
  const status = page.getByRole("status", { name: "Save status" });
  await expect(status).toHaveText("Saved");

  const hiddenAt = new Set([3, 9]);
  const clicks = new Map<number, Click>();
  const hidden = new Set<number>();
  let answersMade = 0;

  const labelPosition = async (i: number) => {
    const frame = order[i] ?? -1;
    await expect(current).toHaveAttribute("data-frame", String(frame));
    await expect(page.getByText(`Frame ${i + 1} of ${order.length}`, { exact: true })).toBeVisible();
    const [x, y] = truth.points[frame] ?? [0, 0];
    if (hiddenAt.has(i) || truth.occluded[frame]) {
      // The big button once, the H key once.
      if (i % 2 === 1) await page.getByRole("button", { name: /^Hidden/ }).click();
      else await page.keyboard.press("h");
      hidden.add(frame);
      answersMade += 1;
      return;
    }
    if (i === 2) await wheelZoom(page, { x, y }, 3); // ≈ 3× the fit scale
    if (i === 5) await wheelZoom(page, { x, y }, 2); // ≈ 6×
    if (i === 7) await page.keyboard.press("0"); // back to the whole frame
    if (i === 10) {
      await page.keyboard.press("+");
      await page.keyboard.press("+");
    }
    if (i === 1) {
      // A first click a little off, then a second click moves the point.
      await clickVideoPoint(page, { x: x + 12, y: y - 9 });
      answersMade += 1;
      await expect(page.getByText("Point placed — click again to move it")).toBeVisible();
    }
    clicks.set(frame, await clickVideoPoint(page, { x, y }));
    answersMade += 1;
    await page.keyboard.press("Enter");
  };

  for (let i = 0; i < 4; i++) await labelPosition(i);

  // The page keeps the segment's frames (and the reference) for offline use.
  await expect
    .poll(() =>
      page.evaluate(async (videoId) => {
        const keys = await (await caches.open("tracklabel-phase1-frames-v1")).keys();
        return keys.filter((r) => new URL(r.url).pathname.startsWith(`/api/videos/${videoId}/frames/`)).length;
      }, fx.videoId),
    )
    .toBe(NUM_FRAMES);

  // The network goes away (once what was answered so far is saved, so the count below is
  // exactly the answers given offline): labelling goes on, the answers wait in the outbox.
  await expect(status).toHaveText("Saved");
  await context.setOffline(true);
  for (let i = 4; i < 7; i++) await labelPosition(i);
  await expect(status).toHaveText(/^Offline — 3 pending$/);

  // A reload while still offline: the page comes back from its offline shell, with the
  // pending answers, at the first unanswered frame.
  await page.reload();
  await expect(current).toHaveAttribute("data-frame", String(order[7]));
  await expect(page.getByText(`Frame 8 of ${order.length}`, { exact: true })).toBeVisible();
  await expect(status).toHaveText(/^Offline — 3 pending$/);

  // Back online: the outbox drains by itself.
  await context.setOffline(false);
  await expect(status).toHaveText("Saved", { timeout: 15_000 });
  for (let i = 7; i < order.length; i++) await labelPosition(i);

  await expect(page.getByText(`${order.length} of ${order.length} frames answered`, { exact: true })).toBeVisible();
  await expect(status).toHaveText("Saved");
  const workUrl = page.url();
  await page.getByRole("button", { name: "Submit" }).click();
  const code = page.locator("output.completion-code");
  await expect(code).toHaveText(fx.campaign.completion_code);
  await expect(page.getByRole("heading", { name: "Thank you — this part is done" })).toBeVisible();
  // The MTurk form is posted to turkSubmitTo with the assignment id and the code.
  await expect.poll(() => turkPosts.length, { timeout: 10_000 }).toBe(1);
  const posted = new URLSearchParams(turkPosts[0]);
  expect(posted.get("assignmentId")).toBe("E2EASSIGN1");
  expect(posted.get("completion_code")).toBe(fx.campaign.completion_code);
  // Coming back to the task page shows the code again (read-only), without posting twice.
  await page.goto(workUrl);
  await expect(code).toHaveText(fx.campaign.completion_code);
  await expect(page.getByRole("button", { name: "Submit to Mechanical Turk" })).toBeVisible();
  await page.waitForTimeout(3_500);
  expect(turkPosts).toHaveLength(1);
  await context.close();

  // The server holds every answer once (retries were idempotent), the newest per frame = the clicks.
  const rows = (await (await request.get(`/api/campaigns/${fx.campaign.id}/answers?track_id=${fx.trackId}`)).json()) as {
    frame: number;
    visible: boolean;
    x: number | null;
    y: number | null;
  }[];
  expect(rows).toHaveLength(answersMade);
  const latest = new Map(rows.map((r) => [r.frame, r]));
  expect([...latest.keys()].sort((a, b) => a - b)).toEqual([...order].sort((a, b) => a - b));
  const errors: number[] = [];
  for (const [frame, click] of clicks) {
    const a = latest.get(frame);
    expect(a?.visible, `frame ${frame} visible`).toBe(true);
    // The stored answer is the video point under the mouse (sub-pixel, not snapped).
    const err = Math.hypot((a?.x ?? NaN) - click.under.x, (a?.y ?? NaN) - click.under.y);
    errors.push(err);
    expect(err, `frame ${frame} at zoom ${click.zoom}`).toBeLessThanOrEqual(0.5);
  }
  for (const frame of hidden) expect(latest.get(frame)).toMatchObject({ visible: false, x: null, y: null });
  const zooms = new Set([...clicks.values()].map((c) => c.zoom.toFixed(2)));
  expect(zooms.size, "clicks at several zoom levels").toBeGreaterThanOrEqual(3);
  expect([...clicks.values()].every((c) => Math.abs(c.scale - 1) > 0.05), "no click at a 1:1 display scale").toBe(true);
  console.log(
    `phase1 e2e: ${clicks.size} clicks at zooms ${[...zooms].join(", ")}; max |stored − mouse| = ${Math.max(...errors).toFixed(3)} video px`,
  );

  // The consensus (k = 1) is the worker's answers; the query frame is the query point.
  const revisions = (await (await request.get(`/api/tracks/${fx.trackId}/revisions`)).json()) as {
    phase: number;
    points: [number, number, boolean][];
    meta: { source?: string };
  }[];
  const rev = revisions.find((r) => r.phase === 1);
  expect(rev, "the phase-1 consensus revision exists").toBeDefined();
  expect(rev?.meta.source).toBe("phase1-consensus");
  expect(rev?.points).toHaveLength(NUM_FRAMES);
  const q = rev?.points[QUERY_FRAME];
  expect(q?.[2]).toBe(true);
  expect(q?.[0]).toBeCloseTo(truth.query.x, 3);
  expect(q?.[1]).toBeCloseTo(truth.query.y, 3);
  for (const frame of order) {
    const p = rev?.points[frame];
    const a = latest.get(frame);
    expect(p?.[2], `frame ${frame} visibility`).toBe(a?.visible);
    // Revisions hold float32 (like the exported .npy): equal to the answer to float32 precision.
    if (a?.visible) {
      expect(p?.[0]).toBeCloseTo(a.x ?? NaN, 3);
      expect(p?.[1]).toBeCloseTo(a.y ?? NaN, 3);
    }
  }
});

test("an admin starts a campaign from the campaigns page, pauses and resumes it, and a personal link opens the task", async ({
  page,
  browser,
  baseURL,
  request,
}) => {
  test.setTimeout(60_000);
  const me = await request.get("/api/auth/me");
  const headers = { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
  const name = uniqueName("e2e-campaign-ui");
  const fx = await createPhase1Fixture(request, headers, name, { numFrames: 13, width: 640, height: 360, queryFrame: 0, segmentLength: -1 });

  await page.goto("/");
  await page.getByRole("navigation", { name: "Main" }).getByRole("link", { name: "Campaigns" }).click();
  await expect(page.getByRole("heading", { name: "Campaigns", level: 1 })).toBeVisible();
  const form = page.getByRole("form", { name: "New campaign" });
  await form.getByLabel("Name").fill(name);
  await form.getByRole("group", { name: fx.datasetName }).getByRole("checkbox", { name: /^clip/ }).check();
  await form.getByLabel("Frames per segment").fill("6");
  const rules = form.getByRole("group", { name: "Crowd rules" });
  await rules.getByLabel("Minimum seconds per frame").fill("1.5");
  await rules.getByLabel("First answer within (minutes)").fill("2");
  await rules.getByRole("checkbox", { name: /Require the platform's assignment/ }).check();
  await form.getByRole("button", { name: "Create campaign (1 video)" }).click();
  await expect(page).toHaveURL(/\/campaigns\/\d+$/);
  const campaignId = Number(new URL(page.url()).pathname.split("/").pop());
  await expect(page.getByRole("heading", { name })).toBeVisible();
  await expect(page.getByRole("status").filter({ hasText: "Campaign created" })).toHaveText(/2 segments over 1 track/);
  await expect(page.getByText(/first answer within 2 min · gold 0% · at least 1\.5 s per frame · platform ids required/)).toBeVisible();
  const campaignLink = await page.getByLabel("Campaign link").inputValue();
  expect(campaignLink).toMatch(/\/c\/[^/]+$/);

  // Paused: a worker is told so; resumed: the worker gets the first segment.
  await page.getByRole("button", { name: "Pause campaign" }).click();
  await expect(page.getByRole("button", { name: "Resume campaign" })).toBeVisible();
  const worker = await browser.newContext({ baseURL });
  const w = await worker.newPage();
  const prolific = `PROLIFIC_PID=e2e-${Date.now().toString(36)}&SESSION_ID=${uniqueName("session")}&STUDY_ID=e2e-study`;
  await w.goto(`${new URL(campaignLink).pathname}?${prolific}`);
  await expect(w.getByRole("heading", { name: "This campaign is paused" })).toBeVisible();
  await page.getByRole("button", { name: "Resume campaign" }).click();
  await expect(page.getByRole("button", { name: "Pause campaign" })).toBeVisible();
  await w.getByRole("button", { name: "Try again" }).click();
  await expect(w.getByText("Frame 1 of 6", { exact: true })).toBeVisible();
  await expect(w.locator("canvas.pair-current-canvas")).toHaveAttribute("data-frame", "1");
  await worker.close();

  // A personal link goes straight to this campaign's task page (the second segment).
  await page.getByLabel("Personal link for").fill("Grace");
  await page.getByRole("button", { name: "Create personal link" }).click();
  const personal = await page.getByLabel("Link for Grace").inputValue();
  expect(personal).toContain(`?campaign=`);
  const grace = await browser.newContext({ baseURL });
  const g = await grace.newPage();
  await g.goto(new URL(personal).pathname + new URL(personal).search);
  await expect(g).toHaveURL(new RegExp(`/work/${campaignId}$`));
  await expect(g.getByText("section 2 of 2", { exact: false })).toBeVisible();
  await expect(g.locator("canvas.pair-current-canvas")).toHaveAttribute("data-frame", "7");
  await grace.close();

  // The progress shows both workers' leases, and the payment sheet downloads.
  await page.reload();
  await expect(page.getByRole("row", { name: /Grace/ })).toBeVisible();
  await expect(page.getByRole("row", { name: /clip/ }).getByRole("cell").last(), "active leases").toHaveText("2");
  // The payment sheet: one row per entry, the platform's ids under their own column names.
  const [download] = await Promise.all([page.waitForEvent("download"), page.getByRole("link", { name: /payment sheet/ }).click()]);
  expect(download.suggestedFilename()).toBe(`campaign-${campaignId}-payments.csv`);
  const lines = readFileSync(await download.path(), "utf8").trim().split(/\r?\n/);
  expect(lines[0]).toMatch(/^AssignmentId,HITId,WorkerId,PROLIFIC_PID,SESSION_ID,STUDY_ID,platform,/);
  expect(lines[0]).toMatch(/,flags,Approve,Reject$/);
  expect(lines.slice(1).map((l) => l.split(",")[6]).sort()).toEqual(["link", "prolific"]);
  const [turk] = await Promise.all([page.waitForEvent("download"), page.getByRole("link", { name: "MTurk approval file" }).click()]);
  expect(turk.suggestedFilename()).toBe(`campaign-${campaignId}-payments-mturk.csv`);
});
