import { expect, test } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { uxShot } from "../helpers/shots";

/**
 * Issue 8 item 1 / issue 10 item 5: an admin creates a refiner in the UI, the refiner logs in,
 * the admin disables the account and the refiner's open page loses its session at once (the
 * next request goes to the login page), then the admin re-enables it.
 */
test("an admin creates, disables and re-enables a refiner in the UI", async ({ page, browser, baseURL }) => {
  const username = uniqueName("rita").replace(/-/g, "_");
  const password = "refiner-password-1";
  await page.goto("/");
  await page.getByRole("navigation", { name: "Main" }).getByRole("link", { name: "Accounts" }).click();
  await expect(page.getByRole("heading", { name: "Accounts", level: 1 })).toBeVisible();

  const form = page.getByRole("form", { name: "New staff account" });
  await form.getByLabel("Username").fill(username);
  await form.getByLabel("Display name").fill("Rita Refiner");
  await form.getByLabel("Role").selectOption("refiner");
  await form.getByLabel("Password").fill(password);
  await form.getByRole("button", { name: "Create account" }).click();
  await expect(form.getByRole("status")).toHaveText(`Refiner ${username} can now log in.`);
  const staff = page.getByRole("table", { name: "Staff accounts" });
  const row = staff.getByRole("row").filter({ hasText: "Rita Refiner" });
  await expect(row).toContainText("Refiner");
  await expect(row).toContainText("Active");

  // The refiner logs in elsewhere and lands on their refinement home.
  const other = await browser.newContext({ baseURL, storageState: { cookies: [], origins: [] } });
  const r = await other.newPage();
  await r.goto("/login");
  await r.getByLabel("Username").fill(username);
  await r.getByLabel("Password").fill(password);
  await r.getByRole("button", { name: "Log in" }).click();
  await expect(r.getByRole("heading", { name: "Refinement", level: 1 })).toBeVisible();
  await expect(r.getByRole("banner")).toContainText("Rita Refiner");

  // Disable: the question first, then it is done.
  await row.getByRole("button", { name: "Disable Rita Refiner" }).click();
  await expect(row.getByText("Sign out everywhere and block?")).toBeVisible();
  await uxShot(page, "accounts-confirm-disable.png", { fullPage: true });
  await row.getByRole("button", { name: "Disable", exact: true }).click();
  await expect(row).toContainText("Disabled");
  await expect(row.getByRole("button", { name: "Re-enable Rita Refiner" })).toBeVisible();

  // The refiner's session ended: the next page load goes to the login page; logging in is refused.
  await r.reload();
  await expect(r).toHaveURL(/\/login/);
  await r.getByLabel("Username").fill(username);
  await r.getByLabel("Password").fill(password);
  await r.getByRole("button", { name: "Log in" }).click();
  await expect(r.getByRole("alert")).toHaveText(/disabled/i);

  await row.getByRole("button", { name: "Re-enable Rita Refiner" }).click();
  await expect(row).toContainText("Active");
  await r.getByRole("button", { name: "Log in" }).click();
  await expect(r.getByRole("heading", { name: "Refinement", level: 1 })).toBeVisible();
  await expect(r.getByRole("banner")).toContainText("Rita Refiner");
  await other.close();

  // A worker with a personal link, listed with it; the admin cannot disable themselves.
  const workerName = uniqueName("Ada");
  const wf = page.getByRole("form", { name: "New worker with a personal link" });
  await wf.getByLabel("Worker name").fill(workerName);
  await wf.getByRole("button", { name: "Create worker" }).click();
  const created = await wf.getByLabel(`Link for ${workerName}`).inputValue();
  await page.getByRole("searchbox", { name: "Search" }).fill(workerName);
  const workers = page.getByRole("table", { name: "Crowd worker accounts" });
  await expect(workers.getByRole("row")).toHaveCount(2);
  await workers.getByRole("button", { name: `Show the link of ${workerName}` }).click();
  await expect(workers.getByLabel(`Personal link of ${workerName}`)).toHaveValue(created);
  const me = staff.getByRole("row").filter({ hasText: "(you)" });
  await expect(me.getByRole("button", { name: /Disable/ })).toHaveCount(0);
  await uxShot(page, "accounts.png", { fullPage: true });
});
