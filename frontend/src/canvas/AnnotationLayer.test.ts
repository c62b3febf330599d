import { describe, expect, it, vi } from "vitest";
import { AnnotationLayer } from "./AnnotationLayer";
import type { Marker } from "./annotations";
import { fitContain, videoToClient, type Point } from "./geometry";
import { FrameStage } from "./FrameStage";

/** A canvas stand-in: a 2D context that records calls, a CSS box, pointer listeners. */
function fakeCanvas(rect: { left: number; top: number; width: number; height: number }) {
  const calls: { name: string; args: unknown[] }[] = [];
  const target: Record<string, unknown> = {};
  const ctx = new Proxy(target, {
    get(target, prop: string) {
      if (prop in target) return target[prop];
      return (...args: unknown[]) => {
        calls.push({ name: prop, args });
      };
    },
    set(target, prop: string, value) {
      target[prop] = value;
      return true;
    },
  });
  const listeners = new Map<string, ((e: Event) => void)[]>();
  const canvas = {
    width: 300,
    height: 150,
    dataset: {} as Record<string, string>,
    getContext: () => ctx,
    getBoundingClientRect: () => rect,
    addEventListener: (type: string, fn: (e: Event) => void) => {
      listeners.set(type, [...(listeners.get(type) ?? []), fn]);
    },
    removeEventListener: (type: string, fn: (e: Event) => void) => {
      listeners.set(type, (listeners.get(type) ?? []).filter((f) => f !== fn));
    },
    setPointerCapture: vi.fn(),
  };
  const fire = (type: string, at: Point, extra: Partial<PointerEvent> = {}) => {
    const event = { clientX: at.x, clientY: at.y, button: 0, pointerId: 1, preventDefault: vi.fn(), ...extra };
    for (const fn of listeners.get(type) ?? []) fn(event as unknown as Event);
  };
  return { canvas: canvas as unknown as HTMLCanvasElement, calls, fire, listeners };
}

const video = { width: 640, height: 360, numFrames: 10 };
// 640×360 in a 500.5 × 400.25 CSS box at (30.25, 80.5), dpr 2: store 1001 × 801, scale 1.5640625
// (fit by width), letterboxed: 0.78 CSS px per video px, neither 1:1 nor the dpr.
const rect = { left: 30.25, top: 80.5, width: 500.5, height: 400.25 };
const store = { width: 1001, height: 801 };
const vp = fitContain(video, store);
const client = (p: Point) => videoToClient(p, rect, store, vp);

const marker = (id: number, x: number, y: number, frame = 3): Marker => ({
  id,
  kind: "gradient",
  frame,
  x,
  y,
  bbox: [x - 20, y - 20, x + 20, y + 20],
  labelled: false,
});

function layer() {
  const fake = fakeCanvas(rect);
  const l = new AnnotationLayer(fake.canvas, video);
  l.setViewport(store, vp);
  l.setFrame(3);
  l.setMarkers([marker(1, 100.5, 80.5), marker(2, 300.5, 200.5), marker(9, 100.5, 80.5, 4)]);
  const events = {
    select: [] as (number | null)[],
    add: [] as unknown[],
    move: [] as [number, Point][],
    box: [] as unknown[],
    boxMove: [] as unknown[],
  };
  l.on("select", (id) => events.select.push(id));
  l.on("add", (p) => events.add.push(p));
  l.on("move", (id, to) => events.move.push([id, to]));
  l.on("box", (b, t) => events.box.push([b, t]));
  l.on("boxMove", (i, b, t) => events.boxMove.push([i, b, t]));
  return { ...fake, l, events };
}

