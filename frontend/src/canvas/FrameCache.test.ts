import { describe, expect, it } from "vitest";
import { FrameCache, isAbortError, motionOrder, prefetchOrder, windowSplit } from "./FrameCache";

interface FakeBitmap {
  index: number;
  closed: boolean;
}

/** A loader whose loads resolve only when the test says so. */
function controllableLoader() {
  const pending = new Map<number, { resolve: () => void; signal: AbortSignal }>();
  const started: number[] = [];
  const released: number[] = [];
  const load = (index: number, signal: AbortSignal) =>
    new Promise<FakeBitmap>((resolve, reject) => {
      started.push(index);
      signal.addEventListener("abort", () => {
        const err = new Error("aborted");
        err.name = "AbortError";
        reject(err);
      });
      pending.set(index, {
        signal,
        resolve: () => {
          resolve({ index, closed: false });
        },
      });
    });
  const finish = async (...indices: number[]) => {
    for (const i of indices) {
      const p = pending.get(i);
      if (!p) throw new Error(`frame ${i} was not requested`);
      pending.delete(i);
      p.resolve();
    }
    // let the cache's then-callbacks run
    await new Promise((r) => setTimeout(r, 0));
  };
  const release = (b: FakeBitmap) => {
    b.closed = true;
    released.push(b.index);
  };
  return { load, finish, pending, started, released, release };
}

describe("prefetchOrder", () => {
  it.each([
    [5, 2, 100, [5, 6, 4, 7, 3]],
    [0, 3, 100, [0, 1, 2, 3]],
    [9, 2, 10, [9, 8, 7]],
    [1, 2, 3, [1, 2, 0]],
    [0, 0, 1, [0]],
  ])("cursor %d radius %d of %d frames → %o", (cursor, radius, n, expected) => {
    expect(prefetchOrder(cursor, radius, n)).toEqual(expected);
  });
});

describe("FrameCache", () => {
  it("loads the cursor frame first and prefetches both directions nearest first", async () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({
      numFrames: 100,
      load: l.load,
      radius: 2,
      maxConcurrent: 2,
      release: l.release,
    });
    const cursor = cache.setCursor(10);
    expect(l.started).toEqual([10, 11]);
    await l.finish(10);
    await expect(cursor).resolves.toMatchObject({ index: 10 });
    expect(l.started).toEqual([10, 11, 9]);
    await l.finish(11, 9);
    expect(l.started).toEqual([10, 11, 9, 12, 8]);
    await l.finish(12, 8);
    expect(cache.cachedIndices).toEqual([8, 9, 10, 11, 12]);
    expect(cache.loadingIndices).toEqual([]);
    cache.dispose();
  });

  it("serves cached frames synchronously and shares running loads", async () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({ numFrames: 10, load: l.load, radius: 1, release: l.release });
    const a = cache.setCursor(3);
    const b = cache.fetch(3);
    expect(l.started.filter((i) => i === 3)).toHaveLength(1);
    await l.finish(3);
    expect(await a).toBe(await b);
    expect(cache.get(3)?.index).toBe(3);
    expect(cache.get(7)).toBeUndefined();
    cache.dispose();
  });

  it("aborts loads that fall out of the window when the cursor jumps", async () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({
      numFrames: 1000,
      load: l.load,
      radius: 2,
      maxConcurrent: 4,
      release: l.release,
    });
    const first = cache.setCursor(0);
    expect(cache.loadingIndices).toEqual([0, 1, 2]);
    const second = cache.setCursor(500);
    await expect(first).rejects.toSatisfy(isAbortError);
    expect(l.pending.get(0)?.signal.aborted).toBe(true);
    expect(cache.loadingIndices).toEqual([499, 500, 501, 502]);
    await l.finish(500);
    await expect(second).resolves.toMatchObject({ index: 500 });
    cache.dispose();
  });

  it("keeps loads that stay inside the window", () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({ numFrames: 100, load: l.load, radius: 3, maxConcurrent: 8, release: l.release });
    void cache.setCursor(10);
    void cache.setCursor(11);
    expect(l.pending.get(10)?.signal.aborted).toBe(false);
    expect(l.pending.get(8)?.signal.aborted).toBe(false);
    expect(l.pending.get(7)?.signal.aborted).toBe(true);
    cache.dispose();
  });

  it("evicts frames outside the window beyond `spare`, least recently used first, and closes them", async () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({
      numFrames: 1000,
      load: l.load,
      radius: 0,
      spare: 2,
      release: l.release,
    });
    for (const t of [10, 20, 30]) {
      const p = cache.setCursor(t);
      await l.finish(t);
      await p;
    }
    // cursor 30 in the window; 10 and 20 are the two spares
    expect(cache.cachedIndices).toEqual([10, 20, 30]);
    cache.get(10); // touch 10: now 20 is the least recently used
    const p = cache.setCursor(40);
    await l.finish(40);
    await p;
    expect(cache.cachedIndices).toEqual([10, 30, 40]);
    expect(l.released).toEqual([20]);
    cache.dispose();
    expect(l.released.sort((a, b) => a - b)).toEqual([10, 20, 30, 40]);
  });

  it("releases a bitmap that arrives after its load was aborted", async () => {
    let resolveLate: (b: FakeBitmap) => void = () => undefined;
    const released: number[] = [];
    const cache = new FrameCache<FakeBitmap>({
      numFrames: 100,
      radius: 0,
      // ignores the abort signal, like createImageBitmap does
      load: (index) =>
        index === 0
          ? new Promise<FakeBitmap>((r) => {
              resolveLate = r;
            })
          : Promise.resolve({ index, closed: false }),
      release: (b) => released.push(b.index),
    });
    const stale = cache.setCursor(0);
    await cache.setCursor(50);
    resolveLate({ index: 0, closed: false });
    await expect(stale).rejects.toSatisfy(isAbortError);
    expect(released).toContain(0);
    expect(cache.has(0)).toBe(false);
    cache.dispose();
  });

  it("clamps the cursor into the video and reports load failures", async () => {
    const cache = new FrameCache<FakeBitmap>({
      numFrames: 5,
      radius: 0,
      load: (index) => (index === 4 ? Promise.reject(new Error("HTTP 500")) : Promise.resolve({ index, closed: false })),
      release: () => undefined,
    });
    await expect(cache.setCursor(99)).rejects.toThrow("HTTP 500");
    await expect(cache.setCursor(-3)).resolves.toMatchObject({ index: 0 });
    cache.dispose();
    expect(() => cache.setCursor(1)).toThrow(/dispose/);
  });
});

