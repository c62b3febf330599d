import { afterEach, describe, expect, it, vi } from "vitest";
import { fakeCanvas } from "./fakeCanvas.testing";
import { DecoderPool } from "./decoderPool";
import { FrameCache } from "./FrameCache";
import { DEFAULT_BUDGET_BYTES, FITTED_MAX_SCALE, PlayerView, decoderWorkers, fittedSize, framesForBudget, nextToFit } from "./PlayerView";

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

/** Decoding workers by hand: the test answers each load (or a cancelled one that was decoding). */
function handWorkers() {
  const asked: { id: number; url: string }[] = [];
  const cancelled = new Set<number>();
  let listener: ((e: MessageEvent) => void) | null = null;
  const worker = {
    postMessage: (msg: { id: number; url?: string; cancel?: boolean }) => {
      if (msg.cancel) cancelled.add(msg.id);
      else asked.push({ id: msg.id, url: msg.url ?? "" });
    },
    addEventListener: (_type: string, fn: (e: MessageEvent) => void) => {
      listener = fn;
    },
    terminate: vi.fn(),
  };
  // DecoderPool uses workers only where the Worker constructor exists (node has none).
  vi.stubGlobal("Worker", function Worker() {
    return worker;
  });
  const pool = new DecoderPool((t) => `/f/${String(t)}`, 1, () => worker as unknown as Worker);
  const idOf = (t: number) => asked.filter((a) => a.url === `/f/${String(t)}`).at(-1)?.id ?? -1;
  return {
    pool,
    cancelled,
    idOf,
    /** The frames asked for so far, in order. */
    asked: () => asked.map((a) => a.url),
    /** The worker's answer for frame t: a bitmap tagged with it. */
    answer: async (t: number) => {
      const id = idOf(t);
      listener?.({ data: { id, bitmap: { width: 640, height: 360, frame: t, close: vi.fn() } } } as unknown as MessageEvent);
      await new Promise((r) => setTimeout(r, 0));
    },
  };
}

/** A player on a 640×360 canvas whose frames come from handWorkers(). */
function handPlayer(video: { width: number; height: number; numFrames: number; fps: number }) {
  const main = fakeCanvas(640, 360);
  const overlay = fakeCanvas(640, 360);
  const w = handWorkers();
  const player = new PlayerView({ main: main.canvas, overlay: overlay.canvas }, { video, frameUrl: (t) => `/f/${String(t)}`, decoders: w.pool });
  return { main, w, player };
}

describe("holding a key faster than frames decode", () => {
  afterEach(() => {
    vi.unstubAllGlobals();
  });

  it("stops waiting for frames the cursor passed and shows those that still arrive on the way", async () => {
    vi.stubGlobal("requestAnimationFrame", () => 1);
    const { main, w, player } = handPlayer({ width: 640, height: 360, numFrames: 100, fps: 30 });
    player.show(0);
    await w.answer(0);
    expect(player.shownFrame).toBe(0);
    // A held key: repeats well within IDLE_MS, none of the frames decoded yet.
    for (let t = 1; t <= 4; t++) player.show(t, { direction: 1, step: 1 });
    expect(player.wantedFrame).toBe(4);
    // The frames passed are no longer waited for: their loads were cancelled in the worker.
    for (const t of [1, 2, 3]) expect(w.cancelled.has(w.idOf(t))).toBe(true);
    expect(w.cancelled.has(w.idOf(4))).toBe(false);
    // Frame 2 was decoding when it was cancelled: it still comes, and is shown on the way.
    await w.answer(2);
    expect(player.shownFrame).toBe(2);
    expect(main.canvas.dataset.loading).toBe("true"); // still waiting for 4
    // A frame behind the one on screen is kept but not shown (the picture never goes back).
    await w.answer(1);
    expect(player.shownFrame).toBe(2);
    await w.answer(4);
    expect(player.shownFrame).toBe(4);
    expect(main.canvas.dataset.loading).toBe("false");
    player.dispose();
  });

  it("paints a jump's frame at once with the fast filter, and prefetches around it only once it is on screen", async () => {
    const frames: FrameRequestCallback[] = [];
    vi.stubGlobal("requestAnimationFrame", (cb: FrameRequestCallback) => frames.push(cb));
    const { main, w, player } = handPlayer({ width: 1920, height: 1080, numFrames: 600, fps: 30 });
    player.show(400);
    player.show(400); // the click's pointerup asks again
    expect(w.asked()).toEqual(["/f/400"]);
    await w.answer(400);
    expect(player.shownFrame).toBe(400);
    expect(main.ctx.imageSmoothingQuality).toBe("low");
    expect(w.asked()).toEqual(["/f/400"]);
    // The browser paints (the animation frame, then afterPaint's message): the prefetches start.
    for (const cb of frames.splice(0)) cb(performance.now());
    await vi.waitFor(() => {
      expect(w.asked()).toContain("/f/401");
    });
    await new Promise((r) => setTimeout(r, 150));
    expect(main.ctx.imageSmoothingQuality).toBe("high"); // drawn again at full quality (settle)
    expect(player.shownFrame).toBe(400);
    player.dispose();
  });

  it("draws a frame shown during the hold at full quality once the player is idle", async () => {
    // Animation frames run (a frame waited for starts its prefetches once painted: afterPaint).
    vi.stubGlobal("requestAnimationFrame", (cb: FrameRequestCallback) => setTimeout(() => {
      cb(performance.now());
    }, 0));
    const { main, w, player } = handPlayer({ width: 1920, height: 1080, numFrames: 100, fps: 30 });
    player.show(0);
    await w.answer(0);
    await vi.waitFor(() => {
      expect(w.idOf(3)).toBeGreaterThan(0);
    });
    for (const t of [1, 2, 3]) await w.answer(t);
    player.show(1, { direction: 1, step: 1 }); // within IDLE_MS of show(0): a held key
    expect(player.shownFrame).toBe(1);
    expect(main.ctx.imageSmoothingQuality).toBe("low");
    const draws = main.drawn.length;
    await new Promise((r) => setTimeout(r, 150));
    expect(main.drawn.length).toBe(draws + 1);
    expect(main.ctx.imageSmoothingQuality).toBe("high");
    expect(player.shownFrame).toBe(1);
    player.dispose();
  });
});
