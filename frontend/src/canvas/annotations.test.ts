import { describe, expect, it } from "vitest";
import { boxAt, dragTo, hitTest, isDrag, markerPath, splitByFrame, styleMask, translateBox, MARKER_STYLES } from "./annotations";
import {
  INSIDE_EDGE,
  boxFromCorners,
  boxToCanvas,
  canvasToVideo,
  clampInsideFrame,
  clientToVideo,
  cssTransform,
  fitContain,
  pixelRatio,
  videoToCanvas,
  videoToClient,
} from "./geometry";

const video = { width: 640, height: 360 };

describe("hitTest", () => {
  // 640×360 shown at 1.6 with a 20 px pillarbox: canvas = video × 1.6 + (20, 0).
  const vp = { scale: 1.6, offsetX: 20, offsetY: 0 };
  const markers = [
    { id: 1, x: 100.5, y: 50.5 },
    { id: 2, x: 110.5, y: 50.5 },
    { id: 3, x: 400, y: 300 },
  ];
  const at = (p: { x: number; y: number }) => videoToCanvas(p, vp);

  it("finds the marker under the pointer in canvas px, not video px", () => {
    expect(hitTest(markers, at({ x: 100.5, y: 50.5 }), vp, 10)?.id).toBe(1);
    // 4 video px away = 6.4 canvas px: inside a 10 px radius…
    expect(hitTest(markers, at({ x: 96.5, y: 50.5 }), vp, 10)?.id).toBe(1);
    // …7 video px = 11.2 canvas px: outside.
    expect(hitTest(markers, at({ x: 93.5, y: 50.5 }), vp, 10)).toBeNull();
  });

  it("takes the nearest of overlapping markers, the top one on a tie", () => {
    expect(hitTest(markers, at({ x: 104, y: 50.5 }), vp, 20)?.id).toBe(1);
    expect(hitTest(markers, at({ x: 107, y: 50.5 }), vp, 20)?.id).toBe(2);
    expect(hitTest(markers, at({ x: 105.5, y: 50.5 }), vp, 20)?.id).toBe(2); // equidistant: drawn last
  });

  it("scales with the device pixel ratio through the radius", () => {
    // At dpr 2 the same 10 CSS px radius is 20 canvas px: 11.2 canvas px is a hit now.
    expect(hitTest(markers, at({ x: 93.5, y: 50.5 }), vp, 10 * 2)?.id).toBe(1);
  });

  it("misses everything on an empty list", () => {
    expect(hitTest([], { x: 0, y: 0 }, vp, 100)).toBeNull();
  });
});

describe("dragTo", () => {
  it("moves the marker by the pointer's displacement (grabbed off-centre, no jump)", () => {
    const start = { marker: { x: 100.5, y: 50.5 }, pointer: { x: 103.25, y: 48 } };
    expect(dragTo(start, { x: 103.25, y: 48 }, video)).toEqual({ x: 100.5, y: 50.5 });
    expect(dragTo(start, { x: 113.25, y: 58 }, video)).toEqual({ x: 110.5, y: 60.5 });
  });

  it("keeps the marker inside the half-open frame the server accepts", () => {
    const start = { marker: { x: 10, y: 10 }, pointer: { x: 10, y: 10 } };
    expect(dragTo(start, { x: -50, y: 400 }, video)).toEqual({ x: 0, y: 360 - INSIDE_EDGE });
    expect(dragTo(start, { x: 700, y: -1 }, video)).toEqual({ x: 640 - INSIDE_EDGE, y: 0 });
  });
});

describe("isDrag", () => {
  it.each([
    [{ x: 0, y: 0 }, { x: 2, y: 2 }, false],
    [{ x: 0, y: 0 }, { x: 3, y: 0 }, true],
    [{ x: 5, y: 5 }, { x: 5, y: 5 }, false],
  ])("%o → %o is a drag: %s", (a, b, expected) => {
    expect(isDrag(a, b, 3)).toBe(expected);
  });
});

describe("splitByFrame", () => {
  it("keeps the drawing order within each part", () => {
    const ms = [
      { id: 1, frame: 0 },
      { id: 2, frame: 5 },
      { id: 3, frame: 0 },
    ];
    const { current, others } = splitByFrame(ms, 0);
    expect(current.map((m) => m.id)).toEqual([1, 3]);
    expect(others.map((m) => m.id)).toEqual([2]);
    expect(splitByFrame(ms, null).current).toEqual([]);
  });
});

describe("marker shapes", () => {
  it("gives every kind its own shape", () => {
    const shapes = Object.values(MARKER_STYLES).map((s) => s.shape);
    expect(new Set(shapes).size).toBe(shapes.length);
  });

  it.each(["diamond", "square", "triangle"] as const)("a %s contains its centre", (shape) => {
    const pts = markerPath(shape, { x: 0, y: 0 }, 6);
    // The centre is on the inner side of every edge (convex polygon, clockwise on screen).
    for (let i = 0; i < pts.length; i++) {
      const a = pts[i];
      const b = pts[(i + 1) % pts.length];
      if (!a || !b) throw new Error("bad polygon");
      const cross = (b.x - a.x) * (0 - a.y) - (b.y - a.y) * (0 - a.x);
      expect(cross).toBeGreaterThan(0);
    }
  });
});

