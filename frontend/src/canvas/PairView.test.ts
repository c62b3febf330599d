import { afterEach, describe, expect, it, vi } from "vitest";
import { clientToVideo, pixelAt, pixelCentre, videoToClient } from "./geometry";
import { PairView } from "./PairView";

/** A 2D context stand-in: records drawImage, accepts every other call. */
function fakeContext() {
  const draws: number[][] = [];
  const props: Record<string | symbol, unknown> = {
    drawImage: (_img: unknown, ...args: number[]) => draws.push(args),
  };
  const ctx = new Proxy(props, {
    get: (target, key) => (key in target ? target[key] : () => undefined),
    set: (target, key, value) => {
      target[key] = value;
      return true;
    },
  });
  return { ctx, draws };
}

/** A canvas stand-in with a CSS box at (left, top), a dataset and real event dispatch. */
function fakeCanvas(left: number, top: number, cssWidth: number, cssHeight: number) {
  const { ctx, draws } = fakeContext();
  const dataset: Record<string, string | undefined> = {};
  const canvas = Object.assign(new EventTarget(), {
    width: 300,
    height: 150,
    dataset,
    getContext: () => ctx,
    getBoundingClientRect: () => ({ left, top, width: cssWidth, height: cssHeight }),
    setPointerCapture: () => undefined,
  });
  return { canvas: canvas as unknown as HTMLCanvasElement, draws };
}

const bitmap = (width: number, height: number) => ({ width, height, close: () => undefined }) as unknown as ImageBitmap;

function pointer(type: string, x: number, y: number, extra: Record<string, number> = {}) {
  return Object.assign(new Event(type), { clientX: x, clientY: y, button: 0, pointerId: 1, ...extra });
}

function click(canvas: HTMLCanvasElement, x: number, y: number) {
  canvas.dispatchEvent(pointer("pointerdown", x, y));
  canvas.dispatchEvent(pointer("pointerup", x, y));
}

const settle = async () => {
  for (let i = 0; i < 10; i++) await Promise.resolve();
};

const video = { width: 640, height: 360, numFrames: 20 };
const query = { frame: 5, x: 100.5, y: 50.5, bbox: [80, 30, 140, 90] };

function setup(dpr = 1) {
  vi.stubGlobal("window", { devicePixelRatio: dpr });
  const reference = fakeCanvas(0, 100, 400, 225);
  const current = fakeCanvas(420, 100, 400, 225);
  const overlay = fakeCanvas(420, 100, 400, 225);
  const loads: number[] = [];
  const pending = new Map<number, ((b: ImageBitmap) => void)[]>();
  const load = (t: number) => {
    loads.push(t);
    return new Promise<ImageBitmap>((resolve) => pending.set(t, [...(pending.get(t) ?? []), resolve]));
  };
  const view = new PairView(
    { reference: reference.canvas, current: current.canvas, overlay: overlay.canvas },
    { video, query, load, prefetchRadius: 1 },
  );
  const places: { frame: number; x: number; y: number }[] = [];
  view.on("place", (frame, p) => places.push({ frame, ...p }));
  const deliver = async (t: number) => {
    for (const resolve of pending.get(t) ?? []) resolve(bitmap(640, 360));
    pending.delete(t);
    await settle();
  };
  /** The transform the current canvas exposes, read back the way the e2e test reads it. */
  const exposed = () => {
    const d = current.canvas.dataset;
    return { scale: Number(d.scale), offsetX: Number(d.offsetX), offsetY: Number(d.offsetY) };
  };
  return { view, reference, current, loads, deliver, places, exposed };
}

afterEach(() => {
  vi.unstubAllGlobals();
});

