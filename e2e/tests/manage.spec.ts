import { expect, test } from "@playwright/test";
import { adminApi, uniqueName } from "../helpers/api";
import { makeAvi } from "../helpers/media";
import { uxShot } from "../helpers/shots";

/**
 * Issue 10 item 5 in the UI: rename and delete a video and a dataset, close a campaign, and a
 * delete refused while a worker holds a segment, then done anyway.
 */
test("an admin renames and deletes videos, datasets and campaigns", async ({ page, request, browser, baseURL }) => {
  test.setTimeout(60_000);
  const api = await adminApi(request);
  const me = (await (await request.get("/api/auth/me")).json()) as { csrf_token: string };
  const headers = { "X-CSRF-Token": me.csrf_token };
  const dataset = await api.createDataset(uniqueName("manage"));
  const upload = async (name: string) => {
    const up = await request.post(`/api/datasets/${String(dataset.id)}/videos`, {
      headers,
      multipart: { file: { name: `${name}.avi`, mimeType: "video/x-msvideo", buffer: makeAvi(4, 160, 96) } },
    });
    expect(up.status(), await up.text()).toBe(201);
    return ((await up.json()) as { video: { id: number } }).video.id;
  };
  const first = await upload("first");
  const second = await upload("second");
  const q = await request.post(`/api/videos/${String(second)}/queries`, { headers, data: { frame: 0, x: 40.5, y: 30.5 } });
  expect(q.status()).toBe(201);

  // ---- a video: rename, then delete (its frames stop being served) ------------------------
  await page.goto(`/videos/${String(first)}`);
  await page.getByRole("button", { name: "Rename" }).click();
  const rename = page.getByRole("form", { name: "Rename video" });
  await rename.getByLabel("New name").fill("street corner");
  await rename.getByRole("button", { name: "Save" }).click();
  await expect(page.getByRole("heading", { level: 1 })).toHaveText("street corner");
  await page.getByRole("button", { name: "Delete video" }).click();
  await expect(page.getByText("Delete “street corner” with its 4 frames, queries and labels? This cannot be undone.")).toBeVisible();
  await uxShot(page, "manage-delete-video.png");
  await page.getByRole("group", { name: "Delete video" }).getByRole("button", { name: "Delete", exact: true }).click();
  await expect(page).toHaveURL(new RegExp(`/datasets/${String(dataset.id)}$`));
  await expect(page.getByRole("list", { name: `Videos in ${dataset.name}` }).getByRole("link")).toHaveCount(1);
  expect((await request.get(`/api/videos/${String(first)}/frames/0`)).status()).toBe(404);

  // ---- a campaign with a worker mid-segment: close it, deletion refused, then forced -------
  const c = await request.post("/api/campaigns", { headers, data: { name: uniqueName("manage-c"), video_ids: [second] } });
  expect(c.status(), await c.text()).toBe(201);
  const campaign = (await c.json()) as { id: number; name: string; link: string };
  const worker = await browser.newContext({ baseURL, storageState: { cookies: [], origins: [] } });
  const token = new URL(campaign.link).pathname.split("/c/")[1] ?? "";
  const entered = await worker.request.post(`/api/phase1/enter/${token}`, { data: { params: { workerId: uniqueName("W") } } });
  expect(entered.status()).toBe(200);
  const wcsrf = ((await entered.json()) as { csrf_token: string }).csrf_token;
  expect((await worker.request.post(`/api/phase1/campaigns/${String(campaign.id)}/next`, { headers: { "X-CSRF-Token": wcsrf } })).status()).toBe(200);

  await page.goto(`/campaigns/${String(campaign.id)}`);
  await page.getByRole("button", { name: "Close campaign" }).click();
  await page.getByRole("group", { name: "Close campaign" }).getByRole("button", { name: "Close", exact: true }).click();
  await expect(page.getByRole("heading", { level: 1 })).toContainText("Closed");
  await expect(page.getByRole("button", { name: "Reopen campaign" })).toBeVisible();
  await page.getByRole("button", { name: "Delete campaign" }).click();
  await page.getByRole("group", { name: "Delete campaign" }).getByRole("button", { name: "Delete", exact: true }).click();
  const refusal = page.getByRole("alert").filter({ hasText: "working on" });
  await expect(refusal).toContainText(`1 person is working on campaign '${campaign.name}' right now`);
  await uxShot(page, "manage-campaign-refused.png");
  await refusal.getByRole("button", { name: "Delete anyway" }).click();
  await expect(page).toHaveURL(/\/campaigns$/);
  await expect(page.getByRole("link", { name: campaign.name })).toHaveCount(0);
  await worker.close();

  // ---- the dataset: rename, then delete ---------------------------------------------------
  await page.goto(`/datasets/${String(dataset.id)}`);
  await page.getByRole("button", { name: "Rename" }).click();
  const newName = uniqueName("renamed");
  await page.getByRole("form", { name: "Rename dataset" }).getByLabel("New name").fill(newName);
  await page.getByRole("form", { name: "Rename dataset" }).getByLabel("New name").press("Enter");
  await expect(page.getByRole("heading", { level: 1 })).toHaveText(newName);
  await page.getByRole("button", { name: "Delete dataset" }).click();
  await expect(page.getByText(`Delete “${newName}”, its 1 video with their frames, queries and labels? This cannot be undone.`)).toBeVisible();
  await uxShot(page, "manage-delete-dataset.png");
  await page.getByRole("group", { name: "Delete dataset" }).getByRole("button", { name: "Delete", exact: true }).click();
  await expect(page).toHaveURL(/\/$/);
  await expect(page.getByRole("heading", { name: newName })).toHaveCount(0);
  expect((await request.get(`/api/datasets/${String(dataset.id)}`)).status()).toBe(404);
  expect((await request.get(`/api/videos/${String(second)}/frames/0`)).status()).toBe(404);
});
