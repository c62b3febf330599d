import { execFileSync } from "node:child_process";
import { mkdirSync } from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { expect, test, type APIRequestContext } from "@playwright/test";
import { adminApi, uniqueName } from "../helpers/api";
import { synthZips, uploadFrames, type SynthSpec } from "../helpers/synth";

const here = path.dirname(fileURLToPath(import.meta.url));
const python = path.join(here, "..", "..", ".venv", "bin", "python");
const SPEC: SynthSpec = { seed: 4, frames: 12, width: 320, height: 192 };
// An import is an upload plus decoding on the server, slower when the suite runs in parallel.
const IMPORT_MS = 30_000;

/** The masks zip reduced to its frame-0 member (a "stray" zip that covers one frame). */
function onlyFrameZero(masks: Buffer): Buffer {
  const script = `
import io, sys, zipfile
src = zipfile.ZipFile(io.BytesIO(sys.stdin.buffer.read()))
out = io.BytesIO()
with zipfile.ZipFile(out, "w") as z:
    z.writestr("0.png", src.read("0.png"))
sys.stdout.buffer.write(out.getvalue())
`;
  return execFileSync(python, ["-c", script], { input: masks });
}

async function objectFrames(request: APIRequestContext, videoId: number): Promise<number[]> {
  const objects = (await (await request.get(`/api/videos/${String(videoId)}/objects`)).json()) as {
    frames_present: number;
  }[];
  return objects.map((o) => o.frames_present);
}

test("a mask re-import that lacks frames asks before emptying them, and keeps them on request", async ({
  page,
  request,
}) => {
  const api = await adminApi(request);
  const { frames, masks } = synthZips(SPEC);
  const dataset = await api.createDataset(uniqueName("reimport"));
  const video = await uploadFrames(request, dataset.id, "reimport", frames);
  await page.goto(`/videos/${String(video.id)}`);

  const maskForm = page.getByRole("form", { name: "Import masks" });
  const file = maskForm.getByLabel("Masks (.zip)");
  await file.setInputFiles({ name: "masks.zip", mimeType: "application/zip", buffer: masks });
  await maskForm.getByRole("button", { name: "Import masks" }).click();
  await expect(page.getByRole("status").filter({ hasText: "Imported" })).toContainText(
    `from ${String(SPEC.frames)} mask frames.`,
    { timeout: IMPORT_MS },
  );
  const before = await objectFrames(request, video.id);
  expect(before.length).toBe(3);

  // A zip with one member: refused until the admin chooses.
  await file.setInputFiles({ name: "stray.zip", mimeType: "application/zip", buffer: onlyFrameZero(masks) });
  await maskForm.getByRole("button", { name: "Import masks" }).click();
  const choice = page.getByRole("alert", { name: "Masks would be lost" });
  await expect(choice).toContainText(`masks for 1 frame, but ${String(SPEC.frames - 1)} other frames with objects`, {
    timeout: IMPORT_MS,
  });
  await expect(choice).toContainText(`1–${String(SPEC.frames - 1)}`);
  expect(await objectFrames(request, video.id)).toEqual(before); // nothing changed yet
  const shots = process.env.SHOTS_DIR_MASKS;
  if (shots) {
    mkdirSync(shots, { recursive: true });
    for (const [w, h] of [
      [1024, 640],
      [1280, 800],
    ] as const) {
      await page.setViewportSize({ width: w, height: h });
      await choice.scrollIntoViewIfNeeded();
      await page.screenshot({ path: path.join(shots, `choice-${String(w)}.png`) });
    }
  }

  await choice.getByRole("button", { name: "Keep their current masks" }).click();
  await expect(page.getByRole("status").filter({ hasText: "Imported" })).toContainText(
    `from 1 mask frames; ${String(SPEC.frames - 1)} other frames kept their masks.`,
    { timeout: IMPORT_MS },
  );
  await expect(choice).toBeHidden();
  expect(await objectFrames(request, video.id)).toEqual(before); // frame 0's new mask is the old one

  // Clear: the one-file zip becomes the whole set.
  await file.setInputFiles({ name: "stray.zip", mimeType: "application/zip", buffer: onlyFrameZero(masks) });
  await maskForm.getByRole("button", { name: "Import masks" }).click();
  await choice.getByRole("button", { name: "Clear them" }).click({ timeout: IMPORT_MS });
  await expect(page.getByRole("status").filter({ hasText: "Imported" })).toContainText(
    `${String(SPEC.frames - 1)} other frames were cleared.`,
    { timeout: IMPORT_MS },
  );
  const after = await objectFrames(request, video.id);
  expect(after.every((n) => n <= 1) && after.some((n) => n === 1)).toBe(true);
});
