import { describe, expect, it } from "vitest";
import { FrameCache } from "./FrameCache";
import { DEFAULT_BUDGET_BYTES, FITTED_MAX_SCALE, decoderWorkers, fittedSize, framesForBudget, nextToFit } from "./PlayerView";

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
    // With the pre-scaled copies, at most FITTED_MAX_SCALE² more: 1.36 × the budget.
    const fitted = fittedSize({ width, height }, { width: 1034, height: 430 });
    const copy = fitted ? fitted.width * fitted.height * 4 : 0;
    expect(copy).toBeLessThanOrEqual(FITTED_MAX_SCALE ** 2 * width * height * 4 + 4 * (width + height));
    expect(cache.capacity * (width * height * 4 + copy)).toBeLessThanOrEqual(1.36 * DEFAULT_BUDGET_BYTES);
    cache.dispose();
  });
});

describe("the pre-scaled copies (fittedSize)", () => {
  it("are the size the frame is drawn at fit zoom, rounded to whole pixels", () => {
    // 1920×1080 in a 1034×430 canvas: height-bound, scale 430 / 1080
    expect(fittedSize({ width: 1920, height: 1080 }, { width: 1034, height: 430 })).toEqual({ width: 764, height: 430 });
    expect(fittedSize({ width: 1280, height: 720 }, { width: 1034, height: 430 })).toEqual({ width: 764, height: 430 });
  });

  it("are not made when fit zoom shrinks the frame little (a plain draw costs the same)", () => {
    expect(fittedSize({ width: 1280, height: 720 }, { width: 1280, height: 800 })).toBeNull();
    expect(fittedSize({ width: 640, height: 360 }, { width: 1034, height: 430 })).toBeNull();
    expect(fittedSize({ width: 1920, height: 1080 }, { width: 0, height: 0 })).toBeNull();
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

describe("which frame gets its fit-size copy next (nextToFit)", () => {
  const all = () => true;
  it("is the cursor's, then the next step stops ahead, then the neighbours", () => {
    const five = { direction: 1 as const, step: 5, playing: false };
    const order: number[] = [];
    const done = new Set<number>();
    for (let k = 0; k < 5; k++) {
      const next = nextToFit(100, five, 20, 600, (i) => !done.has(i));
      if (next === null) break;
      order.push(next);
      done.add(next);
    }
    expect(order).toEqual([100, 105, 101, 99, 110]);
    expect(nextToFit(100, { direction: -1, step: 1, playing: false }, 20, 600, (i) => i !== 100)).toBe(99);
  });

  it("is none when every frame of the window has one", () => {
    expect(nextToFit(3, { direction: 1, step: 1, playing: false }, 4, 5, (i) => i > 4)).toBeNull();
    expect(nextToFit(0, { direction: 1, step: 1, playing: false }, 4, 5, all)).toBe(0);
  });
});
