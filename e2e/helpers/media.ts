import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const python = path.join(here, "..", "..", ".venv", "bin", "python");

/**
 * A small MJPG AVI written with the backend's OpenCV. `keep` < 1 cuts the file, so that its
 * header claims more frames than decode (the backend ingests what decodes and warns).
 */
export function makeAvi(frames: number, width: number, height: number, keep = 1): Buffer {
  const dir = mkdtempSync(path.join(tmpdir(), "tracklabel-e2e-media-"));
  const out = path.join(dir, "clip.avi");
  const script = `
import sys, cv2, numpy as np
out, n, w, h, keep = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
vw = cv2.VideoWriter(out, cv2.VideoWriter_fourcc(*"MJPG"), 10, (w, h))
for i in range(n):
    f = np.zeros((h, w, 3), np.uint8)
    f[:, : (i + 1) * w // n] = (40, 160, 220)
    vw.write(f)
vw.release()
if keep < 1:
    data = open(out, "rb").read()
    open(out, "wb").write(data[: int(len(data) * keep)])
`;
  execFileSync(python, ["-c", script, out, String(frames), String(width), String(height), String(keep)], {
    stdio: ["ignore", "ignore", "pipe"],
  });
  try {
    return readFileSync(out);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}
