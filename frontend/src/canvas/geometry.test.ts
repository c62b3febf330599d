import { describe, expect, it } from "vitest";
import {
  backingStoreSize,
  canvasToVideo,
  clampFrameIndex,
  clampToFrame,
  clientToVideo,
  fitContain,
  frameRect,
  isInsideFrame,
  pixelAt,
  pixelCentre,
  videoToCanvas,
  videoToClient,
} from "./geometry";

describe("fitContain", () => {
  it.each([
    // video, canvas, expected viewport
    [{ width: 640, height: 480 }, { width: 640, height: 480 }, { scale: 1, offsetX: 0, offsetY: 0 }],
    [{ width: 640, height: 480 }, { width: 320, height: 240 }, { scale: 0.5, offsetX: 0, offsetY: 0 }],
    // wider canvas: pillarbox, centred horizontally
    [{ width: 640, height: 480 }, { width: 1000, height: 480 }, { scale: 1, offsetX: 180, offsetY: 0 }],
    // taller canvas: letterbox, centred vertically
    [{ width: 1920, height: 1080 }, { width: 960, height: 1000 }, { scale: 0.5, offsetX: 0, offsetY: 230 }],
    // upscaling a small frame
    [{ width: 100, height: 50 }, { width: 400, height: 400 }, { scale: 4, offsetX: 0, offsetY: 100 }],
  ])("fits %o into %o", (video, canvas, expected) => {
    expect(fitContain(video, canvas)).toEqual(expected);
  });

  it("keeps the aspect ratio", () => {
    const vp = fitContain({ width: 1280, height: 720 }, { width: 777, height: 555 });
    const r = frameRect({ width: 1280, height: 720 }, vp);
    expect(r.width / r.height).toBeCloseTo(1280 / 720, 10);
    expect(r.width).toBeLessThanOrEqual(777);
    expect(r.height).toBeLessThanOrEqual(555);
  });

  it("degrades to identity for empty sizes", () => {
    expect(fitContain({ width: 0, height: 0 }, { width: 10, height: 10 })).toEqual({
      scale: 1,
      offsetX: 0,
      offsetY: 0,
    });
  });
});

describe("video ↔ canvas", () => {
  const vp = { scale: 0.5, offsetX: 10, offsetY: 20 };

  it.each([
    [{ x: 0, y: 0 }, { x: 10, y: 20 }],
    [{ x: 100, y: 50 }, { x: 60, y: 45 }],
    [{ x: 0.5, y: 0.5 }, { x: 10.25, y: 20.25 }],
  ])("maps video %o to canvas %o", (v, c) => {
    expect(videoToCanvas(v, vp)).toEqual(c);
    expect(canvasToVideo(c, vp)).toEqual(v);
  });

  it("round-trips arbitrary points", () => {
    const vp2 = fitContain({ width: 1920, height: 1080 }, { width: 1234, height: 567 });
    for (const p of [
      { x: 0, y: 0 },
      { x: 1919.5, y: 1079.5 },
      { x: 333.25, y: 17.75 },
    ]) {
      const back = canvasToVideo(videoToCanvas(p, vp2), vp2);
      expect(back.x).toBeCloseTo(p.x, 9);
      expect(back.y).toBeCloseTo(p.y, 9);
    }
  });
});

