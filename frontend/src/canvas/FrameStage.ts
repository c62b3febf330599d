import { AnnotationLayer, type AnnotationMode } from "./AnnotationLayer";
import { FrameCache, imageBitmapLoader, isAbortError, type FrameLoader } from "./FrameCache";
import { clampFrameIndex, type Point, type Size } from "./geometry";
import { bindGestures, type GestureState } from "./gestures";
import { drawLoupe, loupePlacement } from "./marks";
import type { DrawnTrack } from "./trackDraw";
import { ZoomView } from "./ZoomView";

/**
 * The canvas facade React talks to: one object per mounted video canvas. It owns the view and
 * the frame cache, and reports back through a small set of events. `mode` is explicit so that
 * the interaction modes (placing points, drawing boxes) switch behaviour in one place.
 *
 * Zoom, pan and the loupe work as on the worker's pair and the refiner's player (ZoomView,
 * gestures.ts, marks.drawLoupe): the wheel zooms at the pointer, a drag on empty frame pans once
 * zoomed in, and the loupe magnifies the pixels under the pointer while a query is being placed
 * or dragged, or a box drawn.
 */

const LOUPE_DIAMETER_CSS = 170;
const LOUPE_MIN_PIXEL_CSS = 12;

/** "view" only shows; the others are the annotation layer's pointer modes. */
export type StageMode = AnnotationMode;

export interface FrameStageOptions {
  video: Size & { numFrames: number };
  /** URL of frame t; used unless `load` is given. */
  frameUrl?: (t: number) => string;
  load?: FrameLoader<ImageBitmap>;
  prefetchRadius?: number;
  /** A transparent canvas over the frame canvas (same CSS box) for masks, queries and boxes. */
  overlay?: HTMLCanvasElement;
}

export interface FrameStageEvents {
  /** Frame `index` is now on the canvas. */
  drawn: (index: number) => void;
  /** The requested frame is (not) being waited for. */
  loading: (loading: boolean) => void;
  error: (index: number, error: unknown) => void;
  zoom: (zoom: number) => void;
}

type Listeners = { [K in keyof FrameStageEvents]: Set<FrameStageEvents[K]> };

export class FrameStage {
  private currentMode: StageMode = "view";
  /** The layer over the frame, when an overlay canvas was given. */
  readonly annotations: AnnotationLayer | null = null;
  private readonly view: ZoomView;
  private readonly cache: FrameCache;
  private readonly numFrames: number;
  private wanted = -1;
  private waiting = false;
  private readonly listeners: Listeners = { drawn: new Set(), loading: new Set(), error: new Set(), zoom: new Set() };
  private readonly video: Size;
  private pointer: Point | null = null;
  private loupeOn = true;
  private gestures: GestureState = { panning: false };
  private readonly offs: (() => void)[] = [];

  constructor(canvas: HTMLCanvasElement, options: FrameStageOptions) {
    const { video } = options;
    this.numFrames = video.numFrames;
    this.video = { width: video.width, height: video.height };
    this.view = new ZoomView(canvas, this.video);
    const load = options.load ?? (options.frameUrl ? imageBitmapLoader(options.frameUrl) : undefined);
    if (!load) throw new Error("FrameStage needs `load` or `frameUrl`");
    this.cache = new FrameCache({
      numFrames: video.numFrames,
      load,
      radius: options.prefetchRadius,
    });
    if (options.overlay) {
      const layer = new AnnotationLayer(options.overlay, video);
      this.annotations = layer;
      layer.setViewport(this.view.store, this.view.viewport);
      this.offs.push(
        this.view.onViewport((store, vp) => {
          layer.setViewport(store, vp);
        }),
      );
      layer.decorate = (ctx, vp, dpr) => {
        this.drawLoupe(ctx, vp.scale, dpr);
      };
    }
    // The overlay (when there is one) is on top and gets the pointer.
    const g = bindGestures(options.overlay ?? canvas, {
      click: () => undefined, // clicks are the annotation layer's
      canPan: () => {
        const a = this.annotations?.activity ?? null;
        return this.zoom > 1 && (a === null || a === "add");
      },
      pan: (dx, dy) => {
        this.view.panClient(dx, dy);
        this.zoomChanged();
      },
      panEnd: () => {
        this.annotations?.redraw();
      },
      zoom: (at, factor) => {
        this.view.zoomAtClient(at, factor);
        this.zoomChanged();
      },
      hover: (at) => {
        this.pointer = at;
        this.annotations?.redraw();
      },
    });
    this.gestures = g.state;
    this.offs.push(g.off);
  }