describe("PairView", () => {
  it("draws the reference (query frame) and the current frame side by side at the same scale", async () => {
    const { view, reference, current, deliver } = setup();
    view.show(6, null);
    await deliver(5);
    await deliver(6);
    expect(reference.canvas.dataset.frame).toBe("5");
    expect(current.canvas.dataset.frame).toBe("6");
    expect(reference.canvas.dataset.scale).toBe(current.canvas.dataset.scale);
    expect(Number(current.canvas.dataset.scale)).toBeCloseTo(400 / 640, 12); // not 1:1
  });

  it("a click places the answer exactly at the video point under the pointer", async () => {
    const { view, current, deliver, places, exposed } = setup();
    view.show(6, null);
    await deliver(6);
    click(current.canvas, 420 + 100.3, 100 + 60.9);
    const vp = exposed();
    const p = clientToVideo({ x: 520.3, y: 160.9 }, { left: 420, top: 100, width: 400, height: 225 }, { width: 400, height: 225 }, vp);
    expect(places).toHaveLength(1);
    expect(places[0]?.frame).toBe(6);
    expect(places[0]?.x).toBeCloseTo(p.x, 9);
    expect(places[0]?.y).toBeCloseTo(p.y, 9);
    expect(places[0]?.x).not.toBe(pixelCentre(pixelAt(p)).x); // sub-pixel, not snapped
  });

  it.each([1, 2])("wheel zoom keeps the click mapping exact (devicePixelRatio %d)", async (dpr) => {
    const { view, current, reference, deliver, places, exposed } = setup(dpr);
    view.show(7, null);
    await deliver(7);
    await deliver(5);
    current.canvas.dispatchEvent(Object.assign(pointer("wheel", 600, 180), { deltaY: -300, deltaMode: 0 }));
    current.canvas.dispatchEvent(Object.assign(pointer("wheel", 610, 150), { deltaY: -200, deltaMode: 0 }));
    const zoom = Number(current.canvas.dataset.zoom);
    expect(zoom).toBeGreaterThan(2);
    expect(reference.canvas.dataset.zoom).toBe(current.canvas.dataset.zoom);
    const rect = { left: 420, top: 100, width: 400, height: 225 };
    const store = { width: current.canvas.width, height: current.canvas.height };
    expect(store.width).toBe(400 * dpr);
    const target = { x: 311.5, y: 122.5 };
    const client = videoToClient(target, rect, store, exposed());
    click(current.canvas, client.x + 0.2, client.y - 0.2);
    const want = clientToVideo({ x: client.x + 0.2, y: client.y - 0.2 }, rect, store, exposed());
    expect(places).toHaveLength(1);
    expect(places[0]?.frame).toBe(7);
    expect(places[0]?.x).toBeCloseTo(want.x, 9);
    expect(places[0]?.y).toBeCloseTo(want.y, 9);
    expect(Math.hypot((places[0]?.x ?? 0) - target.x, (places[0]?.y ?? 0) - target.y)).toBeLessThan(0.2);
  });

  it("the reference stays centred on the query point when zoomed", async () => {
    const { view, reference, deliver } = setup();
    view.show(6, null);
    await deliver(5);
    view.zoomBy(4);
    const d = reference.canvas.dataset;
    const vp = { scale: Number(d.scale), offsetX: Number(d.offsetX), offsetY: Number(d.offsetY) };
    // query (100.5, 50.5) is near the top-left: clamped, but on the canvas
    const c = { x: query.x * vp.scale + vp.offsetX, y: query.y * vp.scale + vp.offsetY };
    expect(c.x).toBeGreaterThan(0);
    expect(c.y).toBeGreaterThan(0);
    expect(c.x).toBeLessThan(400);
    expect(c.y).toBeLessThan(225);
    view.resetZoom();
    expect(d.zoom).toBe("1");
  });

  it("never shows a loading frame as another frame: no data-frame and no placing until it arrives", async () => {
    const { view, current, deliver, places } = setup();
    view.show(6, null);
    await deliver(6);
    view.show(12, null);
    expect(current.canvas.dataset.frame).toBeUndefined();
    click(current.canvas, 600, 200);
    expect(places).toEqual([]);
    await deliver(12);
    expect(current.canvas.dataset.frame).toBe("12");
    click(current.canvas, 600, 200);
    expect(places.map((p) => p.frame)).toEqual([12]);
  });

  it("paints a cached frame synchronously and fetches the upcoming frames in the worker's order", async () => {
    const { view, current, deliver, loads } = setup();
    view.show(18, null, [19, 4]);
    await deliver(18);
    expect(loads).toContain(4); // far from 18: the turn to the backward part
    await deliver(19);
    await deliver(4);
    view.show(19, null, [4]);
    expect(current.canvas.dataset.frame).toBe("19");
    view.show(4, null, [3]);
    expect(current.canvas.dataset.frame).toBe("4");
  });

  it("does not place in read-only mode, nor for a drag (pan)", async () => {
    const { view, current, deliver, places } = setup();
    view.show(6, null);
    await deliver(6);
    view.zoomBy(3);
    current.canvas.dispatchEvent(pointer("pointerdown", 600, 200));
    current.canvas.dispatchEvent(pointer("pointermove", 640, 210));
    current.canvas.dispatchEvent(pointer("pointerup", 640, 210));
    expect(places).toEqual([]);
    view.setMode("readonly");
    click(current.canvas, 600, 200);
    expect(places).toEqual([]);
    view.setMode("label");
    click(current.canvas, 600, 200);
    expect(places).toHaveLength(1);
  });

  it("ignores clicks in the letterbox outside the frame", async () => {
    const { view, current, deliver, places } = setup();
    view.show(6, null);
    await deliver(6);
    // 640×360 in 400×225 fills the box exactly; a click just outside the box's right edge
    click(current.canvas, 420 + 400.5, 150);
    expect(places).toEqual([]);
  });
});
