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

/**
 * Screenshots that acceptance tests always take, for a person to open and check: to
 * $SHOTS_DIR_UX, or e2e/test-results/shots-ux/<port>/ by default (kept after the run).
 */
const uxDir =
  process.env.SHOTS_DIR_UX ??
  path.join(path.dirname(new URL(import.meta.url).pathname), "..", "test-results", "shots-ux", process.env.TRACKLABEL_E2E_PORT ?? "8765");

export async function uxShot(target: Page | Locator, name: string, options: Omit<PageScreenshotOptions, "path"> = {}) {
  mkdirSync(uxDir, { recursive: true });
  await target.screenshot({ ...options, path: path.join(uxDir, name) });
}
