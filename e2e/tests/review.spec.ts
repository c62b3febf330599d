import { writeFileSync, mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { expect, test, type Page } from "@playwright/test";
import { zipText } from "../helpers/labelled";
import { createRefineFixture, refinerContext, revisionsOf, type RefineFixture } from "../helpers/refine";

/**
 * Review in real Chromium: the admin sees a video's tracks on the player, a track's revisions,
 * a frame-by-frame comparison; returns the track with a comment (the refiner sees it and gets
 * the track back), then accepts the fixed revision; an export with the "accepted" policy
 * carries exactly that revision.
 */

const PLAYER = "canvas.player-canvas";

async function refineAndSubmit(page: Page, fx: RefineFixture, edit: () => Promise<void>): Promise<void> {
  await page.goto("/");
  await page.getByRole("row").filter({ hasText: fx.queueName }).getByRole("button").click();
  await expect(page.locator(PLAYER)).toHaveAttribute("data-frame", "0", { timeout: 20_000 });
  await edit();
  await page.keyboard.press(" ");
  await expect(page.getByTestId("viewed-count")).toContainText(`Viewed ${String(fx.clip.numFrames)} of`, { timeout: 20_000 });
  await expect(page.getByTestId("save-status")).toHaveText("Saved", { timeout: 10_000 });
  await page.getByRole("button", { name: "Submit track" }).click();
  await expect(page.getByText("Submitted", { exact: true })).toBeVisible();
}

async function nudgeAt(page: Page, t: number, key: string): Promise<void> {
  for (let i = 0; i < t; i++) await page.keyboard.press("d");
  await expect(page.locator(PLAYER)).toHaveAttribute("data-frame", String(t));
  await page.keyboard.press(key);
  await page.keyboard.press("Home");
}

test("review: tracks overlaid, history and comparison, return with a comment, accept; the export carries the accepted revision", async ({ page, browser, request, baseURL }) => {
  const fx = await createRefineFixture(request, baseURL ?? "", "review", { numFrames: 12, width: 320, height: 240 });
  const at = fx.clip.track.occluded.findIndex((o, t) => t > 0 && !o);
  const refiner = await refinerContext(browser, baseURL ?? "", fx.refiners[0] ?? "");
  const rp = await refiner.newPage();
  await refineAndSubmit(rp, fx, () => nudgeAt(rp, at, "Shift+ArrowRight"));

  // The admin's review page: the track drawn on the player, listed, its revisions, the comparison.
  await page.goto(`/videos/${String(fx.videoId)}/review`);
  await expect(page.getByRole("heading", { name: /Review tracks of/ })).toBeVisible();
  await expect(page.locator(PLAYER)).toHaveAttribute("data-frame", "0");
  await expect(page.locator(PLAYER)).toHaveAttribute("data-point-visible", "true");
  await expect(page.getByRole("button", { name: new RegExp(`Track ${String(fx.trackId)}`) })).toBeVisible();
  await expect(page.getByText(new RegExp(`phase 2 · ${fx.refiners[0] ?? ""}`))).toBeVisible();
  await expect(page.getByTestId("compare-summary")).toContainText("1 frame moved by more than ½ px");
  await expect(page.getByTestId("compare-summary")).toContainText("max 5.00 px");
  await page.screenshot({ path: "/tmp/shots/review.png" });

  // Return with a comment: the refiner sees it and the track comes back to them.
  await page.getByLabel(/Comment for the refiner/).fill("frame 2 is off: please look again");
  await page.getByRole("button", { name: "Return to refiner" }).click();
  await expect(page.getByText("Returned to the refiner with your comment.")).toBeVisible();
  await rp.goto("/");
  await expect(rp.getByText("“frame 2 is off: please look again”")).toBeVisible();
  await rp.screenshot({ path: "/tmp/shots/refine-home-returned.png" });
  await refineAndSubmit(rp, fx, async () => {
    await expect(rp.getByRole("note")).toContainText("frame 2 is off: please look again");
    await nudgeAt(rp, at, "ArrowUp");
  });

  // Accept the newest revision.
  await page.reload();
  await expect(page.getByRole("button", { name: /Accept revision \d+/ })).toBeVisible();
  const revisions = await revisionsOf(request, fx.trackId);
  const newest = revisions[revisions.length - 1];
  await page.getByRole("button", { name: `Accept revision ${String(newest?.id)}` }).click();
  await expect(page.getByText(`Revision ${String(newest?.id)} accepted.`)).toBeVisible();
  await expect(page.getByText(/admin accepted revision/)).toBeVisible();

  // The export with the "accepted" policy carries exactly that revision.
  const datasets = (await (await request.get("/api/datasets")).json()) as { id: number; name: string }[];
  const ds = datasets.find((d) => d.name === fx.datasetName);
  const res = await request.get(`/api/datasets/${String(ds?.id)}/export?format=csv&revision=accepted`);
  expect(res.status()).toBe(200);
  const dir = mkdtempSync(path.join(tmpdir(), "review-export-"));
  try {
    const file = path.join(dir, "export.zip");
    writeFileSync(file, await res.body());
    const lines = zipText(file, `${fx.datasetName}.csv`).trimEnd().split(/\r?\n/);
    const header = (lines[0] ?? "").split(",");
    const rows = lines.slice(1).map((l) => Object.fromEntries(l.split(",").map((v, i) => [header[i], v])));
    const mine = rows.filter((r) => Number(r.track_id) === fx.trackId);
    expect(mine).toHaveLength(fx.clip.numFrames);
    for (const r of mine) {
      expect(Number(r.revision_id)).toBe(newest?.id);
      const p = newest?.points[Number(r.frame)] ?? [0, 0, false];
      expect(Number(r.x)).toBeCloseTo(p[0], 4);
      expect(Number(r.y)).toBeCloseTo(p[1], 4);
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
  await refiner.close();
});
