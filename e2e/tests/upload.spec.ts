import { expect, test } from "@playwright/test";
import { adminApi, uniqueName } from "../helpers/api";
import { makeAvi } from "../helpers/media";

test("uploading a file that is not a video shows the server's error message", async ({ page, request }) => {
  const dataset = await (await adminApi(request)).createDataset(uniqueName("e2e-upload"));
  await page.goto("/");
  const section = page.getByRole("region", { name: dataset.name, exact: true });
  await section.getByLabel("Video file").setInputFiles({
    name: "notes.txt",
    mimeType: "text/plain",
    buffer: Buffer.from("this is not a video\n"),
  });
  const [res] = await Promise.all([
    page.waitForResponse(
      (r) => r.request().method() === "POST" && r.url().endsWith(`/api/datasets/${dataset.id}/videos`),
    ),
    section.getByRole("button", { name: "Upload" }).click(),
  ]);
  expect(res.status()).toBeGreaterThanOrEqual(400);
  expect(res.status()).toBeLessThan(500);
  const body = (await res.json()) as { error: string; detail: string };
  const alert = section.getByRole("alert");
  await expect(alert).toContainText(body.detail);
  await expect(section).toContainText("No videos in this dataset yet.");
});

test("a video that decodes to nothing is refused with a clear message", async ({ page, request }) => {
  const dataset = await (await adminApi(request)).createDataset(uniqueName("e2e-upload"));
  await page.goto("/");
  const section = page.getByRole("region", { name: dataset.name, exact: true });
  await section.getByLabel("Video file").setInputFiles({
    name: "broken.mp4",
    mimeType: "video/mp4",
    buffer: Buffer.from("definitely not an mp4 container"),
  });
  const [res] = await Promise.all([
    page.waitForResponse(
      (r) => r.request().method() === "POST" && r.url().endsWith(`/api/datasets/${dataset.id}/videos`),
    ),
    section.getByRole("button", { name: "Upload" }).click(),
  ]);
  expect(res.status()).toBeGreaterThanOrEqual(400);
  const { detail } = (await res.json()) as { detail: string };
  await expect(section.getByRole("alert")).toContainText(detail);
});

test("a cut-off video is ingested with the server's warning, and the list refreshes", async ({ page, request }) => {
  const dataset = await (await adminApi(request)).createDataset(uniqueName("e2e-upload"));
  await page.goto("/");
  const section = page.getByRole("region", { name: dataset.name, exact: true });
  await section.getByLabel("Video file").setInputFiles({
    name: "cut-off.avi",
    mimeType: "video/x-msvideo",
    buffer: makeAvi(20, 160, 120, 0.6),
  });
  const [res] = await Promise.all([
    page.waitForResponse(
      (r) => r.request().method() === "POST" && r.url().endsWith(`/api/datasets/${dataset.id}/videos`),
    ),
    section.getByRole("button", { name: "Upload" }).click(),
  ]);
  expect(res.status()).toBe(201);
  const body = (await res.json()) as { video: { name: string; num_frames: number }; warnings: string[] };
  expect(body.warnings.length).toBeGreaterThan(0);
  const status = section.getByRole("status").filter({ hasText: "Added" });
  await expect(status).toContainText(body.video.name);
  for (const w of body.warnings) await expect(section.getByRole("list", { name: "Upload warnings" })).toContainText(w);
  const card = section.getByRole("link", { name: new RegExp(body.video.name) });
  await expect(card).toContainText(`160×120 · ${body.video.num_frames} frames`);
  await expect(section).toContainText("1 video ·");
});