  get zoom(): number {
    return this.view.zoomState.zoom;
  }

  /** Zoom by `factor` about the centre of the canvas. */
  zoomBy(factor: number): void {
    this.view.zoomAtCentre(factor);
    this.zoomChanged();
  }

  resetZoom(): void {
    this.view.resetZoom();
    this.zoomChanged();
  }

  get loupe(): boolean {
    return this.loupeOn;
  }

  setLoupe(on: boolean): void {
    this.loupeOn = on;
    this.view.canvas.dataset.loupe = on ? "on" : "off";
    this.annotations?.redraw();
  }

  /** Tracks drawn over the frame (on the annotation layer). */
  setTracks(tracks: readonly DrawnTrack[], shown: boolean): void {
    this.annotations?.setTracks(tracks, shown);
  }

  get mode(): StageMode {
    return this.currentMode;
  }

  /** Switch the pointer behaviour in one place (the overlay ignores the pointer in "view"). */
  setMode(mode: StageMode): void {
    this.currentMode = mode;
    this.annotations?.setMode(mode);
  }

  on<K extends keyof FrameStageEvents>(event: K, listener: FrameStageEvents[K]): () => void {
    this.listeners[event].add(listener);
    return () => {
      this.listeners[event].delete(listener);
    };
  }

  /** The frame index currently drawn (null before the first frame arrives). */
  get shownFrame(): number | null {
    return this.view.frameIndex;
  }

  /**
   * Show frame t. A cached frame is painted synchronously, in the same task as the key press;
   * otherwise the previous frame stays up until t arrives, unless t is no longer wanted by then.
   */
  show(t: number): void {
    const index = clampFrameIndex(t, this.numFrames);
    this.wanted = index;
    const cached = this.cache.get(index);
    if (cached) {
      this.paint(cached, index);
      void this.cache.setCursor(index).catch(() => undefined);
      return;
    }
    this.setWaiting(true);
    this.cache.setCursor(index).then(
      (bitmap) => {
        if (this.wanted === index) this.paint(bitmap, index);
      },
      (err: unknown) => {
        if (isAbortError(err) || this.wanted !== index) return;
        this.setWaiting(false);
        for (const l of this.listeners.error) l(index, err);
      },
    );
  }

  clientToVideo(client: Point): Point {
    return this.view.clientToVideo(client);
  }

  resize(): void {
    this.view.resize();
  }

  dispose(): void {
    for (const off of this.offs) off();
    this.cache.dispose();
    this.annotations?.dispose();
    this.view.dispose();
    for (const set of Object.values(this.listeners) as Set<unknown>[]) set.clear();
  }

  private paint(bitmap: ImageBitmap, index: number): void {
    this.cache.pin(index);
    this.view.draw(bitmap, index);
    this.annotations?.setFrame(index);
    this.setWaiting(false);
    for (const l of this.listeners.drawn) l(index);
  }

  private zoomChanged(): void {
    for (const l of this.listeners.zoom) l(this.zoom);
  }

  /** The loupe over the annotation layer: while placing or dragging a query, or drawing a box. */
  private drawLoupe(ctx: CanvasRenderingContext2D, viewScale: number, dpr: number): void {
    const shown = this.paintLoupe(ctx, viewScale, dpr);
    const layer = this.annotations;
    if (layer) layer.canvas.dataset.loupe = shown ? "shown" : "";
  }

  private paintLoupe(ctx: CanvasRenderingContext2D, viewScale: number, dpr: number): boolean {
    const layer = this.annotations;
    const bitmap = this.view.currentBitmap;
    if (!layer || !this.loupeOn || !this.pointer || !bitmap || this.gestures.panning) return false;
    const mode = this.currentMode;
    if (!(mode === "add-query" || mode === "draw-box" || layer.activity === "drag")) return false;
    const at = this.view.clientToVideo(this.pointer);
    if (at.x < 0 || at.y < 0 || at.x >= this.video.width || at.y >= this.video.height) return false;
    const diameter = LOUPE_DIAMETER_CSS * dpr;
    drawLoupe(ctx, {
      bitmap,
      video: this.video,
      at,
      centre: loupePlacement(this.view.clientToCanvas(this.pointer), diameter, this.view.store, 28 * dpr),
      diameter,
      viewScale,
      loupeScale: Math.max(viewScale * 3, LOUPE_MIN_PIXEL_CSS * dpr),
      dpr,
    });
    return true;
  }

  private setWaiting(waiting: boolean): void {
    if (this.waiting === waiting) return;
    this.waiting = waiting;
    for (const l of this.listeners.loading) l(waiting);
  }
}