describe("FrameCache.pin", () => {
  it("never evicts the pinned frame", async () => {
    const released: number[] = [];
    const cache = new FrameCache<FakeBitmap>({
      numFrames: 1000,
      radius: 0,
      spare: 0,
      load: (index) => Promise.resolve({ index, closed: false }),
      release: (b) => released.push(b.index),
    });
    await cache.setCursor(1);
    cache.pin(1);
    await cache.setCursor(500);
    expect(cache.has(1)).toBe(true);
    cache.pin(500);
    expect(cache.has(1)).toBe(false);
    expect(released).toEqual([1]);
    cache.dispose();
  });
});

describe("FrameCache failures", () => {
  it("does not retry a failing frame on its own, but an explicit request does", async () => {
    let calls = 0;
    const cache = new FrameCache<FakeBitmap>({
      numFrames: 3,
      radius: 2,
      load: (index) => {
        if (index === 1) {
          calls++;
          return Promise.reject(new Error("HTTP 500"));
        }
        return Promise.resolve({ index, closed: false });
      },
      release: () => undefined,
    });
    await cache.setCursor(0);
    await new Promise((r) => setTimeout(r, 10));
    expect(calls).toBe(1);
    expect(cache.cachedIndices).toEqual([0, 2]);
    await expect(cache.setCursor(1)).rejects.toThrow("HTTP 500");
    await new Promise((r) => setTimeout(r, 10));
    expect(calls).toBe(2);
    cache.dispose();
  });
});

