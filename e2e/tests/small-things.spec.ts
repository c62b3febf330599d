import { expect, test, type APIRequestContext, type Page } from "@playwright/test";
import { uniqueName } from "../helpers/api";
import { createLabelledDataset, type LabelledDataset } from "../helpers/labelled";
import { createPhase1Fixture } from "../helpers/phase1";
import { uxShot } from "../helpers/shots";

/**
 * Issue 10 item 7, in real Chromium: the shortcuts dialog keeps the keyboard focus and gives it
 * back; a crowd worker who leaves the task page (the logo, `/`, a wrong address) gets back to
 * the same task; the admin pages load without a console warning or error and never scroll
 * sideways at 1024×640 (a screenshot of each, to look at).
 */

async function csrf(request: APIRequestContext): Promise<Record<string, string>> {
  const me = await request.get("/api/auth/me");
  return { "X-CSRF-Token": ((await me.json()) as { csrf_token: string }).csrf_token };
}

/** Where the focus is: inside the open dialog, or the text of the element that has it. */
async function focusIn(page: Page): Promise<{ inDialog: boolean; text: string }> {
  return page.evaluate(() => {
    const a = document.activeElement;
    return { inDialog: !!a?.closest('[role="dialog"]'), text: (a?.textContent ?? "").trim() };
  });
}

async function expectTrapped(page: Page) {
  const dialog = page.getByRole("dialog", { name: "Keyboard shortcuts" });
  await expect(dialog).toBeVisible();
  await expect(dialog.getByRole("button", { name: "Close" })).toBeFocused();
  for (const key of ["Tab", "Tab", "Tab", "Shift+Tab", "Shift+Tab", "Shift+Tab", "Shift+Tab"]) {
    await page.keyboard.press(key);
    expect((await focusIn(page)).inDialog, `after ${key} the focus is still in the dialog`).toBe(true);
  }
}

