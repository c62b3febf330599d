import { AnnotationLayer, type AnnotationMode } from "./AnnotationLayer";
import { FrameCache, imageBitmapLoader, isAbortError, type FrameLoader } from "./FrameCache";
import { FrameView } from "./FrameView";
import { clampFrameIndex, type Point, type Size } from "./geometry";

/**
 * The canvas facade React talks to: one object per mounted video canvas. It owns the view and
 * the frame cache, and reports back through a small set of events. `mode` is explicit so that
 * later interaction modes (placing points, zoom) switch behaviour in one place.
 */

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
}

type Listeners = { [K in keyof FrameStageEvents]: Set<FrameStageEvents[K]> };

export class FrameStage {
  private currentMode: StageMode = "view";
  /** The layer over the frame, when an overlay canvas was given. */
  readonly annotations: AnnotationLayer | null = null;
  private readonly view: FrameView;
  private readonly cache: FrameCache;
  private readonly numFrames: number;
  private wanted = -1;
  private waiting = false;
  private readonly listeners: Listeners = { drawn: new Set(), loading: new Set(), error: new Set() };

  constructor(canvas: HTMLCanvasElement, options: FrameStageOptions) {
    const { video } = options;
    this.numFrames = video.numFrames;
    this.view = new FrameView(canvas, { width: video.width, height: video.height });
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
      this.view.onViewport((store, vp) => {
        layer.setViewport(store, vp);
      });
    }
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

  private setWaiting(waiting: boolean): void {
    if (this.waiting === waiting) return;
    this.waiting = waiting;
    for (const l of this.listeners.loading) l(waiting);
  }
}