describe("motion-aware prefetching", () => {
  it("reaches the next 5-frame stops first when stepping by 5", () => {
    const order = motionOrder(10, { direction: 1, step: 5, playing: false }, 12, 4, 100);
    expect(order.slice(0, 6)).toEqual([10, 15, 11, 9, 20, 12]);
    expect(order).toContain(22);
    expect(order).not.toContain(23);
    expect(order).not.toContain(5);
  });

  it("leans backward when moving backward", () => {
    expect(motionOrder(10, { direction: -1, step: 1, playing: false }, 3, 1, 100)).toEqual([10, 9, 11, 8, 7]);
  });

  it("keeps most of the window ahead, more so while playing", () => {
    expect(windowSplit(20, { direction: 1, step: 1, playing: false })).toEqual({ ahead: 13, behind: 7 });
    expect(windowSplit(20, { direction: 1, step: 1, playing: true })).toEqual({ ahead: 17, behind: 3 });
  });

  it("holds no more than its window and spares, whatever the motion", async () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({ numFrames: 200, load: l.load, window: 10, spare: 2, maxConcurrent: 50, release: l.release });
    // Every load asked for lands, the prefetches each landing starts too.
    const drain = async () => {
      while (l.pending.size > 0) await l.finish(...[...l.pending.keys()]);
    };
    // The cursor set again once its frame landed, as the player does once it is painted.
    const visit = async (t: number) => {
      void cache.setCursor(t).catch(() => undefined);
      await drain();
      void cache.setCursor(t).catch(() => undefined);
      await drain();
    };
    for (let t = 0; t < 120; t += 5) {
      cache.setMotion({ direction: 1, step: 5, playing: false });
      await visit(t);
      expect(cache.cachedIndices.length).toBeLessThanOrEqual(cache.capacity);
    }
    cache.setMotion({ direction: -1, step: 1, playing: true });
    await visit(100);
    const kept = cache.cachedIndices;
    expect(kept.length).toBeLessThanOrEqual(cache.capacity);
    // Playing backward: the frames ahead (lower indices) are there.
    expect(kept).toEqual(expect.arrayContaining([100, 99, 95, 92]));
  });

  it("aborts loads that fell out of the leaning window", async () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({ numFrames: 200, load: l.load, window: 10, maxConcurrent: 50, release: l.release });
    void cache.setCursor(50).catch(() => undefined);
    await l.finish(50);
    void cache.setCursor(50).catch(() => undefined);
    expect(l.pending.has(57)).toBe(true);
    cache.setMotion({ direction: -1, step: 1, playing: false });
    void cache.setCursor(50).catch(() => undefined);
    expect(l.pending.get(57)?.signal.aborted ?? true).toBe(true);
    expect(l.pending.has(43)).toBe(true);
  });
  it("while a key is held, stops waiting for the frames the cursor passed and skips ahead", async () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({ numFrames: 200, load: l.load, window: 10, maxConcurrent: 4, release: l.release });
    cache.setMotion({ direction: 1, step: 1, playing: false, held: true });
    void cache.setCursor(50).catch(() => undefined);
    await l.finish(50);
    void cache.setCursor(50).catch(() => undefined);
    // Only frames ahead: nothing behind is asked for.
    expect([...l.pending.keys()].sort((a, b) => a - b)).toEqual([51, 52, 53, 54]);
    // The decoder is slow: none arrived, and the key moved the cursor twice.
    void cache.setCursor(51).catch(() => undefined);
    void cache.setCursor(53).catch(() => undefined);
    expect(l.pending.get(51)?.signal.aborted).toBe(true);
    expect(l.pending.get(52)?.signal.aborted).toBe(true);
    expect(l.pending.get(53)?.signal.aborted).toBe(false);
    expect(l.started.filter((i) => i < 50)).toEqual([]);
    expect(cache.loadingIndices).toEqual([53, 54, 55, 56]);
    cache.dispose();
    // Not held: frames behind are prefetched too.
    const c2 = new FrameCache<FakeBitmap>({ numFrames: 200, load: l.load, window: 10, maxConcurrent: 8, release: l.release });
    void c2.setCursor(52).catch(() => undefined);
    await l.finish(52);
    void c2.setCursor(52).catch(() => undefined);
    expect(c2.loadingIndices).toContain(51);
    c2.dispose();
  });

  it("loads a frame nothing asked for yet (a jump) alone, and prefetches from the next setCursor once it landed", async () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({ numFrames: 200, load: l.load, window: 10, maxConcurrent: 4, release: l.release });
    void cache.setCursor(120).catch(() => undefined);
    expect([...l.pending.keys()]).toEqual([120]);
    // Asked for again while it loads (a click's pointerup): still alone.
    void cache.setCursor(120).catch(() => undefined);
    expect([...l.pending.keys()]).toEqual([120]);
    await l.finish(120);
    // Landed: nothing starts until the owner moves the cursor there again (once it is painted).
    expect([...l.pending.keys()]).toEqual([]);
    void cache.setCursor(120).catch(() => undefined);
    expect([...l.pending.keys()].sort((a, b) => a - b)).toEqual([118, 119, 121, 122]);
    // A frame already on its way is not a jump: the prefetches go on around it.
    void cache.setCursor(121).catch(() => undefined);
    expect(l.pending.has(121)).toBe(true);
    cache.dispose();
  });

  it("keeps a frame decoded for an aborted load when it is in the window, else releases it", async () => {
    const l = controllableLoader();
    const cache = new FrameCache<FakeBitmap>({ numFrames: 200, load: l.load, window: 10, spare: 0, maxConcurrent: 1, release: l.release });
    await Promise.all([cache.setCursor(50), l.finish(50)]);
    const late = { index: 49, closed: false };
    expect(cache.offer(49, late)).toBe(true);
    expect(cache.peek(49)).toBe(late);
    const again = { index: 49, closed: false };
    expect(cache.offer(49, again)).toBe(false); // cached already
    expect(again.closed).toBe(true);
    const far = { index: 120, closed: false };
    expect(cache.offer(120, far)).toBe(false);
    expect(far.closed).toBe(true);
    expect(cache.peek(120)).toBeUndefined();
    cache.dispose();
  });
});
