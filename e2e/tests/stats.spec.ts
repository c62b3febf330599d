import { expect, test, type APIRequestContext, type Page } from "@playwright/test";
import { adminApi, uniqueName } from "../helpers/api";
import { PLANNED, createLabelledDataset, type LabelledDataset } from "../helpers/labelled";
import { shot } from "../helpers/shots";

interface StatsJson {
  skipped_tracks: number;
  motion_bucket_labels: string[];
  definitions: Record<string, string>;
  overall: {
    num_tracks: number;
    num_videos: number;
    total_frames: number;
    static_share: number;
    occlusion_rate_mean: number;
    reappearance_mean: number;
    motion_buckets: Record<string, number>;
    frame_to_frame: { normalised_mean: number; pixels_mean: number };
    frame_to_start: { normalised_mean: number; pixels_std: number };
    bor: { video_mean: number; object_mean: number } | null;
  };
  videos: { name: string; stats: { num_tracks: number } }[];
}

/** The page's number format (en-US digits, fixed decimals). */
const fixed = (v: number, digits: number) =>
  v.toLocaleString("en-US", { minimumFractionDigits: digits, maximumFractionDigits: digits });

async function statsOf(request: APIRequestContext, id: number, revision = "accepted"): Promise<StatsJson> {
  const res = await request.get(`/api/datasets/${id}/stats?revision=${revision}`);
  expect(res.status(), await res.text()).toBe(200);
  return (await res.json()) as StatsJson;
}

async function openStats(page: Page, name: string) {
  await page.goto("/");
  await page.getByRole("region", { name, exact: true }).getByRole("link", { name: "Statistics" }).click();
  await expect(page.getByRole("heading", { level: 1, name: `Statistics of ${name}` })).toBeVisible();
}

