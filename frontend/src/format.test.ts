import { describe, expect, it } from "vitest";
import { formatBytes, formatFps, frameCounter, videoSummary } from "./format";

describe("format", () => {
  it("videoSummary", () => {
    expect(videoSummary({ width: 1920, height: 1080, num_frames: 180, fps: 30 })).toBe(
      "1920×1080 · 180 frames · 30 fps",
    );
    expect(videoSummary({ width: 64, height: 48, num_frames: 1, fps: 29.97 })).toBe("64×48 · 1 frame · 29.97 fps");
  });
  it.each([
    [30, "30"],
    [29.97, "29.97"],
    [12.5, "12.5"],
    [23.976, "23.98"],
    [0, "?"],
  ])("formatFps(%d) = %s", (fps, s) => {
    expect(formatFps(fps)).toBe(s);
  });
  it("frameCounter is 0-based and shows the last index", () => {
    expect(frameCounter(0, 180)).toBe("Frame 0 / 179");
    expect(frameCounter(179, 180)).toBe("Frame 179 / 179");
  });
  it.each([
    [10, "10 B"],
    [2048, "2.0 KB"],
    [5 * 1024 * 1024, "5.0 MB"],
    [300 * 1024 * 1024, "300 MB"],
  ])("formatBytes(%d) = %s", (n, s) => {
    expect(formatBytes(n)).toBe(s);
  });
});
