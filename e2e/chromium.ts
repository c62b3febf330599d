import { devices } from "@playwright/test";
import { findChromium } from "./find-chromium.mjs";

/**
 * The Chromium that find-chromium.mjs finds (CHROMIUM_PATH, else a system Chromium, else the
 * one Playwright downloaded); `make test` runs that lookup first and says what to install when
 * there is none. The flags keep it off the network it may have no access to.
 */
export const chromium = {
  ...devices["Desktop Chrome"],
  viewport: { width: 1280, height: 800 },
  launchOptions: {
    executablePath: findChromium(),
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