describe("pixel-centre convention (FORMATS.md)", () => {
  it("pixel (i, j) has its centre at (j + 0.5, i + 0.5)", () => {
    expect(pixelCentre({ row: 0, col: 0 })).toEqual({ x: 0.5, y: 0.5 });
    expect(pixelCentre({ row: 3, col: 7 })).toEqual({ x: 7.5, y: 3.5 });
  });

  it.each([
    [{ x: 0, y: 0 }, { row: 0, col: 0 }],
    [{ x: 0.99, y: 0.01 }, { row: 0, col: 0 }],
    [{ x: 1, y: 0 }, { row: 0, col: 1 }],
    [{ x: 7.5, y: 3.5 }, { row: 3, col: 7 }],
  ])("point %o lies in pixel %o", (p, px) => {
    expect(pixelAt(p)).toEqual(px);
  });

  it("pixelAt ∘ pixelCentre is the identity", () => {
    for (let row = 0; row < 5; row++) {
      for (let col = 0; col < 5; col++) {
        expect(pixelAt(pixelCentre({ row, col }))).toEqual({ row, col });
      }
    }
  });

  it("clamps to the frame when asked", () => {
    const video = { width: 640, height: 480 };
    expect(pixelAt({ x: 640, y: 480 }, video)).toEqual({ row: 479, col: 639 });
    expect(pixelAt({ x: -3, y: -0.1 }, video)).toEqual({ row: 0, col: 0 });
  });

  it("a pixel centre lands on the centre of its drawn square on the canvas", () => {
    // 4×4 video drawn at 10×: pixel (1, 2) covers canvas x 20..30, y 10..20.
    const vp = fitContain({ width: 4, height: 4 }, { width: 40, height: 40 });
    expect(videoToCanvas(pixelCentre({ row: 1, col: 2 }), vp)).toEqual({ x: 25, y: 15 });
  });
});

describe("frame bounds", () => {
  const video = { width: 100, height: 50 };
  it("isInsideFrame is half-open", () => {
    expect(isInsideFrame({ x: 0, y: 0 }, video)).toBe(true);
    expect(isInsideFrame({ x: 99.9, y: 49.9 }, video)).toBe(true);
    expect(isInsideFrame({ x: 100, y: 10 }, video)).toBe(false);
    expect(isInsideFrame({ x: -0.1, y: 10 }, video)).toBe(false);
  });
  it("clampToFrame", () => {
    expect(clampToFrame({ x: -5, y: 60 }, video)).toEqual({ x: 0, y: 50 });
    expect(clampToFrame({ x: 5, y: 6 }, video)).toEqual({ x: 5, y: 6 });
  });
});

describe("devicePixelRatio", () => {
  it.each([
    [{ width: 800, height: 450 }, 1, { width: 800, height: 450 }],
    [{ width: 800, height: 450 }, 2, { width: 1600, height: 900 }],
    [{ width: 333, height: 111 }, 1.5, { width: 500, height: 167 }],
    [{ width: 0, height: 0 }, 2, { width: 1, height: 1 }],
    [{ width: 10, height: 10 }, Number.NaN, { width: 10, height: 10 }],
  ])("backing store of %o at dpr %d is %o", (css, dpr, expected) => {
    expect(backingStoreSize(css, dpr)).toEqual(expected);
  });

  it("clientToVideo undoes CSS offset, dpr and the viewport", () => {
    // 640×480 video in an 800×600 CSS box at dpr 2 → store 1600×1200, scale 2.5, no offset.
    const store = { width: 1600, height: 1200 };
    const vp = fitContain({ width: 640, height: 480 }, store);
    const rect = { left: 100, top: 50, width: 800, height: 600 };
    expect(vp.scale).toBe(2.5);
    // CSS (100, 50) is the frame's top-left corner.
    expect(clientToVideo({ x: 100, y: 50 }, rect, store, vp)).toEqual({ x: 0, y: 0 });
    // CSS (900, 650) is the bottom-right corner.
    expect(clientToVideo({ x: 900, y: 650 }, rect, store, vp)).toEqual({ x: 640, y: 480 });
    const p = { x: 123.5, y: 45.5 };
    const c = videoToClient(p, rect, store, vp);
    const back = clientToVideo(c, rect, store, vp);
    expect(back.x).toBeCloseTo(p.x, 9);
    expect(back.y).toBeCloseTo(p.y, 9);
  });
});

describe("clampFrameIndex", () => {
  it.each([
    [0, 10, 0],
    [9, 10, 9],
    [10, 10, 9],
    [-1, 10, 0],
    [3.7, 10, 3],
    [Number.NaN, 10, 0],
    [5, 0, 0],
  ])("clamp(%d, T=%d) = %d", (t, n, expected) => {
    expect(clampFrameIndex(t, n)).toBe(expected);
  });
});
