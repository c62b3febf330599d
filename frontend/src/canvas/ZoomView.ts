import {
  DEFAULT_ZOOM_LIMITS,
  backingStoreSize,
  clientToCanvas,
  clientToVideo,
  cssTransform,
  fitState,
  frameRect,
  normaliseZoom,
  panBy,
  videoToClient,
  zoomAbout,
  zoomTo,
  zoomedViewport,
  type Point,
  type Size,
  type Viewport,
  type ZoomLimits,
  type ZoomState,
} from "./geometry";

/** What a view draws: a decoded frame (an ImageBitmap in the app, a canvas in tests). */
export type FrameBitmap = CanvasImageSource & { width: number; height: number };

/** Draws marks over the frame, in canvas px (vp maps video px there). */
export type Decorate = (ctx: CanvasRenderingContext2D, vp: Viewport, dpr: number) => void;

/**
 * One frame bitmap in a <canvas> with wheel-style zoom and pan, devicePixelRatio-aware. It
 * exposes what it shows for tests and tools: `data-frame` (index drawn; absent while
 * the frame is loading), `data-scale`, `data-offset-x`, `data-offset-y` (canvas = video × scale +
 * offset, backing-store px), the same in CSS px of the canvas box (`data-css-scale-x/y`,
 * `data-css-offset-x/y`), `data-zoom` and `data-video-width/height`. All coordinate maths goes
 * through geometry.ts, so a click maps to the same video point at any zoom.
 */
export class ZoomView {
  readonly canvas: HTMLCanvasElement;
  private readonly ctx: CanvasRenderingContext2D;
  private readonly video: Size;
  private readonly limits: ZoomLimits;
  private state: ZoomState;
  private vp: Viewport = { scale: 1, offsetX: 0, offsetY: 0 };
  private bitmap: FrameBitmap | null = null;
  private fitted: FrameBitmap | null = null;
  private fast = false;
  private drewFast = false;
  private index: number | null = null;
  private placeholder = "";
  private cssWidth = 0;
  private readonly resizeObserver: ResizeObserver | null = null;
  private readonly onResize: (() => void) | undefined;
  decorate: Decorate | null = null;
  private readonly viewportListeners = new Set<(store: Size, vp: Viewport) => void>();

  constructor(canvas: HTMLCanvasElement, video: Size, options: { limits?: ZoomLimits; onResize?: () => void } = {}) {
    const ctx = canvas.getContext("2d", { alpha: false });
    if (!ctx) throw new Error("2D canvas is not available");
    this.canvas = canvas;
    this.ctx = ctx;
    this.video = video;
    this.limits = options.limits ?? DEFAULT_ZOOM_LIMITS;
    this.onResize = options.onResize;
    this.state = fitState(video);
    canvas.dataset.videoWidth = String(video.width);
    canvas.dataset.videoHeight = String(video.height);
    if (typeof ResizeObserver !== "undefined") {
      this.resizeObserver = new ResizeObserver(() => {
        this.resize();
      });
      this.resizeObserver.observe(canvas);
    }
    this.resize();
  }

  get viewport(): Viewport {
    return this.vp;
  }

  /** Called after every zoom, pan and resize with the store size and viewport (layers on top). */
  onViewport(listener: (store: Size, vp: Viewport) => void): () => void {
    this.viewportListeners.add(listener);
    return () => {
      this.viewportListeners.delete(listener);
    };
  }

  get zoomState(): ZoomState {
    return this.state;
  }

  /** Backing-store size (canvas px). */
  get store(): Size {
    return { width: this.canvas.width, height: this.canvas.height };
  }

  /**
   * Canvas px per CSS px, as of the last resize (the ResizeObserver's): read at every paint, it
   * must not ask for the layout (getBoundingClientRect would lay out the page the key changed).
   */
  get dpr(): number {
    return this.cssWidth > 0 ? this.canvas.width / this.cssWidth : 1;
  }

  get frameIndex(): number | null {
    return this.index;
  }

  get currentBitmap(): FrameBitmap | null {
    return this.bitmap;
  }

  resize(): void {
    const rect = this.canvas.getBoundingClientRect();
    this.cssWidth = rect.width;
    const store = backingStoreSize(
      { width: rect.width, height: rect.height },
      typeof window === "undefined" ? 1 : window.devicePixelRatio,
    );
    if (this.canvas.width !== store.width || this.canvas.height !== store.height) {
      this.canvas.width = store.width;
      this.canvas.height = store.height;
    }
    this.apply(this.state);
    this.onResize?.();
  }

  setZoom(state: ZoomState): void {
    this.apply(state);
  }

  /** Zoom by `factor` about a point given in client px (the pointer). */
  zoomAtClient(client: Point, factor: number): void {
    const anchor = clientToCanvas(client, this.canvas.getBoundingClientRect(), this.store);
    this.apply(zoomAbout(this.state, this.video, this.store, anchor, factor, this.limits));
  }