test.describe("with labelled tracks", () => {
  let fixture: LabelledDataset;
  test.beforeAll(async ({ request, baseURL }) => {
    test.setTimeout(90_000);
    fixture = await createLabelledDataset(request, baseURL ?? "", "e2e-stats");
  });

  test("the figures shown are the API's, and the motion chart is drawn to scale", async ({ page, request }) => {
    const api = await statsOf(request, fixture.dataset.id);
    expect(api.overall.num_tracks).toBe(PLANNED.length);
    await openStats(page, fixture.dataset.name);

    // Table 1.
    const overview = page.getByRole("table", { name: "Dataset statistics (Table 1)" });
    await expect(overview.locator('[data-stat="num_tracks"]')).toHaveText(String(api.overall.num_tracks));
    await expect(overview.locator('[data-stat="num_videos"]')).toHaveText(String(api.overall.num_videos));
    await expect(overview.locator('[data-stat="total_frames"]')).toHaveText(String(api.overall.total_frames));
    await expect(overview.locator('[data-stat="static_share"]')).toHaveText(`${fixed(api.overall.static_share, 1)}%`);
    await expect(overview.locator('[data-stat="occlusion_rate_mean"]')).toHaveText(`${fixed(api.overall.occlusion_rate_mean, 1)}%`);
    await expect(overview.locator('[data-stat="reappearance_mean"]')).toHaveText(fixed(api.overall.reappearance_mean, 2));

    // Table 6: the numbers, in the table and in the chart.
    const motion = page.getByRole("table", { name: "Motion breakdown (Table 6)" });
    for (const label of api.motion_bucket_labels) {
      const share = api.overall.motion_buckets[label] ?? 0;
      await expect(motion.locator(`tr[data-bucket="${label}"] td`).first()).toHaveText(`${fixed(share, 1)}%`);
    }
    const chart = page.getByRole("img", { name: /^Share of tracks per motion bucket/ });
    await expect(chart).toBeVisible();
    const first = api.motion_bucket_labels[0] ?? "";
    await expect(chart).toHaveAttribute("aria-label", new RegExp(`${escape(first)} ${fixed(api.overall.motion_buckets[first] ?? 0, 1)}%`));
    const bars = await chart.locator("g.bar").evaluateAll((groups) =>
      groups.map((g) => ({
        label: g.getAttribute("data-label") ?? "",
        height: Number(g.querySelector("rect")?.getAttribute("height") ?? "NaN"),
      })),
    );
    expect(bars.map((b) => b.label)).toEqual(api.motion_bucket_labels);
    // Heights proportional to the shares (same px per percent), zero for an empty bucket.
    const perPercent = bars.map((b) => {
      const share = api.overall.motion_buckets[b.label] ?? 0;
      return share > 0 ? b.height / share : b.height;
    });
    const nonEmpty = perPercent.filter((_, i) => (api.overall.motion_buckets[api.motion_bucket_labels[i] ?? ""] ?? 0) > 0);
    expect(nonEmpty.length).toBeGreaterThan(1);
    for (const k of nonEmpty) expect(k).toBeCloseTo(nonEmpty[0] ?? 0, 6);
    expect(bars.find((b) => b.label === "[5,100]")?.height).toBe(0);

    // Table 7 and Table 2.
    const displacement = page.getByRole("table", { name: "Displacement (Table 7)" });
    const f2f = displacement.locator('tr[data-row="frame_to_frame"] td');
    await expect(f2f.nth(0)).toHaveText(`${fixed(api.overall.frame_to_frame.normalised_mean, 2)}%`);
    await expect(f2f.nth(2)).toHaveText(fixed(api.overall.frame_to_frame.pixels_mean, 2));
    await expect(displacement.locator('tr[data-row="frame_to_start"] td').nth(3)).toHaveText(
      fixed(api.overall.frame_to_start.pixels_std, 2),
    );
    const bor = page.getByRole("table", { name: "Object complexity (Table 2)" });
    expect(api.overall.bor).not.toBeNull();
    await expect(bor.locator('[data-stat="bor_video_mean"]')).toHaveText(fixed(api.overall.bor?.video_mean ?? NaN, 2));
    await expect(bor.locator('[data-stat="bor_object_mean"]')).toHaveText(fixed(api.overall.bor?.object_mean ?? NaN, 2));

    // Per video, with a link to the video.
    const perVideo = page.getByRole("table", { name: "Statistics per video" });
    const row = perVideo.locator(`tr[data-video="${fixture.video.name}"]`);
    await expect(row.locator('[data-stat="num_tracks"]')).toHaveText(String(api.videos[0]?.stats.num_tracks));
    await expect(row.getByRole("link", { name: fixture.video.name })).toHaveAttribute("href", `/videos/${fixture.video.id}`);

    // Tooltips are the backend's definitions, on hover and on keyboard focus.
    const term = overview.getByText("Static points", { exact: true });
    await term.hover();
    await expect(page.getByRole("tooltip", { name: api.definitions.static_share })).toBeVisible();
    await expect(term).toHaveAccessibleDescription(api.definitions.static_share ?? "");
    await shot(page, "stats-tooltip.png", { clip: { x: 0, y: 150, width: 1280, height: 260 } });
    await page.mouse.move(0, 0);
    await overview.getByText("Occlusion rate", { exact: true }).focus();
    await expect(page.getByRole("tooltip", { name: api.definitions.occlusion_rate_mean })).toBeVisible();
    await page.mouse.move(0, 0);
    await page.locator("body").click({ position: { x: 1, y: 1 } });

    await shot(page, "stats.png", { fullPage: true });
  });

  test("a policy without matching revisions explains the empty page, and switching back works", async ({ page }) => {
    await openStats(page, fixture.dataset.name);
    await page.getByLabel("Revision per track").selectOption("phase2");
    await expect(page).toHaveURL(/\?revision=phase2$/);
    const empty = page.getByRole("region", { name: "No tracks to measure yet" });
    await expect(empty).toContainText(`None of the ${PLANNED.length} tracks has a phase-2 revision yet`);
    await expect(empty).toContainText("phase-1 campaign");
    await expect(page.getByRole("img", { name: /motion bucket/ })).toHaveCount(0);
    // The masks still give Table 2.
    await expect(page.getByRole("table", { name: "Object complexity (Table 2)" })).toBeVisible();
    await shot(page, "stats-empty-policy.png", { fullPage: true });

    await empty.getByRole("link", { name: /accepted, else newest/ }).click();
    await expect(page).not.toHaveURL(/revision=/);
    await expect(page.getByLabel("Revision per track")).toHaveValue("accepted");
    await expect(page.getByRole("img", { name: /^Share of tracks per motion bucket/ })).toBeVisible();
  });
});

test("tracks without revisions: the page says how to get some", async ({ page, request, baseURL }) => {
  const fixture = await createLabelledDataset(request, baseURL ?? "", "e2e-stats-unlabelled", { label: false });
  await openStats(page, fixture.dataset.name);
  const empty = page.getByRole("region", { name: "No tracks to measure yet" });
  await expect(empty).toContainText(`None of the ${PLANNED.length} tracks has a revision yet`);
  await expect(empty).toContainText("tracklabel import-itto ROOT");
  await expect(page.getByRole("table", { name: "Dataset statistics (Table 1)" }).locator('[data-stat="num_tracks"]')).toHaveText("0");
});

test("a dataset without videos says so", async ({ page, request }) => {
  const dataset = await (await adminApi(request)).createDataset(uniqueName("e2e-stats-empty"));
  await page.goto(`/datasets/${dataset.id}/stats`);
  const empty = page.getByRole("region", { name: "No tracks to measure yet" });
  await expect(empty).toContainText("This dataset has no videos yet.");
  await empty.getByRole("link", { name: "Upload videos" }).click();
  await expect(page).toHaveURL(new RegExp(`/datasets/${dataset.id}$`));
  await expect(page.getByText("No videos in this dataset yet.")).toBeVisible();
});

function escape(s: string): string {
  return s.replace(/[.*+?^${}()|[\]\\]/g, "\\$&");
}
