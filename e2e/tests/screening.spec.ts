import { expect, test } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { makeGoldClip } from "../helpers/gold";
import { canvasTransform, videoToClient } from "../helpers/phase1";
import { PLAYER, REFINER_PASSWORD, csrf, pointShown, refinerContext, waitSaved } from "../helpers/refine";
import { uxShot } from "../helpers/shots";

/**
 * Issue 11 item 4: the admin screens a candidate refiner on a gold video in the admin UI; the
 * candidate finds the screening on their refinement home (and no real work), refines the track
 * in the normal player; the admin sees the verdict against the threshold and promotes them, and
 * from then on the candidate's home lists the real queues.
 */

const N = 8;
const W = 320;
const H = 240;

test("an admin screens a candidate, the candidate refines in the player, the admin sees the pass and promotes", async ({
  browser,
  page,
  request,
  baseURL,
}) => {
  test.setTimeout(180_000);
  const headers = await csrf(request);
  const username = uniqueName("e2e-cand").slice(0, 60);
  const account = await request.post("/api/users", { headers, data: { username, password: REFINER_PASSWORD, role: "refiner" } });
  expect(account.status(), await account.text()).toBe(201);
  // Real work the candidate must not see until promoted.
  const realName = uniqueName("e2e-real-queue");
  const real = await request.post("/api/refine/queues", { headers, data: { name: realName } });
  expect(real.status(), await real.text()).toBe(201);
  const gold = makeGoldClip(N, W, H, 11);
  const clipName = uniqueName("screen-clip");
  const up = await request.post("/api/gold/import", {
    headers,
    multipart: {
      file: { name: `${clipName}.npz`, mimeType: "application/octet-stream", buffer: gold.npz },
      dataset: uniqueName("e2e-screen-gold"),
      fps: "30",
    },
  });
  expect(up.status(), await up.text()).toBe(201);

  // The admin starts the screening from the gold pages.
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.goto("/gold");
  await page.getByRole("navigation", { name: "Gold" }).getByRole("link", { name: "Screenings" }).click();
  await expect(page.getByRole("heading", { name: "Refiner screening" })).toBeVisible();
  await page.getByLabel(/^Candidate/).selectOption({ label: username });
  await page.getByRole("checkbox", { name: new RegExp(clipName) }).check();
  await expect(page.getByLabel(/^Pass at/)).toHaveValue("80");
  await page.getByRole("button", { name: "Start screening" }).click();
  await expect(page.getByRole("status").filter({ hasText: "Screening of" })).toContainText(`Screening of ${username} started (1 track)`);
  const card = page.getByRole("article", { name: username });
  await expect(card).toContainText("in progress: 0 of 1 track");
  await expect(card.getByRole("button", { name: "Promote" })).toBeDisabled();
  await uxShot(page, "screening-started-1280.png");

  // The candidate: only the screening on their home, refined in the normal player.
  const ctx = await refinerContext(browser, baseURL ?? "", username);
  const cand = await ctx.newPage();
  await cand.goto("/");
  const rows = cand.getByRole("region", { name: "Queues" }).getByRole("row");
  await expect(rows.filter({ hasText: /Screening/ })).toHaveCount(1);
  await expect(rows.filter({ hasText: realName })).toHaveCount(0);
  await rows.filter({ hasText: /Screening/ }).getByRole("button", { name: "Start refining" }).click();
  await expect(cand.locator(PLAYER)).toHaveAttribute("data-frame", "0", { timeout: 20_000 });
  const { points, occluded } = gold.track;
  for (let t = 1; t < N; t++) {
    // The gold clip's frames carry no stamp: the player's frame index says where it is.
    await cand.keyboard.press("d");
    await expect(cand.locator(PLAYER)).toHaveAttribute("data-frame", String(t));
    if (!occluded[t]) {
      const [x, y] = points[t] ?? [0, 0];
      const tr = await canvasTransform(cand, PLAYER);
      const client = videoToClient(tr, { x, y });
      await cand.mouse.click(client.x, client.y);
      const [sx, sy, sv] = await pointShown(cand);
      expect(sv).toBe(true);
      expect(Math.hypot(sx - x, sy - y)).toBeLessThan(0.05);
    } else if ((await pointShown(cand))[2]) {
      await cand.keyboard.press("h");
      expect((await pointShown(cand))[2]).toBe(false);
    }
  }
  await waitSaved(cand);
  await cand.setViewportSize({ width: 1024, height: 640 });
  await uxShot(cand, "screening-candidate-player-1024.png");
  const submit = cand.getByRole("button", { name: "Submit track" });
  await expect(submit).toBeEnabled();
  await submit.click();
  await expect(cand.getByText("Submitted", { exact: true })).toBeVisible();

  // The admin sees the verdict and promotes.
  await page.reload();
  await expect(card).toContainText("pass", { timeout: 15_000 });
  await expect(card.getByRole("table")).toContainText("100.0 %");
  await uxShot(page, "screening-pass-1280.png");
  await page.setViewportSize({ width: 1024, height: 640 });
  await uxShot(page, "screening-pass-1024.png");
  await card.getByRole("button", { name: "Promote" }).click();
  await expect(card).toContainText("promoted");
  await expect(card.getByRole("button", { name: "Promote" })).toHaveCount(0);
  const verdict = (await (await request.get("/api/screenings")).json()) as { candidate: { username: string }; passed: boolean; within_2: number; decision: string }[];
  const mine = verdict.find((s) => s.candidate.username === username);
  expect(mine?.passed).toBe(true);
  expect(mine?.within_2).toBe(100);
  expect(mine?.decision).toBe("promoted");
  await uxShot(page, "screening-promoted-1024.png");

  // Promoted: the real queue is on the candidate's home now.
  await cand.goto("/");
  await expect(cand.getByRole("region", { name: "Queues" }).getByRole("row").filter({ hasText: realName })).toHaveCount(1);
  await ctx.close();
});
