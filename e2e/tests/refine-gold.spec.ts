import { expect, test } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { makeGoldClip } from "../helpers/gold";
import { createPhase1Fixture } from "../helpers/phase1";
import { REFINER_PASSWORD, csrf, labelPhase1, refinerContext } from "../helpers/refine";
import { uxShot } from "../helpers/shots";

/**
 * Issue 11 item 2 in the admin UI: a refinement queue made with a gold video and a gold share
 * queues a dataset's tracks with the gold copy's among them; its page says how much gold it
 * holds and warns that the gold video's name would tell refiners; a refiner's home counts the
 * real and the gold tracks alike.
 */

const N = 8;
const W = 320;
const H = 240;

test("an admin makes a refinement queue with gold; the refiner's home counts gold and real alike", async ({ browser, page, request, baseURL }) => {
  test.setTimeout(120_000);
  const headers = await csrf(request);
  const fx = await createPhase1Fixture(request, headers, uniqueName("e2e-rq"), { numFrames: N, width: W, height: H, queryFrame: 0, segmentLength: 0 });
  const { points, occluded } = fx.clip.track;
  await labelPhase1(baseURL ?? "", fx.campaign, (frame) => ({
    frame,
    visible: !occluded[frame],
    x: occluded[frame] ? null : (points[frame]?.[0] ?? 0),
    y: occluded[frame] ? null : (points[frame]?.[1] ?? 0),
  }));
  const gold = makeGoldClip(N, W, H, 13);
  const clipName = uniqueName("kubric-clip");
  const up = await request.post("/api/gold/import", {
    headers,
    multipart: {
      file: { name: `${clipName}.npz`, mimeType: "application/octet-stream", buffer: gold.npz },
      dataset: uniqueName("e2e-rq-gold"),
      fps: "30",
    },
  });
  expect(up.status(), await up.text()).toBe(201);

  await page.setViewportSize({ width: 1280, height: 800 });
  await page.goto("/refine/queues");
  const queueName = uniqueName("e2e-gold-queue");
  await page.getByLabel("Name").fill(queueName);
  await page.getByLabel("Queue every track of a dataset").selectOption({ label: fx.datasetName });
  await page.getByRole("checkbox", { name: new RegExp(clipName) }).check();
  await page.getByLabel(/^Gold share/).fill("50");
  await uxShot(page, "refine-gold-form-1280.png");
  await page.getByRole("button", { name: "Create queue" }).click();
  await expect(page.getByRole("status").filter({ hasText: queueName })).toContainText("1 tracks queued");
  const row = page.getByRole("row").filter({ hasText: queueName });
  await expect(row).toContainText("50 %");
  // The real track and the gold copy's track.
  await expect(row.getByRole("cell").nth(2)).toHaveText("2");
  await row.getByRole("link", { name: queueName }).click();
  await expect(page.getByText("1 gold video at 50 %")).toBeVisible();
  await expect(page.getByRole("rowheader", { name: new RegExp(clipName) })).toContainText("gold");
  await expect(page.getByRole("rowheader", { name: "clip", exact: true })).toBeVisible();
  const warning = page.getByRole("alert").filter({ hasText: "Refiners could tell gold apart" });
  await expect(warning).toContainText(`gold video '${clipName}': refiners are shown its name`);
  await page.setViewportSize({ width: 1024, height: 640 });
  await uxShot(page, "refine-gold-queue-1024.png");

  const username = uniqueName("e2e-rq-refiner").slice(0, 60);
  const account = await request.post("/api/users", { headers, data: { username, password: REFINER_PASSWORD, role: "refiner" } });
  expect(account.status(), await account.text()).toBe(201);
  const ctx = await refinerContext(browser, baseURL ?? "", username, { width: 1024, height: 640 });
  const home = await ctx.newPage();
  await home.goto("/");
  const listed = home.getByRole("region", { name: "Queues" }).getByRole("row").filter({ hasText: queueName });
  await expect(listed.getByRole("cell").nth(1)).toHaveText("2");
  await uxShot(home, "refine-gold-home-1024.png");
  await ctx.close();
});
