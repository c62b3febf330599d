import { mkdirSync } from "node:fs";
import { expect, test, type Page } from "@playwright/test";
import { createRefineFixture, refinerContext } from "../helpers/refine";

/**
 * Opt-in screenshots of phase 2 (`npm run shots`), to $SHOTS_DIR or /tmp/shots: the refiner's
 * player with its timeline and reference image, the timeline alone, and the admin's review page,
 * at 1024×640, 1280×800 and 1920×1080. The 1280×800 ones are the README's (docs/).
 */
const dir = process.env.SHOTS_DIR ?? "/tmp/shots";
mkdirSync(dir, { recursive: true });
const PLAYER = "canvas.player-canvas";
const SIZES = [
  { width: 1024, height: 640 },
  { width: 1280, height: 800 },
  { width: 1920, height: 1080 },
];

async function settle(page: Page): Promise<void> {
  await expect(page.locator(PLAYER)).toHaveAttribute("data-loading", "false");
  await page.waitForTimeout(300);
}

test("phase 2: player, timeline, reference and the review page", async ({ browser, request, baseURL, page }) => {
  test.setTimeout(180_000);
  const fx = await createRefineFixture(request, baseURL ?? "", "shots-refine", { numFrames: 60, width: 960, height: 540, format: "jpg" });
  const refiner = await refinerContext(browser, baseURL ?? "", fx.refiners[0] ?? "");
  const rp = await refiner.newPage();
  await rp.goto("/");
  await rp.getByRole("row").filter({ hasText: fx.queueName }).getByRole("button").click();
  await expect(rp.locator(PLAYER)).toHaveAttribute("data-frame", "0", { timeout: 30_000 });
  // Some work done: frames viewed, two edits, the cursor mid-track on a visible frame.
  for (let i = 0; i < 5; i++) await rp.keyboard.press("Shift+D");
  const at = fx.clip.track.occluded.findIndex((o, t) => t >= 25 && !o);
  while (Number(await rp.locator(PLAYER).getAttribute("data-frame")) < at) await rp.keyboard.press("d");
  await rp.keyboard.press("Shift+ArrowRight");
  await rp.keyboard.press("ArrowUp");
  await expect(rp.getByTestId("save-status")).toHaveText("Saved", { timeout: 10_000 });
  for (const size of SIZES) {
    await rp.setViewportSize(size);
    await settle(rp);
    await rp.screenshot({ path: `${dir}/refine-player-${String(size.width)}.png` });
  }
  await rp.setViewportSize({ width: 1280, height: 800 });
  await settle(rp);
  await rp.locator(".timeline").screenshot({ path: `${dir}/refine-timeline.png` });
  await rp.keyboard.press("?");
  await expect(rp.getByRole("dialog")).toBeVisible();
  await rp.screenshot({ path: `${dir}/refine-help.png` });
  await rp.keyboard.press("Escape");

  await page.goto(`/videos/${String(fx.videoId)}/review`);
  await expect(page.getByRole("heading", { name: /Review tracks of/ })).toBeVisible();
  await expect(page.locator(PLAYER)).toHaveAttribute("data-frame", "0");
  await expect(page.getByTestId("compare-summary")).toBeVisible();
  for (const size of SIZES) {
    await page.setViewportSize(size);
    await settle(page);
    await page.screenshot({ path: `${dir}/review-${String(size.width)}.png`, fullPage: true });
  }
  await refiner.close();
});
