import { devices } from "@playwright/test";

/**
 * Debian's Chromium, as every Playwright run here uses it (browsers cannot be downloaded on
 * this machine). The flags keep it off the network it has no access to.
 */
export const chromium = {
  ...devices["Desktop Chrome"],
  viewport: { width: 1280, height: 800 },
  launchOptions: {
    executablePath: process.env.CHROMIUM_PATH ?? "/usr/bin/chromium",
    args: [
      "--no-sandbox",
      "--disable-gpu",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
      "--no-first-run",
      "--disable-quic",
    ],
  },
};
