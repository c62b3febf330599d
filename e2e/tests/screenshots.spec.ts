import { mkdirSync } from "node:fs";
import { expect, test } from "@playwright/test";
import { adminApi } from "../helpers/api";
import { DEMO_DATASET } from "../helpers/env";
import { expectFrameShown } from "../helpers/video";

// Opt-in design screenshots (`npm run shots`), written to $SHOTS_DIR or /tmp/shots.
const dir = process.env.SHOTS_DIR ?? "/tmp/shots";
mkdirSync(dir, { recursive: true });

test("login page", async ({ browser, baseURL }) => {
  const context = await browser.newContext({ baseURL, viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  await page.goto("/login");
  await page.getByLabel("Username").fill("admin");
  await page.getByLabel("Password").fill("wrong");
  await page.getByRole("button", { name: "Log in" }).click();
  await expect(page.getByRole("alert")).toBeVisible();
  await page.screenshot({ path: `${dir}/login.png` });
  await context.close();
});

test("admin home", async ({ page }) => {
  await page.goto("/");
  await expect(page.getByRole("region", { name: DEMO_DATASET, exact: true })).toBeVisible();
  await page.waitForLoadState("networkidle");
  await page.screenshot({ path: `${dir}/admin.png`, fullPage: true });
});

test("upload error", async ({ page }) => {
  await page.goto("/");
  const demo = page.getByRole("region", { name: DEMO_DATASET, exact: true });
  await demo.getByLabel("Video file").setInputFiles({
    name: "notes.txt",
    mimeType: "text/plain",
    buffer: Buffer.from("not a video"),
  });
  await demo.getByRole("button", { name: "Upload" }).click();
  await expect(demo.getByRole("alert")).toBeVisible();
  await demo.screenshot({ path: `${dir}/upload-error.png` });
});

test("video page", async ({ page, request }) => {
  const [video] = await (await adminApi(request)).videosOf(DEMO_DATASET);
  if (!video) throw new Error("no demo video");
  await page.goto(`/videos/${video.id}?t=30`);
  await expectFrameShown(page, 30, video.num_frames);
  await page.screenshot({ path: `${dir}/video.png` });
  await page.keyboard.press("?");
  await page.screenshot({ path: `${dir}/video-help.png` });
});
