import path from "node:path";
import { fileURLToPath } from "node:url";
import { defineConfig } from "@playwright/test";
import { chromium } from "./chromium";

/**
 * E2E suite against a real backend started by start-server.sh (fresh database with the demo
 * videos). Browsers cannot be downloaded here, so the system Chromium is used.
 */
const port = Number(process.env.TRACKLABEL_E2E_PORT ?? 8765);
const baseURL = process.env.E2E_BASE_URL ?? `http://127.0.0.1:${port}`;
const here = path.dirname(fileURLToPath(import.meta.url));
// Per port: several suites (or people) may run at once against different servers.
export const STORAGE_STATE = path.join(here, ".auth", `admin-${port}.json`);


export default defineConfig({
  testDir: "./tests",
  timeout: Number(process.env.E2E_TEST_TIMEOUT ?? 30_000),
  // Both can be raised for a run on a machine that is busy with other work (never in CI).
  expect: { timeout: Number(process.env.E2E_EXPECT_TIMEOUT ?? 5_000) },
  fullyParallel: true,
  forbidOnly: !!process.env.CI,
  retries: 0,
  workers: 2,
  reporter: [["list"]],
  outputDir: `test-results/${port}`,
  use: {
    baseURL,
    trace: "retain-on-failure",
    screenshot: "only-on-failure",
  },
  projects: [
    { name: "setup", testMatch: /.*\.setup\.ts/, use: chromium },
    {
      name: "chromium",
      testMatch: /.*\.spec\.ts/,
      testIgnore: /screenshots\.spec\.ts/,
      dependencies: ["setup"],
      use: { ...chromium, storageState: STORAGE_STATE },
    },
    // Opt-in (`npm run shots`): writes design screenshots to /tmp/shots.
    ...(process.env.SHOTS
      ? [
          {
            name: "shots",
            testMatch: /screenshots\.spec\.ts/,
            dependencies: ["setup"],
            use: { ...chromium, storageState: STORAGE_STATE },
          },
        ]
      : []),
  ],
  webServer: process.env.E2E_BASE_URL
    ? undefined
    : {
        command: "bash ./start-server.sh",
        url: `${baseURL}/healthz`,
        reuseExistingServer: !process.env.CI,
        timeout: 180_000,
        stdout: "pipe",
        stderr: "pipe",
        // SIGTERM lets start-server.sh stop uvicorn and delete its temporary var dir.
        gracefulShutdown: { signal: "SIGTERM", timeout: 10_000 },
        env: { TRACKLABEL_E2E_PORT: String(port) },
      },
});
