import { describe, expect, it } from "vitest";
import {
  backingStoreSize,
  canvasToVideo,
  clampCentre,
  clientToCanvas,
  clientToVideo,
  fitContain,
  fitState,
  loupeSource,
  panBy,
  clickAnswer,
  videoToCanvas,
  videoToClient,
  wheelZoomFactor,
  zoomAbout,
  zoomTo,
  zoomedViewport,
  type Point,
  type Size,
} from "./geometry";

const video: Size = { width: 640, height: 360 };
const canvas: Size = { width: 800, height: 450 }; // fit scale 1.25, no letterbox

const close = (a: Point, b: Point, digits = 9) => {
  expect(a.x).toBeCloseTo(b.x, digits);
  expect(a.y).toBeCloseTo(b.y, digits);
};

describe("zoomedViewport", () => {
  it("is the fit viewport at zoom 1", () => {
    expect(zoomedViewport(video, canvas, fitState(video))).toEqual(fitContain(video, canvas));
  });

  it("scales the fit scale and puts the centre in the middle of the canvas", () => {
    const vp = zoomedViewport(video, canvas, { zoom: 4, centre: { x: 320, y: 180 } });
    expect(vp.scale).toBe(5);
    close(videoToCanvas({ x: 320, y: 180 }, vp), { x: 400, y: 225 });
  });

  it("clamps the centre so no background shows at the edges", () => {
    const vp = zoomedViewport(video, canvas, { zoom: 2, centre: { x: 0, y: 0 } });
    // scale 2.5: the top-left corner of the frame is at the top-left corner of the canvas
    close(videoToCanvas({ x: 0, y: 0 }, vp), { x: 0, y: 0 });
    const vp2 = zoomedViewport(video, canvas, { zoom: 2, centre: { x: 640, y: 360 } });
    close(videoToCanvas({ x: 640, y: 360 }, vp2), { x: 800, y: 450 });
  });

  it("centres an axis along which the zoomed frame is still smaller than the canvas", () => {
    // tall canvas: letterboxed at zoom 1; at zoom 1.5 the height still fits
    const tall: Size = { width: 640, height: 1000 };
    const c = clampCentre({ x: 10, y: 10 }, video, tall, 1.5);
    expect(c.y).toBe(180);
    expect(c.x).toBeCloseTo(640 / 3, 9); // half width 640/(2·1.5)
  });
});

describe("zoomAbout", () => {
  it.each([
    [{ x: 100, y: 100 }, 2],
    [{ x: 400, y: 225 }, 3],
    [{ x: 720, y: 300 }, 1.7],
  ])("keeps the video point under the anchor %o fixed (×%d)", (anchor, factor) => {
    const before = zoomedViewport(video, canvas, { zoom: 2, centre: { x: 320, y: 180 } });
    const p = canvasToVideo(anchor, before);
    const state = zoomAbout({ zoom: 2, centre: { x: 320, y: 180 } }, video, canvas, anchor, factor);
    expect(state.zoom).toBeCloseTo(2 * factor, 12);
    close(videoToCanvas(p, zoomedViewport(video, canvas, state)), anchor);
  });

  it("returns to the fit state when zooming out past 1, and stops at the limits", () => {
    expect(zoomAbout({ zoom: 2, centre: { x: 10, y: 10 } }, video, canvas, { x: 0, y: 0 }, 0.1)).toEqual(fitState(video));
    expect(zoomAbout(fitState(video), video, canvas, { x: 0, y: 0 }, 1000).zoom).toBe(32);
    expect(zoomAbout(fitState(video), video, canvas, { x: 0, y: 0 }, 1000, { min: 1, max: 8 }).zoom).toBe(8);
  });

  it("zoomTo centres a point", () => {
    const s = zoomTo(video, canvas, 4, { x: 300, y: 200 });
    close(videoToCanvas({ x: 300, y: 200 }, zoomedViewport(video, canvas, s)), { x: 400, y: 225 });
  });
});

