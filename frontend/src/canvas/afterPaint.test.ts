import { afterEach, describe, expect, it, vi } from "vitest";
import { afterPaint, afterPaintLatest } from "./afterPaint";

/** A browser's frame loop by hand: rAF callbacks run when `paint()` is called. */
function frameLoop(): { paint: () => void } {
  let queued: FrameRequestCallback[] = [];
  vi.stubGlobal("requestAnimationFrame", (cb: FrameRequestCallback) => {
    queued.push(cb);
    return queued.length;
  });
  return {
    paint() {
      const now = queued;
      queued = [];
      for (const cb of now) cb(0);
    },
  };
}

const tick = () => new Promise((resolve) => setTimeout(resolve, 5));

afterEach(() => {
  vi.unstubAllGlobals();
});

describe("afterPaint", () => {
  it("runs nothing before the frame is painted, then once after it, in a task of its own", async () => {
    const loop = frameLoop();
    const ran: string[] = [];
    afterPaint(() => ran.push("after"));
    await tick();
    expect(ran).toEqual([]);
    loop.paint();
    ran.push("paint done");
    await tick();
    expect(ran).toEqual(["paint done", "after"]);
  });

  it("delivers only the latest value of a burst, once per paint", async () => {
    const loop = frameLoop();
    const got: number[] = [];
    const deliver = afterPaintLatest((v: number) => got.push(v));
    deliver(1);
    deliver(2);
    deliver(3);
    loop.paint();
    await tick();
    expect(got).toEqual([3]);
    deliver(4);
    loop.paint();
    await tick();
    expect(got).toEqual([3, 4]);
    loop.paint();
    await tick();
    expect(got).toEqual([3, 4]);
  });

  it("with a minimum gap, delivers a value coming sooner once the gap is over, and only the latest", async () => {
    const loop = frameLoop();
    const got: number[] = [];
    const deliver = afterPaintLatest((v: number) => got.push(v), 60);
    deliver(1);
    loop.paint();
    await tick();
    expect(got).toEqual([1]);
    // Repeats within the gap: nothing is asked of the browser until it is over.
    deliver(2);
    deliver(3);
    loop.paint();
    await tick();
    expect(got).toEqual([1]);
    await new Promise((r) => setTimeout(r, 70));
    loop.paint();
    await tick();
    expect(got).toEqual([1, 3]);
  });
});
