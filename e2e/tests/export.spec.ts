import path from "node:path";
import { expect, test, type Page } from "@playwright/test";
import { FRAMES, PLANNED, createLabelledDataset, zipNames, zipNpyShape, zipText, type LabelledDataset } from "../helpers/labelled";
import { shot, uxShot } from "../helpers/shots";

// One labelled dataset for the file: every test below reads it, none changes it.
let fixture: LabelledDataset;
test.beforeAll(async ({ request, baseURL }) => {
  test.setTimeout(90_000);
  fixture = await createLabelledDataset(request, baseURL ?? "", "e2e-export");
});

async function openExport(page: Page, shotName?: string) {
  await page.goto("/");
  const section = page.getByRole("region", { name: fixture.dataset.name, exact: true });
  if (shotName) {
    await expect(section.getByRole("navigation", { name: "Dataset pages" })).toBeVisible();
    await shot(section, shotName);
  }
  await section.getByRole("link", { name: "Export" }).click();
  await expect(page).toHaveURL(new RegExp(`/datasets/${fixture.dataset.id}#export$`));
  await expect(page.getByRole("heading", { level: 1, name: fixture.dataset.name })).toBeVisible();
  return page.getByRole("region", { name: "Export" });
}

/** Click Download, wait for the browser's download, save it, and return path + what the page says. */
async function download(page: Page, panel: ReturnType<Page["getByRole"]>, file: string) {
  const [dl] = await Promise.all([page.waitForEvent("download"), panel.getByRole("button", { name: "Download" }).click()]);
  const out = path.join(test.info().outputDir, file);
  await dl.saveAs(out);
  return { out, suggested: dl.suggestedFilename() };
}

test("the dataset page lists the videos and exports the ITTO layout as a zip", async ({ page }) => {
  const panel = await openExport(page, "admin-home-links.png");
  await expect(page.getByRole("list", { name: `Videos in ${fixture.dataset.name}` }).getByRole("link", { name: /clip/ })).toBeVisible();
  await expect(panel.getByLabel("Format")).toHaveValue("itto");
  await expect(panel.getByLabel("Revision per track")).toHaveValue("accepted");
  await expect(panel.getByText("the newest revision of the highest phase the track has (phase 3, else 2, else 1)", { exact: false })).toBeVisible();
  await expect(panel.getByLabel("Equivalent command")).toHaveText(
    `tracklabel export ${fixture.dataset.name} ${fixture.dataset.name}_itto --format itto --revision accepted`,
  );

  const { out, suggested } = await download(page, panel, "itto.zip");
  expect(suggested).toBe(`${fixture.dataset.name}_itto.zip`);
  const result = panel.getByRole("status").filter({ hasText: "Saved" });
  await expect(result).toContainText(`Saved ${suggested}`);
  await expect(result).toContainText(`${fixture.tracks} tracks, 0 skipped`);
  await shot(page, "dataset-after-export.png", { fullPage: true });

  const root = `${fixture.dataset.name}/`;
  const v = fixture.video.name;
  const names = new Set(zipNames(out));
  for (const t of [0, FRAMES - 1]) expect(names, `frame ${t}`).toContain(`${root}frames/${v}/${t}.jpg`);
  expect(names).not.toContain(`${root}frames/${v}/${FRAMES}.jpg`);
  for (const kind of ["gradient", "random", "background"]) {
    const npy = `${root}annotations/${v}/${v}_${kind}.npy`;
    expect(names).toContain(npy);
    expect(zipNpyShape(out, npy)).toEqual([1, FRAMES, 4]);
  }
  expect(names).toContain(`${root}masks/${v}/0.png`);
  expect(names).toContain(`${root}metadata/${v}.json`);

  const sidecar = JSON.parse(zipText(out, `${root}annotations/${v}/${v}_tracks.json`)) as {
    video: string;
    num_frames: number;
    tracks: { kind: string; row: number; phase: number; query_xy: [number, number] }[];
  };
  expect(sidecar.video).toBe(v);
  expect(sidecar.num_frames).toBe(FRAMES);
  expect(sidecar.tracks).toHaveLength(fixture.tracks);
  expect(sidecar.tracks.map((t) => t.kind)).toEqual(["gradient", "random", "background"]);
  expect(sidecar.tracks.every((t) => t.phase === 1 && t.row === 0)).toBe(true);
  expect(sidecar.tracks.map((t) => t.query_xy)).toEqual(PLANNED.map((p) => [p.query.x, p.query.y]));
});

