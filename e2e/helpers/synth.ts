import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { expect, type APIRequestContext } from "@playwright/test";

const here = path.dirname(fileURLToPath(import.meta.url));
const venv = path.join(here, "..", "..", ".venv", "bin");

export interface SynthSpec {
  seed: number;
  frames: number;
  width: number;
  height: number;
}

/** The demo videos of `tracklabel seed-demo` (backend/tracklabel/demo.py, DEMO_VIDEOS). */
export const SYNTH_ORBIT: SynthSpec = { seed: 1, frames: 96, width: 640, height: 360 };

/**
 * `tracklabel synth` regenerates a demo video exactly (frames and masks, deterministic per
 * seed). Returns a .zip of its frames (for an upload) and a .zip of its masks, both with
 * `<t>.png` at the root, stored uncompressed (PNG is compressed already).
 */
export function synthZips(spec: SynthSpec): { frames: Buffer; masks: Buffer } {
  const dir = mkdtempSync(path.join(tmpdir(), "tracklabel-e2e-synth-"));
  try {
    const out = path.join(dir, "video");
    execFileSync(
      path.join(venv, "tracklabel"),
      ["synth", out, "--seed", String(spec.seed), "--frames", String(spec.frames), "--size", `${spec.width}x${spec.height}`, "--stamp"],
      { stdio: ["ignore", "ignore", "pipe"] },
    );
    const zipDir = `
import sys, zipfile, pathlib
src, dst = pathlib.Path(sys.argv[1]), sys.argv[2]
with zipfile.ZipFile(dst, "w", zipfile.ZIP_STORED) as z:
    for p in sorted(src.glob("*.png"), key=lambda p: int(p.stem)):
        z.write(p, p.name)
`;
    const zip = (sub: string) => {
      const dst = path.join(dir, `${sub}.zip`);
      execFileSync(path.join(venv, "python"), ["-c", zipDir, path.join(out, sub), dst], { stdio: ["ignore", "ignore", "pipe"] });
      return readFileSync(dst);
    };
    return { frames: zip("frames"), masks: zip("masks") };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

/** Upload a .zip of frames into a dataset through the API; returns the new video. */
export async function uploadFrames(
  request: APIRequestContext,
  datasetId: number,
  name: string,
  zip: Buffer,
): Promise<{ id: number; name: string; num_frames: number; width: number; height: number }> {
  const me = (await (await request.get("/api/auth/me")).json()) as { csrf_token: string };
  const res = await request.post(`/api/datasets/${String(datasetId)}/videos`, {
    headers: { "X-CSRF-Token": me.csrf_token },
    multipart: { file: { name: `${name}.zip`, mimeType: "application/zip", buffer: zip }, name },
    timeout: 120_000,
  });
  expect(res.status(), await res.text()).toBe(201);
  return ((await res.json()) as { video: { id: number; name: string; num_frames: number; width: number; height: number } }).video;
}
