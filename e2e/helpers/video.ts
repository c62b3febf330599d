import { expect, type Locator, type Page } from "@playwright/test";
import { decodeCanvasStamp } from "./stamp";

export function frameCanvas(page: Page): Locator {
  return page.locator("canvas.frame-canvas");
}

/**
 * Wait until frame t is on the canvas, then check it BY PIXELS: the stamp decoded from what
 * the canvas shows must be t, as must the counter ("Frame t / T−1").
 */
export async function expectFrameShown(page: Page, t: number, numFrames: number): Promise<void> {
  const canvas = frameCanvas(page);
  await expect(canvas).toHaveAttribute("data-frame", String(t));
  await expect(page.getByText(`Frame ${t} / ${numFrames - 1}`, { exact: true })).toBeVisible();
  expect(await decodeCanvasStamp(canvas), `stamp of the frame drawn for index ${t}`).toBe(t);
}
