import { expect, test } from "@playwright/test";
import { canvasTransform, clientToVideo, videoToClient } from "../helpers/phase1";
import {
  PLAYER,
  createRefineFixture,
  expectFrame,
  openFirstTrack,
  pointShown,
  q,
  queueButton,
  refinerContext,
  revisionsOf,
  stepTo,
  waitSaved,
  type RefineFixture,
} from "../helpers/refine";

/**
 * Phase 2 in real Chromium, on a synthetic clip whose frames carry their index as a stamp: a
 * refiner opens a track and edits it with the keyboard and the mouse; the stored revisions must
 * hold exactly what was done. Two browsers on one track, edits offline, submit, phase 3.
 */

function f32(v: number): number {
  return Math.fround(v);
}

test("a refiner steps, nudges at two zooms, hides, places, undoes and redoes; the revision holds exactly that", async ({ browser, request, baseURL }) => {
  const fx: RefineFixture = await createRefineFixture(request, baseURL ?? "", "refine-keys", { numFrames: 24, width: 320, height: 240 });
  const ctx = await refinerContext(browser, baseURL ?? "", fx.refiners[0] ?? "");
  const page = await ctx.newPage();
  await openFirstTrack(page, fx);
  // Stepping: D / A by one, Shift+D / Shift+A by five, End / Home; every frame checked by its stamp.
  await page.keyboard.press("d");
  await expectFrame(page, 1);
  await page.keyboard.press("Shift+D");
  await expectFrame(page, 6);
  await page.keyboard.press("a");
  await expectFrame(page, 5);
  await page.keyboard.press("Shift+A");
  await expectFrame(page, 0);
  await page.keyboard.press("End");
  await expectFrame(page, 23);
  await page.keyboard.press("Home");
  await expectFrame(page, 0);

  const expected = fx.phase1.map(([x, y, v]) => [f32(x), f32(y), v] as [number, number, boolean]);
  // Frame 3: nudge at zoom 1 (→ → ↓), then zoom in twice and nudge again (Shift+← = 5 px, ↑).
  const n3 = fx.clip.track.occluded.findIndex((o, t) => t >= 3 && !o);
  await stepTo(page, n3);
  expect(await pointShown(page)).toEqual(expected[n3]);
  let [x, y] = expected[n3] ?? [0, 0];
  for (const [key, dx, dy] of [["ArrowRight", 1, 0], ["ArrowRight", 1, 0], ["ArrowDown", 0, 1]] as const) {
    await page.keyboard.press(key);
    x = q(x + dx);
    y = q(y + dy);
  }
  await page.keyboard.press("+");
  await page.keyboard.press("+");
  await expect.poll(async () => Number(await page.locator(PLAYER).getAttribute("data-zoom"))).toBeGreaterThan(2);
  for (const [key, dx, dy] of [["Shift+ArrowLeft", -5, 0], ["ArrowUp", 0, -1]] as const) {
    await page.keyboard.press(key);
    x = q(x + dx);
    y = q(y + dy);
  }
  expected[n3] = [x, y, true];
  expect(await pointShown(page)).toEqual(expected[n3]);
  await page.keyboard.press("0");

  // Frame n3 + 2: H marks it hidden (the position stays).
  const hideAt = n3 + 2;
  await stepTo(page, hideAt);
  const before = expected[hideAt] ?? [0, 0, true];
  await page.keyboard.press("h");
  expected[hideAt] = [before[0], before[1], !before[2]];
  expect(await pointShown(page)).toEqual(expected[hideAt]);

  // Frame 12: a click places the point exactly where the pointer is (and marks it visible).
  await stepTo(page, 12);
  const t = await canvasTransform(page, PLAYER);
  const target = { x: 150.3, y: 100.7 };
  const client = videoToClient(t, target);
  await page.mouse.click(client.x, client.y);
  const clicked = clientToVideo(t, client);
  expected[12] = [q(clicked.x), q(clicked.y), true];
  expect(await pointShown(page)).toEqual(expected[12]);
  expect(Math.abs((expected[12]?.[0] ?? 0) - target.x)).toBeLessThan(0.01);

  // Undo the click and the H (Ctrl+Z twice), redo both (Ctrl+Shift+Z): undo goes to the frame it changes.
  await page.keyboard.press("Control+z");
  expect(await pointShown(page)).toEqual([f32(fx.phase1[12]?.[0] ?? 0), f32(fx.phase1[12]?.[1] ?? 0), fx.phase1[12]?.[2] ?? false]);
  await page.keyboard.press("Control+z");
  await expectFrame(page, hideAt);
  expect(await pointShown(page)).toEqual(before);
  await page.keyboard.press("Control+Shift+Z");
  expect(await pointShown(page)).toEqual(expected[hideAt]);
  await page.keyboard.press("Control+Shift+Z");
  await expectFrame(page, 12);
  expect(await pointShown(page)).toEqual(expected[12]);
  await waitSaved(page);

  const revisions = await revisionsOf(request, fx.trackId);
  const mine = revisions.filter((r) => r.phase === 2);
  expect(mine.length).toBeGreaterThan(0);
  const newest = mine[mine.length - 1];
  // The chain: phase 1 → this pass's autosaves, each on top of the one before.
  expect(mine[0]?.parent_id).toBe(fx.phase1RevisionId);
  mine.slice(1).forEach((r, i) => {
    expect(r.parent_id).toBe(mine[i]?.id);
  });
  expect(newest?.author).toBe(fx.refiners[0]);
  let worst = 0;
  newest?.points.forEach(([px, py, pv], f) => {
    const e = expected[f] ?? [0, 0, false];
    worst = Math.max(worst, Math.abs(px - e[0]), Math.abs(py - e[1]));
    expect(pv, `visibility of frame ${String(f)}`).toBe(e[2]);
  });
  expect(worst).toBeLessThan(1e-6);
  console.log(`refine-keys: ${String(mine.length)} autosaved revisions; max coordinate error ${worst.toExponential(1)} video px`);
  await ctx.close();
});

