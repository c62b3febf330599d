import { createHash } from "node:crypto";
import { expect, test, type Page, type Response } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { makeGoldClip } from "../helpers/gold";
import { clickVideoPoint, createPhase1Fixture } from "../helpers/phase1";

/**
 * Issue 11 acceptance: a crowd worker labels a gold segment in the normal labelling page. Every
 * network response and a DOM snapshot after every answer are recorded; none may carry a gold
 * marker or the ground truth. The static files (the app's bundle, the service worker) are the
 * same for every visitor, so for them the test asserts byte equality with a session that labels
 * a real segment instead. Then the admin's quality page shows the worker's score, equal to the
 * API's.
 */

const N = 8;
const W = 320;
const H = 240;
// Words that would say "gold" to a worker reading the traffic or the page.
const MARKERS = /gold|kubric|movi|cotracker|ground.?truth|synth/i;

interface Seen {
  url: URL;
  status: number;
  headers: Record<string, string>;
  text: string | null;
  sha1: string;
}

function record(page: Page): Seen[] {
  const seen: Seen[] = [];
  page.on("response", (res: Response) => {
    void (async () => {
      const headers = await res.allHeaders();
      let body: Buffer = Buffer.alloc(0);
      try {
        body = await res.body();
      } catch {
        // redirects and aborted requests have no body
      }
      const type = headers["content-type"] ?? "";
      const textual = /json|text|javascript|css|html|svg/.test(type);
      seen.push({
        url: new URL(res.url()),
        status: res.status(),
        headers,
        text: textual ? body.toString("utf8") : null,
        sha1: createHash("sha1").update(body).digest("hex"),
      });
    })();
  });
  return seen;
}

