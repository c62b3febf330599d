import { existsSync } from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { defineConfig } from "@playwright/test";
import { chromium } from "./chromium";

/**
 * Browser benchmarks (`npm run bench`): real Chromium against a real server started by
 * start-server.sh, like the e2e suite, but kept out of `npm test`. Its own default port, so a
 * benchmark can run beside the suite; TRACKLABEL_E2E_PORT overrides it (the admin session is
 * stored per port, by tests/auth.setup.ts).
 */
const port = Number(process.env.TRACKLABEL_E2E_PORT ?? 8766);
process.env.TRACKLABEL_E2E_PORT = String(port);
const baseURL = process.env.E2E_BASE_URL ?? `http://127.0.0.1:${port}`;
const here = path.dirname(fileURLToPath(import.meta.url));
const storageState = path.join(here, ".auth", `admin-${port}.json`);
// Frames as production serves them: nginx in front of the app (deploy/nginx.conf, serving the
// frame files itself), where nginx is installed; TRACKLABEL_E2E_PROXY=none for the app alone.
// Each benchmark prints who served its frames.
const nginxInstalled = ["/usr/sbin/nginx", "/usr/local/sbin/nginx", "/usr/bin/nginx"].some((p) => existsSync(p));
const proxy = process.env.TRACKLABEL_E2E_PROXY ?? (nginxInstalled ? "nginx" : "none");


export default defineConfig({
  testDir: "./bench",
  timeout: 600_000,
  expect: { timeout: 10_000 },
  fullyParallel: false,
  workers: 1,
  retries: 0,
  reporter: [["list"]],
  outputDir: "test-results/bench",
  use: { baseURL, trace: "off", screenshot: "off" },
  projects: [
    { name: "setup", testDir: "./tests", testMatch: /auth\.setup\.ts/, use: chromium },
    {
      name: "bench",
      testMatch: /.*\.bench\.ts/,
      dependencies: ["setup"],
      use: { ...chromium, storageState },
    },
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
        gracefulShutdown: { signal: "SIGTERM", timeout: 10_000 },
        env: { TRACKLABEL_E2E_PORT: String(port), TRACKLABEL_E2E_PROXY: proxy },
      },
});
