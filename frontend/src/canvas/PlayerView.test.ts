import { describe, expect, it } from "vitest";
import { FrameCache } from "./FrameCache";
import { DEFAULT_BUDGET_BYTES, decoderWorkers, framesForBudget } from "./PlayerView";

describe("the player's bound on decoded frames", () => {
  it.each([
    [1280, 720, 72],
    [1920, 1080, 32],
    [3840, 2160, 8],
  ])("%i×%i: the cache holds at most %i frames, within the 256 MiB budget", (width, height, frames) => {
    const window = framesForBudget({ width, height }, DEFAULT_BUDGET_BYTES);
    const cache = new FrameCache<ImageBitmap>({
      numFrames: 1000,
      load: () => Promise.reject(new Error("not loaded in this test")),
      window,
      spare: 2,
      maxConcurrent: 4,
    });
    expect(cache.capacity).toBe(frames);
    expect(cache.capacity * width * height * 4).toBeLessThanOrEqual(DEFAULT_BUDGET_BYTES);
    cache.dispose();
  });
});

describe("the player's decoding workers", () => {
  it.each([
    [1, 1],
    [2, 1],
    [3, 2],
    [16, 2],
  ])("on %i cores: %i (a core is left to the page and the compositor)", (cores, workers) => {
    expect(decoderWorkers(cores)).toBe(workers);
  });
});