test("CSV export: one row per track and frame, plus the header", async ({ page }) => {
  const panel = await openExport(page);
  await panel.getByLabel("Format").selectOption("csv");
  await expect(panel.getByLabel("Equivalent command")).toContainText("--format csv");
  const { out, suggested } = await download(page, panel, "csv.zip");
  expect(suggested).toBe(`${fixture.dataset.name}_csv.zip`);
  await expect(panel.getByRole("status").filter({ hasText: "Saved" })).toContainText(`${fixture.tracks} tracks, 0 skipped`);

  const csv = zipText(out, `${fixture.dataset.name}.csv`).trimEnd().split(/\r?\n/);
  expect(csv[0]).toBe("video,track_id,kind,object_id,frame,x,y,visible,phase,revision_id,provenance");
  expect(csv).toHaveLength(fixture.tracks * FRAMES + 1);
  // Crowd answers only: every frame is a person's.
  expect(new Set(csv.slice(1).map((r) => r.split(",")[10]))).toEqual(new Set(["human"]));
  // The background track is hidden on frames 10–13, as the worker answered.
  const background = csv.slice(1).filter((r) => r.split(",")[2] === "background");
  expect(background.filter((r) => r.split(",")[7] === "0").map((r) => Number(r.split(",")[4]))).toEqual([10, 11, 12, 13]);
});

test("an export with no track to export is refused before anything is written, and says why", async ({ page }) => {
  // Issue 10 item 6: a TAP-Vid export of 0 tracks wrote 1,006 MB and reported a green "Saved".
  const panel = await openExport(page);
  await panel.getByLabel("Format").selectOption("tapvid");
  await panel.getByLabel("Revision per track").selectOption("phase2");
  await expect(panel.getByText("tracks without one are skipped")).toBeVisible();
  let downloads = 0;
  page.on("download", () => downloads++);
  const [res] = await Promise.all([
    page.waitForResponse((r) => r.url().includes("/export?")),
    panel.getByRole("button", { name: "Download" }).click(),
  ]);
  expect(res.status()).toBe(409);
  const alert = panel.getByRole("alert");
  await expect(alert).toContainText(`Nothing exported: dataset '${fixture.dataset.name}' has nothing to export`);
  await expect(alert).toContainText(`none of its ${String(fixture.tracks)} track(s) has a phase-2 revision`);
  await expect(alert).toContainText("Nothing was written");
  await expect(panel.getByRole("status").filter({ hasText: /^Saved/ })).toHaveCount(0);
  expect(downloads).toBe(0);
  await uxShot(panel, "export-nothing-to-export.png");
});

test("a server error is shown with the server's detail, and nothing is downloaded", async ({ page }) => {
  await page.goto("/datasets/999999");
  await expect(page.getByRole("alert")).toHaveText("dataset 999999 does not exist");

  // The export request itself fails (the dataset went away between page load and click).
  const panel = await openExport(page);
  await page.route((url) => url.pathname.endsWith("/export"), (route) =>
    route.fulfill({
      status: 404,
      contentType: "application/json",
      body: JSON.stringify({ error: "not_found", detail: "video 'clip': 24 media file(s) missing from the media directory" }),
    }),
  );
  let downloads = 0;
  page.on("download", () => downloads++);
  await panel.getByRole("button", { name: "Download" }).click();
  await expect(panel.getByRole("alert")).toHaveText("Export failed: video 'clip': 24 media file(s) missing from the media directory");
  expect(downloads).toBe(0);
});

test("progress while the export streams: bytes received and the track count, then the result", async ({ page }) => {
  const panel = await openExport(page);
  await panel.getByLabel("Format").selectOption("tapvid");
  await page.evaluate(() => {
    // The real export of a 24-frame clip streams in a blink; this wrapper around the page's fetch
    // delivers the first half of the real body, then holds the rest until the test lets it go,
    // so the page can be seen (and checked) mid-download.
    const real = window.fetch.bind(window);
    window.fetch = async (input, init) => {
      const res = await real(input, init);
      if (!String(input).includes("/export?") || !res.body) return res;
      const buffer = new Uint8Array(await res.arrayBuffer());
      const half = Math.floor(buffer.length / 2);
      let step = 0;
      const gate = new Promise<void>((r) => ((window as unknown as { __releaseExport: () => void }).__releaseExport = r));
      const body = new ReadableStream<Uint8Array>({
        async pull(controller) {
          if (step === 0) controller.enqueue(buffer.slice(0, half));
          else if (step === 1) {
            await gate;
            controller.enqueue(buffer.slice(half));
          } else controller.close();
          step++;
        },
      });
      return new Response(body, { status: res.status, headers: res.headers });
    };
  });
  const downloadEvent = page.waitForEvent("download");
  await panel.getByRole("button", { name: "Download" }).click();
  const progress = panel.getByRole("status").filter({ has: page.getByRole("progressbar", { name: "Export progress" }) });
  await expect(progress).toContainText(/\d+(\.\d)? (KB|MB) received · 3 tracks · .*_tapvid\.pkl/);
  await expect(panel.getByRole("button", { name: "Cancel" })).toBeVisible();
  // No Content-Length: an indeterminate bar.
  expect(await panel.getByRole("progressbar").getAttribute("value")).toBeNull();
  await shot(page, "dataset-during-export.png", { fullPage: true });

  await page.evaluate(() => (window as unknown as { __releaseExport: () => void }).__releaseExport());
  const dl = await downloadEvent;
  expect(dl.suggestedFilename()).toBe(`${fixture.dataset.name}_tapvid.pkl`);
  await expect(panel.getByRole("status").filter({ hasText: "Saved" })).toContainText(`${fixture.tracks} tracks, 0 skipped`);
});
