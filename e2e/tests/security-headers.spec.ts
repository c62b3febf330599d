import { expect, test, type Page } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { createPhase1Fixture } from "../helpers/phase1";

/**
 * Issue 9 item 10: the built app runs under its Content-Security-Policy without a single
 * violation, on the admin pages and through a crowd worker's whole entry and labelling flow.
 * Violations are collected from the page's `securitypolicyviolation` events and from the
 * console (Chromium reports each blocked resource there too).
 */

async function watchViolations(page: Page): Promise<string[]> {
  const found: string[] = [];
  page.on("console", (m) => {
    if (/Content Security Policy|Refused to/i.test(m.text())) found.push(`console: ${m.text()}`);
  });
  await page.addInitScript(() => {
    document.addEventListener("securitypolicyviolation", (e) => {
      console.error(`Refused to load (CSP): ${e.violatedDirective} ${e.blockedURI}`);
    });
  });
  return found;
}

test("admin pages load and work under the CSP with no violation", async ({ page, request }) => {
  const violations = await watchViolations(page);
  const res = await page.goto("/");
  const csp = res?.headers()["content-security-policy"] ?? "";
  expect(csp).toContain("script-src 'self'");
  expect(csp).not.toContain("unsafe-inline");
  expect(res?.headers()["x-frame-options"]).toBe("DENY");
  await expect(page.getByRole("heading").first()).toBeVisible();
  const [ds] = (await (await request.get("/api/datasets")).json()) as { id: number }[];
  if (!ds) throw new Error("the demo seed made no dataset");
  await page.goto(`/datasets/${ds.id}`);
  await expect(page.getByRole("heading").first()).toBeVisible();
  const [video] = (await (await request.get(`/api/datasets/${ds.id}/videos`)).json()) as { id: number }[];
  if (!video) throw new Error("the demo dataset has no video");
  await page.goto(`/videos/${video.id}`);
  await expect(page.locator("canvas").first()).toBeVisible();
  await page.goto(`/datasets/${ds.id}/stats`);
  await page.goto("/campaigns");
  await expect(page.getByRole("heading").first()).toBeVisible();
  await page.waitForLoadState("networkidle");
  expect(violations).toEqual([]);
  // The watch itself works: an inline script is a violation it reports.
  await page.evaluate(() => {
    const s = document.createElement("script");
    s.textContent = "window.__inline = 1";
    document.body.append(s);
  });
  await expect.poll(() => violations.length).toBeGreaterThan(0);
});

test("a crowd worker's entry and labelling page run under the CSP with no violation", async ({ browser, request }) => {
  test.setTimeout(90_000);
  const me = await request.get("/api/auth/me");
  const headers = { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
  const fx = await createPhase1Fixture(request, headers, uniqueName("e2e-csp"), {
    numFrames: 6,
    width: 320,
    height: 180,
    queryFrame: 0,
    segmentLength: 5,
  });
  const context = await browser.newContext({ storageState: { cookies: [], origins: [] } });
  const page = await context.newPage();
  const violations = await watchViolations(page);
  const link = new URL(fx.campaign.link);
  const res = await page.goto(`${link.pathname}?workerId=${uniqueName("W")}&assignmentId=${uniqueName("A")}&hitId=H1`);
  expect(res?.headers()["content-security-policy"]).toContain("frame-ancestors 'self' https://worker.mturk.com");
  const current = page.locator("canvas.pair-current-canvas");
  await expect(current).toBeVisible({ timeout: 20_000 });
  const box = await current.boundingBox();
  if (!box) throw new Error("no canvas");
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  await page.waitForLoadState("networkidle");
  expect(violations).toEqual([]);
  await context.close();
});