describe("styleMask", () => {
  it("makes object boundaries opaque and interiors translucent; background stays clear", () => {
    // 4×3: object A (red) in columns 0–2, background in column 3.
    const w = 4;
    const h = 3;
    const px = new Uint8ClampedArray(w * h * 4);
    for (let y = 0; y < h; y++) {
      for (let x = 0; x < 3; x++) px.set([255, 0, 0, 255], (y * w + x) * 4);
    }
    styleMask(px, w, h, 100, 255);
    const alpha = (x: number, y: number) => px[(y * w + x) * 4 + 3];
    expect(alpha(0, 1)).toBe(100); // the frame edge is not a boundary
    expect(alpha(1, 1)).toBe(100);
    expect(alpha(2, 1)).toBe(255); // next to the background
    expect(alpha(3, 1)).toBe(0);
    expect(Array.from(px.subarray(4, 7))).toEqual([255, 0, 0]); // colours untouched
  });

  it("outlines where two objects touch", () => {
    const px = new Uint8ClampedArray([255, 0, 0, 255, 0, 255, 0, 255]);
    styleMask(px, 2, 1, 100, 255);
    expect([px[3], px[7]]).toEqual([255, 255]);
  });
});

describe("video ↔ canvas ↔ client at a non-1:1 scale and devicePixelRatio 2", () => {
  // A 640×360 frame in a 1000.5 × 490.25 CSS box (fractional, as layouts give) at dpr 2.
  const rect = { left: 24.5, top: 151.75, width: 1000.5, height: 490.25 };
  const store = { width: 2001, height: 981 }; // round(css × 2)
  const vp = fitContain(video, store);

  it("fits by height here, at ≈ 2.72 store px (≈ 1.36 CSS px) per video px", () => {
    expect(vp.scale).toBeCloseTo(981 / 360, 12);
    expect(vp.offsetY).toBe(0);
    expect(pixelRatio(rect, store)).toBeCloseTo(2, 3);
  });

  it("round-trips points exactly enough for query positions (1e-9 px)", () => {
    for (const p of [
      { x: 0.5, y: 0.5 },
      { x: 117.62770768058259, y: 248.53316326530611 },
      { x: 639.5, y: 359.5 },
    ]) {
      const c = videoToClient(p, rect, store, vp);
      const back = clientToVideo(c, rect, store, vp);
      expect(Math.abs(back.x - p.x)).toBeLessThan(1e-9);
      expect(Math.abs(back.y - p.y)).toBeLessThan(1e-9);
      expect(canvasToVideo(videoToCanvas(p, vp), vp).x).toBeCloseTo(p.x, 9);
    }
  });

  it("cssTransform gives the same mapping in CSS px, per axis", () => {
    const css = cssTransform(vp, rect, store);
    // The two axes differ a little: the store rounds each side to whole pixels.
    expect(css.scaleX).not.toBe(css.scaleY);
    const p = { x: 321.25, y: 99.75 };
    const c = videoToClient(p, rect, store, vp);
    expect(rect.left + css.offsetX + p.x * css.scaleX).toBeCloseTo(c.x, 9);
    expect(rect.top + css.offsetY + p.y * css.scaleY).toBeCloseTo(c.y, 9);
  });

  it("a box maps corner to corner", () => {
    const r = boxToCanvas({ x0: 10, y0: 20, x1: 110, y1: 70 }, vp);
    expect(r.x).toBeCloseTo(10 * vp.scale + vp.offsetX, 9);
    expect(r.width).toBeCloseTo(100 * vp.scale, 9);
    expect(r.height).toBeCloseTo(50 * vp.scale, 9);
  });
});

describe("frame bounds for edits", () => {
  it("clampInsideFrame is half-open", () => {
    expect(clampInsideFrame({ x: 640, y: 360 }, video)).toEqual({ x: 640 - INSIDE_EDGE, y: 360 - INSIDE_EDGE });
    expect(clampInsideFrame({ x: 5.25, y: 7 }, video)).toEqual({ x: 5.25, y: 7 });
  });

  it("boxFromCorners sorts, clamps and snaps to pixel edges", () => {
    expect(boxFromCorners({ x: 400.3, y: 259.6 }, { x: 199.8, y: 100.2 }, video)).toEqual({ x0: 200, y0: 100, x1: 400, y1: 260 });
    expect(boxFromCorners({ x: -20, y: -5 }, { x: 900, y: 30.4 }, video)).toEqual({ x0: 0, y0: 0, x1: 640, y1: 30 });
  });
});

describe("boxAt / translateBox", () => {
  const a = { x0: 0, y0: 0, x1: 10, y1: 10 };
  const b = { x0: 5, y0: 5, x1: 20, y1: 20 };
  it.each([
    [{ x: 2, y: 2 }, 0],
    [{ x: 7, y: 7 }, 1], // in both: the one drawn last
    [{ x: 10, y: 2 }, -1], // x1 is exclusive
    [{ x: 19.9, y: 19.9 }, 1],
    [{ x: 25, y: 1 }, -1],
  ])("box at %o is %i", (p, i) => {
    expect(boxAt([a, b], p)).toBe(i);
  });
  it.each([
    [3.4, -2.6, { x0: 8, y0: 2, x1: 23, y1: 17 }],
    [-100, 0, { x0: 0, y0: 5, x1: 15, y1: 20 }],
    [100, 100, { x0: 25, y0: 10, x1: 40, y1: 25 }],
  ])("moved by (%f, %f) inside a 40×25 frame", (dx, dy, want) => {
    expect(translateBox({ ...b, kind: "foreground" }, dx, dy, { width: 40, height: 25 })).toEqual({ ...want, kind: "foreground" });
  });
});
