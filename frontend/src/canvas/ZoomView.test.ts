import { describe, expect, it, vi } from "vitest";
import { fakeCanvas } from "./fakeCanvas.testing";
import { FrameStage } from "./FrameStage";
import { ZoomView } from "./ZoomView";

const bitmap = (width: number, height: number, tag = 0) => ({ width, height, tag }) as unknown as ImageBitmap;

describe("ZoomView (fitted, before any zoom)", () => {
  it("sizes the backing store to the CSS box and draws the frame fitted and centred", () => {
    const { canvas, draws } = fakeCanvas(800, 600);
    const view = new ZoomView(canvas, { width: 640, height: 360 });
    expect([canvas.width, canvas.height]).toEqual([800, 600]);
    view.draw(bitmap(640, 360), 12);
    // scale 1.25 → 800 × 450, centred vertically: offset (0, 75)
    expect(draws.at(-1)).toEqual([0, 0, 640, 360, 0, 75, 800, 450]);
    expect(canvas.dataset).toMatchObject({
      frame: "12",
      scale: "1.25",
      offsetX: "0",
      offsetY: "75",
      videoWidth: "640",
      videoHeight: "360",
    });
    expect(view.frameIndex).toBe(12);
  });

  it("maps a click back to video pixels", () => {
    const { canvas } = fakeCanvas(800, 600);
    const view = new ZoomView(canvas, { width: 640, height: 360 });
    expect(view.clientToVideo({ x: 400, y: 300 })).toEqual({ x: 320, y: 180 });
    expect(view.clientToVideo({ x: 0, y: 75 })).toEqual({ x: 0, y: 0 });
  });

  it("honours devicePixelRatio", () => {
    vi.stubGlobal("window", { devicePixelRatio: 2 });
    try {
      const { canvas, draws } = fakeCanvas(400, 300);
      const view = new ZoomView(canvas, { width: 640, height: 480 });
      expect([canvas.width, canvas.height]).toEqual([800, 600]);
      view.draw(bitmap(640, 480), 0);
      expect(draws.at(-1)).toEqual([0, 0, 640, 480, 0, 0, 800, 600]);
      // CSS (200, 150) is the centre of the frame
      expect(view.clientToVideo({ x: 200, y: 150 })).toEqual({ x: 320, y: 240 });
    } finally {
      vi.unstubAllGlobals();
    }
  });

  it("draws the pre-scaled copy ~1:1 while it has the frame's drawn size, the full frame once zoomed", () => {
    const { canvas, ctx } = fakeCanvas(800, 600);
    const view = new ZoomView(canvas, { width: 1920, height: 1080 });
    // fit: scale 800 / 1920 → 800 × 450 at (0, 75)
    const full = bitmap(1920, 1080, 1);
    const fitted = bitmap(800, 450, 2);
    view.draw(full, 3, fitted);
    expect(ctx.drawImage.mock.calls.at(-1)).toEqual([fitted, 0, 0, 800, 450, 0, 75, 800, 450]);
    expect(ctx.imageSmoothingQuality).toBe("low");
    expect(view.currentBitmap).toBe(full); // the loupe magnifies the full frame
    view.zoomAtCentre(2);
    const [drawn, , , sw, sh, , , dw] = ctx.drawImage.mock.calls.at(-1) as [unknown, number, number, number, number, number, number, number];
    expect([drawn, sw, sh, dw]).toEqual([full, 1920, 1080, 1600]);
    expect(ctx.imageSmoothingQuality).toBe("high");
    view.resetZoom();
    expect(ctx.drawImage.mock.calls.at(-1)?.[0]).toBe(fitted);
    // A copy made for another canvas size is never stretched: the full frame is drawn.
    view.draw(full, 4, bitmap(640, 360, 3));
    expect(ctx.drawImage.mock.calls.at(-1)?.[0]).toBe(full);
  });

  it("draws a frame shown for a moment with the fast filter, and says so", () => {
    const { canvas, ctx } = fakeCanvas(800, 600);
    const view = new ZoomView(canvas, { width: 1920, height: 1080 });
    const full = bitmap(1920, 1080, 1);
    view.draw(full, 3, null, true);
    expect(ctx.imageSmoothingQuality).toBe("low");
    expect(view.drawnFast).toBe(true);
    view.draw(full, 3);
    expect(ctx.imageSmoothingQuality).toBe("high");
    expect(view.drawnFast).toBe(false);
    // A pre-scaled copy is a ~1:1 draw anyway: nothing to draw again later.
    view.draw(full, 4, bitmap(800, 450, 2), true);
    expect(view.drawnFast).toBe(false);
    // Not downscaled (zoomed in): the filter does not matter.
    const small = new ZoomView(fakeCanvas(800, 600).canvas, { width: 320, height: 180 });
    small.draw(bitmap(320, 180), 0, null, true);
    expect(small.drawnFast).toBe(false);
  });

  it("keeps the previous frame when a bitmap was closed under it", () => {
    const { canvas, ctx } = fakeCanvas(100, 100);
    const view = new ZoomView(canvas, { width: 100, height: 100 });
    view.draw(bitmap(100, 100), 1);
    ctx.drawImage.mockImplementationOnce(() => {
      throw new DOMException("closed", "InvalidStateError");
    });
    view.draw(bitmap(100, 100), 2);
    expect(canvas.dataset.frame).toBe("1");
  });
});

describe("FrameStage", () => {
  it("paints a cached frame synchronously and skips frames that arrive too late", async () => {
    const { canvas } = fakeCanvas(640, 360);
    const resolvers = new Map<number, (b: ImageBitmap) => void>();
    const stage = new FrameStage(canvas, {
      video: { width: 640, height: 360, numFrames: 50 },
      prefetchRadius: 1,
      load: (t) =>
        new Promise<ImageBitmap>((resolve) => {
          resolvers.set(t, resolve);
        }),
    });
    const drawn: number[] = [];
    const loading: boolean[] = [];
    stage.on("drawn", (t) => drawn.push(t));
    stage.on("loading", (l) => loading.push(l));

    stage.show(10);
    expect(loading).toEqual([true]);
    resolvers.get(11)?.(bitmap(640, 360, 11)); // prefetch arrives first
    resolvers.get(10)?.(bitmap(640, 360, 10));
    await new Promise((r) => setTimeout(r, 0));
    expect(drawn).toEqual([10]);
    expect(loading).toEqual([true, false]);

    stage.show(11); // cached: painted before show() returns
    expect(drawn).toEqual([10, 11]);
    expect(canvas.dataset.frame).toBe("11");

    // ask for 30 then 31 before 30 arrives: 30 must never be painted
    stage.show(30);
    stage.show(31);
    resolvers.get(30)?.(bitmap(640, 360, 30));
    resolvers.get(31)?.(bitmap(640, 360, 31));
    await new Promise((r) => setTimeout(r, 0));
    expect(drawn).toEqual([10, 11, 31]);
    expect(stage.shownFrame).toBe(31);
    stage.dispose();
  });

  it("reports a failed frame", async () => {
    const { canvas } = fakeCanvas(64, 64);
    const stage = new FrameStage(canvas, {
      video: { width: 64, height: 64, numFrames: 3 },
      prefetchRadius: 0,
      load: () => Promise.reject(new Error("HTTP 404")),
    });
    const errors: number[] = [];
    stage.on("error", (t) => errors.push(t));
    stage.show(2);
    await new Promise((r) => setTimeout(r, 0));
    expect(errors).toEqual([2]);
    stage.dispose();
  });
});