test("two browsers on one track: the second sees the conflict, both revisions exist", async ({ browser, request, baseURL }) => {
  const fx = await createRefineFixture(request, baseURL ?? "", "refine-conflict", { numFrames: 12, width: 320, height: 240 });
  const who = fx.refiners[0] ?? "";
  const a = await refinerContext(browser, baseURL ?? "", who);
  const b = await refinerContext(browser, baseURL ?? "", who);
  const pa = await a.newPage();
  const pb = await b.newPage();
  await openFirstTrack(pa, fx);
  await openFirstTrack(pb, fx);
  const visibleAt = fx.clip.track.occluded.findIndex((o, t) => t > 0 && !o);
  await stepTo(pa, visibleAt);
  await pa.keyboard.press("ArrowRight");
  await waitSaved(pa);
  await stepTo(pb, visibleAt);
  await pb.keyboard.press("ArrowLeft");
  const dialog = pb.getByRole("alertdialog");
  await expect(dialog).toBeVisible({ timeout: 10_000 });
  await expect(dialog).toContainText(`saved by ${who}`);
  await expect(pb.getByTestId("save-status")).toContainText("Conflict");
  await dialog.getByRole("button", { name: /Keep mine/ }).click();
  await waitSaved(pb);
  const revs = (await revisionsOf(request, fx.trackId)).filter((r) => r.phase === 2);
  expect(revs).toHaveLength(2);
  const [first, second] = revs;
  expect(first?.parent_id).toBe(fx.phase1RevisionId);
  expect(second?.parent_id).toBe(first?.id);
  const p1 = fx.phase1[visibleAt] ?? [0, 0, true];
  expect(first?.points[visibleAt]?.[0]).toBe(q(f32(p1[0]) + 1));
  expect(second?.points[visibleAt]?.[0]).toBe(q(f32(p1[0]) - 1));
  await a.close();
  await b.close();
});

