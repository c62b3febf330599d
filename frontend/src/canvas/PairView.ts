import { FrameCache, imageBitmapLoader, isAbortError, type FrameLoader } from "./FrameCache";
import { clampFrameIndex, clickAnswer, videoToCanvas, wheelZoomFactor, type Point, type Size } from "./geometry";
import { bindGestures, type GestureState } from "./gestures";
import { drawAnswerMarker, drawLoupe, loupePlacement } from "./marks";
import { ReferenceView } from "./ReferenceView";
import { ZoomView } from "./ZoomView";

/**
 * The phase-1 canvas facade: the reference frame (the query frame with a yellow arrow at the
 * query point and the object's box) beside the frame being labelled, at the same scale and zoom.
 * React reaches it through components/PairCanvas.tsx only.
 *
 * Mode "label": a click places the answer (at the centre of the pixel under the pointer), a
 * second click moves it, a drag pans, the wheel zooms both frames together (the reference stays
 * centred on the query point). Mode "readonly": no placing. A frame that is still loading is
 * never shown as another frame's stand-in: the stage stays empty and clicks are ignored, so an
 * answer can only land on the frame it is meant for.
 */

export type PairMode = "label" | "readonly";

export interface PairQuery {
  frame: number;
  x: number;
  y: number;
  bbox: readonly number[] | null;
}

export interface PairAnswer {
  visible: boolean;
  x: number | null;
  y: number | null;
}

export interface PairViewOptions {
  video: Size & { numFrames: number };
  query: PairQuery;
  frameUrl?: (t: number) => string;
  load?: FrameLoader<ImageBitmap>;
  prefetchRadius?: number;
}

export interface PairElements {
  reference: HTMLCanvasElement;
  current: HTMLCanvasElement;
  /** Transparent canvas over `current` for the loupe (pointer-events: none). */
  overlay: HTMLCanvasElement;
}

export interface PairViewEvents {
  /** Frame `index` is painted on the current canvas. */
  drawn: (index: number) => void;
  referenceDrawn: () => void;
  loading: (loading: boolean) => void;
  error: (index: number, error: unknown) => void;
  /** The worker clicked pixel centre `point` (video px) on frame `frame`. */
  place: (frame: number, point: Point, event: { timeStamp: number }) => void;
  zoom: (zoom: number) => void;
}

type Listeners = { [K in keyof PairViewEvents]: Set<PairViewEvents[K]> };

const LOUPE_DIAMETER_CSS = 150;
/** Loupe pixels are at least this many CSS px wide. */
const LOUPE_MIN_PIXEL_CSS = 11;

export class PairView {
  private modeValue: PairMode = "label";
  private readonly ref: ReferenceView;
  private readonly cur: ZoomView;
  private readonly overlay: HTMLCanvasElement;
  private readonly octx: CanvasRenderingContext2D | null;
  private readonly cache: FrameCache;
  private readonly video: Size & { numFrames: number };
  private readonly query: PairQuery;
  private wanted = -1;
  private answer: PairAnswer | null = null;
  private waiting = false;
  private loupeOn = true;
  private pointer: Point | null = null;
  private gestures: GestureState = { panning: false };
  private overlayFrame = 0;
  private overlayDrawn = true;
  private disposed = false;
  private ready = false;
  private readonly listeners: Listeners = {
    drawn: new Set(),
    referenceDrawn: new Set(),
    loading: new Set(),
    error: new Set(),
    place: new Set(),
    zoom: new Set(),
  };
  private readonly offs: (() => void)[] = [];

