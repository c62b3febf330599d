import { expect, test } from "@playwright/test";
import { adminApi, uniqueName } from "../helpers/api";
import { ADMIN_PASSWORD, ADMIN_USER, DEMO_DATASET } from "../helpers/env";

test("the admin sees the demo videos with thumbnails and sizes", async ({ page, request }) => {
  const api = await adminApi(request);
  const videos = await api.videosOf(DEMO_DATASET);
  expect(videos.length).toBeGreaterThanOrEqual(2);

  await page.goto("/");
  await expect(page.getByRole("banner")).toContainText("Admin");
  const demo = page.getByRole("region", { name: DEMO_DATASET, exact: true });
  await expect(demo).toBeVisible();
  for (const v of videos) {
    const card = demo.getByRole("link", { name: new RegExp(v.name) });
    await expect(card).toBeVisible();
    await expect(card).toContainText(`${v.num_frames} frames`);
    const thumb = card.locator("img");
    await expect(thumb).toHaveAttribute("src", `/api/videos/${v.id}/thumbnail`);
    // The thumbnail actually loaded (naturalWidth stays 0 for a broken image).
    await expect.poll(() => thumb.evaluate((img: HTMLImageElement) => img.naturalWidth)).toBeGreaterThan(0);
  }
});

test("a new dataset appears, and a duplicate name shows the server's error", async ({ page }) => {
  const name = uniqueName("e2e-ds");
  await page.goto("/");
  const form = page.getByRole("form", { name: "New dataset" });
  await form.getByLabel("Dataset name").fill(name);
  await form.getByRole("button", { name: "New dataset" }).click();
  await expect(page.getByRole("region", { name, exact: true })).toBeVisible();
  // The form clears the field once the creation has finished (after the list refreshed).
  await expect(form.getByLabel("Dataset name")).toHaveValue("");

  await form.getByLabel("Dataset name").fill(name);
  const [res] = await Promise.all([
    page.waitForResponse((r) => r.url().endsWith("/api/datasets") && r.request().method() === "POST"),
    form.getByRole("button", { name: "New dataset" }).click(),
  ]);
  expect(res.status()).toBe(409);
  const { detail } = (await res.json()) as { detail: string };
  await expect(form.getByRole("alert")).toHaveText(detail);
});

test("log out ends the session", async ({ browser, baseURL }) => {
  // A session of its own: logging out must not end the shared storage-state session.
  const context = await browser.newContext({ baseURL, storageState: undefined });
  const page = await context.newPage();
  await page.goto("/login");
  await page.getByLabel("Username").fill(ADMIN_USER);
  await page.getByLabel("Password").fill(ADMIN_PASSWORD);
  await page.getByRole("button", { name: "Log in" }).click();
  await page.getByRole("button", { name: "Log out" }).click();
  await expect(page).toHaveURL(/\/login$/);
  await page.goto("/");
  await expect(page).toHaveURL(/\/login$/);
  await context.close();
});