test("edits made offline survive a reload and are saved once when back online", async ({ browser, request, baseURL }) => {
  const fx = await createRefineFixture(request, baseURL ?? "", "refine-offline", { numFrames: 12, width: 320, height: 240 });
  const ctx = await refinerContext(browser, baseURL ?? "", fx.refiners[0] ?? "");
  const page = await ctx.newPage();
  await openFirstTrack(page, fx);
  // The offline shell is in place before the network goes.
  await page.waitForFunction(() => navigator.serviceWorker.controller !== null || navigator.serviceWorker.ready.then(() => false), null, { timeout: 10_000 }).catch(() => undefined);
  await page.reload();
  await expect(page.locator(PLAYER)).toHaveAttribute("data-frame", "0");
  await expect.poll(() => page.evaluate(() => navigator.serviceWorker.controller !== null)).toBe(true);
  // Frames 1–4 decoded while online (they are what the refiner had on screen).
  await stepTo(page, 4);
  await stepTo(page, 0);
  const before = (await revisionsOf(request, fx.trackId)).length;
  await ctx.setOffline(true);
  const at = fx.clip.track.occluded.findIndex((o, t) => t > 0 && t <= 4 && !o);
  await stepTo(page, at);
  await page.keyboard.press("ArrowDown");
  await page.keyboard.press("ArrowDown");
  await expect(page.getByTestId("save-status")).toContainText("Offline", { timeout: 10_000 });
  const edited = await pointShown(page);
  await page.reload();
  await expect(page.getByText("Your unsaved edits from before were restored.")).toBeVisible();
  await stepTo(page, at);
  expect(await pointShown(page)).toEqual(edited);
  expect((await revisionsOf(request, fx.trackId)).length).toBe(before);
  await ctx.setOffline(false);
  await page.evaluate(() => window.dispatchEvent(new Event("online")));
  await waitSaved(page);
  const after = await revisionsOf(request, fx.trackId);
  expect(after.length).toBe(before + 1);
  expect(after[after.length - 1]?.points[at]?.slice(0, 2)).toEqual(edited.slice(0, 2));
  await ctx.close();
});

test("submit is refused until every frame was viewed; then the track is read-only; phase 3 goes to another refiner", async ({ browser, request, baseURL }) => {
  const fx = await createRefineFixture(request, baseURL ?? "", "refine-submit", { numFrames: 16, width: 320, height: 240, refiners: 2 });
  const me = await request.get("/api/auth/me");
  const headers = { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
  const flag = await request.put(`/api/videos/${String(fx.videoId)}/challenging`, { headers, data: { challenging: true } });
  expect(flag.status()).toBe(200);
  const ctx = await refinerContext(browser, baseURL ?? "", fx.refiners[0] ?? "");
  const page = await ctx.newPage();
  await openFirstTrack(page, fx);
  const submit = page.getByRole("button", { name: "Submit track" });
  await expect(submit).toBeDisabled();
  // The server refuses too, whatever the page says.
  const leaseId = Number(new URL(page.url()).pathname.split("/").pop());
  const head = ((await (await ctx.request.get(`/api/refine/assignments/${String(leaseId)}`)).json()) as { head_revision_id: number }).head_revision_id;
  const csrfB = ((await (await ctx.request.get("/api/auth/me")).json()) as { csrf_token: string }).csrf_token;
  const early = await ctx.request.post(`/api/refine/assignments/${String(leaseId)}/submit`, { headers: { "X-CSRF-Token": csrfB }, data: { revision_id: head } });
  expect(early.status()).toBe(400);
  expect(((await early.json()) as { error: string }).error).toBe("not_viewed");
  // Play through the video (Space) until every frame was on screen.
  await page.keyboard.press(" ");
  await expect(page.getByTestId("viewed-count")).toContainText("Viewed 16 of 16", { timeout: 20_000 });
  await expect(submit).toBeEnabled();
  await submit.click();
  await expect(page.getByText("Submitted", { exact: true })).toBeVisible();
  const count = (await revisionsOf(request, fx.trackId)).length;
  await page.keyboard.press("h");
  await page.keyboard.press("ArrowRight");
  await page.waitForTimeout(600);
  expect((await revisionsOf(request, fx.trackId)).length).toBe(count);
  // Phase 3: the same refiner gets nothing more; the other one gets the track, as phase 3.
  await page.goto("/");
  await expect(queueButton(page, fx)).toBeDisabled();
  const other = await refinerContext(browser, baseURL ?? "", fx.refiners[1] ?? "");
  const p2 = await other.newPage();
  await openFirstTrack(p2, fx);
  await expect(p2.getByText(/phase 3/)).toBeVisible();
  await ctx.close();
  await other.close();
});