  constructor(elements: PairElements, options: PairViewOptions) {
    this.video = options.video;
    this.query = options.query;
    const size = { width: options.video.width, height: options.video.height };
    this.overlay = elements.overlay;
    this.octx = elements.overlay.getContext("2d");
    this.cur = new ZoomView(elements.current, size, {
      onResize: () => {
        if (this.ready) {
          this.syncOverlay();
          this.ref.follow(this.zoom);
        }
      },
    });
    this.cur.decorate = (ctx, vp, dpr) => {
      const a = this.answer;
      if (a?.visible && a.x !== null && a.y !== null) drawAnswerMarker(ctx, videoToCanvas({ x: a.x, y: a.y }, vp), dpr);
    };
    const load = options.load ?? (options.frameUrl ? imageBitmapLoader(options.frameUrl) : undefined);
    if (!load) throw new Error("PairView needs `load` or `frameUrl`");

    this.cache = new FrameCache({ numFrames: options.video.numFrames, load, radius: options.prefetchRadius });
    this.cur.clear("Loading…");
    this.ref = new ReferenceView(elements.reference, size, this.query, load, {
      drawn: () => {
        for (const l of this.listeners.referenceDrawn) l();
      },
      error: (f, err) => {
        for (const l of this.listeners.error) l(f, err);
      },
    });
    this.ready = true;
    this.syncOverlay();
    this.ref.follow(this.zoom);
    this.bindPointer(elements.current, elements.reference);
  }

  get mode(): PairMode {
    return this.modeValue;
  }

  setMode(mode: PairMode): void {
    this.modeValue = mode;
    this.cur.canvas.dataset.mode = mode;
    this.drawOverlay();
  }

  get zoom(): number {
    return this.cur.zoomState.zoom;
  }

  /** Frame index painted on the current canvas (null while the wanted frame loads). */
  get shownFrame(): number | null {
    return this.cur.frameIndex;
  }

  on<K extends keyof PairViewEvents>(event: K, listener: PairViewEvents[K]): () => void {
    this.listeners[event].add(listener);
    return () => {
      this.listeners[event].delete(listener);
    };
  }

  /**
   * Show frame t with its answer. A cached frame is painted synchronously (same task as the key
   * press); `upcoming` (the next frames in the worker's order) are fetched ahead even when they
   * are far from t in the video, as at the turn from the forward to the backward part.
   */
  show(t: number, answer: PairAnswer | null, upcoming: readonly number[] = []): void {
    const index = clampFrameIndex(t, this.video.numFrames);
    this.wanted = index;
    this.answer = answer;
    const cached = this.cache.get(index);
    if (cached) {
      this.paint(cached, index);
      void this.cache.setCursor(index).catch(() => undefined);
    } else {
      this.cur.clear(`Loading frame…`);
      this.drawOverlay();
      this.setWaiting(true);
      this.cache.setCursor(index).then(
        (bitmap) => {
          if (this.wanted === index && !this.disposed) this.paint(bitmap, index);
        },
        (err: unknown) => {
          if (isAbortError(err) || this.wanted !== index || this.disposed) return;
          this.setWaiting(false);
          for (const l of this.listeners.error) l(index, err);
        },
      );
    }
    for (const u of upcoming) {
      if (u >= 0 && u < this.video.numFrames) void this.cache.fetch(u).catch(() => undefined);
    }
  }

  /** Retry a frame that failed to load. */
  retry(): void {
    if (this.wanted >= 0) this.show(this.wanted, this.answer);
  }

  /** Change the answer drawn on the current frame. */
  setAnswer(answer: PairAnswer | null): void {
    this.answer = answer;
    this.cur.redraw();
    this.drawOverlay();
  }

  setLoupe(enabled: boolean): void {
    this.loupeOn = enabled;
    this.drawOverlay();
  }

  get loupe(): boolean {
    return this.loupeOn;
  }

  zoomBy(factor: number): void {
    const a = this.answer;
    if (a?.visible && a.x !== null && a.y !== null && this.zoom === 1 && factor > 1) {
      this.cur.zoomOn(factor, { x: a.x, y: a.y });
    } else {
      this.cur.zoomAtCentre(factor);
    }
    this.zoomChanged();
  }

  resetZoom(): void {
    this.cur.resetZoom();
    this.zoomChanged();
  }

  resize(): void {
    this.cur.resize();
    this.ref.resize();
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    for (const off of this.offs) off();
    cancelFrame(this.overlayFrame);
    this.cache.dispose();
    this.cur.dispose();
    this.ref.dispose();
    for (const set of Object.values(this.listeners) as Set<unknown>[]) set.clear();
  }

  private paint(bitmap: ImageBitmap, index: number): void {
    this.cache.pin(index);
    this.cur.draw(bitmap, index);
    this.setWaiting(false);
    this.drawOverlay();
    for (const l of this.listeners.drawn) l(index);
  }

