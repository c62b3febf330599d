import { expect, test } from "@playwright/test";
import { adminApi, uniqueName } from "../helpers/api";

test.describe("worker link", () => {
  test("opens a worker session and greets the worker by name", async ({ browser, baseURL, request }) => {
    const name = uniqueName("Worker");
    const worker = await (await adminApi(request)).createWorker(name);
    const path = new URL(worker.link).pathname;
    const context = await browser.newContext({ baseURL });
    const page = await context.newPage();
    await page.goto(path);
    await expect(page.getByRole("heading", { name: `Welcome, ${name}` })).toBeVisible();
    await expect(page.getByRole("banner")).toContainText("Worker");
    await context.close();
  });

  test("a forged link says so", async ({ browser, baseURL }) => {
    const context = await browser.newContext({ baseURL });
    const page = await context.newPage();
    await page.goto("/w/not-a-real-token");
    await expect(page.getByRole("heading", { name: "This link does not work" })).toBeVisible();
    await expect(page.getByRole("alert")).not.toBeEmpty();
    await context.close();
  });
});