describe("AnnotationLayer", () => {
  it("matches its backing store to the frame view's and draws only the frame's markers", () => {
    const { canvas, l } = layer();
    expect([canvas.width, canvas.height]).toEqual([1001, 801]);
    expect(canvas.dataset).toMatchObject({ frame: "3", markers: "2", mode: "view" });
    l.setLayers({ masks: false, queries: false, otherFrames: false });
    expect(canvas.dataset.markers).toBe("0");
  });

  it("ignores the pointer in view mode", () => {
    const { fire, events } = layer();
    fire("pointerdown", client({ x: 100.5, y: 80.5 }));
    expect(events.select).toEqual([]);
  });

  it("selects the marker under a click (hit-tested in canvas px at dpr 2) and deselects on empty frame", () => {
    const { l, fire, events } = layer();
    l.setMode("select");
    // 8 video px off = 6.25 CSS px off: inside the 10 CSS px hit radius.
    fire("pointerdown", client({ x: 108.5, y: 80.5 }));
    fire("pointerup", client({ x: 108.5, y: 80.5 }));
    expect(events.select).toEqual([1]);
    l.setSelected(1);
    // 14 video px off = 10.9 CSS px: a miss.
    fire("pointerdown", client({ x: 114.5, y: 80.5 }));
    expect(events.select).toEqual([1, null]);
    expect(events.move).toEqual([]);
  });

  it("drags a marker: the drop is the marker plus the pointer's displacement, in video px", () => {
    const { l, fire, events, canvas } = layer();
    l.setMode("select");
    const grab = client({ x: 302, y: 199 }); // off-centre on marker 2
    fire("pointerdown", grab);
    fire("pointermove", { x: grab.x + 1, y: grab.y }); // under the drag threshold
    const drop = { x: grab.x + 39.1, y: grab.y - 23.7 };
    fire("pointermove", drop);
    fire("pointerup", drop);
    expect(events.move).toHaveLength(1);
    const [id, to] = events.move[0] ?? [0, { x: 0, y: 0 }];
    expect(id).toBe(2);
    // CSS px → video px: × store/rect, then ÷ scale.
    const k = store.width / rect.width / vp.scale;
    const ky = store.height / rect.height / vp.scale;
    expect(Math.abs(to.x - (300.5 + 39.1 * k))).toBeLessThan(1e-9);
    expect(Math.abs(to.y - (200.5 - 23.7 * ky))).toBeLessThan(1e-9);
    // Drawn at the drop until the server's answer replaces the markers.
    expect(canvas.dataset.markers).toBe("2");
  });

  it("a press without movement does not move anything", () => {
    const { l, fire, events } = layer();
    l.setMode("select");
    const at = client({ x: 300.5, y: 200.5 });
    fire("pointerdown", at);
    fire("pointerup", { x: at.x + 2, y: at.y + 1 });
    expect(events.move).toEqual([]);
    expect(events.select).toEqual([2]);
  });

  it("adds a query at the clicked video position on the frame on screen", () => {
    const { l, fire, events } = layer();
    l.setMode("add-query");
    const p = { x: 412.37, y: 51.9 };
    fire("pointerdown", client(p));
    fire("pointerup", client(p));
    expect(events.add).toHaveLength(1);
    const added = events.add[0] as { frame: number; x: number; y: number };
    expect(added.frame).toBe(3);
    expect(Math.abs(added.x - p.x)).toBeLessThan(1e-9);
    expect(Math.abs(added.y - p.y)).toBeLessThan(1e-9);
    // Outside the frame (the letterbox above it): nothing.
    fire("pointerdown", { x: rect.left + 100, y: rect.top + 2 });
    fire("pointerup", { x: rect.left + 100, y: rect.top + 2 });
    expect(events.add).toHaveLength(1);
  });

  it("draws a sampling box snapped to pixel edges", () => {
    const { l, fire, events } = layer();
    l.setBoxes(new Map(), "background");
    l.setMode("draw-box");
    fire("pointerdown", client({ x: 50.2, y: 60.4 }));
    fire("pointermove", client({ x: 120, y: 100 }));
    fire("pointerup", client({ x: 150.4, y: 140.6 }));
    expect(events.box).toEqual([[{ kind: "background", x0: 50, y0: 60, x1: 150, y1: 141 }, 3]]);
  });

  it("shows each frame's own boxes and moves a box dragged in the box tool, inside the frame", () => {
    const { l, fire, events, canvas } = layer();
    const box = { kind: "foreground" as const, x0: 100, y0: 100, x1: 200, y1: 150 };
    l.setBoxes(new Map([[3, [box]], [4, [box, box]]]), "foreground");
    l.setMode("draw-box");
    expect(canvas.dataset.boxes).toBe("1");
    fire("pointerdown", client({ x: 150, y: 120 }));
    fire("pointermove", client({ x: 170.4, y: 110 }));
    fire("pointerup", client({ x: 170.4, y: 110 }));
    expect(events.box).toEqual([]);
    expect(events.boxMove).toEqual([[0, { ...box, x0: 120, y0: 90, x1: 220, y1: 140 }, 3]]);
    // Pushed past the right edge (640 wide): it stops there, same size.
    fire("pointerdown", client({ x: 150, y: 120 }));
    fire("pointerup", client({ x: 900, y: 120 }));
    expect(events.boxMove[1]).toEqual([0, { ...box, x0: 540, x1: 640 }, 3]);
    l.setFrame(4);
    expect(canvas.dataset.boxes).toBe("2");
    l.setFrame(5);
    expect(canvas.dataset.boxes).toBe("0");
  });

  it("a labelled query is selected by a click but never dragged", () => {
    const { l, fire, events } = layer();
    l.setMarkers([{ ...marker(7, 300.5, 200.5), labelled: true }]);
    l.setMode("select");
    const grab = client({ x: 300.5, y: 200.5 });
    fire("pointerdown", grab);
    fire("pointermove", { x: grab.x + 40, y: grab.y + 10 });
    fire("pointerup", { x: grab.x + 40, y: grab.y + 10 });
    expect(events.select).toEqual([7]);
    expect(events.move).toEqual([]);
  });

  it("switching frames cancels a drag", () => {
    const { l, fire, events } = layer();
    l.setMode("select");
    const grab = client({ x: 100.5, y: 80.5 });
    fire("pointerdown", grab);
    fire("pointermove", { x: grab.x + 30, y: grab.y });
    l.setFrame(4);
    fire("pointerup", { x: grab.x + 30, y: grab.y });
    expect(events.move).toEqual([]);
  });

  it("stops listening when disposed", () => {
    const { l, listeners } = layer();
    l.dispose();
    expect([...listeners.values()].every((fns) => fns.length === 0)).toBe(true);
  });
});

describe("FrameStage with an overlay", () => {
  it("hands the frame view's viewport and each drawn frame to the annotation layer", async () => {
    const frame = fakeCanvas({ left: 0, top: 0, width: 800, height: 600 });
    const over = fakeCanvas({ left: 0, top: 0, width: 800, height: 600 });
    const bitmap = { width: 640, height: 360 } as unknown as ImageBitmap;
    const stage = new FrameStage(frame.canvas, {
      video: { width: 640, height: 360, numFrames: 5 },
      load: () => Promise.resolve(bitmap),
      prefetchRadius: 0,
      overlay: over.canvas,
    });
    expect(stage.annotations).not.toBeNull();
    expect([over.canvas.width, over.canvas.height]).toEqual([800, 600]);
    stage.setMode("select");
    expect(stage.mode).toBe("select");
    expect(over.canvas.dataset.mode).toBe("select");
    stage.show(2);
    await new Promise((r) => setTimeout(r, 0));
    expect(frame.canvas.dataset.frame).toBe("2");
    expect(over.canvas.dataset.frame).toBe("2");
    stage.dispose();
  });
});