test.describe("the shortcuts dialog", () => {
  test("on the admin video page: opened from the keyboard, Tab and Shift+Tab stay inside, Escape gives the focus back", async ({
    page,
    request,
  }) => {
    const fx = await createPhase1Fixture(request, await csrf(request), uniqueName("e2e-focus"), {
      numFrames: 6,
      width: 320,
      height: 180,
      queryFrame: 0,
      segmentLength: -1,
    });
    await page.goto(`/videos/${fx.videoId}`);
    await expect(page.getByRole("heading", { level: 1, name: "clip" })).toBeVisible();
    const opener = page.getByRole("button", { name: /^Shortcuts/ });
    await opener.focus();
    await page.keyboard.press("Enter");
    await expectTrapped(page);
    await page.keyboard.press("Escape");
    await expect(page.getByRole("dialog")).toHaveCount(0);
    await expect(opener).toBeFocused();
  });

  test("on the worker page: opened with ?, the focus stays inside and goes back to where it was", async ({ browser, baseURL, request }) => {
    const fx = await createPhase1Fixture(request, await csrf(request), uniqueName("e2e-focus-w"), {
      numFrames: 6,
      width: 320,
      height: 180,
      queryFrame: 0,
      segmentLength: 0,
    });
    const context = await browser.newContext({ baseURL, viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    await page.goto(`${new URL(fx.campaign.link).pathname}?PROLIFIC_PID=${uniqueName("focus")}`);
    await expect(page.locator("canvas.pair-current-canvas")).toHaveAttribute("data-frame", "1");
    const opener = page.getByRole("button", { name: /^Shortcuts/ });
    await opener.focus();
    await page.keyboard.press("?");
    await expectTrapped(page);
    await page.keyboard.press("Escape");
    await expect(page.getByRole("dialog")).toHaveCount(0);
    await expect(opener).toBeFocused();
    // The dialog's Close button does the same.
    await page.keyboard.press("?");
    await page.getByRole("dialog").getByRole("button", { name: "Close" }).click();
    await expect(opener).toBeFocused();
    await context.close();
  });
});

test("a crowd worker who leaves the task page (the logo, /, a wrong address) gets back to the same task", async ({ browser, baseURL, request }) => {
  test.setTimeout(60_000);
  const fx = await createPhase1Fixture(request, await csrf(request), uniqueName("e2e-logo"), {
    numFrames: 8,
    width: 320,
    height: 180,
    queryFrame: 0,
    segmentLength: 0,
  });
  const context = await browser.newContext({ baseURL, viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const mturk = new URLSearchParams({ workerId: uniqueName("LOGO"), assignmentId: uniqueName("A"), hitId: "H1", turkSubmitTo: "https://workersandbox.mturk.com" });
  await page.goto(`${new URL(fx.campaign.link).pathname}?${mturk.toString()}`);
  await expect(page).toHaveURL(new RegExp(`/work/${fx.campaign.id}\\?`));
  const current = page.locator("canvas.pair-current-canvas");
  await expect(current).toHaveAttribute("data-frame", "1");
  // Two answers (Hidden, twice), saved.
  await page.keyboard.press("h");
  await expect(current).toHaveAttribute("data-frame", "2");
  await page.keyboard.press("h");
  await expect(current).toHaveAttribute("data-frame", "3");
  const answered = page.getByTestId("answered-count");
  await expect(answered).toHaveText("2 of 7 frames answered");
  await expect(page.getByRole("status", { name: "Save status" })).toHaveText("Saved");
  const workUrl = page.url();

  const backToTask = async (how: string) => {
    await expect(page, how).toHaveURL(workUrl);
    await expect(answered, how).toHaveText("2 of 7 frames answered");
    await expect(current, how).toHaveAttribute("data-frame", "3");
  };
  const logo = page.getByRole("link", { name: "Tracklabel: back to your task" });
  await logo.click();
  await backToTask("the logo on the task page");
  await page.goto("/");
  await backToTask("the start page /");
  await page.goto("/no-such-page");
  await expect(page.getByRole("heading", { name: "Page not found" })).toBeVisible();
  await logo.click();
  await backToTask("the logo on another page");
  await context.close();
});

interface AdminFixture {
  data: LabelledDataset;
  campaign: { id: number; name: string };
}

// One labelled dataset (with its campaign) per worker process, shared by the two page tours.
let adminFixture: Promise<AdminFixture> | null = null;

function adminData(request: APIRequestContext, baseURL: string): Promise<AdminFixture> {
  adminFixture ??= (async () => {
    const data = await createLabelledDataset(request, baseURL, "e2e-pages");
    const campaigns = (await (await request.get("/api/campaigns")).json()) as { id: number; name: string; video_ids: number[] }[];
    const campaign = campaigns.find((c) => c.video_ids.includes(data.video.id));
    if (!campaign) throw new Error("the labelled dataset's campaign is missing");
    return { data, campaign };
  })();
  return adminFixture;
}

function adminPages(fx: AdminFixture): { name: string; path: string; h1: string | RegExp }[] {
  const { dataset, video } = fx.data;
  return [
    { name: "home", path: "/", h1: "Datasets" },
    { name: "campaigns", path: "/campaigns", h1: "Campaigns" },
    { name: "campaign", path: `/campaigns/${fx.campaign.id}`, h1: new RegExp(`^${fx.campaign.name}`) },
    { name: "accounts", path: "/accounts", h1: "Accounts" },
    { name: "gold", path: "/gold", h1: "Gold videos" },
    { name: "refine-queues", path: "/refine/queues", h1: "Refinement queues" },
    { name: "dataset", path: `/datasets/${dataset.id}`, h1: dataset.name },
    { name: "stats", path: `/datasets/${dataset.id}/stats`, h1: `Statistics of ${dataset.name}` },
    { name: "video", path: `/videos/${video.id}`, h1: video.name },
    { name: "review", path: `/videos/${video.id}/review`, h1: `Review tracks of ${video.name}` },
  ];
}

/** A fresh load of `path`, until its h1 is shown and nothing is loading any more. */
async function load(page: Page, path: string, h1: string | RegExp) {
  await page.goto(path);
  await expect(page.getByRole("heading", { level: 1, name: h1 })).toBeVisible();
  await expect(page.locator(".spinner")).toHaveCount(0);
}

test("the admin pages load without a console warning or error", async ({ page, request, baseURL }) => {
  test.setTimeout(120_000);
  const fx = await adminData(request, baseURL ?? "");
  const messages: string[] = [];
  let at = "";
  page.on("console", (m) => {
    if (m.type() === "warning" || m.type() === "error") messages.push(`${at}: [${m.type()}] ${m.text()}`);
  });
  page.on("pageerror", (e) => messages.push(`${at}: [pageerror] ${e.message}`));
  const pages = adminPages(fx);
  for (const p of pages) {
    at = p.path;
    await load(page, p.path, p.h1);
  }
  expect(messages).toEqual([]);
  console.log(`small-things: ${pages.length} admin pages loaded, ${messages.length} console warnings or errors`);
});

test("no admin page scrolls sideways at 1024×640", async ({ page, request, baseURL }) => {
  test.setTimeout(120_000);
  const fx = await adminData(request, baseURL ?? "");
  await page.setViewportSize({ width: 1024, height: 640 });
  const widths: string[] = [];
  for (const p of adminPages(fx)) {
    await load(page, p.path, p.h1);
    const m = await page.evaluate(() => {
      const doc = document.documentElement;
      // What sticks out, to name in a failure.
      const wide = [...document.querySelectorAll<HTMLElement>("body *")]
        .filter((el) => el.getBoundingClientRect().right > doc.clientWidth + 0.5)
        .slice(0, 5)
        .map((el) => `${el.tagName.toLowerCase()}.${[...el.classList].join(".")}`);
      return { scroll: doc.scrollWidth, client: doc.clientWidth, wide };
    });
    widths.push(`${p.name} ${m.scroll}/${m.client}`);
    await uxShot(page, `small-things-1024-${p.name}.png`, { fullPage: true });
    expect.soft(m.scroll, `${p.path} scrolls sideways: ${m.wide.join(", ")}`).toBeLessThanOrEqual(m.client);
  }
  console.log(`small-things at 1024×640 (scrollWidth/clientWidth): ${widths.join(", ")}`);
});
