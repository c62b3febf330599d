#!/usr/bin/env node
// Which Chromium the browser tests run on, decided before `make test` spends minutes on the
// rest: CHROMIUM_PATH if set; else a system Chromium or Chrome on PATH; else the one
// Playwright downloaded; else `npx playwright install chromium` (where the internet allows
// it); else one line saying what to install, and exit status 1.
//
//   node find-chromium.mjs             prints the executable's path (installs if needed)
//   node find-chromium.mjs --no-install  the lookup only (what playwright.config.ts uses)
import { spawnSync } from "node:child_process";
import { accessSync, constants, statSync } from "node:fs";
import { createRequire } from "node:module";
import path from "node:path";
import { fileURLToPath } from "node:url";

export const SYSTEM_NAMES = [
  "chromium",
  "chromium-browser",
  "google-chrome",
  "google-chrome-stable",
  "chrome",
];
export const MISSING_MESSAGE =
  "make test needs Chromium for the browser tests and found none: install it " +
  "(Debian/Ubuntu: apt-get install chromium) or set CHROMIUM_PATH to a Chromium or Chrome " +
  "executable";

const here = path.dirname(fileURLToPath(import.meta.url));

function isExecutable(file) {
  try {
    accessSync(file, constants.X_OK);
    return statSync(file).isFile();
  } catch {
    return false;
  }
}

function onPath(name) {
  for (const dir of (process.env.PATH ?? "").split(path.delimiter)) {
    if (dir && isExecutable(path.join(dir, name))) return path.join(dir, name);
  }
  return undefined;
}

function playwrightsOwn() {
  try {
    const require = createRequire(path.join(here, "package.json"));
    const file = require("playwright-core").chromium.executablePath();
    return isExecutable(file) ? file : undefined;
  } catch {
    return undefined; // playwright-core not installed (npm ci not run yet)
  }
}

/** The Chromium to use, or undefined; throws when CHROMIUM_PATH names no executable. */
export function findChromium() {
  const given = process.env.CHROMIUM_PATH;
  if (given) {
    if (!isExecutable(given)) throw new Error(`CHROMIUM_PATH=${given} is not an executable`);
    return given;
  }
  for (const name of SYSTEM_NAMES) {
    const found = onPath(name);
    if (found) return found;
  }
  return playwrightsOwn();
}

function install() {
  if (!onPath("npx")) return false;
  process.stderr.write("no Chromium found: trying `npx playwright install chromium`\n");
  const run = spawnSync("npx", ["playwright", "install", "chromium"], {
    cwd: here,
    stdio: ["ignore", "ignore", "pipe"],
    timeout: 600_000,
  });
  return run.status === 0;
}

function main() {
  let found;
  try {
    found = findChromium();
    if (!found && !process.argv.includes("--no-install") && install()) found = playwrightsOwn();
  } catch (error) {
    process.stderr.write(`${error.message}\n`);
    process.exit(1);
  }
  if (!found) {
    process.stderr.write(`${MISSING_MESSAGE}\n`);
    process.exit(1);
  }
  process.stdout.write(`${found}\n`);
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main();