  /** Zoom by `factor` about the canvas centre. */
  zoomAtCentre(factor: number): void {
    const anchor = { x: this.canvas.width / 2, y: this.canvas.height / 2 };
    this.apply(zoomAbout(this.state, this.video, this.store, anchor, factor, this.limits));
  }

  /** Zoom to `zoom` with video point p in the middle (as far as the edges allow). */
  zoomOn(zoom: number, p: Point): void {
    this.apply(zoomTo(this.video, this.store, zoom, p, this.limits));
  }

  /** Drag by (dx, dy) client px. */
  panClient(dx: number, dy: number): void {
    const d = this.dpr;
    this.apply(panBy(this.state, this.video, this.store, dx * d, dy * d));
  }

  resetZoom(): void {
    this.apply(fitState(this.video));
  }

  /**
   * Show `bitmap` as frame `index`. `fitted`: the same frame already scaled to the size it is
   * drawn at (fit zoom), drawn instead whenever the frame's rectangle has that size. `fast`: a
   * frame that is on screen for a moment only (a held key, playback): a full frame drawn
   * downscaled is filtered bilinearly (≈ 1 ms at 1080p) rather than with mipmaps (≈ 8 ms);
   * `drawnFast` then says so, and the caller draws it again once the motion stops.
   */
  draw(bitmap: FrameBitmap, index: number, fitted: FrameBitmap | null = null, fast = false): void {
    this.bitmap = bitmap;
    this.fitted = fitted;
    this.fast = fast;
    this.index = index;
    this.placeholder = "";
    this.paint();
  }

  /** Nothing to show (the frame is on its way): an empty stage with a short text. */
  clear(text = ""): void {
    this.bitmap = null;
    this.fitted = null;
    this.index = null;
    this.placeholder = text;
    this.paint();
  }

  redraw(): void {
    this.paint();
  }

  /** The frame on screen was drawn downscaled with the fast filter (see draw). */
  get drawnFast(): boolean {
    return this.drewFast;
  }

  clientToVideo(client: Point): Point {
    return clientToVideo(client, this.canvas.getBoundingClientRect(), this.store, this.vp);
  }

  videoToClient(p: Point): Point {
    return videoToClient(p, this.canvas.getBoundingClientRect(), this.store, this.vp);
  }

  clientToCanvas(client: Point): Point {
    return clientToCanvas(client, this.canvas.getBoundingClientRect(), this.store);
  }

  dispose(): void {
    this.resizeObserver?.disconnect();
    this.viewportListeners.clear();
    this.bitmap = null;
    this.fitted = null;
    this.decorate = null;
  }

  private apply(state: ZoomState): void {
    this.state = normaliseZoom(state, this.video, this.store, this.limits);
    this.vp = zoomedViewport(this.video, this.store, this.state);
    const d = this.canvas.dataset;
    d.scale = String(this.vp.scale);
    d.offsetX = String(this.vp.offsetX);
    d.offsetY = String(this.vp.offsetY);
    d.zoom = String(this.state.zoom);
    // The same transform in CSS px of the canvas box, for tests that move a real mouse.
    const css = cssTransform(this.vp, this.canvas.getBoundingClientRect(), this.store);
    d.cssScaleX = String(css.scaleX);
    d.cssScaleY = String(css.scaleY);
    d.cssOffsetX = String(css.offsetX);
    d.cssOffsetY = String(css.offsetY);
    this.paint();
    for (const l of this.viewportListeners) l(this.store, this.vp);
  }

  private paint(): void {
    const { ctx, canvas } = this;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#111418";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    this.drewFast = false;
    if (!this.bitmap) {
      delete canvas.dataset.frame;
      if (this.placeholder) {
        const dpr = this.dpr;
        ctx.fillStyle = "#9aa5b4";
        ctx.font = `${String(Math.round(15 * dpr))}px system-ui, sans-serif`;
        ctx.textAlign = "center";
        ctx.textBaseline = "middle";
        ctx.fillText(this.placeholder, canvas.width / 2, canvas.height / 2);
      }
      return;
    }
    const r = frameRect(this.video, this.vp);
    const f = this.fitted;
    // The pre-scaled copy when it has the rectangle's size (to under a pixel): a ~1:1 draw.
    const src = f && Math.abs(f.width - r.width) <= 1 && Math.abs(f.height - r.height) <= 1 ? f : this.bitmap;
    ctx.imageSmoothingEnabled = src === f || this.vp.scale < 2;
    // Filtering a downscale with mipmaps costs the page ≈ 8 ms a 1080p frame; bilinear ≈ 1 ms.
    const fast = src !== f && this.fast && this.vp.scale < 1;
    ctx.imageSmoothingQuality = src === f || fast ? "low" : "high";
    try {
      ctx.drawImage(src, 0, 0, src.width, src.height, r.x, r.y, r.width, r.height);
    } catch {
      return; // a bitmap closed under us (evicted): the next show() repaints
    }
    this.drewFast = fast;
    this.decorate?.(ctx, this.vp, this.dpr);
    if (this.index !== null) canvas.dataset.frame = String(this.index);
  }
}
