import type { Video } from "./api/types";

/** "1920×1080 · 180 frames · 30 fps" */
export function videoSummary(v: Pick<Video, "width" | "height" | "num_frames" | "fps">): string {
  const frames = `${v.num_frames} ${v.num_frames === 1 ? "frame" : "frames"}`;
  return `${v.width}×${v.height} · ${frames} · ${formatFps(v.fps)} fps`;
}

export function formatFps(fps: number): string {
  if (!Number.isFinite(fps) || fps <= 0) return "?";
  return Number.isInteger(fps) ? String(fps) : fps.toFixed(2).replace(/0+$/, "").replace(/\.$/, "");
}

/**
 * The frame counter of the video page. Frame indices are 0-based everywhere (FORMATS.md), so
 * the counter shows the index and the last index: "Frame 0 / 179" … "Frame 179 / 179".
 */
export function frameCounter(t: number, numFrames: number): string {
  return `Frame ${t} / ${Math.max(0, numFrames - 1)}`;
}

export function formatBytes(n: number): string {
  if (n < 1024) return `${n} B`;
  const units = ["KB", "MB", "GB"];
  let v = n / 1024;
  let i = 0;
  while (v >= 1024 && i < units.length - 1) {
    v /= 1024;
    i++;
  }
  return `${v.toFixed(v < 10 ? 1 : 0)} ${units[i] ?? "GB"}`;
}

export function formatDate(iso: string): string {
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleDateString(undefined, { dateStyle: "medium" });
}

export function formatDateTime(iso: string): string {
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString(undefined, { dateStyle: "medium", timeStyle: "medium" });
}
