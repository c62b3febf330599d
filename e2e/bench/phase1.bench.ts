import { expect, test } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { createPhase1Fixture } from "../helpers/phase1";

/**
 * PRODUCT.md experience target: "Phase 1: next frame pair shown ≤ 50 ms after the answer
 * (prefetched)". A worker answers (a click then Enter, or H for hidden) on every frame of a
 * segment of 1080p frames; the page (its opt-in probe, src/phase1/perf.ts) records, for every
 * answer that moves on, the time from the key event to the first moment after the next pair
 * was painted (a message posted from the requestAnimationFrame after the canvas draw).
 */

const FRAMES = 121; // query at frame 0: 120 answers, every one moving to the next pair
const WIDTH = 1920;
const HEIGHT = 1080;
/** A worker spends a second or more per frame; the benchmark gives the prefetch a little time. */
const THINK_MS = Number(process.env.BENCH_THINK_MS ?? 200);
const TARGET_P95_MS = 50;

function percentile(sorted: number[], p: number): number {
  if (sorted.length === 0) return NaN;
  const i = Math.min(sorted.length - 1, Math.max(0, Math.ceil((p / 100) * sorted.length) - 1));
  return sorted[i] ?? NaN;
}

test("phase 1: next pair shown after an answer (p95 ≤ 50 ms)", async ({ browser, request, baseURL }) => {
  const me = await request.get("/api/auth/me");
  const headers = { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
  const fx = await createPhase1Fixture(request, headers, uniqueName("bench-phase1"), {
    numFrames: FRAMES,
    width: WIDTH,
    height: HEIGHT,
    queryFrame: 0,
    segmentLength: 0,
    format: "jpg",
  });

  const context = await browser.newContext({ baseURL, viewport: { width: 1280, height: 800 } });
  await context.addInitScript(() => {
    (window as unknown as { __tracklabelPhase1Perf: { samples: unknown[] } }).__tracklabelPhase1Perf = { samples: [] };
  });
  const page = await context.newPage();
  const link = new URL(fx.campaign.link);
  await page.goto(`${link.pathname}?PROLIFIC_PID=bench-${Date.now().toString(36)}`);
  await page.getByRole("button", { name: "Hide instructions" }).click();
  const current = page.locator("canvas.pair-current-canvas");
  await expect(page.locator("canvas.pair-reference-canvas")).toHaveAttribute("data-frame", "0");

  const total = FRAMES - 1;
  for (let i = 0; i < total; i++) {
    const frame = i + 1;
    await expect(current).toHaveAttribute("data-frame", String(frame));
    await page.waitForTimeout(THINK_MS);
    if (i === total - 1) break; // the last answer leads to Submit, not to a next pair
    if (i % 6 === 5) {
      await page.keyboard.press("h");
    } else {
      const box = await current.boundingBox();
      if (!box) throw new Error("no canvas");
      await page.mouse.click(box.x + box.width * (0.3 + 0.4 * ((i * 37) % 100) / 100), box.y + box.height * 0.5);
      await page.keyboard.press("Enter");
    }
  }
  await page.waitForTimeout(300);
  const samples = await page.evaluate(
    () =>
      (window as unknown as { __tracklabelPhase1Perf: { samples: { kind: string; ms: number; drawnMs: number; handlerMs: number }[] } })
        .__tracklabelPhase1Perf.samples,
  );
  await context.close();

  const ms = samples.map((s) => s.ms).sort((a, b) => a - b);
  const p50 = percentile(ms, 50);
  const p95 = percentile(ms, 95);
  const max = ms.at(-1) ?? NaN;
  const byKind = (k: string) => samples.filter((s) => s.kind === k).length;
  const drawn = samples.map((s) => s.drawnMs).sort((a, b) => a - b);
  const handler = samples.map((s) => s.handlerMs).sort((a, b) => a - b);
  const verdict = p95 <= TARGET_P95_MS ? "PASS" : "FAIL";
  const version = browser.version();
  console.log(
    `BENCH phase1-next-pair: n=${ms.length} (next=${byKind("next")}, hidden=${byKind("hidden")}) ` +
      `p50=${p50.toFixed(1)} ms p95=${p95.toFixed(1)} ms max=${max.toFixed(1)} ms — target p95 ≤ ${TARGET_P95_MS} ms: ${verdict} ` +
      `(answer key event → next pair painted; ${WIDTH}×${HEIGHT} JPEG frames, Chromium ${version} headless, think time ${THINK_MS} ms)`,
  );
  console.log(
    `  breakdown: event → handler p50=${percentile(handler, 50).toFixed(1)} p95=${percentile(handler, 95).toFixed(1)} ms; ` +
      `event → next frame drawn on the canvas p50=${percentile(drawn, 50).toFixed(1)} p95=${percentile(drawn, 95).toFixed(1)} ms; ` +
      `the rest is waiting for the display frame and painting it`,
  );
  expect(ms.length).toBeGreaterThanOrEqual(100);
  expect.soft(p95, `p95 ${p95.toFixed(1)} ms`).toBeLessThanOrEqual(TARGET_P95_MS);
});