describe("panBy", () => {
  it("moves the image with the pointer, in canvas px", () => {
    const s0 = { zoom: 4, centre: { x: 320, y: 180 } };
    const vp0 = zoomedViewport(video, canvas, s0);
    const p = canvasToVideo({ x: 300, y: 200 }, vp0);
    const s1 = panBy(s0, video, canvas, 50, -20);
    close(videoToCanvas(p, zoomedViewport(video, canvas, s1)), { x: 350, y: 180 });
  });

  it("cannot drag the frame off the canvas", () => {
    const s = panBy({ zoom: 2, centre: { x: 320, y: 180 } }, video, canvas, 10_000, 10_000);
    close(videoToCanvas({ x: 0, y: 0 }, zoomedViewport(video, canvas, s)), { x: 0, y: 0 });
  });
});

describe("click → video px under zoom, pan and devicePixelRatio", () => {
  // CSS box of 400 × 225 at devicePixelRatio 2 → backing store 800 × 450.
  const rect = { left: 30, top: 70, width: 400, height: 225 };
  const store = backingStoreSize({ width: 400, height: 225 }, 2);

  it.each([1, 2, 3.5, 8])("maps client px to the exact video point at zoom %d", (zoom) => {
    const state = panBy(zoomTo(video, store, zoom, { x: 211.3, y: 97.8 }), video, store, 13, -7);
    const vp = zoomedViewport(video, store, state);
    for (const p of [{ x: 211.3, y: 97.8 }, { x: 205.25, y: 101.75 }, { x: 214.5, y: 95.5 }]) {
      const client = videoToClient(p, rect, store, vp);
      close(clientToVideo(client, rect, store, vp), p);
    }
  });

  it("a client pixel covers 1 / (scale / dpr) video px", () => {
    const state = zoomTo(video, store, 4, { x: 320, y: 180 });
    const vp = zoomedViewport(video, store, state); // scale 5 in store px = 2.5 per CSS px
    const a = clientToVideo({ x: 100, y: 100 }, rect, store, vp);
    const b = clientToVideo({ x: 101, y: 100 }, rect, store, vp);
    expect(b.x - a.x).toBeCloseTo(1 / 2.5, 12);
  });

  it("clientToCanvas scales by the effective devicePixelRatio", () => {
    expect(clientToCanvas({ x: 130, y: 170 }, rect, store)).toEqual({ x: 200, y: 200 });
    expect(clientToCanvas({ x: 130, y: 170 }, { ...rect, width: 0, height: 0 }, store)).toEqual({ x: 100, y: 100 });
  });
});

describe("clickAnswer", () => {
  it.each([
    { x: 0, y: 0 },
    { x: 0.99, y: 0.01 },
    { x: 12.37, y: 7.5 },
    { x: 639.9, y: 359.9 },
  ])("keeps the click %o exactly (sub-pixel)", (p) => {
    expect(clickAnswer(p, video)).toEqual(p);
  });

  it.each([{ x: -0.01, y: 3 }, { x: 640, y: 3 }, { x: 3, y: 360 }])("refuses %o outside the frame", (p) => {
    expect(clickAnswer(p, video)).toBeNull();
  });
});

describe("wheelZoomFactor and loupeSource", () => {
  it("zooms in on wheel up, out on wheel down, symmetric", () => {
    expect(wheelZoomFactor(-100)).toBeGreaterThan(1);
    expect(wheelZoomFactor(100)).toBeLessThan(1);
    expect(wheelZoomFactor(-100) * wheelZoomFactor(100)).toBeCloseTo(1, 12);
    expect(wheelZoomFactor(-3, 1)).toBeCloseTo(wheelZoomFactor(-48), 12);
  });

  it("the loupe shows diameter / (scale × magnification) video px around the point", () => {
    expect(loupeSource({ x: 100, y: 50 }, 200, 1.25, 4)).toEqual({ x: 80, y: 30, width: 40, height: 40 });
  });
});
