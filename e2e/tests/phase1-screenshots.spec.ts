import { mkdirSync } from "node:fs";
import { expect, test } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { createPhase1Fixture } from "../helpers/phase1";

// Opt-in design screenshots of the phase-1 pages (`npm run shots`), to $SHOTS_DIR or /tmp/shots.
const dir = process.env.SHOTS_DIR ?? "/tmp/shots";
mkdirSync(dir, { recursive: true });

test("phase 1: worker page, zoom and loupe, offline, completion; admin campaign pages", async ({ browser, request, baseURL, page }) => {
  test.setTimeout(120_000);
  const me = await request.get("/api/auth/me");
  const headers = { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
  const fx = await createPhase1Fixture(request, headers, uniqueName("shots-phase1"), {
    numFrames: 9,
    width: 960,
    height: 540,
    queryFrame: 2,
    segmentLength: 0,
  });
  const link = new URL(fx.campaign.link);

  // MTurk preview: instructions only.
  const worker = await browser.newContext({ baseURL, viewport: { width: 1366, height: 900 } });
  const w = await worker.newPage();
  await w.goto(`${link.pathname}?assignmentId=ASSIGNMENT_ID_NOT_AVAILABLE&hitId=H1`);
  await expect(w.getByRole("heading", { name: "How to do this task" })).toBeVisible();
  await w.screenshot({ path: `${dir}/phase1-preview.png` });

  await w.goto(`${link.pathname}?PROLIFIC_PID=shots-${Date.now().toString(36)}`);
  const current = w.locator("canvas.pair-current-canvas");
  await expect(current).toHaveAttribute("data-frame", "3");
  await expect(w.locator("canvas.pair-reference-canvas")).toHaveAttribute("data-frame", "2");
  await w.waitForTimeout(300);
  await w.screenshot({ path: `${dir}/phase1-worker.png`, fullPage: true });

  const truth = fx.clip.track;
  const at = async (frame: number) => {
    const t = await current.evaluate((el) => {
      const c = el as HTMLCanvasElement;
      const r = c.getBoundingClientRect();
      return { left: r.left, top: r.top, k: r.width / c.width, s: Number(c.dataset.scale), ox: Number(c.dataset.offsetX), oy: Number(c.dataset.offsetY) };
    });
    const [x, y] = truth.points[frame] ?? [0, 0];
    return { x: t.left + (x * t.s + t.ox) * t.k, y: t.top + (y * t.s + t.oy) * t.k };
  };
  let p = await at(3);
  await w.mouse.click(p.x, p.y);
  await w.getByRole("button", { name: "Hide instructions" }).click();
  p = await at(3);
  await w.mouse.move(p.x, p.y);
  for (let i = 0; i < 3; i++) await w.mouse.wheel(0, -200);
  p = await at(3);
  await w.mouse.move(p.x + 6, p.y + 4);
  await w.waitForTimeout(300);
  await w.screenshot({ path: `${dir}/phase1-worker-zoom-loupe.png` });

  await w.keyboard.press("Enter");
  await w.keyboard.press("h");
  await w.keyboard.press("ArrowLeft");
  await expect(w.getByText("Marked hidden")).toBeVisible();
  await w.keyboard.press("0");
  await w.screenshot({ path: `${dir}/phase1-worker-hidden.png` });

  await w.keyboard.press("ArrowRight");
  await worker.setOffline(true);
  for (const f of [5, 6]) {
    p = await at(f);
    await w.mouse.click(p.x, p.y);
    await w.keyboard.press("Enter");
  }
  await expect(w.getByRole("status", { name: "Save status" })).toHaveText(/Offline — 2 pending/);
  await w.screenshot({ path: `${dir}/phase1-worker-offline.png` });
  await worker.setOffline(false);
  await expect(w.getByRole("status", { name: "Save status" })).toHaveText("Saved", { timeout: 15_000 });

  await w.keyboard.press("?");
  await expect(w.getByRole("dialog", { name: "Keyboard shortcuts" })).toBeVisible();
  await w.screenshot({ path: `${dir}/phase1-worker-help.png` });
  await w.keyboard.press("Escape");

  for (const f of [7, 8, 1, 0]) {
    await expect(current).toHaveAttribute("data-frame", String(f));
    if (truth.occluded[f]) {
      await w.keyboard.press("h");
      continue;
    }
    p = await at(f);
    await w.mouse.click(p.x, p.y);
    if (f !== 0) await w.keyboard.press("Enter");
  }
  await w.getByRole("button", { name: "Submit" }).click();
  await expect(w.locator("output.completion-code")).toHaveText(fx.campaign.completion_code);
  await w.screenshot({ path: `${dir}/phase1-completion.png` });
  await worker.close();

  // Admin: the campaign page with a worker's progress, and the list with the create form.
  await page.goto(`/campaigns/${fx.campaign.id}`);
  await expect(page.getByRole("heading", { name: "Workers" })).toBeVisible();
  await page.getByLabel("Personal link for").fill("Ada (lab)");
  await page.getByRole("button", { name: "Create personal link" }).click();
  await expect(page.getByLabel("Link for Ada (lab)")).toBeVisible();
  await page.screenshot({ path: `${dir}/phase1-admin-campaign.png`, fullPage: true });
  await page.goto("/campaigns");
  await page.getByRole("checkbox").nth(1).check();
  await page.screenshot({ path: `${dir}/phase1-admin-campaigns.png`, fullPage: true });
});