  private setWaiting(waiting: boolean): void {
    if (this.waiting === waiting) return;
    this.waiting = waiting;
    for (const l of this.listeners.loading) l(waiting);
  }

  private zoomChanged(): void {
    this.ref.follow(this.zoom);
    this.drawOverlay();
    for (const l of this.listeners.zoom) l(this.zoom);
  }

  private bindPointer(current: HTMLCanvasElement, reference: HTMLCanvasElement): void {
    const cur = bindGestures(current, {
      click: (at, timeStamp) => {
        this.placeAt(at, timeStamp);
      },
      canPan: () => this.zoom > 1,
      pan: (dx, dy) => {
        this.cur.panClient(dx, dy);
      },
      panEnd: () => {
        this.scheduleOverlay();
      },
      zoom: (at, factor) => {
        this.cur.zoomAtClient(at, factor);
        this.zoomChanged();
      },
      hover: (at) => {
        this.pointer = at;
        this.scheduleOverlay();
      },
    });
    this.gestures = cur.state;
    const onReferenceWheel = (e: WheelEvent) => {
      e.preventDefault();
      this.cur.zoomAtCentre(wheelZoomFactor(e.deltaY, e.deltaMode));
      this.zoomChanged();
    };
    reference.addEventListener("wheel", onReferenceWheel, { passive: false });
    this.offs.push(cur.off, () => {
      reference.removeEventListener("wheel", onReferenceWheel);
    });
  }

  private placeAt(client: Point, timeStamp: number): void {
    if (this.modeValue !== "label" || this.cur.frameIndex !== this.wanted || this.wanted < 0) return;
    const p = clickAnswer(this.cur.clientToVideo(client), this.video);
    if (!p) return;
    for (const l of this.listeners.place) l(this.wanted, p, { timeStamp });
  }

  private syncOverlay(): void {
    const c = this.cur.canvas;
    if (this.overlay.width !== c.width || this.overlay.height !== c.height) {
      this.overlay.width = c.width;
      this.overlay.height = c.height;
    }
    this.drawOverlay();
  }

  private scheduleOverlay(): void {
    if (this.overlayFrame) return;
    this.overlayFrame = requestFrame(() => {
      this.overlayFrame = 0;
      this.drawOverlay();
    });
  }

  private drawOverlay(): void {
    const ctx = this.octx;
    if (!ctx || this.disposed) return;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    // Clearing a clear canvas still makes the browser composite it again: only when drawn on.
    if (this.overlayDrawn) ctx.clearRect(0, 0, this.overlay.width, this.overlay.height);
    this.overlayDrawn = false;
    const bitmap = this.cur.currentBitmap;
    if (!this.loupeOn || !this.pointer || !bitmap || this.gestures.panning || this.modeValue !== "label") return;
    const at = this.cur.clientToVideo(this.pointer);
    if (at.x < 0 || at.y < 0 || at.x >= this.video.width || at.y >= this.video.height) return;
    const dpr = this.cur.dpr;
    const vp = this.cur.viewport;
    const diameter = LOUPE_DIAMETER_CSS * dpr;
    const pointer = this.cur.clientToCanvas(this.pointer);
    const a = this.answer;
    drawLoupe(ctx, {
      bitmap,
      video: this.video,
      at,
      centre: loupePlacement(pointer, diameter, this.cur.store, 28 * dpr),
      diameter,
      viewScale: vp.scale,
      loupeScale: Math.max(vp.scale * 3, LOUPE_MIN_PIXEL_CSS * dpr),
      dpr,
      answer: a?.visible && a.x !== null && a.y !== null ? { x: a.x, y: a.y } : null,
    });
    this.overlayDrawn = true;
  }
}

function requestFrame(fn: () => void): number {
  if (typeof requestAnimationFrame === "function") return requestAnimationFrame(fn);
  return setTimeout(fn, 16);
}

function cancelFrame(handle: number): void {
  if (!handle) return;
  if (typeof cancelAnimationFrame === "function") cancelAnimationFrame(handle);
  else clearTimeout(handle);
}
