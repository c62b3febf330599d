import { expect, test } from "@playwright/test";
import { ADMIN_PASSWORD, ADMIN_USER } from "../helpers/env";

test.describe("without a session", () => {
  test.use({ storageState: { cookies: [], origins: [] } });

  test("a protected page sends you to the login page and back", async ({ page }) => {
    await page.goto("/");
    await expect(page).toHaveURL(/\/login$/);
    await expect(page.getByRole("button", { name: "Log in" })).toBeVisible();
  });

  test("wrong credentials show the server's error detail", async ({ page }) => {
    await page.goto("/login");
    await page.getByLabel("Username").fill(ADMIN_USER);
    await page.getByLabel("Password").fill("definitely-not-the-password");
    const [res] = await Promise.all([
      page.waitForResponse((r) => r.url().endsWith("/api/auth/login")),
      page.getByRole("button", { name: "Log in" }).click(),
    ]);
    expect(res.status()).toBe(401);
    const { detail } = (await res.json()) as { detail: string };
    await expect(page.getByRole("alert")).toHaveText(detail);
    await expect(page).toHaveURL(/\/login$/);
  });
});

test.describe("deep links", () => {
  test.use({ storageState: { cookies: [], origins: [] } });

  test("logging in returns to the page that asked for it", async ({ page }) => {
    await page.goto("/videos/1?t=3");
    await expect(page).toHaveURL(/\/login\?next=/);
    await page.getByLabel("Username").fill(ADMIN_USER);
    await page.getByLabel("Password").fill(ADMIN_PASSWORD);
    await page.getByRole("button", { name: "Log in" }).click();
    await expect(page).toHaveURL(/\/videos\/1\?t=3$/);
    await expect(page.locator("canvas.frame-canvas")).toHaveAttribute("data-frame", "3");
  });
});
