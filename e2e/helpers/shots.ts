import { mkdirSync } from "node:fs";
import path from "node:path";
import type { Locator, Page, PageScreenshotOptions } from "@playwright/test";

/**
 * Screenshots of the dataset and statistics pages taken along the way, when SHOTS_DIR_DATASET
 * names a folder (e.g. /tmp/shots-dataset); without it nothing is written.
 */
const dir = process.env.SHOTS_DIR_DATASET;

export async function shot(target: Page | Locator, name: string, options: Omit<PageScreenshotOptions, "path"> = {}) {
  if (!dir) return;
  mkdirSync(dir, { recursive: true });
  await target.screenshot({ ...options, path: path.join(dir, name) });
}
