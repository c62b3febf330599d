import { expect, test } from "@playwright/test";
import { adminApi } from "../helpers/api";
import { DEMO_DATASET } from "../helpers/env";
import { expectFrameShown, frameCanvas } from "../helpers/video";

test("the frame on the canvas is the frame asked for: slider, keys and jump", async ({ page, request }) => {
  const api = await adminApi(request);
  const [video] = await api.videosOf(DEMO_DATASET);
  if (!video) throw new Error("the demo dataset has no video");
  const n = video.num_frames;
  const last = n - 1;

  await page.goto("/");
  await page.getByRole("link", { name: new RegExp(video.name) }).click();
  await expect(page).toHaveURL(new RegExp(`/videos/${video.id}$`));
  await expect(page.getByRole("heading", { name: video.name })).toBeVisible();
  await expectFrameShown(page, 0, n);

  const slider = page.getByRole("slider", { name: "Frame" });
  await expect(slider).toHaveAttribute("max", String(last));
  for (const t of [37, 5, last, Math.floor(n / 2)]) {
    await slider.fill(String(t));
    await expectFrameShown(page, t, n);
  }

  // Keyboard stepping from the middle (keys go to the page, not a text field).
  let t = Math.floor(n / 2);
  await page.locator("body").click({ position: { x: 5, y: 5 } });
  const steps: [string, number][] = [
    ["d", 1],
    ["Shift+D", 5],
    ["a", -1],
    [".", 1],
    [",", -1],
    ["Shift+A", -5],
    ["Shift+A", -5],
  ];
  for (const [key, delta] of steps) {
    await page.keyboard.press(key);
    t += delta;
    await expectFrameShown(page, t, n);
  }
  await page.keyboard.press("End");
  await expectFrameShown(page, last, n);
  await page.keyboard.press("d"); // clamps at the last frame
  await expectFrameShown(page, last, n);
  await page.keyboard.press("Home");
  await expectFrameShown(page, 0, n);

  // Jump by number; typing digits there must not trigger shortcuts.
  const jump = page.getByLabel("Go to frame");
  await jump.fill("42");
  await jump.press("Enter");
  await expectFrameShown(page, 42, n);
  await expect(frameCanvas(page)).toHaveAttribute("data-frame", "42");
});

test("a reload with ?t= opens that frame; ? shows the shortcut help", async ({ page, request }) => {
  const api = await adminApi(request);
  const videos = await api.videosOf(DEMO_DATASET);
  const video = videos[videos.length - 1];
  if (!video) throw new Error("the demo dataset has no video");
  await page.goto(`/videos/${video.id}?t=17`);
  await expectFrameShown(page, 17, video.num_frames);

  await page.keyboard.press("?");
  const help = page.getByRole("dialog", { name: "Keyboard shortcuts" });
  await expect(help).toBeVisible();
  await expect(help).toContainText("Next frame");
  await expect(help).toContainText("Shift+D");
  await page.keyboard.press("Escape");
  await expect(help).toBeHidden();
  await page.keyboard.press("d");
  await expectFrameShown(page, 18, video.num_frames);
});