test("a worker labels a gold segment and nothing they receive marks it as gold; the quality page shows their score", async ({
  browser,
  page,
  request,
  baseURL,
}) => {
  test.setTimeout(180_000);
  const me = await request.get("/api/auth/me");
  const headers = { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
  // Neutral names: the campaign's name is shown to workers.
  const real = await createPhase1Fixture(request, headers, uniqueName("e2e-qa"), {
    numFrames: N,
    width: W,
    height: H,
    queryFrame: 0,
    segmentLength: -1,
  });
  const other = await createPhase1Fixture(request, headers, uniqueName("e2e-qb"), {
    numFrames: N,
    width: W,
    height: H,
    queryFrame: 0,
    segmentLength: 0,
  });
  const gold = makeGoldClip(N, W, H, 5);
  const goldDataset = uniqueName("e2e-gold");
  const up = await request.post("/api/gold/import", {
    headers,
    multipart: {
      file: { name: "kubric-e2e.npz", mimeType: "application/octet-stream", buffer: gold.npz },
      dataset: goldDataset,
      fps: "30",
    },
  });
  expect(up.status(), await up.text()).toBe(201);
  const goldVideoId = ((await up.json()) as { videos: { id: number }[] }).videos[0]?.id ?? -1;
  const created = await request.post("/api/campaigns", {
    headers,
    data: { name: uniqueName("e2e-qc"), video_ids: [real.videoId], gold_video_ids: [goldVideoId], gold_share: 1 },
  });
  expect(created.status(), await created.text()).toBe(201);
  const campaign = (await created.json()) as { id: number; link: string; gold_tasks: number; warnings: string[] };
  expect(campaign.gold_tasks).toBe(1);
  expect(campaign.warnings, "the gold video matches the real ones in size, fps and length").toEqual([]);

  // --- the gold session ------------------------------------------------------------------
  const workerId = `E2EW${Date.now().toString(36).toUpperCase()}`;
  const ctx = await browser.newContext({ baseURL, viewport: { width: 1280, height: 900 } });
  const w = await ctx.newPage();
  const seen = record(w);
  const dom: string[] = [];
  await w.goto(`${new URL(campaign.link).pathname}?workerId=${workerId}`);
  await expect(w).toHaveURL(new RegExp(`/work/${String(campaign.id)}`));
  const current = w.locator("canvas.pair-current-canvas");
  const truth = gold.track;
  for (let f = 1; f < N; f++) {
    await expect(current).toHaveAttribute("data-frame", String(f));
    dom.push(await w.content());
    if (truth.occluded[f]) {
      await w.keyboard.press("h");
    } else {
      const [x, y] = truth.points[f] ?? [0, 0];
      await clickVideoPoint(w, { x, y });
      await w.keyboard.press("Enter");
    }
  }
  await expect(w.getByText(`${N - 1} of ${N - 1} frames answered`, { exact: true })).toBeVisible();
  await expect(w.getByRole("status", { name: "Save status" })).toHaveText("Saved");
  dom.push(await w.content());
  await w.getByRole("button", { name: "Submit" }).click();
  await expect(w.getByRole("heading", { name: "Thank you — this part is done" })).toBeVisible();
  dom.push(await w.content());
  await ctx.close();

  // --- a real session, for the static files -------------------------------------------------
  const ctx2 = await browser.newContext({ baseURL, viewport: { width: 1280, height: 900 } });
  const r = await ctx2.newPage();
  const seenReal = record(r);
  await r.goto(`${new URL(other.campaign.link).pathname}?workerId=${workerId}R`);
  await expect(r.locator("canvas.pair-current-canvas")).toHaveAttribute("data-frame", "1");
  await r.waitForLoadState("networkidle");
  await ctx2.close();

  // --- what the gold session received -----------------------------------------------------
  const api = seen.filter((s) => s.url.pathname.startsWith("/api/"));
  expect(api.some((s) => s.url.pathname.endsWith("/next")), "the assignment was recorded").toBe(true);
  const frameUrls = api.filter((s) => /^\/api\/videos\/\d+\/frames\/\d+$/.test(s.url.pathname));
  expect(frameUrls.length).toBeGreaterThanOrEqual(N);
  // The frames come from the campaign's copy, never the imported gold video itself.
  expect(frameUrls.every((s) => !s.url.pathname.startsWith(`/api/videos/${String(goldVideoId)}/`))).toBe(true);
  // Ground truth: every position of the track but the query point (which every task shows), at
  // the precision the server stores it; the worker's own clicks land elsewhere on the grid.
  const truthStrings = truth.points
    .flatMap(([x, y], f) => (f === truth.queryFrame || truth.occluded[f] ? [] : [x, y]))
    .map((v) => v.toFixed(3));
  const texts = [
    ...api.map((s) => ({ where: `${s.url.pathname} (${String(s.status)})`, text: s.text ?? "" })),
    ...dom.map((text, i) => ({ where: `DOM snapshot ${String(i)}`, text })),
  ];
  for (const { where, text } of texts) {
    expect(text, `${where} carries a gold marker`).not.toMatch(MARKERS);
    expect(text, where).not.toContain(goldDataset);
    for (const t of truthStrings) expect(text, `${where} carries the ground truth ${t}`).not.toContain(t);
  }
  for (const s of seen) {
    const flat = Object.entries(s.headers)
      .map(([k, v]) => `${k}: ${v}`)
      .join("\n");
    expect(flat, `headers of ${s.url.pathname}`).not.toMatch(MARKERS);
  }
  // Static files: byte for byte what the real session got.
  const staticReal = new Map(seenReal.filter((s) => !s.url.pathname.startsWith("/api/")).map((s) => [s.url.pathname, s.sha1]));
  const staticGold = seen.filter((s) => !s.url.pathname.startsWith("/api/") && !s.url.pathname.startsWith("/c/") && !s.url.pathname.startsWith("/work/"));
  expect(staticGold.length).toBeGreaterThan(0);
  for (const s of staticGold) {
    expect(staticReal.get(s.url.pathname), `static ${s.url.pathname} differs from a real session's`).toBe(s.sha1);
  }
  // The same response headers for the assignment of a gold and of a real segment.
  const nextGold = api.find((s) => s.url.pathname.endsWith("/next"));
  const nextReal = seenReal.find((s) => s.url.pathname.endsWith("/next"));
  expect(Object.keys(nextGold?.headers ?? {}).sort()).toEqual(Object.keys(nextReal?.headers ?? {}).sort());

  // --- the admin's view ------------------------------------------------------------------------
  const report = (await (await request.get(`/api/quality/campaigns/${String(campaign.id)}`)).json()) as {
    annotators: { name: string; phase: number; accuracy: { within: Record<string, number | null>; mean_error: number | null } }[];
  };
  const mine = report.annotators.find((a) => a.name === `mturk:${workerId}` && a.phase === 1);
  expect(mine, "the worker is scored").toBeDefined();
  const within2 = mine?.accuracy.within["2"] ?? null;
  const mean = mine?.accuracy.mean_error ?? null;
  expect(within2).not.toBeNull();
  expect(mean).not.toBeNull();
  // Clicked at the truth (to the nearest CSS pixel of a scaled display): within 2 px everywhere.
  expect(within2).toBe(100);
  console.log(`gold e2e: ${workerId} within 2 px ${String(within2)} %, mean error ${(mean ?? NaN).toFixed(3)} px`);

  await page.goto(`/campaigns/${String(campaign.id)}`);
  await page.getByRole("link", { name: "Gold quality" }).click();
  await expect(page).toHaveURL(new RegExp(`/campaigns/${String(campaign.id)}/quality$`));
  const row = page.getByRole("region", { name: "Per annotator (their own work)" }).getByRole("row", { name: new RegExp(`mturk:${workerId} · phase 1`) });
  const cells = row.getByRole("cell");
  await expect(cells.nth(2), "within 2 px").toHaveText(`${(within2 ?? 0).toFixed(1)} %`);
  await expect(cells.nth(6), "mean error").toHaveText(`${(mean ?? 0).toFixed(2)} px`);
  if (process.env.SHOTS) {
    // Opt-in design screenshots (SHOTS=1), at the small and the usual laptop size.
    const dir = process.env.SHOTS_DIR ?? "/tmp/shots";
    for (const [vw, vh] of [[1024, 640], [1280, 800]] as const) {
      await page.setViewportSize({ width: vw, height: vh });
      await page.screenshot({ path: `${dir}/gold-quality-${String(vw)}.png`, fullPage: true });
    }
    await page.goto("/gold");
    await expect(page.getByRole("heading", { name: "Gold videos" })).toBeVisible();
    await page.screenshot({ path: `${dir}/gold-videos-1280.png`, fullPage: true });
    await page.goto("/campaigns");
    await expect(page.getByRole("heading", { name: "Campaigns", level: 1 })).toBeVisible();
    await page.screenshot({ path: `${dir}/gold-campaign-form-1280.png`, fullPage: true });
  }
  // And on the campaign's progress page.
  await page.goto(`/campaigns/${String(campaign.id)}`);
  const wrow = page.getByRole("row", { name: new RegExp(`mturk:${workerId}`) });
  await expect(wrow.getByRole("cell").nth(-2)).toHaveText(`${(within2 ?? 0).toFixed(1)} %`);
  await expect(wrow.getByRole("cell").nth(-1)).toHaveText(`${(mean ?? 0).toFixed(2)} px`);
});
